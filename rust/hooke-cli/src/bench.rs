//! `hooke bench`: time one or more (scene, integrator, backend) runs.

use std::path::PathBuf;

use clap::Args;
use hooke::{IntegratorKind, Layout, Real, Scene, SimdLevel, Simulation, Stepper};
use indicatif::{ProgressBar, ProgressStyle};
use serde::Serialize;

use crate::error::CliError;
use crate::npy::write_npy;
use crate::projective::{ProjectiveArgs, check_solve};
use crate::rss;
use crate::scenes::{self, SceneArgs, SceneLabel};
use crate::timing::{Run, Timing, time_run};

#[derive(Args, Clone, Debug)]
pub struct BenchArgs {
    #[command(flatten)]
    pub scene: SceneArgs,
    /// euler | midpoint | rk4 | verlet | implicit | projective | all
    #[arg(long, default_value = "euler")]
    pub integrator: String,
    /// Projective: local/global iterations per step (default 10)
    #[arg(long)]
    pub iterations: Option<u32>,
    /// Projective: direct | chebyshev | multigrid (multigrid: the cloth only; default direct)
    #[arg(long)]
    pub global_solve: Option<String>,
    /// Projective: backward-euler | bdf2 | midpoint | tr-bdf2 (default tr-bdf2)
    #[arg(long)]
    pub scheme: Option<String>,
    /// Projective: anderson | none, acceleration of the direct and multigrid iterations (default anderson)
    #[arg(long)]
    pub acceleration: Option<String>,
    /// Write the positions after exactly --check-steps steps as a float32 NumPy array (nodes, 3)
    #[arg(long)]
    pub dump: Option<PathBuf>,
    /// serial | threads | paper-mutex | gpu | gpu-hybrid | all
    #[arg(long, default_value = "serial")]
    pub backend: String,
    /// Timed steps (after the check steps)
    #[arg(long, default_value_t = 100)]
    pub steps: u64,
    /// Steps from the initial state before sum_xyz and sum_y are taken
    #[arg(long, default_value_t = 100)]
    pub check_steps: u64,
    /// Worker threads for threads and paper-mutex (default: every core)
    #[arg(long)]
    pub threads: Option<usize>,
    /// Force layout: stencil | pairs | gather | colored (default: the fastest for the scene)
    #[arg(long)]
    pub layout: Option<String>,
    /// Split scenes across threads only from this many nodes (default: the built-in threshold; 0 always splits)
    #[arg(long)]
    pub min_parallel: Option<usize>,
    /// Scalar type: f32 (default) or f64
    #[arg(long, default_value = "f32")]
    pub precision: String,
    /// Time step in seconds (default: the scene's)
    #[arg(long, allow_negative_numbers = true)]
    pub dt: Option<f64>,
    /// Simulated seconds to run after the check steps and before the timed ones (e.g. until bodies rest)
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub settle: f64,
    /// Keep every body awake (no sleeping)
    #[arg(long)]
    pub no_sleep: bool,
    /// One JSON object per run, one per line
    #[arg(long)]
    pub json: bool,
}

