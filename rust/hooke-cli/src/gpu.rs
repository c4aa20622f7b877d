//! The GPU backends in the CLI.
//!
//! `gpu-hybrid` is a core `Backend` and goes through `make_backend` like the
//! CPU backends. `gpu` is a device-resident simulation, not a `Backend`, so
//! `bench` and `paper` hand it to [`bench_gpu`] and [`time_gpu`] here, which
//! time batches of steps (many per submit, one wait per batch) instead of
//! single steps.
//!
//! The adapter is the best one (discrete first), or the one whose name
//! contains `HOOKE_GPU_ADAPTER`; `WGPU_BACKEND` picks the API (e.g. `vulkan`).

use std::any::Any;
use std::path::Path;
use std::sync::OnceLock;
use std::time::{Duration, Instant};

use hooke::{Backend, Cpu, IntegratorKind, Layout, Model, Real, Scene};
use hooke_gpu::{DeviceBackend, ForceLayout, Gpu, GpuError, GpuHybrid, GpuOptions, GpuSimulation, SimOptions};

use crate::error::CliError;
use crate::timing::{Run, Timing, median};

/// The GPU, opened once per process.
fn gpu() -> Result<&'static Gpu, String> {
    static GPU: OnceLock<Result<Gpu, String>> = OnceLock::new();
    GPU.get_or_init(|| Gpu::new(&GpuOptions::from_env()).map_err(|e| e.to_string())).as_ref().map_err(Clone::clone)
}

/// Why the GPU backends cannot run here (no adapter), if they cannot.
pub fn unavailable() -> Option<String> {
    gpu().err()
}

/// Whether the adapter the GPU backends would use is a CPU rasteriser (e.g. lavapipe).
pub fn software_adapter() -> bool {
    gpu().is_ok_and(|g| g.adapter().device_type == "Cpu")
}

/// The adapter's name for a GPU backend's record (`None` for CPU backends).
pub fn adapter_for(backend: &str) -> Option<String> {
    matches!(backend, "gpu" | "gpu-hybrid").then(|| gpu().ok().map(|g| g.adapter_name().to_string())).flatten()
}

/// Why `kind` at scalar `T` cannot run on `backend`, if it cannot: the GPU
/// backends run f32, and `hooke_gpu::support` declares the integrators each runs.
pub fn refusal<T: Real>(kind: IntegratorKind, backend: &str) -> Option<CliError> {
    let device = DeviceBackend::parse(backend)?;
    if T::NAME != "f32" {
        return Some(precision_error::<T>());
    }
    hooke_gpu::support::check(kind, device).err().map(|e| gpu_error(backend, e))
}

/// Whether `kind` at scalar `T` cannot run on `backend` ([`refusal`]).
pub fn unsupported<T: Real>(kind: IntegratorKind, backend: &str) -> bool {
    refusal::<T>(kind, backend).is_some()
}

fn precision_error<T: Real>() -> CliError {
    CliError::option("--precision", format!("{}: the GPU backends run in f32 only", T::NAME))
}

fn gpu_layout(layout: Option<Layout>) -> Result<Option<ForceLayout>, CliError> {
    layout
        .map(|l| {
            ForceLayout::from_core(l).ok_or_else(|| {
                CliError::option("--layout", format!("{}: the GPU backends run stencil, gather or pairs", l.name()))
            })
        })
        .transpose()
}

/// The layout a GPU backend uses for a model, as reported.
pub fn layout_name<T: Real>(model: &Model<T>, layout: Option<Layout>) -> Result<String, CliError> {
    Ok(match (gpu_layout(layout)?, &model.springs) {
        (Some(l), _) => l.name(),
        (None, hooke::Springs::Grid(_)) => ForceLayout::Stencil.name(),
        (None, hooke::Springs::List(_)) => ForceLayout::Gather.name(),
    }
    .to_string())
}

