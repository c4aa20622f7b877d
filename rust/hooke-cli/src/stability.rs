//! `hooke stability`: the largest stable dt per integrator, measured by
//! bisection, beside the bound from the sharp `ω_max`.

use std::path::PathBuf;
use std::time::Duration;

use clap::Args;
use hooke::study::stability::{Prepared, StabilityConfig, StabilityResult};
use hooke::study::{self, Bound};
use hooke::{Cpu, IntegratorKind, Real, Scene};
use serde::Serialize;

use crate::accuracy::integrator_list;
use crate::bench::progress;
use crate::error::CliError;
use crate::plot::{self, COLORS, Panel, Series};
use crate::scenes::SceneArgs;

#[derive(Args, Clone, Debug)]
pub struct StabilityArgs {
    #[command(flatten)]
    pub scene: SceneArgs,
    /// Integrators, comma-separated, or all
    #[arg(long, default_value = "all")]
    pub integrator: String,
    /// Runs with the scene's dashpots and drag (on), without (off), or both
    #[arg(long, default_value = "both")]
    pub damped: String,
    /// Steps per trial run
    #[arg(long, default_value_t = 1000)]
    pub horizon: u64,
    /// Scalar type of the runs: f64 (default: resolves slow growth) or f32
    #[arg(long, default_value = "f64")]
    pub precision: String,
    /// Wall time per integrator for the real-time factor at the auto dt, s (0: skip)
    #[arg(long, default_value_t = 0.3)]
    pub rtf_seconds: f64,
    /// Folder for stability.json and stability.svg
    #[arg(long, default_value = "hooke-stability")]
    pub out: PathBuf,
    /// One JSON object per (integrator, damped) pair, one per line
    #[arg(long)]
    pub json: bool,
}

#[derive(Serialize)]
struct TrialOut {
    dt: f64,
    y: f64,
    verdict: &'static str,
    growth_per_step: Option<f64>,
    theory_growth_per_step: Option<f64>,
    steps: u64,
}

/// One (integrator, damped) pair: the `--json` contract.
#[derive(Serialize)]
struct PairOut {
    scene: String,
    size: String,
    integrator: String,
    damped: bool,
    /// Largest stable dt measured, s (null: none on the ladder was stable).
    dt_stable: Option<f64>,
    /// The largest dt tried was stable: dt_stable is a lower bound.
    stable_at_every_dt: bool,
    /// Test-equation bound at w_max, s (null when there is none: see bound_kind).
    dt_bound: Option<f64>,
    /// "finite", "never" (no stable dt) or "always" (stable at every dt).
    bound_kind: &'static str,
    /// The safer bound the auto dt takes a fraction of, s.
    dt_bound_safe: Option<f64>,
    /// dt_stable / dt_bound.
    ratio: Option<f64>,
    w_max: f64,
    w_gershgorin: f64,
    zeta: f64,
    /// Auto time step of this integrator on the scene as built (with damping), s.
    auto_dt: f64,
    /// Simulated seconds per wall second at the auto dt (f32, serial; damped rows only).
    real_time_factor: Option<f64>,
    precision: &'static str,
    horizon_steps: u64,
    trials: Vec<TrialOut>,
}

fn finite(v: f64) -> Option<f64> {
    v.is_finite().then_some(v)
}

/// Runs `hooke stability`.
pub fn run(args: &StabilityArgs) -> Result<(), CliError> {
    let integrators = integrator_list(&args.integrator)?;
    let damping: &[bool] = match args.damped.as_str() {
        "both" => &[false, true],
        "on" => &[true],
        "off" => &[false],
        other => return Err(CliError::option("--damped", format!("{other}: expected both, on or off"))),
    };
    if args.horizon < 8 || args.horizon > 10_000_000 {
        return Err(CliError::option("--horizon", format!("{}: expected 8 to 10000000 steps", args.horizon)));
    }
    if !(args.rtf_seconds.is_finite() && (0.0..=60.0).contains(&args.rtf_seconds)) {
        return Err(CliError::option("--rtf-seconds", format!("{}: expected 0 to 60", args.rtf_seconds)));
    }
    match args.precision.as_str() {
        "f64" => run_in::<f64>(args, &integrators, damping),
        "f32" => run_in::<f32>(args, &integrators, damping),
        other => Err(CliError::option("--precision", format!("{other}: expected f64 or f32"))),
    }
}