/// One benchmark result (the `--json` contract tools read).
#[derive(Clone, Debug, Serialize)]
pub struct Record {
    pub scene: String,
    pub size: String,
    pub nodes: usize,
    pub springs: usize,
    pub springs_paper: usize,
    pub integrator: String,
    pub backend: String,
    pub threads: usize,
    pub layout: String,
    pub precision: String,
    pub simd: String,
    pub dt: f64,
    pub steps: u64,
    pub check_steps: u64,
    /// Median wall time of one step, ms.
    pub ms_per_step: f64,
    /// Fastest step, ms.
    pub ms_min: f64,
    /// Median time per step in spring forces, ms.
    pub force_ms: f64,
    /// Median time per step in integrator updates, ms.
    pub integrate_ms: f64,
    pub force_evals_per_step: f64,
    pub sum_xyz: f64,
    pub sum_y: f64,
    pub peak_rss_mb: Option<f64>,
    /// Resident memory after the check steps and at the end of the run, MB: over a long run
    /// (`--settle`) the two show whether memory stays flat.
    pub rss_after_check_mb: Option<f64>,
    pub rss_end_mb: Option<f64>,
    pub adapter: Option<String>,
    /// Work per timed step (mean, rounded; null where the backend does not count it).
    pub springs_evaluated: Option<u64>,
    pub nodes_integrated: Option<u64>,
    pub collision_tests: Option<u64>,
    /// Bodies asleep at the end of the timed steps.
    pub sleeping_bodies: Option<usize>,
    pub bodies: usize,
    /// Simulated seconds per wall second: dt / (median seconds per step).
    pub realtime_factor: f64,
    /// Outer iterations per step (projective local/global, implicit Newton); null for explicit integrators.
    pub iterations: Option<u64>,
    /// Inner linear-solver iterations per step (CG, Jacobi sweeps, V-cycles); null where not iterative.
    pub linear_iterations: Option<u64>,
    /// Projective only: the global solve and the scheme.
    pub global_solve: Option<String>,
    pub scheme: Option<String>,
    /// Time of the last factorisation, ms, and the memory the factors hold, MB; null where none.
    pub factor_ms: Option<f64>,
    pub factor_mb: Option<f64>,
    /// Factorisations made during the run (null where none).
    pub factorizations: Option<u64>,
}

impl Record {
    /// The record of one timed run, with `sums` the position sums after the check steps.
    pub fn new(
        label: &SceneLabel,
        kind: IntegratorKind,
        backend: &str,
        run: Run,
        check_steps: u64,
        timing: &Timing,
        sums: [f64; 3],
    ) -> Record {
        Record {
            scene: label.scene.clone(),
            size: label.size.clone(),
            nodes: run.nodes,
            springs: run.springs,
            springs_paper: 2 * run.springs,
            integrator: kind.name().into(),
            backend: backend.into(),
            threads: run.threads,
            layout: run.layout,
            precision: run.precision.into(),
            simd: SimdLevel::current().name().into(),
            dt: run.dt,
            steps: timing.steps,
            check_steps,
            ms_per_step: timing.median_ms,
            ms_min: timing.min_ms,
            force_ms: timing.force_ms,
            integrate_ms: timing.integrate_ms,
            force_evals_per_step: timing.evals_per_step,
            sum_xyz: sums.iter().sum(),
            sum_y: sums[1],
            peak_rss_mb: rss::peak_mb(),
            rss_after_check_mb: None,
            rss_end_mb: rss::current_mb(),
            adapter: run.adapter,
            springs_evaluated: timing.work.map(|w| w.springs_evaluated),
            nodes_integrated: timing.work.map(|w| w.nodes_integrated),
            collision_tests: timing.work.map(|w| w.collision_tests),
            sleeping_bodies: timing.sleeping_bodies,
            bodies: run.bodies,
            realtime_factor: run.dt / (timing.median_ms * 1e-3),
            iterations: timing.solver.map(|s| s.iterations),
            linear_iterations: timing.solver.and_then(|s| (s.linear_iterations > 0).then_some(s.linear_iterations)),
            global_solve: match kind {
                IntegratorKind::Projective(p) => Some(p.solve.name().into()),
                _ => None,
            },
            scheme: match kind {
                IntegratorKind::Projective(p) => Some(p.scheme.name().into()),
                _ => None,
            },
            factor_ms: timing.solver.and_then(|s| (s.factorizations > 0).then_some(s.factor_ms)),
            factor_mb: timing.solver.and_then(|s| (s.factorizations > 0).then_some(s.factor_mb)),
            factorizations: timing.solver.and_then(|s| (s.factorizations > 0).then_some(s.factorizations)),
        }
    }
}

