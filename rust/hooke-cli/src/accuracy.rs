// Long: one subcommand; its options and its JSON, CSV, SVG and text outputs of the same report.
//! `hooke accuracy`: a work-precision study against a converged float64 reference.

use std::path::{Path, PathBuf};

use clap::Args;
use hooke::study::accuracy::{self, AccuracyConfig, AccuracyReport, Curve, Method, Point};
use hooke::{GlobalSolve, IntegratorKind, ProjectiveSettings, Scheme};
use serde::{Deserialize, Serialize};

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
    /// Projective: schemes to run, comma-separated (backward-euler, bdf2, midpoint, tr-bdf2)
    #[arg(long, value_delimiter = ',', default_value = "tr-bdf2")]
    pub scheme: Vec<String>,
    /// Projective: global solves to run, comma-separated (direct, chebyshev, multigrid; multigrid on the cloth only)
    #[arg(long, value_delimiter = ',', default_value = "direct")]
    pub global_solve: Vec<String>,
    /// Projective: iteration counts to run, comma-separated
    #[arg(long, value_delimiter = ',', default_value = "10")]
    pub iterations: Vec<u32>,
    /// Projective: anderson | none
    #[arg(long, default_value = "anderson")]
    pub acceleration: String,
    /// Frame steps: 1/30 s halved down to the explicit limit for implicit and projective, the auto step for explicit integrators
    #[arg(long)]
    pub frame_ladder: bool,
    /// The reference's (rk4, f64) first step, s (default: half the finest step)
    #[arg(long, allow_negative_numbers = true)]
    pub reference_dt: Option<f64>,
    /// Most halvings of the reference's step while its Richardson estimate is above 1e-11 m
    #[arg(long, default_value_t = 3)]
    pub reference_refinements: u32,
    /// Stop a run after this many wall seconds and list it as skipped
    #[arg(long, allow_negative_numbers = true)]
    pub max_run_seconds: Option<f64>,
    /// Precisions: both (f64 and f32), f64, or f32 (the reference is always f64)
    #[arg(long, default_value = "both")]
    pub precision: String,
    /// Merge this scene's named methods into a methods table (JSON; created if missing)
    #[arg(long)]
    pub methods_table: Option<PathBuf>,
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

/// Every projective configuration the lists name (schemes × solves × iterations).
fn projective_variants(args: &AccuracyArgs) -> Result<Vec<IntegratorKind>, CliError> {
    let anderson = match args.acceleration.as_str() {
        "anderson" => true,
        "none" => false,
        other => return Err(CliError::option("--acceleration", format!("{other}: expected anderson or none"))),
    };
    let mut kinds = Vec::new();
    for scheme in &args.scheme {
        let scheme = Scheme::parse(scheme.trim()).ok_or_else(|| {
            let names: Vec<_> = Scheme::ALL.iter().map(|k| k.name()).collect();
            CliError::option("--scheme", format!("{scheme}: expected one of {}", names.join(", ")))
        })?;
        for solve in &args.global_solve {
            let solve = GlobalSolve::parse(solve.trim()).ok_or_else(|| {
                let names: Vec<_> = GlobalSolve::ALL.iter().map(|k| k.name()).collect();
                CliError::option("--global-solve", format!("{solve}: expected one of {}", names.join(", ")))
            })?;
            for &iterations in &args.iterations {
                if !(1..=crate::projective::MAX_ITERATIONS).contains(&iterations) {
                    return Err(CliError::option(
                        "--iterations",
                        format!("{iterations}: expected 1 to {}", crate::projective::MAX_ITERATIONS),
                    ));
                }
                kinds.push(IntegratorKind::Projective(ProjectiveSettings { scheme, solve, iterations, anderson }));
            }
        }
    }
    Ok(kinds)
}