fn run_in<T: Real>(args: &StabilityArgs, integrators: &[IntegratorKind], damping: &[bool]) -> Result<(), CliError> {
    let label = args.scene.label();
    let scene: Scene<T> = args.scene.build::<T>()?;
    let config = StabilityConfig { horizon_steps: args.horizon, ..StabilityConfig::default() };
    let spectrum = study::spectrum(&scene.model, &scene.initial.pos, config.power);
    // About 20 trials per pair; the bar is a guide.
    let pb = progress(
        20 * (integrators.len() * damping.len()) as u64,
        args.json,
        format!("stability {} {}", label.scene, label.size),
    );
    let mut rows = Vec::new();
    let mut out = Vec::new();
    for &damped in damping {
        let prepared = Prepared::new(&scene, damped, &config);
        for &kind in integrators {
            pb.set_message(format!("{} {}", kind.name(), if damped { "damped" } else { "undamped" }));
            let mut backend = Cpu::<T>::serial();
            let r = prepared.measure_with(kind, &mut backend, &config, &mut |_| pb.inc(1));
            let auto_dt = study::auto_dt(kind, &spectrum);
            let rtf = if damped && args.rtf_seconds > 0.0 {
                let s32 = scene.cast::<f32>();
                Some(
                    study::real_time_factor(
                        &s32,
                        kind,
                        Box::new(Cpu::serial()),
                        Duration::from_secs_f64(args.rtf_seconds),
                    )?
                    .factor,
                )
            } else {
                None
            };
            out.push(pair(&label.scene, &label.size, &r, auto_dt, rtf, T::NAME, config.horizon_steps));
            rows.push(r);
        }
    }
    pb.finish_and_clear();
    std::fs::create_dir_all(&args.out).map_err(|e| CliError::Io { path: args.out.display().to_string(), source: e })?;
    let json_path = args.out.join("stability.json");
    std::fs::write(&json_path, serde_json::to_string_pretty(&out).unwrap_or_default())
        .map_err(|e| CliError::Io { path: json_path.display().to_string(), source: e })?;
    let svg_path = args.out.join("stability.svg");
    std::fs::write(&svg_path, svg(&rows, &format!("{} {}", label.scene, label.size)))
        .map_err(|e| CliError::Io { path: svg_path.display().to_string(), source: e })?;
    if args.json {
        for p in &out {
            println!("{}", serde_json::to_string(p).unwrap_or_default());
        }
        return Ok(());
    }
    println!(
        "stability: {} {}, {} nodes; w_max {:.2} rad/s (power iteration, {} iterations), Gershgorin {:.2} rad/s; top-mode zeta {:.4}",
        label.scene,
        label.size,
        scene.model.node_count(),
        spectrum.w_max,
        spectrum.iterations,
        spectrum.w_gershgorin,
        spectrum.zeta
    );
    println!(
        "runs: gravity off, rest state + 1e-4 x mean rest length along the top mode, {} steps, {}",
        config.horizon_steps,
        T::NAME
    );
    println!();
    println!(
        "{:<9} {:<8} {:>12} {:>12} {:>7} {:>12} {:>12} {:>10}",
        "integr.", "damping", "dt stable", "dt bound", "ratio", "auto dt", "trials", "RTF (f32)"
    );
    for p in &out {
        let dt = |v: Option<f64>, none: &str| v.map_or(none.to_string(), |d| format!("{d:.4e}"));
        let stable = match (p.dt_stable, p.stable_at_every_dt) {
            (None, _) => "none".to_string(),
            (Some(d), true) => format!(">={d:.3e}"),
            (Some(d), false) => format!("{d:.4e}"),
        };
        let bound = dt(p.dt_bound, if p.bound_kind == "never" { "none" } else { "any" });
        println!(
            "{:<9} {:<8} {:>12} {:>12} {:>7} {:>12.4e} {:>12} {:>10}",
            p.integrator,
            if p.damped { "on" } else { "off" },
            stable,
            bound,
            p.ratio.map_or("-".into(), |r| format!("{r:.3}")),
            p.auto_dt,
            p.trials.len(),
            p.real_time_factor.map_or("-".into(), |r| format!("{r:.2}"))
        );
    }
    for r in rows.iter().filter(|r| r.dt_stable.is_none()) {
        println!();
        println!(
            "{} ({}): no stable dt; energy growth per step at each dt tried, measured vs the test equation:",
            r.integrator.name(),
            if r.damped { "damped" } else { "undamped" }
        );
        for t in r.trials.iter().filter(|t| t.growth_per_step.is_finite()) {
            println!(
                "  w dt = {:>8.4}: {:>11.4e} measured, {:>11.4e} theory ({})",
                t.y,
                t.growth_per_step,
                t.theory_growth_per_step,
                t.verdict.name()
            );
        }
    }
    println!();
    println!("wrote {} and {}", json_path.display(), svg_path.display());
    Ok(())
}

