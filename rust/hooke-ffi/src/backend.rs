//! Backends by their FFI name: the one place a backend is constructed.
//!
//! The GPU crate (`hooke-gpu`) plugs in here: `GpuHybrid` is a core
//! [`hooke::Backend`] and becomes one more arm of [`make_backend`];
//! the device-resident `gpu` backend steps a `GpuSimulation` instead of a core
//! one, so it becomes a second engine in `simulation::Inner` built here too,
//! and [`available_backends`] asks for an adapter once.

use hooke::{Cpu, PaperMutex};

use crate::error::{HookeError, Result};

/// Where the force evaluation runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, uniffi::Enum)]
pub enum Backend {
    /// One thread: the caller's.
    Serial,
    /// A pool of worker threads (`SceneConfig.threads`, default every core), race-free.
    Threads,
    /// The paper's baseline: threads with a mutex around every force write.
    PaperMutex,
    /// Device-resident GPU simulation (wgpu).
    Gpu,
    /// The paper's split: spring forces on the GPU, node updates on CPU threads.
    GpuHybrid,
}

impl Backend {
    /// Every backend, CPU ones first.
    pub const ALL: [Backend; 5] =
        [Backend::Serial, Backend::Threads, Backend::PaperMutex, Backend::Gpu, Backend::GpuHybrid];

    /// The backend's name as the CLI spells it.
    pub fn name(self) -> &'static str {
        match self {
            Backend::Serial => "serial",
            Backend::Threads => "threads",
            Backend::PaperMutex => "paper-mutex",
            Backend::Gpu => "gpu",
            Backend::GpuHybrid => "gpu-hybrid",
        }
    }

    fn is_gpu(self) -> bool {
        matches!(self, Backend::Gpu | Backend::GpuHybrid)
    }
}

/// The most worker threads a config may ask for.
pub const MAX_THREADS: u32 = 256;

/// The backends that can run on this device (the GPU ones once the GPU crate
/// is linked and finds an adapter).
#[uniffi::export]
pub fn available_backends() -> Vec<Backend> {
    Backend::ALL.into_iter().filter(|b| gpu_unavailable_reason(*b).is_none()).collect()
}

/// Makes the core backend `kind`; the threaded ones get `threads` workers
/// (default every core).
///
/// # Errors
/// `InvalidConfig` for 0 or more than [`MAX_THREADS`] threads or when the
/// threads cannot start; `GpuUnavailable` for the GPU backends in this build.
pub(crate) fn make_backend(kind: Backend, threads: Option<u32>) -> Result<Box<dyn hooke::Backend<f32>>> {
    Ok(match kind {
        Backend::Serial => Box::new(Cpu::serial()),
        Backend::Threads => Box::new(Cpu::threads(resolve_threads(threads)?)?),
        Backend::PaperMutex => Box::new(PaperMutex::new(resolve_threads(threads)?)?),
        Backend::Gpu | Backend::GpuHybrid => {
            return Err(HookeError::GpuUnavailable { reason: gpu_unavailable_reason(kind).unwrap_or_default() });
        }
    })
}

/// Why a GPU backend cannot run, if it cannot.
fn gpu_unavailable_reason(kind: Backend) -> Option<String> {
    kind.is_gpu().then(|| format!("the {} backend is not part of this build yet (hooke-gpu)", kind.name()))
}

/// The thread count to use: the config's, or every core.
///
/// # Errors
/// `InvalidConfig` outside `1..=MAX_THREADS`.
pub(crate) fn resolve_threads(threads: Option<u32>) -> Result<usize> {
    match threads {
        None => Ok(std::thread::available_parallelism().map_or(1, |n| n.get())),
        Some(n) if (1..=MAX_THREADS).contains(&n) => Ok(n as usize),
        Some(n) => Err(HookeError::invalid(format!("threads = {n}: must be between 1 and {MAX_THREADS}"))),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cpu_backends_are_available_and_gpu_ones_say_why_not() {
        assert_eq!(available_backends(), vec![Backend::Serial, Backend::Threads, Backend::PaperMutex]);
        for b in available_backends() {
            assert!(make_backend(b, Some(2)).is_ok(), "{b:?}");
        }
        assert!(matches!(make_backend(Backend::Gpu, None), Err(HookeError::GpuUnavailable { .. })));
        assert!(matches!(make_backend(Backend::GpuHybrid, None), Err(HookeError::GpuUnavailable { .. })));
    }

    #[test]
    fn thread_counts_are_checked() {
        for n in [0, MAX_THREADS + 1, u32::MAX] {
            assert!(matches!(make_backend(Backend::Threads, Some(n)), Err(HookeError::InvalidConfig { .. })), "{n}");
        }
    }
}
