//! `hooke paper`: the paper's Tables 1 and 3 rerun here, beside its Nexus 7 numbers.

use std::collections::BTreeMap;
use std::time::{Duration, Instant};

use clap::Args;
use hooke::{GlobalSolve, IntegratorKind, ProjectiveSettings, Scheme, Simulation, Stepper};
use hooke_paper as paper;
use serde::Serialize;

use crate::bench::progress;
use crate::error::CliError;
use crate::scenes::{self, SceneArgs};
use crate::timing::time_run;

#[derive(Args, Clone, Debug)]
pub struct PaperArgs {
    /// 1 (cloth) or 3 (multi-body drops)
    #[arg(long)]
    pub table: u32,
    /// Backends to run, comma-separated (default: every one that runs here)
    #[arg(long, default_value = "all")]
    pub backends: String,
    /// Most timed steps per cell
    #[arg(long, default_value_t = 200)]
    pub steps: u64,
    /// Wall-time budget per cell, seconds (at least 5 steps are always timed)
    #[arg(long, default_value_t = 0.4)]
    pub budget: f64,
    /// Worker threads (default: every core)
    #[arg(long)]
    pub threads: Option<usize>,
    /// Only these sizes (comma-separated, e.g. 50x50,200x200)
    #[arg(long)]
    pub sizes: Option<String>,
    /// JSON, one object per row
    #[arg(long)]
    pub json: bool,
}

/// One row: a size and an integrator, ours beside the paper's.
#[derive(Serialize)]
pub struct Row {
    pub table: u32,
    pub size: String,
    pub nodes: usize,
    pub springs: usize,
    pub springs_paper: usize,
    pub paper_nodes: usize,
    pub paper_springs: usize,
    pub integrator: String,
    /// Our ms per step by backend.
    pub ours: BTreeMap<String, f64>,
    /// The paper's ms per step by its column name (cpu, threads, gpu / gpu_threads).
    pub paper: BTreeMap<String, f64>,
    /// Paper's time / ours for matching columns (serial vs cpu, threads vs threads, ...).
    pub speedup: BTreeMap<String, f64>,
    /// The GPU adapter's name when a GPU backend ran.
    pub adapter: Option<String>,
    /// The integrator's auto time step for this scene, s.
    pub auto_dt: f64,
    /// Simulated seconds per wall second at the auto time step on the `threads` backend.
    pub real_time_factor: f64,
}

/// The frame step of the large-step rows, s.
pub const FRAME_DT: f64 = 1.0 / 60.0;

/// Simulated time each large-step row runs, s.
const LARGE_STEP_SECONDS: f64 = 1.0;

/// The schemes and local/global iterations (a stage, for TR-BDF2) of the
/// large-step rows: from the cheapest step to an accurate one.
const LARGE_STEPS: [(Scheme, u32); 5] =
    [(Scheme::Bdf2, 1), (Scheme::Bdf2, 3), (Scheme::TrBdf2, 1), (Scheme::TrBdf2, 3), (Scheme::TrBdf2, 10)];

/// A large-step row: `projective` at [`FRAME_DT`] on `threads`.
#[derive(Serialize)]
pub struct LargeStepRow {
    pub table: u32,
    pub size: String,
    pub nodes: usize,
    /// `projective`; then its scheme, global solve and iterations.
    pub integrator: String,
    pub scheme: String,
    pub global_solve: String,
    pub iterations: u32,
    pub dt: f64,
    /// Mean ms per step on `threads` over the first simulated second (null
    /// when the run was unstable).
    pub ms: Option<f64>,
    /// Simulated seconds per wall second, `dt / ms` (null when unstable).
    pub realtime_factor: Option<f64>,
    pub stable: bool,
}

/// The scene's projective solve: the cloth's multigrid, the bodies' direct factors.
fn large_step_settings(scene: &str, scheme: Scheme, iterations: u32) -> ProjectiveSettings {
    let solve = if scene == "cloth" { GlobalSolve::Multigrid } else { GlobalSolve::Direct };
    ProjectiveSettings { scheme, solve, iterations, anderson: true }
}