/// The integrator list with projective expanded to every configuration given.
fn study_integrators(args: &AccuracyArgs) -> Result<Vec<IntegratorKind>, CliError> {
    let mut out = Vec::new();
    for k in integrator_list(&args.integrator)? {
        if k.is_projective() {
            out.extend(projective_variants(args)?);
        } else {
            out.push(k);
        }
    }
    Ok(out)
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
    realtime_factor: f64,
    force_evals: u64,
    cg_products: u64,
    iterations: f64,
    linear_iterations: f64,
    rms_error: Option<f64>,
    max_error: Option<f64>,
    com_error: Option<f64>,
    energy: Option<f64>,
    energy_error: Option<f64>,
    max_strain: Option<f64>,
    stable: bool,
    skipped: bool,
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
            realtime_factor: p.realtime_factor,
            force_evals: p.force_evals,
            cg_products: p.cg_products,
            iterations: p.iterations,
            linear_iterations: p.linear_iterations,
            rms_error: finite(p.rms_error),
            max_error: finite(p.max_error),
            com_error: finite(p.com_error),
            energy: finite(p.energy),
            energy_error: finite(p.energy_error),
            max_strain: finite(p.max_strain),
            stable: p.stable,
            skipped: p.skipped,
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
    /// The integrator with its settings (projective: scheme, solve, iterations).
    label: String,
    scheme: Option<&'static str>,
    global_solve: Option<&'static str>,
    iterations: Option<u32>,
    anderson: Option<bool>,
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
    /// Worker threads of every timed run, and the machine they ran on.
    threads: usize,
    machine: String,
    t_end: f64,
    nodes: usize,
    springs: usize,
    w_max: f64,
    reference: ReferenceOut,
    integrators: &'a [IntegratorOut],
    recommendations: Vec<RecommendationOut>,
    /// Today's default and the methods the apps offer for this scene.
    methods: MethodsOut,
}

/// A named method, as the methods table gives it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MethodOut {
    pub integrator: String,
    pub scheme: Option<String>,
    pub global_solve: Option<String>,
    pub iterations: Option<u32>,
    pub anderson: Option<bool>,
    pub precision: String,
    pub dt: f64,
    pub rms_error_m: f64,
    pub max_error_m: f64,
    pub com_error_m: f64,
    pub max_strain: f64,
    pub realtime_factor: f64,
}

impl MethodOut {
    fn new(m: &Method) -> Self {
        let p = match m.integrator {
            IntegratorKind::Projective(p) => Some(p),
            _ => None,
        };
        Self {
            integrator: m.integrator.name().into(),
            scheme: p.map(|p| p.scheme.name().into()),
            global_solve: p.map(|p| p.solve.name().into()),
            iterations: p.map(|p| p.iterations),
            anderson: p.map(|p| p.anderson),
            precision: m.precision.into(),
            dt: m.point.dt,
            rms_error_m: m.point.rms_error,
            max_error_m: m.point.max_error,
            com_error_m: m.point.com_error,
            max_strain: m.point.max_strain,
            realtime_factor: m.point.realtime_factor,
        }
    }
}

