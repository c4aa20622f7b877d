//! `hooke accuracy`: a work-precision study against a converged float64 reference.

use std::path::{Path, PathBuf};

use clap::Args;
use hooke::IntegratorKind;
use hooke::study::accuracy::{self, AccuracyConfig, AccuracyReport, Curve, Point};
use serde::Serialize;

use crate::bench::progress;
use crate::error::CliError;
use crate::plot::{self, COLORS, Panel, Series};
use crate::scenes::SceneArgs;

#[derive(Args, Clone, Debug)]
pub struct AccuracyArgs {
    #[command(flatten)]
    pub scene: SceneArgs,
    /// Simulated time every run covers, s
    #[arg(long, default_value_t = 0.05)]
    pub t_end: f64,
    /// Time steps to try, s, comma-separated (default: halving from 1/w_max)
    #[arg(long, value_delimiter = ',')]
    pub dt: Vec<f64>,
    /// Number of dt levels when --dt is not given
    #[arg(long, default_value_t = 7)]
    pub levels: u32,
    /// Integrators, comma-separated, or all
    #[arg(long, default_value = "all")]
    pub integrator: String,
    /// Precisions: both (f64 and f32) or f64 (the reference is always f64)
    #[arg(long, default_value = "both")]
    pub precision: String,
    /// Worker threads (1: the serial backend)
    #[arg(long, default_value_t = 1)]
    pub threads: usize,
    /// Folder for accuracy.csv, accuracy.json and accuracy.svg
    #[arg(long, default_value = "hooke-accuracy")]
    pub out: PathBuf,
    /// One JSON object per integrator, one per line
    #[arg(long)]
    pub json: bool,
}

/// Parses `all` or a comma-separated list of integrators.
pub fn integrator_list(s: &str) -> Result<Vec<IntegratorKind>, CliError> {
    if s == "all" {
        return Ok(IntegratorKind::ALL.to_vec());
    }
    s.split(',')
        .map(|name| {
            IntegratorKind::parse(name.trim()).ok_or_else(|| {
                let names: Vec<_> = IntegratorKind::ALL.iter().map(|k| k.name()).collect();
                CliError::option("--integrator", format!("{name}: expected one of {}, or all", names.join(", ")))
            })
        })
        .collect()
}

/// One point as `--json` and the JSON file give it.
#[derive(Serialize)]
struct PointOut {
    dt: f64,
    steps: u64,
    wall_ms: f64,
    force_evals: u64,
    cg_products: u64,
    rms_error: Option<f64>,
    max_error: Option<f64>,
    energy_error: Option<f64>,
    max_strain: Option<f64>,
    stable: bool,
    pareto_wall: bool,
    pareto_evals: bool,
}

fn finite(v: f64) -> Option<f64> {
    v.is_finite().then_some(v)
}

impl From<&Point> for PointOut {
    fn from(p: &Point) -> Self {
        Self {
            dt: p.dt,
            steps: p.steps,
            wall_ms: p.wall_ms,
            force_evals: p.force_evals,
            cg_products: p.cg_products,
            rms_error: finite(p.rms_error),
            max_error: finite(p.max_error),
            energy_error: finite(p.energy_error),
            max_strain: finite(p.max_strain),
            stable: p.stable,
            pareto_wall: p.pareto_wall,
            pareto_evals: p.pareto_evals,
        }
    }
}

/// One integrator (the `--json` contract: integrator, order, points).
#[derive(Serialize)]
struct IntegratorOut {
    scene: String,
    size: String,
    nodes: usize,
    springs: usize,
    integrator: String,
    /// Observed order in f64 (null when the asymptotic range held under two points).
    order: Option<f64>,
    /// The dts the order was fitted over.
    order_fit_dts: Vec<f64>,
    /// Precision of `points`.
    precision: &'static str,
    t_end: f64,
    w_max: f64,
    reference_dt: f64,
    reference_error_estimate: f64,
    points: Vec<PointOut>,
    /// The same ladder in f32 (empty with --precision f64).
    points_f32: Vec<PointOut>,
    /// Smallest RMS error reached in f32: where round-off stops it falling.
    min_error_f32: Option<f64>,
}

#[derive(Serialize)]
struct ReportOut<'a> {
    scene: String,
    size: String,
    t_end: f64,
    nodes: usize,
    springs: usize,
    w_max: f64,
    reference: ReferenceOut,
    integrators: &'a [IntegratorOut],
    recommendations: Vec<RecommendationOut>,
}

#[derive(Serialize)]
struct ReferenceOut {
    integrator: &'static str,
    precision: &'static str,
    dt: f64,
    steps: u64,
    rms_vs_double_step: f64,
    error_estimate: f64,
    energy_scale: f64,
    max_strain: f64,
}

#[derive(Serialize)]
struct RecommendationOut {
    tolerance: f64,
    integrator: Option<String>,
    precision: Option<&'static str>,
    dt: Option<f64>,
    wall_ms: Option<f64>,
    line: String,
}