fn gpu_error(backend: &str, e: GpuError) -> CliError {
    match e {
        GpuError::Unsupported { integrator, backend, reason } => CliError::Unsupported {
            integrator: hooke_gpu::integrator_label(integrator),
            backend: backend.into(),
            reason: reason.into(),
        },
        GpuError::Layout(msg) => CliError::option("--layout", msg),
        GpuError::InvalidDt(dt) => CliError::option("--dt", format!("{dt}: must be a finite number > 0")),
        other => CliError::BackendUnavailable { backend: backend.into(), reason: other.to_string() },
    }
}

/// The error for `gpu` where a step-by-step core backend is needed.
pub fn not_a_backend() -> CliError {
    CliError::BackendUnavailable {
        backend: "gpu".into(),
        reason: "the device-resident backend runs whole batches of steps; this command needs a core backend".into(),
    }
}

/// `gpu-hybrid` as a core backend in scalar `T` (f32 only).
pub fn hybrid<T: Real>(
    threads: usize,
    layout: Option<Layout>,
    min_parallel: Option<usize>,
) -> Result<Box<dyn Backend<T>>, CliError> {
    let gpu = gpu().map_err(|reason| CliError::BackendUnavailable { backend: "gpu-hybrid".into(), reason })?;
    let cpu = if threads > 1 { Cpu::threads(threads)? } else { Cpu::serial() };
    let cpu = match min_parallel {
        Some(n) => cpu.with_min_parallel(n),
        None => cpu,
    };
    let backend: Box<dyn Backend<f32>> = Box::new(GpuHybrid::new(gpu, cpu).with_layout(gpu_layout(layout)?));
    // `Box<dyn Backend<f32>>` is a `Box<dyn Backend<T>>` exactly when T is f32.
    let any: Box<dyn Any> = Box::new(backend);
    any.downcast::<Box<dyn Backend<T>>>().map(|b| *b).map_err(|_| precision_error::<T>())
}

/// The scene in f32, or the precision error for another scalar.
fn as_f32<T: Real>(scene: Scene<T>) -> Result<Scene<f32>, CliError> {
    let any: Box<dyn Any> = Box::new(scene);
    any.downcast::<Scene<f32>>().map(|s| *s).map_err(|_| precision_error::<T>())
}

/// Times `steps` steps of a device-resident simulation in batches (each
/// `batch` steps recorded and submitted, then one wait), stopping once `budget` is spent after
/// at least `min_steps`. Per-step times are batch time / batch size; the
/// force/integrate split is not measured on the device (NaN).
fn time_batches(
    sim: &mut GpuSimulation,
    steps: u64,
    min_steps: u64,
    budget: Option<Duration>,
) -> Result<Timing, CliError> {
    let err = |e| gpu_error("gpu", e);
    // Warm the pipelines and the first step (Verlet: two evaluations; BDF2: its restart).
    sim.run(1).map_err(err)?;
    sim.wait().map_err(err)?;
    // A sample spans up to four submits, so recording overlaps execution as in a real run.
    let batch = (steps / 10).clamp(1, 4 * sim.steps_per_submit() as u64);
    let mut per_step = Vec::new();
    let (mut done, start) = (0, Instant::now());
    while done < steps {
        let k = batch.min(steps - done);
        let t = Instant::now();
        sim.run(k).map_err(err)?;
        sim.wait().map_err(err)?;
        per_step.push(t.elapsed().as_secs_f64() * 1e3 / k as f64);
        done += k;
        if done >= min_steps && budget.is_some_and(|b| start.elapsed() > b) {
            break;
        }
    }
    let state = sim.state().map_err(err)?;
    if !state.is_finite() {
        return Err(CliError::Sim(hooke::SimError::Unstable {
            step: state.step,
            time: state.time,
            suggested_dt: sim.dt() / 4.0,
        }));
    }
    let min_ms = per_step.iter().copied().fold(f64::INFINITY, f64::min);
    let evals = sim.evals_per_step();
    Ok(Timing {
        median_ms: median(&mut per_step),
        min_ms,
        force_ms: f64::NAN,
        integrate_ms: f64::NAN,
        evals_per_step: evals as f64,
        steps: done,
        // The device-resident backend keeps no work counters (every spring and node, every step).
        work: None,
        sleeping_bodies: None,
        solver: None,
    })
}