/// The methods a study names.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MethodsOut {
    pub baseline: Option<MethodOut>,
    pub accurate: Option<MethodOut>,
    pub realtime: Option<MethodOut>,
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
    let integrators = study_integrators(args)?;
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
    let (f64, f32) = match args.precision.as_str() {
        "both" => (true, true),
        "f64" => (true, false),
        "f32" => (false, true),
        other => return Err(CliError::option("--precision", format!("{other}: expected both, f64 or f32"))),
    };
    if let Some(dt) = args.reference_dt.filter(|d| !(d.is_finite() && *d > 0.0 && *d <= args.t_end)) {
        return Err(CliError::option("--reference-dt", format!("{dt}: must be finite, > 0 and at most --t-end")));
    }
    if let Some(b) = args.max_run_seconds.filter(|b| !(b.is_finite() && *b > 0.0)) {
        return Err(CliError::option("--max-run-seconds", format!("{b}: must be a finite number > 0")));
    }
    if args.frame_ladder && !args.dt.is_empty() {
        return Err(CliError::option("--frame-ladder", "chooses the steps itself; leave out --dt"));
    }
    let label = args.scene.label();
    let scene = args.scene.build::<f64>()?;
    for &k in &integrators {
        crate::projective::check_solve(k, &scene.model)?;
    }
    let config = AccuracyConfig {
        t_end: args.t_end,
        dts: args.dt.clone(),
        levels: args.levels,
        integrators,
        f32,
        f64,
        threads,
        frame_ladder: args.frame_ladder,
        reference_dt: args.reference_dt,
        reference_refinements: args.reference_refinements,
        max_run_seconds: args.max_run_seconds,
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
            let p = match kind {
                IntegratorKind::Projective(p) => Some(p),
                _ => None,
            };
            IntegratorOut {
                scene: label.scene.clone(),
                size: label.size.clone(),
                nodes: report.nodes,
                springs: report.springs,
                integrator: kind.name().into(),
                label: kind.label(),
                scheme: p.map(|p| p.scheme.name()),
                global_solve: p.map(|p| p.solve.name()),
                iterations: p.map(|p| p.iterations),
                anderson: p.map(|p| p.anderson),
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
        threads,
        machine: crate::methods::this_machine(),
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
        methods: methods_out(&report),
    };
    let json_path = args.out.join("accuracy.json");
    write(&json_path, &serde_json::to_string_pretty(&full).unwrap_or_default())?;
    let csv_path = args.out.join("accuracy.csv");
    write(&csv_path, &csv(&report))?;
    let svg_path = args.out.join("accuracy.svg");
    write(&svg_path, &svg(&report, &format!("{} {}", label.scene, label.size)))?;
    if let Some(table) = &args.methods_table {
        crate::methods::merge(table, &label, report.nodes, threads, args.t_end, &full.methods)?;
    }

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

fn methods_out(report: &AccuracyReport) -> MethodsOut {
    let m = &report.methods;
    MethodsOut {
        baseline: m.baseline.as_ref().map(MethodOut::new),
        accurate: m.accurate.as_ref().map(MethodOut::new),
        realtime: m.realtime.as_ref().map(MethodOut::new),
    }
}

fn io(path: &Path, source: std::io::Error) -> CliError {
    CliError::Io { path: path.display().to_string(), source }
}

fn write(path: &Path, text: &str) -> Result<(), CliError> {
    std::fs::write(path, text).map_err(|e| io(path, e))
}

fn csv(report: &AccuracyReport) -> String {
    let mut s = String::from(
        "integrator,label,precision,dt,steps,wall_ms,realtime_factor,force_evals,cg_products,iterations,linear_iterations,rms_error,max_error,com_error,energy,energy_error,max_strain,stable,skipped,pareto_wall,pareto_evals\n",
    );
    for c in &report.curves {
        for p in &c.points {
            s.push_str(&format!(
                "{},{},{},{:e},{},{:.4},{:e},{},{},{:.2},{:.2},{:e},{:e},{:e},{:e},{:e},{:e},{},{},{},{}\n",
                c.integrator.name(),
                c.integrator.label(),
                c.precision,
                p.dt,
                p.steps,
                p.wall_ms,
                p.realtime_factor,
                p.force_evals,
                p.cg_products,
                p.iterations,
                p.linear_iterations,
                p.rms_error,
                p.max_error,
                p.com_error,
                p.energy,
                p.energy_error,
                p.max_strain,
                p.stable,
                p.skipped,
                p.pareto_wall,
                p.pareto_evals
            ));
        }
    }
    s
}

/// A colour per integrator (with its settings), in the order the report lists them.
fn color(report: &AccuracyReport, kind: IntegratorKind) -> &'static str {
    let mut kinds: Vec<IntegratorKind> = Vec::new();
    for c in &report.curves {
        if !kinds.contains(&c.integrator) {
            kinds.push(c.integrator);
        }
    }
    let i = IntegratorKind::ALL
        .iter()
        .position(|k| *k == kind && !k.is_projective())
        .unwrap_or_else(|| 5 + kinds.iter().filter(|k| k.is_projective()).position(|k| *k == kind).unwrap_or(0));
    COLORS[i % COLORS.len()]
}

fn series(
    report: &AccuracyReport,
    c: &Curve,
    x: fn(&Point) -> f64,
    y: fn(&Point) -> f64,
    rings: fn(&Point) -> bool,
) -> Series {
    let stable: Vec<&Point> = c.points.iter().filter(|p| p.stable).collect();
    let mut s = Series::new(
        format!(
            "{} {}{}",
            c.integrator.label(),
            c.precision,
            c.order.map(|o| format!(" (order {o:.2})")).unwrap_or_default()
        ),
        stable.iter().map(|p| (x(p), y(p))).collect(),
        color(report, c.integrator),
    );
    s.dashed = c.precision == "f32";
    s.rings = stable.iter().map(|p| rings(p)).collect();
    s
}

