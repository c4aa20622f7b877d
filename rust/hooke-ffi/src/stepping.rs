//! What steps a `Simulation`: the CPU simulation (the CPU backends and
//! `gpu-hybrid`) or the device-resident one (`gpu`). Both step through
//! [`Stepper`]; the few calls beyond it (scene, positions, energy, touches,
//! parameter changes) delegate arm by arm, each type doing its own job.

use hooke::{IntegratorKind, Scene, State, Stepper, TimeStep, Vec3s};
use hooke_gpu::{DeviceSimulation, Gpu};

use crate::error::{HookeError, Result};
use crate::gpu::gpu_error;

// One value per simulation, kept in place behind its lock: the arms' sizes do not matter.
#[allow(clippy::large_enum_variant)]
pub(crate) enum Stepping {
    Cpu(hooke::Simulation<f32>),
    Device(DeviceSimulation),
}

impl Stepping {
    pub(crate) fn stepper(&mut self) -> &mut dyn Stepper<f32> {
        match self {
            Stepping::Cpu(s) => s,
            Stepping::Device(d) => d,
        }
    }

    fn stepper_ref(&self) -> &dyn Stepper<f32> {
        match self {
            Stepping::Cpu(s) => s,
            Stepping::Device(d) => d,
        }
    }

    pub(crate) fn is_device(&self) -> bool {
        matches!(self, Stepping::Device(_))
    }

    pub(crate) fn scene(&self) -> &Scene<f32> {
        match self {
            Stepping::Cpu(s) => s.scene(),
            Stepping::Device(d) => d.scene(),
        }
    }

    pub(crate) fn dt(&self) -> f64 {
        self.stepper_ref().dt()
    }

    pub(crate) fn time(&self) -> f64 {
        self.stepper_ref().time()
    }

    pub(crate) fn integrator(&self) -> IntegratorKind {
        self.stepper_ref().integrator()
    }

    pub(crate) fn time_step(&self) -> TimeStep {
        match self {
            Stepping::Cpu(s) => s.time_step(),
            Stepping::Device(d) => d.time_step(),
        }
    }

    /// The latest state in host memory (on `gpu`, read back when steps ran since the last read).
    ///
    /// # Errors
    /// `GpuUnavailable` when the readback fails.
    pub(crate) fn state(&mut self) -> Result<&State<f32>> {
        match self {
            Stepping::Cpu(s) => Ok(s.state()),
            Stepping::Device(d) => d.state().map_err(gpu_error),
        }
    }

    /// The scene and the latest positions, for a touch's pick.
    ///
    /// # Errors
    /// As [`Stepping::state`].
    pub(crate) fn scene_and_positions(&mut self) -> Result<(&Scene<f32>, &Vec3s<f32>)> {
        self.state()?;
        Ok((self.scene(), &self.last_state().pos))
    }

    /// The state as last known in host memory, without a readback.
    pub(crate) fn last_state(&self) -> &State<f32> {
        match self {
            Stepping::Cpu(s) => s.state(),
            Stepping::Device(d) => d.last_state(),
        }
    }

    /// # Errors
    /// As [`Stepping::state`].
    pub(crate) fn energy(&mut self) -> Result<f64> {
        match self {
            Stepping::Cpu(s) => Ok(s.energy()),
            Stepping::Device(d) => d.energy().map_err(gpu_error),
        }
    }

    /// # Errors
    /// `GpuUnavailable` when the upload fails.
    pub(crate) fn reset(&mut self) -> Result<()> {
        match self {
            Stepping::Cpu(s) => {
                s.reset();
                Ok(())
            }
            Stepping::Device(d) => d.reset().map_err(gpu_error),
        }
    }

    /// # Errors
    /// `GpuUnavailable` when the readback or upload fails.
    pub(crate) fn apply_impulse(&mut self, center: [f64; 3], radius: f64, impulse: [f64; 3]) -> Result<usize> {
        match self {
            Stepping::Cpu(s) => Ok(s.apply_impulse(center, radius, impulse)),
            Stepping::Device(d) => d.apply_impulse(center, radius, impulse).map_err(gpu_error),
        }
    }

    /// Switches integrator, keeping the state; on failure the old one stays.
    ///
    /// # Errors
    /// `InvalidConfig` for one the device cannot run; device errors.
    pub(crate) fn set_integrator(&mut self, kind: IntegratorKind) -> Result<()> {
        match self {
            Stepping::Cpu(s) => {
                s.set_integrator(kind);
                Ok(())
            }
            Stepping::Device(d) => d.set_integrator(kind).map_err(gpu_error),
        }
    }

    /// # Errors
    /// `InvalidConfig` for a step that cannot be used (unchanged then); device errors.
    pub(crate) fn set_time_step(&mut self, time_step: TimeStep) -> Result<()> {
        match self {
            Stepping::Cpu(s) => Ok(s.set_time_step(time_step)?),
            Stepping::Device(d) => d.set_time_step(time_step).map_err(gpu_error),
        }
    }

    /// Replaces the scene (a parameter change), keeping the state; on failure nothing changes.
    ///
    /// # Errors
    /// `InvalidConfig` when no step can be chosen for it; device errors.
    pub(crate) fn set_scene(&mut self, scene: Scene<f32>) -> Result<()> {
        match self {
            Stepping::Cpu(s) => Ok(s.set_scene(scene)?),
            Stepping::Device(d) => d.set_scene(scene).map_err(gpu_error),
        }
    }

    /// Moves the run onto a core backend: on `gpu`, a CPU simulation takes
    /// over the device's scene, integrator, time-step rule and latest state.
    /// On failure nothing changes.
    ///
    /// # Errors
    /// The readback's; `Internal` for a state of another shape.
    pub(crate) fn set_core_backend(&mut self, backend: Box<dyn hooke::Backend<f32>>) -> Result<()> {
        let d = match self {
            Stepping::Cpu(s) => {
                s.set_backend(backend);
                return Ok(());
            }
            Stepping::Device(d) => d,
        };
        let state = d.state().map_err(gpu_error)?.clone();
        let mut sim = hooke::Simulation::with_time_step(d.scene().clone(), d.integrator(), backend, d.time_step())?;
        if !sim.set_state(state) {
            return Err(HookeError::Internal { reason: "the device state has another node count".into() });
        }
        // The runaway ceiling starts from the state handed over, as on the device.
        sim.rebase_runaway_check();
        *self = Stepping::Cpu(sim);
        Ok(())
    }

    /// Moves the run onto `gpu` (nothing to do when it is there already). On failure nothing changes.
    ///
    /// # Errors
    /// `InvalidConfig` for a pair the device cannot run; device errors.
    pub(crate) fn set_device(&mut self, gpu: &Gpu) -> Result<()> {
        if let Stepping::Cpu(s) = self {
            *self = Stepping::Device(DeviceSimulation::from_simulation(gpu, s).map_err(gpu_error)?);
        }
        Ok(())
    }
}