fn new_sim(
    scene: &Scene<f32>,
    kind: IntegratorKind,
    dt: Option<f64>,
    layout: Option<Layout>,
) -> Result<GpuSimulation, CliError> {
    let gpu = gpu().map_err(|reason| CliError::BackendUnavailable { backend: "gpu".into(), reason })?;
    let options = SimOptions { dt, layout: gpu_layout(layout)?, ..SimOptions::default() };
    GpuSimulation::new(gpu, scene, kind, options).map_err(|e| gpu_error("gpu", e))
}

/// `hooke paper`'s timing of one cell on `gpu`.
pub fn time_gpu(
    scene: &Scene<f32>,
    kind: IntegratorKind,
    steps: u64,
    min_steps: u64,
    budget: Option<Duration>,
) -> Result<Timing, CliError> {
    let mut sim = new_sim(scene, kind, None, None)?;
    time_batches(&mut sim, steps, min_steps, budget)
}

/// What `hooke bench` asks of a `gpu` run.
pub struct BenchSteps<'a> {
    /// The time step (None: the scene's).
    pub dt: Option<f64>,
    /// Steps run before the position sums are taken.
    pub check_steps: u64,
    /// Steps timed after them.
    pub steps: u64,
    /// Where to write the positions after the check steps.
    pub dump: Option<&'a Path>,
}

/// `hooke bench` on `gpu`: the check steps in one run, then timed batches.
/// `record` makes the row from what ran, its timing and the position sums
/// after the check steps; it runs while the simulation still holds its
/// buffers, so the row's resident memory includes them.
pub fn bench_gpu<T: Real, R>(
    scene: Scene<T>,
    kind: IntegratorKind,
    layout: Option<Layout>,
    ask: &BenchSteps<'_>,
    record: impl FnOnce(Run, &Timing, [f64; 3]) -> R,
) -> Result<R, CliError> {
    if let Some(e) = refusal::<T>(kind, "gpu") {
        return Err(e);
    }
    let scene = as_f32(scene)?;
    let (nodes, springs, bodies) = (scene.model.node_count(), scene.model.spring_count(), scene.model.bodies.len());
    let mut sim = new_sim(&scene, kind, ask.dt, layout)?;
    let err = |e| gpu_error("gpu", e);
    sim.run(ask.check_steps).map_err(err)?;
    let checked = sim.state().map_err(err)?;
    if !checked.is_finite() {
        return Err(CliError::Sim(hooke::SimError::Unstable {
            step: checked.step,
            time: checked.time,
            suggested_dt: sim.dt() / 4.0,
        }));
    }
    let sums = checked.pos.sum_f64();
    if let Some(path) = ask.dump {
        crate::npy::write_npy(path, &checked.pos)?;
    }
    let timing = time_batches(&mut sim, ask.steps, ask.steps, None)?;
    let run = Run {
        nodes,
        springs,
        threads: 1,
        layout: sim.layout().name().into(),
        precision: "f32",
        dt: sim.dt(),
        adapter: Some(sim.adapter_name().to_string()),
        bodies,
    };
    Ok(record(run, &timing, sums))
}

/// The GPU `hooke render` draws with (the one the GPU backends use).
///
/// # Errors
/// `BackendUnavailable` naming `render` when there is no adapter.
pub fn for_render() -> Result<&'static Gpu, CliError> {
    gpu().map_err(|reason| CliError::BackendUnavailable { backend: "render".into(), reason })
}

/// A `gpu` simulation of `scene` for `hooke render` (drawn from its own buffer).
///
/// # Errors
/// `Unsupported` for implicit Euler; `BackendUnavailable` without an adapter; device errors.
pub fn device_sim(scene: &Scene<f32>, kind: IntegratorKind, dt: Option<f64>) -> Result<GpuSimulation, CliError> {
    if let Some(e) = refusal::<f32>(kind, "gpu") {
        return Err(e);
    }
    new_sim(scene, kind, dt, None)
}

/// A GPU error of `backend` (or of `render` itself) as the CLI's error.
pub fn error(backend: &str, e: GpuError) -> CliError {
    gpu_error(backend, e)
}
