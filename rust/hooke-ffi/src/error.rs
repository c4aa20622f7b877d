//! The one error type of the FFI, gathered from the core's errors.

use std::any::Any;
use std::panic::{AssertUnwindSafe, catch_unwind};

use hooke::{BackendError, SceneError, SimError};

/// Why a call failed. UniFFI names it `HookeException` in Kotlin (with
/// subclasses `HookeException.InvalidConfig`, ...) and `HookeError` in Swift.
#[derive(Clone, Debug, PartialEq, thiserror::Error, uniffi::Error)]
pub enum HookeError {
    /// A config or argument was refused: an unknown resolution, a zero,
    /// negative, NaN or too large size or parameter, a bad time step.
    ///
    /// (The field is `reason`, not `message`: a `message` field would clash
    /// with `Throwable.message` in the generated Kotlin.)
    #[error("invalid config: {reason}")]
    InvalidConfig { reason: String },
    /// The state blew up (non-finite, or faster than the scene's energy
    /// allows) at `step` (time `time`, s); `suggested_dt` (s) is a smaller
    /// step to try. `reset()` starts again.
    #[error("unstable at step {step} (t = {time:.6} s); try dt <= {suggested_dt:.3e} s")]
    Unstable { step: u64, time: f64, suggested_dt: f64 },
    /// A GPU backend was asked for and cannot run here.
    #[error("GPU unavailable: {reason}")]
    GpuUnavailable { reason: String },
    /// The method table has no answer: it has no scene of the model asked
    /// for. Keep the config's own integrator.
    #[error("no method: {reason}")]
    NoMethod { reason: String },
    /// A bug: a call panicked inside Rust (the panic was caught and logged).
    /// `reset()` rebuilds the simulation.
    #[error("internal error: {reason}")]
    Internal { reason: String },
}

/// The crate's `Result`, with [`HookeError`] by default.
pub type Result<T, E = HookeError> = std::result::Result<T, E>;

impl HookeError {
    pub(crate) fn invalid(reason: impl Into<String>) -> Self {
        HookeError::InvalidConfig { reason: reason.into() }
    }
}

impl From<SceneError> for HookeError {
    fn from(e: SceneError) -> Self {
        HookeError::invalid(e.to_string())
    }
}

impl From<BackendError> for HookeError {
    fn from(e: BackendError) -> Self {
        HookeError::invalid(e.to_string())
    }
}

impl From<SimError> for HookeError {
    fn from(e: SimError) -> Self {
        match e {
            SimError::InvalidDt(_) => HookeError::invalid(e.to_string()),
            SimError::Unstable { step, time, suggested_dt } => HookeError::Unstable { step, time, suggested_dt },
            SimError::Device(reason) => HookeError::GpuUnavailable { reason },
        }
    }
}

/// Runs an exported call's body, turning a panic into [`HookeError::Internal`]
/// so that no panic crosses the FFI.
pub(crate) fn guarded<T>(call: &str, body: impl FnOnce() -> Result<T>) -> Result<T> {
    catch_unwind(AssertUnwindSafe(body)).unwrap_or_else(|payload| {
        let reason = format!("{call} panicked: {}", panic_message(&*payload));
        log::error!("{reason}");
        Err(HookeError::Internal { reason })
    })
}

/// Like [`guarded`] for calls that cannot fail: a panic logs and returns `fallback`.
pub(crate) fn guarded_or<T>(call: &str, fallback: T, body: impl FnOnce() -> T) -> T {
    guarded(call, || Ok(body())).unwrap_or(fallback)
}

fn panic_message(payload: &(dyn Any + Send)) -> &str {
    payload
        .downcast_ref::<&str>()
        .copied()
        .or_else(|| payload.downcast_ref::<String>().map(String::as_str))
        .unwrap_or("(no message)")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_panic_becomes_internal() {
        let prev = std::panic::take_hook();
        std::panic::set_hook(Box::new(|_| {}));
        let r: Result<()> = guarded("test", || panic!("boom"));
        std::panic::set_hook(prev);
        match r {
            Err(HookeError::Internal { reason }) => assert!(reason.contains("boom"), "{reason}"),
            other => panic!("expected Internal, got {other:?}"),
        }
    }

    #[test]
    fn core_errors_map_to_cases() {
        let e: HookeError = SimError::Unstable { step: 3, time: 0.5, suggested_dt: 1e-4 }.into();
        assert_eq!(e, HookeError::Unstable { step: 3, time: 0.5, suggested_dt: 1e-4 });
        let e: HookeError = SimError::InvalidDt(-1.0).into();
        assert!(matches!(e, HookeError::InvalidConfig { .. }));
    }
}
