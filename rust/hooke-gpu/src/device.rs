//! `gpu` as a whole simulation: a [`GpuSimulation`] together with what a
//! host needs of it — the scene, the time-step rule, the state as last read
//! back, the blow-up check and energy on that state, reset, impulses and
//! parameter changes — so a frame loop drives it as it drives a CPU
//! [`hooke::Simulation`], through [`Stepper`] and the same few calls.

use std::sync::OnceLock;

use hooke::sim::{StateCheck, apply_impulse, scene_spectrum};
use hooke::study::spectrum::Spectrum;
use hooke::{IntegratorKind, Scene, SimError, Simulation, State, Stepper, TimeStep};

use crate::context::Gpu;
use crate::error::{GpuError, Result};
use crate::sim::{GpuSimulation, SimOptions, device_error};

/// A device-resident simulation that owns its scene and time-step rule and
/// keeps the state it last read back, reading again only after steps ran.
pub struct DeviceSimulation {
    sim: GpuSimulation,
    scene: Scene<f32>,
    time_step: TimeStep,
    /// The scene's stiffest mode, computed on first need (auto dt, a blow-up).
    spectrum: OnceLock<Spectrum>,
    /// The state as last read back or handed to the device.
    state: State<f32>,
    /// Whether steps ran on the device since `state` was read or handed in.
    stale: bool,
    check: StateCheck,
}

impl std::fmt::Debug for DeviceSimulation {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("DeviceSimulation")
            .field("sim", &self.sim)
            .field("time_step", &self.time_step)
            .field("stale", &self.stale)
            .finish()
    }
}

/// The step `time_step` picks for `kind` on `scene` ([`TimeStep::pick`]).
fn resolve_dt(
    time_step: TimeStep,
    kind: IntegratorKind,
    scene: &Scene<f32>,
    spectrum: &OnceLock<Spectrum>,
) -> Result<f64> {
    time_step
        .pick::<f32>(kind, scene.dt, || spectrum.get_or_init(|| scene_spectrum(scene)))
        .map_err(GpuError::InvalidDt)
}

fn upload(gpu: &Gpu, scene: &Scene<f32>, kind: IntegratorKind, dt: f64) -> Result<GpuSimulation> {
    GpuSimulation::new(gpu, scene, kind, SimOptions { dt: Some(dt), ..SimOptions::default() })
}

impl DeviceSimulation {
    /// Uploads `scene` for `kind` at the step `time_step` picks, from the scene's initial state.
    ///
    /// # Errors
    /// `InvalidDt` for a step that cannot be used; as [`GpuSimulation::new`].
    pub fn new(gpu: &Gpu, scene: Scene<f32>, kind: IntegratorKind, time_step: TimeStep) -> Result<Self> {
        Self::with_spectrum(gpu, scene, kind, time_step, OnceLock::new())
    }

    /// Takes over a CPU simulation: its scene, integrator, time-step rule and
    /// state (and its spectrum when the auto step already computed it). The
    /// runaway check starts from the state handed over.
    ///
    /// # Errors
    /// As [`DeviceSimulation::new`].
    pub fn from_simulation(gpu: &Gpu, cpu: &Simulation<f32>) -> Result<Self> {
        let spectrum = OnceLock::new();
        if cpu.time_step() == TimeStep::Auto {
            let _ = spectrum.set(cpu.spectrum().clone());
        }
        let mut sim = Self::with_spectrum(gpu, cpu.scene().clone(), cpu.integrator(), cpu.time_step(), spectrum)?;
        sim.set_state(cpu.state().clone())?;
        sim.check.rebase(&sim.scene.model, &sim.state);
        Ok(sim)
    }

    fn with_spectrum(
        gpu: &Gpu,
        scene: Scene<f32>,
        kind: IntegratorKind,
        time_step: TimeStep,
        spectrum: OnceLock<Spectrum>,
    ) -> Result<Self> {
        let dt = resolve_dt(time_step, kind, &scene, &spectrum)?;
        let sim = upload(gpu, &scene, kind, dt)?;
        let check = StateCheck::new(&scene.model, &scene.initial);
        let state = scene.initial.clone();
        Ok(Self { sim, scene, time_step, spectrum, state, stale: false, check })
    }

    /// The device simulation that steps (its buffers, for drawing).
    pub fn gpu_simulation(&self) -> &GpuSimulation {
        &self.sim
    }

    pub fn scene(&self) -> &Scene<f32> {
        &self.scene
    }

    pub fn time_step(&self) -> TimeStep {
        self.time_step
    }

    /// The current state, read back (one copy) only when steps ran since the last read.
    ///
    /// # Errors
    /// `Readback` when mapping fails or the device was lost.
    pub fn state(&mut self) -> Result<&State<f32>> {
        if self.stale {
            self.state = self.sim.state()?;
            self.stale = false;
        }
        Ok(&self.state)
    }

    /// The state as last read back or handed in (no copy; behind the device after steps).
    pub fn last_state(&self) -> &State<f32> {
        &self.state
    }

    /// Replaces the state (one upload), keeping the runaway check's baseline:
    /// the state continues the same run.
    ///
    /// # Errors
    /// `StateShape` for another node count; errors wgpu reported.
    pub fn set_state(&mut self, state: State<f32>) -> Result<()> {
        self.sim.set_state(&state)?;
        self.state = State { accel_valid: false, ..state };
        self.stale = false;
        Ok(())
    }

    /// Back to the scene's initial state.
    ///
    /// # Errors
    /// As [`DeviceSimulation::set_state`].
    pub fn reset(&mut self) -> Result<()> {
        self.set_state(self.scene.initial.clone())?;
        self.check.rebase(&self.scene.model, &self.state);
        Ok(())
    }