/// A progress bar on a terminal, nothing otherwise.
pub fn progress(len: u64, quiet: bool, msg: String) -> ProgressBar {
    if quiet {
        return ProgressBar::hidden();
    }
    let pb = ProgressBar::new(len);
    pb.set_style(
        ProgressStyle::with_template("{spinner} {msg:40} [{bar:30}] {pos}/{len} {elapsed}")
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .progress_chars("=> "),
    );
    pb.set_message(msg);
    pb
}

/// Parses an integrator list (`all` = every one).
pub fn integrators(s: &str) -> Result<Vec<IntegratorKind>, CliError> {
    if s == "all" {
        return Ok(IntegratorKind::ALL.to_vec());
    }
    IntegratorKind::parse(s).map(|k| vec![k]).ok_or_else(|| {
        let names: Vec<_> = IntegratorKind::ALL.iter().map(|k| k.name()).collect();
        CliError::option("--integrator", format!("{s}: expected one of {}, or all", names.join(", ")))
    })
}

/// Parses a backend list (`all` = every one that runs here).
pub fn backends(s: &str) -> Result<Vec<&'static str>, CliError> {
    if s == "all" {
        return Ok(scenes::BACKENDS.into_iter().filter(|b| scenes::unavailable(b).is_none()).collect());
    }
    scenes::BACKENDS.into_iter().find(|b| *b == s).map(|b| vec![b]).ok_or_else(|| {
        CliError::option("--backend", format!("{s}: expected one of {}, or all", scenes::BACKENDS.join(", ")))
    })
}

pub fn parse_layout(s: Option<&str>) -> Result<Option<Layout>, CliError> {
    s.map(|s| {
        Layout::ALL
            .into_iter()
            .find(|l| l.name() == s)
            .ok_or_else(|| CliError::option("--layout", format!("{s}: expected stencil, pairs, gather or colored")))
    })
    .transpose()
}

impl BenchArgs {
    fn projective(&self) -> ProjectiveArgs<'_> {
        ProjectiveArgs {
            scheme: self.scheme.as_deref(),
            global_solve: self.global_solve.as_deref(),
            iterations: self.iterations,
            acceleration: self.acceleration.as_deref(),
        }
    }
}

/// Runs `hooke bench`.
pub fn run(args: &BenchArgs) -> Result<(), CliError> {
    let ints = args.projective().apply(&integrators(&args.integrator)?)?;
    let backs = backends(&args.backend)?;
    let layout = parse_layout(args.layout.as_deref())?;
    let threads = scenes::threads(args.threads)?;
    // No timed step, no timing: a median of nothing would print NaN.
    if args.steps == 0 {
        return Err(CliError::option("--steps", "must be at least 1 (the steps that are timed)"));
    }
    if let Some(dt) = args.dt.filter(|dt| !(dt.is_finite() && *dt > 0.0)) {
        return Err(CliError::option("--dt", format!("{dt}: must be a finite number > 0")));
    }
    if !(args.settle.is_finite() && args.settle >= 0.0) {
        return Err(CliError::option("--settle", format!("{}: must be a finite number >= 0", args.settle)));
    }
    for b in &backs {
        if let Some(reason) = scenes::unavailable(b) {
            return Err(CliError::BackendUnavailable { backend: b.to_string(), reason });
        }
    }
    let label = args.scene.label();
    match args.precision.as_str() {
        "f32" => run_all::<f32>(args, &label, &ints, &backs, threads, layout),
        "f64" => run_all::<f64>(args, &label, &ints, &backs, threads, layout),
        other => Err(CliError::option("--precision", format!("{other}: expected f32 or f64"))),
    }
}

fn print_header() {
    println!(
        "{:<8} {:<10} {:>8} {:>9} {:<9} {:<12} {:>3} {:>10} {:>9} {:>9} {:>16}",
        "scene", "size", "nodes", "springs", "integr.", "backend", "thr", "ms/step", "force", "integr.", "sum_y"
    );
}