/// Runs `hooke accuracy`.
pub fn run(args: &AccuracyArgs) -> Result<(), CliError> {
    let integrators = integrator_list(&args.integrator)?;
    if !(args.t_end.is_finite() && args.t_end > 0.0) {
        return Err(CliError::option("--t-end", format!("{}: must be a finite number > 0", args.t_end)));
    }
    if let Some(bad) = args.dt.iter().find(|d| !(d.is_finite() && **d > 0.0 && **d <= args.t_end)) {
        return Err(CliError::option("--dt", format!("{bad}: each dt must be finite, > 0 and at most --t-end")));
    }
    if args.levels == 0 || args.levels > 16 {
        return Err(CliError::option("--levels", format!("{}: expected 1 to 16", args.levels)));
    }
    let threads = crate::scenes::threads(Some(args.threads))?;
    let f32 = match args.precision.as_str() {
        "both" => true,
        "f64" => false,
        other => return Err(CliError::option("--precision", format!("{other}: expected both or f64"))),
    };
    let label = args.scene.label();
    let scene = args.scene.build::<f64>()?;
    let config = AccuracyConfig {
        t_end: args.t_end,
        dts: args.dt.clone(),
        levels: args.levels,
        integrators,
        f32,
        threads,
        ..AccuracyConfig::default()
    };
    let pb = progress(accuracy::planned_runs(&config), args.json, format!("accuracy {} {}", label.scene, label.size));
    let mut first = true;
    let report = accuracy::study(&scene, &config, &mut |msg| {
        if !first {
            pb.inc(1);
        }
        first = false;
        pb.set_message(msg.to_string());
    })?;
    pb.finish_and_clear();

    let per: Vec<IntegratorOut> = config
        .integrators
        .iter()
        .map(|&kind| {
            let f64c = report.curve(kind, "f64");
            let f32c = report.curve(kind, "f32");
            IntegratorOut {
                scene: label.scene.clone(),
                size: label.size.clone(),
                nodes: report.nodes,
                springs: report.springs,
                integrator: kind.name().into(),
                order: f64c.and_then(|c| c.order),
                order_fit_dts: f64c.map(|c| c.fit_dts.clone()).unwrap_or_default(),
                precision: "f64",
                t_end: report.t_end,
                w_max: report.w_max,
                reference_dt: report.reference.dt,
                reference_error_estimate: report.reference.error_estimate,
                points: f64c.map(|c| c.points.iter().map(PointOut::from).collect()).unwrap_or_default(),
                points_f32: f32c.map(|c| c.points.iter().map(PointOut::from).collect()).unwrap_or_default(),
                min_error_f32: f32c.and_then(|c| finite(c.min_error)),
            }
        })
        .collect();

    std::fs::create_dir_all(&args.out).map_err(|e| io(&args.out, e))?;
    let full = ReportOut {
        scene: label.scene.clone(),
        size: label.size.clone(),
        t_end: report.t_end,
        nodes: report.nodes,
        springs: report.springs,
        w_max: report.w_max,
        reference: ReferenceOut {
            integrator: "rk4",
            precision: "f64",
            dt: report.reference.dt,
            steps: report.reference.steps,
            rms_vs_double_step: report.reference.rms_vs_double_step,
            error_estimate: report.reference.error_estimate,
            energy_scale: report.reference.energy_scale,
            max_strain: report.reference.max_strain,
        },
        integrators: &per,
        recommendations: report
            .recommendations
            .iter()
            .map(|r| RecommendationOut {
                tolerance: r.tolerance,
                integrator: r.choice.map(|c| c.0.name().to_string()),
                precision: r.choice.map(|c| c.1),
                dt: r.choice.map(|c| c.2.dt),
                wall_ms: r.choice.map(|c| c.2.wall_ms),
                line: r.line.clone(),
            })
            .collect(),
    };
    let json_path = args.out.join("accuracy.json");
    write(&json_path, &serde_json::to_string_pretty(&full).unwrap_or_default())?;
    let csv_path = args.out.join("accuracy.csv");
    write(&csv_path, &csv(&report))?;
    let svg_path = args.out.join("accuracy.svg");
    write(&svg_path, &svg(&report, &format!("{} {}", label.scene, label.size)))?;

    if args.json {
        for p in &per {
            println!("{}", serde_json::to_string(p).unwrap_or_default());
        }
        return Ok(());
    }
    print_text(&report, &label.scene, &label.size);
    println!("wrote {}, {} and {}", csv_path.display(), json_path.display(), svg_path.display());
    Ok(())
}

fn io(path: &Path, source: std::io::Error) -> CliError {
    CliError::Io { path: path.display().to_string(), source }
}

fn write(path: &Path, text: &str) -> Result<(), CliError> {
    std::fs::write(path, text).map_err(|e| io(path, e))
}

