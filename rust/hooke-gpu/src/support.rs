//! Which integrators each device backend runs, declared once: the device
//! simulation, the CLI and the FFI all ask [`check`], and a test holds the
//! device programs to it.

use hooke::IntegratorKind;
use hooke::integrator::projective::{GlobalSolve, Scheme};

use crate::error::{GpuError, Result};

/// The backends that run on a device.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum DeviceBackend {
    /// Everything on the device: state, forces and the integrator's op list.
    Gpu,
    /// Spring forces on the device, the integrator on the CPU.
    GpuHybrid,
}

impl DeviceBackend {
    pub const ALL: [DeviceBackend; 2] = [DeviceBackend::Gpu, DeviceBackend::GpuHybrid];

    /// The name the CLI, the FFI and the records use.
    pub fn name(self) -> &'static str {
        match self {
            DeviceBackend::Gpu => "gpu",
            DeviceBackend::GpuHybrid => "gpu-hybrid",
        }
    }

    /// The backend called `name`, if it is a device backend.
    pub fn parse(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|b| b.name() == name)
    }
}

/// Why `kind` does not run on `backend`, or `None` where it does.
pub fn refusal(kind: IntegratorKind, backend: DeviceBackend) -> Option<&'static str> {
    match (backend, kind) {
        (DeviceBackend::Gpu, IntegratorKind::Implicit) => Some(
            "its conjugate-gradient solve needs reductions the device passes do not have; \
             use gpu-hybrid or a CPU backend",
        ),
        (DeviceBackend::Gpu, IntegratorKind::Projective(p)) if p.scheme == Scheme::TrBdf2 => {
            Some("the two-stage scheme has no device program; use bdf2 on the device or tr-bdf2 on a CPU backend")
        }
        (DeviceBackend::Gpu, IntegratorKind::Projective(p)) if p.solve != GlobalSolve::Chebyshev => {
            Some("a factorisation or a grid hierarchy has no device program; use the chebyshev solve or a CPU backend")
        }
        (DeviceBackend::GpuHybrid, IntegratorKind::Projective(_)) => Some(
            "its device work is a force evaluation, which projective dynamics does not make; \
             use gpu or a CPU backend",
        ),
        _ => None,
    }
}

/// `Ok` where `kind` runs on `backend`.
///
/// # Errors
/// `Unsupported` naming the pair and why.
pub fn check(kind: IntegratorKind, backend: DeviceBackend) -> Result<()> {
    match refusal(kind, backend) {
        None => Ok(()),
        Some(reason) => Err(GpuError::Unsupported { integrator: kind, backend: backend.name(), reason }),
    }
}

#[cfg(test)]
mod tests {
    use hooke::integrator::projective::ProjectiveSettings;

    use super::*;

    fn every_kind() -> Vec<IntegratorKind> {
        let mut kinds: Vec<_> = IntegratorKind::ALL.to_vec();
        for solve in [GlobalSolve::Direct, GlobalSolve::Chebyshev, GlobalSolve::Multigrid] {
            for scheme in Scheme::ALL {
                kinds.push(IntegratorKind::Projective(ProjectiveSettings {
                    solve,
                    scheme,
                    ..ProjectiveSettings::DEFAULT
                }));
            }
        }
        kinds
    }

    #[test]
    fn the_device_programs_exist_exactly_where_gpu_accepts() {
        for kind in every_kind() {
            let program = crate::program::step(kind, 1e-3, false, 0.5);
            assert_eq!(program.is_ok(), check(kind, DeviceBackend::Gpu).is_ok(), "{kind:?}");
            if let Err(e) = program {
                assert_eq!(Err(e), check(kind, DeviceBackend::Gpu));
            }
        }
    }

    #[test]
    fn refusals_name_the_pair_and_a_way_out() {
        let e = check(IntegratorKind::Implicit, DeviceBackend::Gpu).unwrap_err().to_string();
        assert!(e.starts_with("the implicit integrator does not run on the gpu backend: "), "{e}");
        assert!(e.contains("gpu-hybrid"), "{e}");
        let e = check(IntegratorKind::Projective(ProjectiveSettings::DEFAULT), DeviceBackend::GpuHybrid)
            .unwrap_err()
            .to_string();
        assert!(e.contains("gpu-hybrid backend") && e.contains("CPU backend"), "{e}");
        assert_eq!(check(IntegratorKind::Implicit, DeviceBackend::GpuHybrid), Ok(()));
        for b in DeviceBackend::ALL {
            assert_eq!(DeviceBackend::parse(b.name()), Some(b));
            assert_eq!(check(IntegratorKind::Rk4, b), Ok(()));
        }
    }
}