fn run_all<T: Real>(
    args: &BenchArgs,
    label: &SceneLabel,
    ints: &[IntegratorKind],
    backs: &[&str],
    threads: usize,
    layout: Option<Layout>,
) -> Result<(), CliError> {
    // The header goes out with the first row, so a run that fails first prints only its error.
    let mut header = !args.json;
    for &kind in ints {
        for &back in backs {
            // Pairs a GPU backend cannot run are skipped under `all`, an error when named.
            if crate::gpu::unsupported::<T>(kind, back) && (args.integrator == "all" || args.backend == "all") {
                continue;
            }
            rss::reset_peak();
            let scene = args.scene.build::<T>()?;
            check_solve(kind, &scene.model)?;
            let rec = bench_one(args, label, scene, kind, back, threads, layout)?;
            if args.json {
                println!("{}", serde_json::to_string(&rec).unwrap_or_default());
            } else {
                if std::mem::take(&mut header) {
                    print_header();
                }
                println!(
                    "{:<8} {:<10} {:>8} {:>9} {:<9} {:<12} {:>3} {:>10.4} {:>9.4} {:>9.4} {:>16.9}",
                    rec.scene,
                    rec.size,
                    rec.nodes,
                    rec.springs,
                    rec.integrator,
                    rec.backend,
                    rec.threads,
                    rec.ms_per_step,
                    rec.force_ms,
                    rec.integrate_ms,
                    rec.sum_y
                );
            }
        }
    }
    Ok(())
}

fn bench_one<T: Real>(
    args: &BenchArgs,
    label: &SceneLabel,
    scene: Scene<T>,
    kind: IntegratorKind,
    back: &str,
    threads: usize,
    layout: Option<Layout>,
) -> Result<Record, CliError> {
    let (nodes, springs, bodies) = (scene.model.node_count(), scene.model.spring_count(), scene.model.bodies.len());
    // Every backend is stepped through one interface; only what the record
    // names (threads, layout, adapter) differs.
    let (mut stepper, used_threads, layout_name, adapter): (Box<dyn Stepper<T>>, _, _, _) = if back == "gpu" {
        let run = crate::gpu::stepper(&scene, kind, args.dt, layout)?;
        (run.stepper, 1, run.layout, Some(run.adapter))
    } else {
        let backend = scenes::make_backend::<T>(back, threads, layout, args.min_parallel)?;
        let layout_name = match back {
            "paper-mutex" => "pairs-mutex".to_string(),
            "gpu-hybrid" => crate::gpu::layout_name(&scene.model, layout)?,
            _ => hooke::Cpu::<T>::serial().with_layout(layout).layout_for(&scene.model)?.name().to_string(),
        };
        let used_threads = backend.threads();
        let mut sim = Simulation::new(scene, kind, backend, args.dt)?;
        if args.no_sleep {
            sim.set_sleep(None);
        }
        (Box::new(sim), used_threads, layout_name, crate::gpu::adapter_for(back))
    };
    let pb = progress(
        args.check_steps + args.steps + 1,
        args.json,
        format!("{} {} {} {back}", label.scene, label.size, kind.name()),
    );
    stepper.advance(args.check_steps)?;
    stepper.finish()?;
    pb.inc(args.check_steps);
    stepper.check()?;
    let checked = stepper.read_state()?;
    let sums = checked.pos.sum_f64();
    if let Some(path) = &args.dump {
        write_npy(path, &checked.pos)?;
    }
    drop(checked);
    let rss_after_check = rss::current_mb();
    if args.settle > 0.0 {
        pb.set_message(format!("settling {} s", args.settle));
        stepper.advance((args.settle / stepper.dt()).ceil() as u64)?;
        stepper.check()?;
    }
    let timing = time_run(stepper.as_mut(), args.steps, args.steps, None, &pb)?;
    pb.finish_and_clear();
    let run = Run {
        nodes,
        springs,
        threads: used_threads,
        layout: layout_name,
        precision: T::NAME,
        dt: stepper.dt(),
        adapter,
        bodies,
    };
    let mut record = Record::new(label, kind, back, run, args.check_steps, &timing, sums);
    record.rss_after_check_mb = rss_after_check;
    Ok(record)
}