/// Error against wall time, against force evaluations and against the real-time
/// factor (with the centre-of-mass error beside it), log-log, Pareto front ringed.
pub fn svg(report: &AccuracyReport, scene: &str) -> String {
    let rms = |p: &Point| p.rms_error;
    let wall: Vec<Series> =
        report.curves.iter().map(|c| series(report, c, |p| p.wall_ms, rms, |p| p.pareto_wall)).collect();
    let evals: Vec<Series> =
        report.curves.iter().map(|c| series(report, c, |p| p.force_evals as f64, rms, |p| p.pareto_evals)).collect();
    let realtime: Vec<Series> =
        report.curves.iter().map(|c| series(report, c, |p| p.realtime_factor, rms, |_| false)).collect();
    let com: Vec<Series> =
        report.curves.iter().map(|c| series(report, c, |p| p.realtime_factor, |p| p.com_error, |_| false)).collect();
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
                v_lines: Vec::new(),
            },
            Panel {
                title: "error vs force evaluations".into(),
                x_label: "force evaluations (implicit: + CG products; projective: + iterations)".into(),
                y_label: "RMS position error, m".into(),
                series: evals,
                notes: Vec::new(),
                v_lines: Vec::new(),
            },
            Panel {
                title: "error vs real-time factor".into(),
                x_label: "simulated seconds per wall second".into(),
                y_label: "RMS position error, m".into(),
                series: realtime,
                notes: Vec::new(),
                v_lines: vec![(1.0, "1x real time".into())],
            },
            Panel {
                title: "centre-of-mass error vs real-time factor".into(),
                x_label: "simulated seconds per wall second".into(),
                y_label: "centre-of-mass position error, m".into(),
                series: com,
                notes: Vec::new(),
                v_lines: vec![(1.0, "1x real time".into())],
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
    let e = |v: f64| if v.is_finite() { format!("{v:.3e}") } else { "-".into() };
    for c in &report.curves {
        println!();
        println!(
            "{} ({}): observed order {}",
            c.integrator.label(),
            c.precision,
            c.order.map_or("n/a".to_string(), |o| format!("{o:.3}"))
        );
        println!(
            "  {:>10} {:>7} {:>10} {:>9} {:>8} {:>6} {:>10} {:>10} {:>10} {:>10} {:>8}",
            "dt", "steps", "wall ms", "realtime", "evals", "iters", "rms", "max", "com", "energy", "strain"
        );
        for p in &c.points {
            let status = if p.skipped {
                "  over the time budget"
            } else if !p.stable {
                "  unstable"
            } else if p.pareto_wall {
                "  *"
            } else {
                ""
            };
            println!(
                "  {:>10.3e} {:>7} {:>10.1} {:>8.3}x {:>8} {:>6.1} {:>10} {:>10} {:>10} {:>10} {:>8}{status}",
                p.dt,
                p.steps,
                p.wall_ms,
                p.realtime_factor,
                p.force_evals,
                p.iterations,
                e(p.rms_error),
                e(p.max_error),
                e(p.com_error),
                e(p.energy_error),
                e(p.max_strain),
            );
        }
    }
    println!();
    println!("(* on the Pareto front of error against wall time; energy: (E - E_ref) / E_scale)");
    println!("recommendations:");
    for rec in &report.recommendations {
        println!("  {}", rec.line);
    }
    let m = &report.methods;
    let line = |name: &str, x: &Option<Method>| match x {
        Some(x) => println!(
            "  {name:<9} {} at dt {:.4e} s: {:.3}x real time, RMS {:.1} mm, centre of mass {:.1} mm, max strain {:.3}",
            x.integrator.label(),
            x.point.dt,
            x.point.realtime_factor,
            x.point.rms_error * 1e3,
            x.point.com_error * 1e3,
            x.point.max_strain
        ),
        None => println!("  {name:<9} none"),
    };
    println!(
        "methods (baseline: euler at its auto step; accurate: the fastest within {}x of its RMS error; real time: the most accurate at >= 1x):",
        accuracy::ACCURATE_RATIO
    );
    line("baseline", &m.baseline);
    line("accurate", &m.accurate);
    line("real time", &m.realtime);
}