fn large_step_row(
    table: u32,
    size: &str,
    scene: &hooke::Scene<f32>,
    settings: ProjectiveSettings,
    threads: usize,
) -> Result<LargeStepRow, CliError> {
    let kind = IntegratorKind::Projective(settings);
    let backend = scenes::make_backend::<f32>("threads", threads, None, None)?;
    let mut sim = Simulation::new(scene.clone(), kind, backend, Some(FRAME_DT))?;
    // One simulated second from the scene's start, as the study times it: the
    // fall, the landing and the one-off factorisation included, checked once
    // a frame. (A median of later steps would time the drops' bodies asleep on
    // the floor; a budget cutting it short would spread the factorisation over
    // a few steps.)
    let steps = (LARGE_STEP_SECONDS / FRAME_DT).round() as u64;
    let start = Instant::now();
    let ms = match sim.run(steps) {
        Ok(()) => Some(start.elapsed().as_secs_f64() * 1e3 / steps as f64),
        Err(hooke::SimError::Unstable { .. }) => None,
        Err(e) => return Err(e.into()),
    };
    Ok(LargeStepRow {
        table,
        size: size.to_string(),
        nodes: scene.model.node_count(),
        integrator: "projective".into(),
        scheme: settings.scheme.name().into(),
        global_solve: settings.solve.name().into(),
        iterations: settings.iterations,
        dt: FRAME_DT,
        ms,
        realtime_factor: ms.map(|m| FRAME_DT * 1e3 / m),
        stable: ms.is_some(),
    })
}

pub fn run(args: &PaperArgs) -> Result<(), CliError> {
    // The tables' data and parsing are shared with the apps (the hooke-paper crate).
    let tables = paper::built_in().map_err(|e| CliError::option("--table", format!("built-in paper data: {e}")))?;
    let (table, scene) = match args.table {
        1 => (&tables.table1_cloth, "cloth"),
        3 => (&tables.table3_mass_spring, "drop"),
        t => return Err(CliError::option("--table", format!("{t}: the paper's timing tables are 1 and 3"))),
    };
    if !(args.budget.is_finite() && args.budget >= 0.0) {
        return Err(CliError::option("--budget", format!("{}: must be a number of seconds >= 0", args.budget)));
    }
    let threads = scenes::threads(args.threads)?;
    let backends = if args.backends == "all" {
        // A CPU rasteriser (lavapipe) is for correctness, not for a timing table.
        let software = crate::gpu::software_adapter();
        if software && !args.json {
            eprintln!(
                "hooke paper: GPU backends skipped (the only adapter is a CPU rasteriser); name them with --backends"
            );
        }
        crate::bench::backends("all")?.into_iter().filter(|b| !(software && b.starts_with("gpu"))).collect()
    } else {
        args.backends
            .split(',')
            .map(|b| crate::bench::backends(b.trim()).map(|v| v[0]))
            .collect::<Result<Vec<_>, _>>()?
    };
    for b in &backends {
        if let Some(reason) = scenes::unavailable(b) {
            return Err(CliError::BackendUnavailable { backend: b.to_string(), reason });
        }
    }
    let sizes: Vec<String> = table.sizes();
    let wanted: Option<Vec<String>> = args.sizes.as_ref().map(|s| s.split(',').map(|t| t.trim().to_string()).collect());
    if let Some(bad) = wanted.iter().flatten().find(|s| !sizes.contains(s)) {
        return Err(CliError::option("--sizes", format!("{bad}: the paper's sizes are {}", sizes.join(", "))));
    }
    let ints = [IntegratorKind::Euler, IntegratorKind::Midpoint, IntegratorKind::Rk4];
    let picked: Vec<usize> =
        (0..sizes.len()).filter(|i| wanted.as_ref().is_none_or(|w| w.contains(&sizes[*i]))).collect();
    let cells = (picked.len() * (ints.len() * backends.len() + LARGE_STEPS.len())) as u64;
    let overall = progress(cells, args.json, format!("paper table {}", args.table));
    let mut rows = Vec::new();
    let mut large = Vec::new();
    for &i in &picked {
        let args_scene = SceneArgs { scene: scene.into(), size: Some(sizes[i].clone()), ..SceneArgs::default() };
        let base = args_scene.build::<f32>()?;
        for kind in ints {
            let mut ours = BTreeMap::new();
            for &back in &backends {
                overall.set_message(format!("{} {} {back}", sizes[i], kind.name()));
                let budget = Some(Duration::from_secs_f64(args.budget));
                // `gpu` is device-resident (not a core backend); both step through one interface.
                let mut stepper: Box<dyn Stepper<f32>> = if back == "gpu" {
                    crate::gpu::stepper(&base, kind, None, None)?.stepper
                } else {
                    let backend = scenes::make_backend::<f32>(back, threads, None, None)?;
                    Box::new(Simulation::new(base.clone(), kind, backend, None)?)
                };
                let t = time_run(stepper.as_mut(), args.steps, 5, budget, &indicatif::ProgressBar::hidden())?;
                ours.insert(back.to_string(), t.median_ms);
                overall.inc(1);
            }
            let Some(pcols) = paper::integrator_key(kind.name()).and_then(|k| table.ms.get(k)) else {
                return Err(CliError::option("--table", format!("built-in paper data: no {} times", kind.name())));
            };
            let paper: BTreeMap<String, f64> = pcols.iter().map(|(k, v)| (k.clone(), v[i])).collect();
            let speedup = ours
                .iter()
                .filter_map(|(b, ms)| paper.get(paper::column_for(args.table, b)).map(|p| (b.clone(), p / ms)))
                .collect();
            let springs = base.model.spring_count();
            overall.set_message(format!("{} {} real-time factor", sizes[i], kind.name()));
            let rt = hooke::study::real_time_factor(
                &base,
                kind,
                scenes::make_backend::<f32>("threads", threads, None, None)?,
                Duration::from_secs_f64(args.budget.max(0.05)),
            )?;
            rows.push(Row {
                table: args.table,
                size: sizes[i].clone(),
                nodes: base.model.node_count(),
                springs,
                springs_paper: 2 * springs,
                paper_nodes: table.nodes[i],
                paper_springs: table.springs_paper[i],
                integrator: kind.name().into(),
                ours,
                paper,
                speedup,
                adapter: backends.iter().find_map(|b| crate::gpu::adapter_for(b)),
                auto_dt: rt.dt,
                real_time_factor: rt.factor,
            });
        }
        for (scheme, iterations) in LARGE_STEPS {
            let settings = large_step_settings(scene, scheme, iterations);
            overall.set_message(format!("{} projective {} x{iterations} at 1/60 s", sizes[i], scheme.name()));
            large.push(large_step_row(args.table, &sizes[i], &base, settings, threads)?);
            overall.inc(1);
        }
    }
    overall.finish_and_clear();
    if args.json {
        for r in &rows {
            println!("{}", serde_json::to_string(r).unwrap_or_default());
        }
        for r in &large {
            println!("{}", serde_json::to_string(r).unwrap_or_default());
        }
    } else {
        print_markdown(args.table, &backends, &rows);
        print_large_steps(&large);
    }
    Ok(())
}

