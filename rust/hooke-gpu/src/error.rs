//! Every way the GPU backends can fail. None of them panics.

use hooke::IntegratorKind;

/// Why a GPU backend could not start or run.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GpuError {
    /// No usable adapter (no driver, no device, or none matching the requested name).
    #[error("no GPU adapter available: {0}")]
    GpuUnavailable(String),
    /// The adapter exists but refused to open a device.
    #[error("the adapter {adapter} could not open a device: {reason}")]
    Device { adapter: String, reason: String },
    /// The pair cannot run on this backend ([`crate::support::check`] says why).
    #[error("the {} integrator does not run on the {backend} backend: {reason}", integrator_label(*integrator))]
    Unsupported { integrator: IntegratorKind, backend: &'static str, reason: &'static str },
    /// The force layout cannot run this model (the stencil on a spring list, `colored` on the GPU).
    #[error("{0}")]
    Layout(String),
    /// A buffer the model needs is larger than the device allows in one binding.
    #[error("{what} needs {need} bytes in one buffer; this device allows {limit}")]
    TooLarge { what: &'static str, need: u64, limit: u64 },
    /// The driver ran out of memory creating a buffer.
    #[error("out of GPU memory allocating {what}")]
    OutOfMemory { what: &'static str },
    /// wgpu rejected a shader, pipeline or command (a bug in this crate, or a driver limit).
    #[error("GPU validation failed: {0}")]
    Validation(String),
    /// Reading results back failed, or the device was lost.
    #[error("GPU readback failed: {0}")]
    Readback(String),
    /// The time step is not a finite number > 0.
    #[error("dt = {0}: must be a finite number > 0")]
    InvalidDt(f64),
    /// A window surface or frame could not be used: no presentable format, a
    /// bad size, a PNG that would not encode, a handle on the wrong platform.
    #[error("{0}")]
    Surface(String),
    /// The state handed in does not have the model's node count.
    #[error("the state has {got} nodes but the model has {want}")]
    StateShape { got: usize, want: usize },
}

/// An integrator's name, with the global solve for projective dynamics
/// (whether it runs on `gpu` depends on the solve): `projective (direct solve)`.
pub fn integrator_label(kind: IntegratorKind) -> String {
    match kind {
        IntegratorKind::Projective(p) => format!("{} ({} solve)", kind.name(), p.solve.name()),
        _ => kind.name().to_string(),
    }
}

/// This crate's `Result`.
pub type Result<T, E = GpuError> = std::result::Result<T, E>;
