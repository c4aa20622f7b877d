//! The one GPU of the process: opened on first need and shared by every GPU
//! simulation and the renderer, so a renderer draws a `gpu` simulation's
//! buffers on the device that owns them.

use std::sync::OnceLock;

use hooke_gpu::{Gpu, GpuError, GpuOptions};

use crate::error::HookeError;

/// The shared GPU, or why there is none (asked once per process: a missing
/// driver does not appear while the app runs, and probing costs milliseconds).
///
/// # Errors
/// `GpuUnavailable` with the adapter search's reason.
pub(crate) fn shared_gpu() -> Result<Gpu, HookeError> {
    static GPU: OnceLock<Result<Gpu, String>> = OnceLock::new();
    GPU.get_or_init(|| {
        let gpu = Gpu::new(&GpuOptions::from_env()).map_err(|e| e.to_string());
        match &gpu {
            Ok(g) => log::info!("GPU for the FFI: {} ({})", g.adapter_name(), g.adapter().backend),
            Err(e) => log::info!("no GPU for the FFI: {e}"),
        }
        gpu
    })
    .clone()
    .map_err(|reason| HookeError::GpuUnavailable { reason })
}

/// A GPU crate error as the FFI's error: what the caller asked for that
/// cannot run is `InvalidConfig`; a device that cannot (any more) is
/// `GpuUnavailable`; a rejected shader or command is a bug, `Internal`.
pub(crate) fn gpu_error(e: GpuError) -> HookeError {
    match e {
        GpuError::Surface(_)
        | GpuError::Unsupported { .. }
        | GpuError::Layout(_)
        | GpuError::InvalidDt(_)
        | GpuError::TooLarge { .. } => HookeError::invalid(e.to_string()),
        GpuError::GpuUnavailable(_)
        | GpuError::Device { .. }
        | GpuError::OutOfMemory { .. }
        | GpuError::Readback(_) => HookeError::GpuUnavailable { reason: e.to_string() },
        GpuError::Validation(_) | GpuError::StateShape { .. } => HookeError::Internal { reason: e.to_string() },
    }
}
