//! The GPU backends in the CLI.
//!
//! `gpu-hybrid` is a core `Backend` and goes through `make_backend` like the
//! CPU backends. `gpu` is a device-resident simulation, not a `Backend`:
//! [`stepper`] makes one, and `bench` and `paper` time it through
//! `hooke::Stepper` like any other, in samples of several steps (many per
//! submit, one wait per sample) instead of single steps.
//!
//! The adapter is the best one (discrete first), or the one whose name
//! contains `HOOKE_GPU_ADAPTER`; `WGPU_BACKEND` picks the API (e.g. `vulkan`).

use std::any::Any;
use std::sync::OnceLock;

use hooke::{Backend, Cpu, IntegratorKind, Layout, Model, Real, Scene, Stepper};
use hooke_gpu::{DeviceBackend, ForceLayout, Gpu, GpuError, GpuHybrid, GpuOptions, GpuSimulation, SimOptions};

use crate::error::CliError;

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

/// A `gpu` simulation, stepped like any other, and what its record reports.
pub struct DeviceRun<T: Real> {
    pub stepper: Box<dyn Stepper<T>>,
    pub layout: String,
    pub adapter: String,
}

/// A device-resident simulation of `scene` in scalar `T` (f32 only) with
/// step `dt` (None: the scene's), for `bench` and `paper` to time.
///
/// # Errors
/// The pair's refusal, the precision error, no adapter, device errors.
pub fn stepper<T: Real>(
    scene: &Scene<T>,
    kind: IntegratorKind,
    dt: Option<f64>,
    layout: Option<Layout>,
) -> Result<DeviceRun<T>, CliError> {
    if let Some(e) = refusal::<T>(kind, "gpu") {
        return Err(e);
    }
    let scene = (scene as &dyn Any).downcast_ref::<Scene<f32>>().ok_or_else(precision_error::<T>)?;
    let sim = new_sim(scene, kind, dt, layout)?;
    let (layout, adapter) = (sim.layout().name().to_string(), sim.adapter_name().to_string());
    let boxed: Box<dyn Stepper<f32>> = Box::new(sim);
    // `Box<dyn Stepper<f32>>` is a `Box<dyn Stepper<T>>` exactly when T is f32.
    let any: Box<dyn Any> = Box::new(boxed);
    let stepper = any.downcast::<Box<dyn Stepper<T>>>().map(|b| *b).map_err(|_| precision_error::<T>())?;
    Ok(DeviceRun { stepper, layout, adapter })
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