fn print_large_steps(rows: &[LargeStepRow]) {
    println!("### Large steps: projective at dt = 1/60 s, threads\n");
    println!(
        "Each run is the scene's first simulated second, timed whole (the factorisation included); \
         errors at t = 1 s against a converged reference are in the README's one-second studies.\n"
    );
    println!("| size | nodes | scheme | global solve | iterations | ms per step | real time × |");
    println!("|---|---:|---|---|---:|---:|---:|");
    for r in rows {
        let (ms, rt) = match (r.ms, r.realtime_factor) {
            (Some(ms), Some(rt)) => (fmt_ms(Some(ms)), format!("{rt:.2}")),
            _ => ("unstable".into(), "–".into()),
        };
        println!("| {} | {} | {} | {} | {} | {ms} | {rt} |", r.size, r.nodes, r.scheme, r.global_solve, r.iterations);
    }
    println!();
}

fn print_markdown(table: u32, backends: &[&str], rows: &[Row]) {
    let title = if table == 1 { "Table 1: cloth" } else { "Table 3: multi-body drop" };
    println!("### {title}, ms per step: this machine beside the paper's Nexus 7 (2013)\n");
    if let Some(adapter) = rows.iter().find_map(|r| r.adapter.as_deref()) {
        println!("GPU adapter: {adapter}\n");
    }
    let mut head = String::from("| size | nodes (paper) | springs: unique / paper count (paper) | integrator |");
    let mut rule = String::from("|---|---:|---:|---|");
    for b in backends {
        head += &format!(" {b} |");
        rule += "---:|";
    }
    let pcols: Vec<&String> = rows.first().map(|r| r.paper.keys().collect()).unwrap_or_default();
    for p in &pcols {
        head += &format!(" paper {p} |");
        rule += "---:|";
    }
    for b in backends {
        head += &format!(" × {b} vs paper {} |", paper::column_for(table, b));
        rule += "---:|";
    }
    head += " auto dt | real time × (threads) |";
    rule += "---:|---:|";
    println!("{head}\n{rule}");
    for r in rows {
        let mut line = format!(
            "| {} | {} ({}) | {} / {} ({}) | {} |",
            r.size, r.nodes, r.paper_nodes, r.springs, r.springs_paper, r.paper_springs, r.integrator
        );
        for b in backends {
            line += &format!(" {} |", fmt_ms(r.ours.get(*b).copied()));
        }
        for p in &pcols {
            line += &format!(" {} |", fmt_ms(r.paper.get(*p).copied()));
        }
        for b in backends {
            line += &r.speedup.get(*b).map_or(" – |".to_string(), |s| format!(" {s:.0}× |"));
        }
        line += &format!(" {:.2e} s | {:.3} |", r.auto_dt, r.real_time_factor);
        println!("{line}");
    }
    println!();
}

fn fmt_ms(ms: Option<f64>) -> String {
    match ms {
        Some(m) if m >= 100.0 => format!("{m:.0}"),
        Some(m) if m >= 1.0 => format!("{m:.2}"),
        Some(m) => format!("{m:.4}"),
        None => "–".into(),
    }
}