    /// A touch, as [`Simulation::apply_impulse`]: read back, change the
    /// velocities, upload. Returns the nodes moved.
    ///
    /// # Errors
    /// Readback and upload errors.
    pub fn apply_impulse(&mut self, center: [f64; 3], radius: f64, impulse: [f64; 3]) -> Result<usize> {
        self.state()?;
        let touched = apply_impulse(&self.scene.model, &mut self.state, center, radius, impulse);
        if !touched.is_empty() {
            self.sim.set_state(&self.state)?;
            self.check.rebase(&self.scene.model, &self.state);
        }
        Ok(touched.len())
    }

    /// Total energy of the current state (kinetic, gravitational, elastic), J.
    ///
    /// # Errors
    /// As [`DeviceSimulation::state`].
    pub fn energy(&mut self) -> Result<f64> {
        self.state()?;
        Ok(hooke::energy::total(&self.scene.model, &self.state))
    }

    /// The step to suggest after a blow-up, as [`Simulation::suggested_dt`].
    pub fn suggested_dt(&self) -> f64 {
        let spectrum = self.spectrum.get_or_init(|| scene_spectrum(&self.scene));
        let auto = hooke::timestep::auto_dt(self.sim.integrator(), spectrum);
        hooke::stepper::step_after_blowup(self.sim.dt(), Some(auto))
    }

    /// Sets how the step is chosen. Only the device plans' parameters are
    /// rewritten ([`GpuSimulation::set_dt`]); model and state stay uploaded.
    ///
    /// # Errors
    /// `InvalidDt` (unchanged then); errors wgpu reported.
    pub fn set_time_step(&mut self, time_step: TimeStep) -> Result<()> {
        let dt = resolve_dt(time_step, self.sim.integrator(), &self.scene, &self.spectrum)?;
        self.sim.set_dt(dt)?;
        self.time_step = time_step;
        Ok(())
    }

    /// Switches integrator, keeping the state (under `Auto`, at the new
    /// integrator's step). The device program changes, so the simulation is
    /// uploaded again; on failure the old one stays.
    ///
    /// # Errors
    /// `Unsupported` for a pair the device cannot run; readback and device errors.
    pub fn set_integrator(&mut self, kind: IntegratorKind) -> Result<()> {
        if kind == self.sim.integrator() {
            return Ok(());
        }
        let dt = match self.time_step {
            TimeStep::Auto => resolve_dt(TimeStep::Auto, kind, &self.scene, &self.spectrum)?,
            _ => self.sim.dt(),
        };
        self.state()?;
        let mut sim = upload(self.sim.gpu(), &self.scene, kind, dt)?;
        sim.set_state(&self.state)?;
        self.sim = sim;
        self.state.accel_valid = false;
        Ok(())
    }

    /// Replaces the scene (a parameter change), as [`Simulation::set_scene`]:
    /// the state is kept when the node counts match, else the new scene's
    /// initial state is taken; the step is chosen again; the runaway check
    /// is rebased. On failure nothing changes.
    ///
    /// # Errors
    /// `InvalidDt` when the step cannot be chosen for the new scene; readback and device errors.
    pub fn set_scene(&mut self, scene: Scene<f32>) -> Result<()> {
        let spectrum = OnceLock::new();
        let kind = self.sim.integrator();
        let dt = resolve_dt(self.time_step, kind, &scene, &spectrum)?;
        let state = if scene.initial.node_count() == self.state.node_count() {
            self.state()?.clone()
        } else {
            scene.initial.clone()
        };
        let mut sim = upload(self.sim.gpu(), &scene, kind, dt)?;
        sim.set_state(&state)?;
        self.check = StateCheck::new(&scene.model, &state);
        (self.sim, self.scene, self.spectrum, self.stale) = (sim, scene, spectrum, false);
        self.state = State { accel_valid: false, ..state };
        Ok(())
    }
}

impl Stepper<f32> for DeviceSimulation {
    fn integrator(&self) -> IntegratorKind {
        self.sim.integrator()
    }

    fn dt(&self) -> f64 {
        self.sim.dt()
    }

    fn set_dt(&mut self, dt: f64) -> std::result::Result<(), SimError> {
        self.set_time_step(TimeStep::Fixed(dt)).map_err(device_error)
    }

    fn time(&self) -> f64 {
        self.sim.time()
    }

    fn advance(&mut self, steps: u64) -> std::result::Result<(), SimError> {
        self.stale |= steps > 0;
        self.sim.run(steps).map_err(device_error)
    }

    fn finish(&mut self) -> std::result::Result<(), SimError> {
        self.sim.wait().map_err(device_error)
    }

    /// The CPU simulation's check ([`Simulation::check`]) on the state read
    /// back: finite, no runaway, no spring past its strain limit under
    /// projective dynamics; `Unstable` suggests the same step it would.
    fn check(&mut self) -> std::result::Result<(), SimError> {
        self.state().map_err(device_error)?;
        let (model, kind) = (&self.scene.model, self.sim.integrator());
        self.check.check(model, &self.state, kind, || self.suggested_dt())
    }

    fn read_state(&mut self) -> std::result::Result<State<f32>, SimError> {
        self.state().cloned().map_err(device_error)
    }

    fn take_times(&mut self) -> Option<hooke::PhaseTimes> {
        None
    }

    fn evals_per_step(&self) -> f64 {
        self.sim.evals_per_step() as f64
    }

    fn steps_per_sample(&self, steps: u64) -> u64 {
        Stepper::steps_per_sample(&self.sim, steps)
    }

    fn solver_stats(&self) -> Option<hooke::integrator::SolverStats> {
        None
    }

    /// The device keeps every body awake.
    fn sleeping_bodies(&self) -> Option<usize> {
        None
    }
}