fn csv(report: &AccuracyReport) -> String {
    let mut s = String::from(
        "integrator,precision,dt,steps,wall_ms,force_evals,cg_products,rms_error,max_error,energy_error,max_strain,stable,pareto_wall,pareto_evals\n",
    );
    for c in &report.curves {
        for p in &c.points {
            s.push_str(&format!(
                "{},{},{:e},{},{:.4},{},{},{:e},{:e},{:e},{:e},{},{},{}\n",
                c.integrator.name(),
                c.precision,
                p.dt,
                p.steps,
                p.wall_ms,
                p.force_evals,
                p.cg_products,
                p.rms_error,
                p.max_error,
                p.energy_error,
                p.max_strain,
                p.stable,
                p.pareto_wall,
                p.pareto_evals
            ));
        }
    }
    s
}

fn color(kind: IntegratorKind) -> &'static str {
    let i = IntegratorKind::ALL.iter().position(|k| *k == kind).unwrap_or(0);
    COLORS[i % COLORS.len()]
}

fn series(c: &Curve, x: fn(&Point) -> f64, rings: fn(&Point) -> bool) -> Series {
    let stable: Vec<&Point> = c.points.iter().filter(|p| p.stable).collect();
    let mut s = Series::new(
        format!(
            "{} {}{}",
            c.integrator.name(),
            c.precision,
            c.order.map(|o| format!(" (order {o:.2})")).unwrap_or_default()
        ),
        stable.iter().map(|p| (x(p), p.rms_error)).collect(),
        color(c.integrator),
    );
    s.dashed = c.precision == "f32";
    s.rings = stable.iter().map(|p| rings(p)).collect();
    s
}

/// Error against wall time and against force evaluations, log-log, Pareto front ringed.
pub fn svg(report: &AccuracyReport, scene: &str) -> String {
    let wall: Vec<Series> = report.curves.iter().map(|c| series(c, |p| p.wall_ms, |p| p.pareto_wall)).collect();
    let evals: Vec<Series> =
        report.curves.iter().map(|c| series(c, |p| p.force_evals as f64, |p| p.pareto_evals)).collect();
    let notes = vec![
        "solid: f64, dashed: f32; ringed: Pareto front (no run is both cheaper and more accurate)".to_string(),
        format!(
            "reference: rk4 f64 at dt {:.2e} s (error estimate {:.1e} m)",
            report.reference.dt, report.reference.error_estimate
        ),
    ];
    plot::render(
        &format!("Work-precision, {scene}: RMS position error at t = {} s", report.t_end),
        &[
            Panel {
                title: "error vs wall time".into(),
                x_label: "wall time, ms".into(),
                y_label: "RMS position error, m".into(),
                series: wall,
                notes: notes.clone(),
            },
            Panel {
                title: "error vs force evaluations".into(),
                x_label: "force evaluations (implicit: + CG products)".into(),
                y_label: "RMS position error, m".into(),
                series: evals,
                notes: Vec::new(),
            },
        ],
    )
}

fn print_text(report: &AccuracyReport, scene: &str, size: &str) {
    println!(
        "work-precision: {scene} {size}, {} nodes, {} springs, t_end {} s, w_max {:.1} rad/s",
        report.nodes, report.springs, report.t_end, report.w_max
    );
    let r = &report.reference;
    println!(
        "reference: rk4 f64 at dt {:.3e} s ({} steps); vs twice the step {:.2e} m, so its error is about {:.1e} m",
        r.dt, r.steps, r.rms_vs_double_step, r.error_estimate
    );
    let kinds: Vec<IntegratorKind> = report.curves.iter().map(|c| c.integrator).fold(Vec::new(), |mut v, k| {
        if !v.contains(&k) {
            v.push(k);
        }
        v
    });
    for kind in kinds {
        let c64 = report.curve(kind, "f64");
        let c32 = report.curve(kind, "f32");
        println!();
        println!(
            "{}: observed order {}",
            kind.name(),
            c64.and_then(|c| c.order).map_or("n/a".to_string(), |o| format!("{o:.3}"))
        );
        println!(
            "  {:>10} {:>7} {:>10} {:>8} {:>11} {:>11} {:>11} {:>10} {:>11}",
            "dt", "steps", "wall ms", "evals", "rms f64", "max f64", "energy err", "strain", "rms f32"
        );
        let Some(c64) = c64 else { continue };
        for (i, p) in c64.points.iter().enumerate() {
            let f32e = c32.and_then(|c| c.points.get(i)).map(|q| q.rms_error);
            let e = |v: f64| if v.is_finite() { format!("{v:.3e}") } else { "unstable".into() };
            println!(
                "  {:>10.3e} {:>7} {:>10.3} {:>8} {:>11} {:>11} {:>11} {:>10} {:>11}{}",
                p.dt,
                p.steps,
                p.wall_ms,
                p.force_evals,
                e(p.rms_error),
                e(p.max_error),
                e(p.energy_error),
                e(p.max_strain),
                f32e.map_or("-".into(), e),
                if p.pareto_wall { "  *" } else { "" }
            );
        }
    }
    println!();
    println!("(* on the Pareto front of error against wall time)");
    println!("recommendations:");
    for rec in &report.recommendations {
        println!("  {}", rec.line);
    }
}
