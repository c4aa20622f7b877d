//! Backends by their FFI name: the one place a backend is constructed.
//!
//! The CPU backends and `gpu-hybrid` are core [`hooke::Backend`]s that a
//! core simulation steps. The device-resident `gpu` backend steps a
//! `hooke_gpu::DeviceSimulation` instead (`stepping::Stepping` holds one or
//! the other); [`make_engine`] says which of the two a backend is.

use hooke::{Cpu, PaperMutex};
use hooke_gpu::{ErrorSlot, Gpu, GpuHybrid};

use crate::error::{HookeError, Result};
use crate::gpu::shared_gpu;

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

    pub(crate) fn is_gpu(self) -> bool {
        matches!(self, Backend::Gpu | Backend::GpuHybrid)
    }
}

/// The most worker threads a config may ask for.
pub const MAX_THREADS: u32 = 256;

/// The backends that can run on this device: the CPU ones, and the GPU ones
/// when an adapter exists (probed once per process).
#[uniffi::export]
pub fn available_backends() -> Vec<Backend> {
    crate::error::guarded_or("available_backends", Vec::new(), || {
        let gpu = shared_gpu().is_ok();
        Backend::ALL.into_iter().filter(|b| gpu || !b.is_gpu()).collect()
    })
}

/// What steps a simulation on some backend.
pub(crate) enum Engine {
    /// A core backend; `errors` is where `gpu-hybrid` leaves a failed evaluation's cause.
    Core { backend: Box<dyn hooke::Backend<f32>>, errors: Option<ErrorSlot> },
    /// The device-resident `gpu` backend on this GPU.
    Device(Gpu),
}

/// Makes what steps on `kind`; the threaded ones (and `gpu-hybrid`'s node
/// updates) get `threads` workers (default every core).
///
/// # Errors
/// `InvalidConfig` for 0 or more than [`MAX_THREADS`] threads or when the
/// threads cannot start; `GpuUnavailable` for the GPU backends without an adapter.
pub(crate) fn make_engine(kind: Backend, threads: Option<u32>) -> Result<Engine> {
    let core = |backend: Box<dyn hooke::Backend<f32>>| Engine::Core { backend, errors: None };
    Ok(match kind {
        Backend::Serial => core(Box::new(Cpu::serial())),
        Backend::Threads => core(Box::new(Cpu::threads(resolve_threads(threads)?)?)),
        Backend::PaperMutex => core(Box::new(PaperMutex::new(resolve_threads(threads)?)?)),
        Backend::GpuHybrid => {
            let gpu = shared_gpu()?;
            let n = resolve_threads(threads)?;
            let cpu = if n > 1 { Cpu::threads(n)? } else { Cpu::serial() };
            let hybrid = GpuHybrid::new(&gpu, cpu);
            let errors = Some(hybrid.errors());
            Engine::Core { backend: Box::new(hybrid), errors }
        }
        Backend::Gpu => Engine::Device(shared_gpu()?),
    })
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
    fn cpu_backends_are_always_available_and_gpu_ones_with_an_adapter() {
        let have = available_backends();
        assert!(have.starts_with(&[Backend::Serial, Backend::Threads, Backend::PaperMutex]));
        for b in Backend::ALL {
            match make_engine(b, Some(2)) {
                Ok(_) => assert!(have.contains(&b), "{b:?} made but not listed"),
                Err(HookeError::GpuUnavailable { reason }) => {
                    assert!(b.is_gpu() && !have.contains(&b) && !reason.is_empty(), "{b:?}: {reason}")
                }
                Err(e) => panic!("{b:?}: {e}"),
            }
        }
    }

    #[test]
    fn thread_counts_are_checked() {
        for n in [0, MAX_THREADS + 1, u32::MAX] {
            assert!(matches!(make_engine(Backend::Threads, Some(n)), Err(HookeError::InvalidConfig { .. })), "{n}");
        }
    }
}