fn pair(
    scene: &str,
    size: &str,
    r: &StabilityResult,
    auto_dt: f64,
    rtf: Option<f64>,
    precision: &'static str,
    horizon: u64,
) -> PairOut {
    PairOut {
        scene: scene.into(),
        size: size.into(),
        integrator: r.integrator.name().into(),
        damped: r.damped,
        dt_stable: r.dt_stable,
        stable_at_every_dt: r.stable_at_every_dt,
        dt_bound: r.bound.dt(),
        bound_kind: r.bound.name(),
        dt_bound_safe: r.bound_safe.dt(),
        ratio: r.dt_stable.zip(r.bound.dt()).map(|(a, b)| a / b),
        w_max: r.w_max,
        w_gershgorin: r.w_gershgorin,
        zeta: r.zeta,
        auto_dt,
        real_time_factor: rtf,
        precision,
        horizon_steps: horizon,
        trials: r
            .trials
            .iter()
            .map(|t| TrialOut {
                dt: t.dt,
                y: t.y,
                verdict: t.verdict.name(),
                growth_per_step: finite(t.growth_per_step),
                theory_growth_per_step: finite(t.theory_growth_per_step),
                steps: t.steps,
            })
            .collect(),
    }
}

fn color(kind: IntegratorKind) -> &'static str {
    let i = IntegratorKind::ALL.iter().position(|k| *k == kind).unwrap_or(0);
    COLORS[i % COLORS.len()]
}

/// Left: every unstable undamped trial, `ω_max dt` against the measured
/// energy growth per step, with the test equation's as a dashed line. Right: measured
/// stable dt against the bound, one marker per (integrator, damping).
pub fn svg(rows: &[StabilityResult], scene: &str) -> String {
    let mut growth = Vec::new();
    for r in rows.iter().filter(|r| !r.damped || rows.iter().all(|q| q.damped)) {
        let mut trials: Vec<_> =
            r.trials.iter().filter(|t| !t.verdict.is_stable() && t.growth_per_step.is_finite()).collect();
        trials.sort_by(|a, b| a.dt.total_cmp(&b.dt));
        let mut measured = Series::new(
            format!("{} measured", r.integrator.name()),
            trials.iter().map(|t| (t.y, t.growth_per_step)).collect(),
            color(r.integrator),
        );
        measured.line = false;
        measured.dashed = false;
        if trials.is_empty() {
            continue;
        }
        let mut theory = Series::new(
            format!("{} test equation rho^2 - 1", r.integrator.name()),
            trials.iter().map(|t| (t.y, t.theory_growth_per_step)).collect(),
            color(r.integrator),
        );
        theory.marker = "none";
        theory.dashed = true;
        growth.push(measured);
        growth.push(theory);
    }
    // Measured against predicted: one marker per (integrator, damping), the diagonal is agreement.
    let mut limits = Vec::new();
    let mut off = Vec::new();
    let (mut lo, mut hi) = (f64::INFINITY, 0.0f64);
    for r in rows {
        let tag = if r.damped { "damped" } else { "undamped" };
        match (r.bound.dt(), r.dt_stable) {
            (Some(b), Some(m)) => {
                let mut p = Series::new(format!("{} {tag}", r.integrator.name()), vec![(b, m)], color(r.integrator));
                p.line = false;
                p.dashed = r.damped;
                lo = lo.min(b.min(m));
                hi = hi.max(b.max(m));
                limits.push(p);
            }
            (b, m) => off.push(format!(
                "{} {tag}: bound {}, measured {}",
                r.integrator.name(),
                b.map_or(if r.bound == Bound::Never { "none".into() } else { "any dt".into() }, |d| format!(
                    "{d:.3e} s"
                )),
                m.map_or("none".into(), |d| if r.stable_at_every_dt {
                    format!(">= {d:.3e} s (every dt tried)")
                } else {
                    format!("{d:.3e} s")
                })
            )),
        }
    }
    if hi > 0.0 {
        let mut diag = Series::new("measured = bound", vec![(lo / 1.5, lo / 1.5), (hi * 1.5, hi * 1.5)], "#888888");
        diag.marker = "none";
        diag.dashed = true;
        limits.push(diag);
    }
    off.insert(0, "filled: undamped, hollow: damped".into());
    plot::render(
        &format!("Stability, {scene}"),
        &[
            Panel {
                title: "energy growth per step of the unstable undamped runs".into(),
                x_label: "w_max dt".into(),
                y_label: "|energy growth per step|".into(),
                series: growth,
                notes: vec!["dots: measured over the second half of each run; dashed: test equation at w_max".into()],
                v_lines: Vec::new(),
            },
            Panel {
                title: "largest stable dt: measured against the bound".into(),
                x_label: "bound from w_max (test equation), s".into(),
                y_label: "measured by bisection, s".into(),
                series: limits,
                notes: off,
                v_lines: Vec::new(),
            },
        ],
    )
}
