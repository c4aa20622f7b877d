// Long: the exported object and the frame loop behind its lock (`Inner`) share every invariant (the target time, the check rate).
//! The `Simulation` object: a CPU or device simulation behind a lock, stepped by display frames.

use std::sync::{Arc, Mutex, MutexGuard, PoisonError};
use std::time::{Duration, Instant};

use hooke::{IntegratorKind, TimeStep};
use hooke_gpu::{DeviceBackend, DeviceSimulation, ErrorSlot, Gpu};

use crate::backend::{Backend, Engine, make_engine};
use crate::config::{GlobalSolve, Integrator, MAX_STEPS_PER_FRAME, SceneConfig, Scheme, Vector3, check_solve};
use crate::error::{HookeError, Result, guarded, guarded_or};
use crate::gpu::gpu_error;
use crate::stepping::Stepping;
use crate::timing::TimingWindow;

/// The most steps one `step(frames)` call may take.
pub const MAX_STEPS_PER_CALL: u64 = 10_000_000;

/// On `gpu` with `report_energy` off, the state is read back (and checked
/// for a blow-up) every this many `step` calls, not every call: the readback
/// is the one copy a device-resident run makes, so it is kept rare (half a
/// second of 60 Hz frames; a blow-up is reported that much later at worst).
pub const GPU_CHECK_EVERY_CALLS: u32 = 30;

/// What one `step(frames)` call did, with the timings the apps show.
#[derive(Clone, Copy, Debug, PartialEq, uniffi::Record)]
pub struct StepReport {
    /// Steps of `dt` taken by this call.
    pub steps: u32,
    /// The time step, s.
    pub dt: f64,
    /// Spring forces and accelerations, ms per step (mean over this call).
    /// NaN on `gpu`, whose passes run back to back on the device unsplit.
    pub force_ms: f64,
    /// Integrator updates, ms per step (mean over this call). NaN on `gpu`.
    pub integrate_ms: f64,
    /// Wall time of the stepping, ms per step (mean over this call). On
    /// `gpu`: recording, submitting and waiting for the device to finish.
    pub total_ms: f64,
    /// Steps per wall-clock second during this call (0 when no step was taken).
    pub steps_per_second: f64,
    /// Simulated time after the call, s.
    pub sim_time: f64,
    /// Total energy after the call (kinetic, gravitational, elastic), J;
    /// NaN when `SceneConfig.report_energy` is off.
    pub energy: f64,
    /// Work per step (mean over this call), so an app can show what was
    /// skipped: spring evaluations, nodes handed to integrator updates and
    /// floor tests. 0 on `gpu`, which does not count them.
    #[uniffi(default = 0)]
    pub springs_evaluated: u64,
    #[uniffi(default = 0)]
    pub nodes_integrated: u64,
    #[uniffi(default = 0)]
    pub collision_tests: u64,
    /// Bodies asleep after the call (at rest, skipped until poked or changed).
    #[uniffi(default = 0)]
    pub sleeping_bodies: u32,
    /// Bodies in the scene.
    #[uniffi(default = 0)]
    pub bodies: u32,
    /// Simulated seconds per wall-clock second of this call's stepping
    /// (steps × dt over the wall time of the steps): 1 or more keeps up with
    /// real time. 0 for a call that took no step.
    #[uniffi(default = 0.0)]
    pub realtime_factor: f64,
    /// Outer solver iterations of the call's last step (projective:
    /// local/global iterations). 0 for the explicit integrators, which have
    /// no solver, for any whose solver reports none, and on `gpu`, which does not count.
    #[uniffi(default = 0)]
    pub iterations: u32,
    /// Inner linear-solver iterations of the call's last step (projective's
    /// Chebyshev sweeps or multigrid V-cycles; 0 for a direct solve). 0 where
    /// `iterations` is.
    #[uniffi(default = 0)]
    pub linear_iterations: u32,
}

/// A running simulation, safe to call from any thread (calls take turns on
/// an internal lock). Kotlin: `Simulation(config)`, `close()` when done.
#[derive(uniffi::Object)]
pub struct Simulation {
    inner: Mutex<Inner>,
}

#[uniffi::export]
impl Simulation {
    /// Builds the scene, integrator and backend that `config` names.
    ///
    /// # Errors
    /// `InvalidConfig` for a bad model size, parameter, thread count, dt or
    /// frame time; `GpuUnavailable` for a GPU backend that cannot run.
    #[uniffi::constructor]
    pub fn new(config: SceneConfig) -> Result<Arc<Self>> {
        guarded("Simulation(config)", || Ok(Arc::new(Self { inner: Mutex::new(Inner::new(config)?) })))
    }

    /// Advances `frames` display frames: `frames * frame_time` seconds of
    /// simulated time in steps of `dt`. When `dt` does not divide the frame,
    /// a call takes the whole number of steps that brings simulated time
    /// nearest to `frames_so_far * frame_time` (within `dt / 2`), so it
    /// never drifts. `step(0)` takes no step and only reports.
    ///
    /// # Errors
    /// `Unstable` when the state blows up (`reset()` starts again);
    /// `InvalidConfig` for more than `MAX_STEPS_PER_CALL` steps in one call.
    pub fn step(&self, frames: u32) -> Result<StepReport> {
        guarded("step", || self.lock()?.step(frames))
    }

    /// The apps' per-frame call: steps as `step(frames)`, records the call's
    /// timings into `timing` as a frame that ended at `at_seconds` (the
    /// caller's monotonic clock, s), and returns only the stepping's wall
    /// time, ms (`steps × total_ms` of its report). The report stays behind
    /// for `last_report()`. A record crossing the FFI costs tens of µs on the
    /// JVM, a primitive well under one, so the overlay reads the report and
    /// `timing.snapshot()` at its own, lower rate instead of every frame.
    ///
    /// # Errors
    /// As `step`; a failed call records nothing.
    pub fn advance(&self, frames: u32, timing: Arc<TimingWindow>, at_seconds: f64) -> Result<f64> {
        guarded("advance", || {
            // Recorded under the simulation's lock, so that a `reset` (and the
            // caller's `timing.clear()` after it) orders after this frame.
            let mut inner = self.lock()?;
            let report = inner.step(frames)?;
            timing.record_step(&report, at_seconds);
            Ok(f64::from(report.steps) * report.total_ms)
        })
    }

    /// The report of the latest `step` or `advance` call; null before the
    /// first one and after `reset()`.
    pub fn last_report(&self) -> Option<StepReport> {
        // A copy of plain data: nothing here can panic.
        self.read().last_report
    }

    /// Node positions, little-endian f32 `x, y, z` per node (12 bytes a node).
    pub fn positions_bytes(&self) -> Vec<u8> {
        guarded_or("positions_bytes", Vec::new(), || {
            let mut inner = self.read();
            if let Err(e) = inner.sim.state() {
                log::warn!("positions_bytes: the GPU state could not be read back ({e}); returning the last one read");
            }
            inner.sim.last_state().pos.to_le_f32_bytes()
        })
    }

    /// Surface triangles, little-endian u32 node indices, three per triangle,
    /// counter-clockwise seen from outside.
    pub fn triangle_indices_bytes(&self) -> Vec<u8> {
        guarded_or("triangle_indices_bytes", Vec::new(), || {
            self.read().sim.scene().triangles.iter().flatten().flat_map(|i| i.to_le_bytes()).collect()
        })
    }

    pub fn node_count(&self) -> u32 {
        guarded_or("node_count", 0, || self.read().sim.scene().model.node_count() as u32)
    }

    /// Unique springs (the paper counts each twice).
    pub fn spring_count(&self) -> u64 {
        guarded_or("spring_count", 0, || self.read().sim.scene().model.spring_count() as u64)
    }

    pub fn triangle_count(&self) -> u32 {
        guarded_or("triangle_count", 0, || self.read().sim.scene().triangles.len() as u32)
    }

    /// The time step, s.
    pub fn dt(&self) -> f64 {
        guarded_or("dt", 0.0, || self.read().sim.dt())
    }

    /// The config as it stands now (parameter changes and swaps included).
    pub fn config(&self) -> SceneConfig {
        // A clone of plain data: nothing here can panic.
        self.read().config.clone()
    }

    /// Turns the energy in each `StepReport` on or off (`SceneConfig.report_energy`).
    pub fn set_report_energy(&self, on: bool) {
        guarded_or("set_report_energy", (), || self.read().config.report_energy = on);
    }

    /// Switches integrator, keeping the state (under auto dt, the step is
    /// chosen again for the new integrator).
    ///
    /// # Errors
    /// `InvalidConfig` when the new auto step would be too small; the
    /// integrator is unchanged then.
    pub fn set_integrator(&self, integrator: Integrator) -> Result<()> {
        guarded("set_integrator", || self.lock()?.set_integrator(integrator))
    }

    /// Sets projective dynamics' settings (`SceneConfig.scheme`, `global_solve`,
    /// `iterations`, `anderson`; null/nil: the default). Under `Projective` the
    /// integrator is swapped at once, keeping the state; under another
    /// integrator they wait for a swap to `Projective`.
    ///
    /// # Errors
    /// `InvalidConfig` naming the field (iterations outside 1..=100000,
    /// multigrid on a tetrahedral scene) or, on `gpu`, the pair the device
    /// cannot run; the settings are unchanged then.
    pub fn set_projective(
        &self,
        scheme: Option<Scheme>,
        global_solve: Option<GlobalSolve>,
        iterations: Option<u32>,
        anderson: Option<bool>,
    ) -> Result<()> {
        guarded("set_projective", || self.lock()?.set_projective(scheme, global_solve, iterations, anderson))
    }

    /// Switches backend, keeping the state.
    ///
    /// # Errors
    /// `GpuUnavailable` or `InvalidConfig` as for the constructor; the backend is unchanged then.
    pub fn set_backend(&self, backend: Backend) -> Result<()> {
        guarded("set_backend", || self.lock()?.set_backend(backend))
    }

    /// Sets the time step, s; `None` (null/nil) picks it automatically.
    ///
    /// # Errors
    /// `InvalidConfig` for a non-finite, non-positive or too small step; unchanged then.
    pub fn set_dt(&self, dt: Option<f64>) -> Result<()> {
        guarded("set_dt", || self.lock()?.set_dt(dt))
    }

    /// Back to the initial state (with the current parameters). After an
    /// `Internal` error this also rebuilds the simulation from its config.
    ///
    /// # Errors
    /// Only when that rebuild fails.
    pub fn reset(&self) -> Result<()> {
        guarded("reset", || {
            let poisoned = self.inner.is_poisoned();
            let mut inner = self.inner.lock().unwrap_or_else(PoisonError::into_inner);
            if poisoned {
                *inner = Inner::new(inner.config.clone())?;
                self.inner.clear_poison();
            } else {
                inner.reset()?;
            }
            Ok(())
        })
    }

    /// Scales the stiffness to `scale` times the one the simulation started
    /// with (1 = unchanged), keeping the state.
    ///
    /// # Errors
    /// `InvalidConfig` unless `scale` is finite and > 0 (or when the auto step would be too small).
    pub fn set_stiffness_scale(&self, scale: f64) -> Result<()> {
        guarded("set_stiffness_scale", || {
            if !(scale.is_finite() && scale > 0.0) {
                return Err(HookeError::invalid(format!("stiffness scale = {scale}: must be a finite number > 0")));
            }
            let mut inner = self.lock()?;
            let stiffness = inner.base_stiffness * scale;
            inner.reconfigure(|c| c.stiffness = Some(stiffness))
        })
    }

    /// Sets the damping (`SceneConfig.damping` units), keeping the state.
    ///
    /// # Errors
    /// `InvalidConfig` for a NaN or negative value.
    pub fn set_damping(&self, damping: f64) -> Result<()> {
        guarded("set_damping", || self.lock()?.reconfigure(|c| c.damping = Some(damping)))
    }

    /// Sets the air drag, 1/s, keeping the state.
    ///
    /// # Errors
    /// `InvalidConfig` for a NaN or negative value.
    pub fn set_drag(&self, drag: f64) -> Result<()> {
        guarded("set_drag", || self.lock()?.reconfigure(|c| c.drag = Some(drag)))
    }

    /// Sets gravity, m/s², keeping the state.
    ///
    /// # Errors
    /// `InvalidConfig` for a non-finite component.
    pub fn set_gravity(&self, x: f64, y: f64, z: f64) -> Result<()> {
        guarded("set_gravity", || self.lock()?.reconfigure(|c| c.gravity = Some(Vector3 { x, y, z })))
    }

    /// A touch: adds the impulse `(impulse_x, impulse_y, impulse_z)` (N·s) to the
    /// free nodes within `radius` m of `(x, y, z)`, weighted `1 - d/radius`, so
    /// that the momentum added is exactly the impulse. Returns the nodes moved
    /// (0 when none is that close).
    ///
    /// # Errors
    /// `InvalidConfig` for a non-finite value or a radius that is not > 0.
    #[allow(clippy::too_many_arguments)]
    pub fn poke(
        &self,
        x: f64,
        y: f64,
        z: f64,
        radius: f64,
        impulse_x: f64,
        impulse_y: f64,
        impulse_z: f64,
    ) -> Result<u32> {
        guarded("poke", || {
            let values = [x, y, z, impulse_x, impulse_y, impulse_z];
            if !(values.iter().all(|v| v.is_finite()) && radius.is_finite() && radius > 0.0) {
                return Err(HookeError::invalid(format!(
                    "poke at ({x}, {y}, {z}), radius {radius}, impulse ({impulse_x}, {impulse_y}, {impulse_z}): \
                     values must be finite and the radius > 0"
                )));
            }
            let moved = self.lock()?.sim.apply_impulse([x, y, z], radius, [impulse_x, impulse_y, impulse_z])?;
            Ok(moved as u32)
        })
    }
}

impl Simulation {
    /// The state, for a call that changes it.
    ///
    /// # Errors
    /// `Internal` after a call panicked (the state may be half-written; `reset()` rebuilds).
    fn lock(&self) -> Result<MutexGuard<'_, Inner>> {
        self.inner.lock().map_err(|_| HookeError::Internal {
            reason: "an earlier call panicked and left the simulation inconsistent; call reset()".into(),
        })
    }

    /// The state, for a read-only call (a half-written state still reads safely).
    fn read(&self) -> MutexGuard<'_, Inner> {
        self.inner.lock().unwrap_or_else(PoisonError::into_inner)
    }

    /// Runs `f` on the scene and the latest positions in host memory (on
    /// `gpu`, read back first: one copy, for a touch's pick).
    ///
    /// # Errors
    /// `Internal` after a panic; `GpuUnavailable` when the readback fails; what `f` returns.
    pub(crate) fn with_positions<R>(
        &self,
        f: impl FnOnce(&hooke::Scene<f32>, &hooke::Vec3s<f32>) -> Result<R>,
    ) -> Result<R> {
        let mut inner = self.lock()?;
        let (scene, positions) = inner.sim.scene_and_positions()?;
        f(scene, positions)
    }

    /// Runs `f` on what a renderer draws: the device simulation's own
    /// buffers on `gpu`, the core state's positions otherwise, with the scene
    /// (topology, floor) either way. Holds the lock while `f` runs.
    ///
    /// # Errors
    /// `Internal` after a panic (as [`Simulation::lock`]); what `f` returns.
    pub(crate) fn with_frame<R>(&self, f: impl FnOnce(Frame<'_>) -> Result<R>) -> Result<R> {
        let inner = self.lock()?;
        let scene = inner.sim.scene();
        match &inner.sim {
            Stepping::Device(d) => {
                let device = d.gpu_simulation();
                f(Frame { scene, positions: FramePositions::Device(device.position_buffer(), device.gpu()) })
            }
            Stepping::Cpu(s) => f(Frame { scene, positions: FramePositions::Host(&s.state().pos) }),
        }
    }
}

/// What a renderer draws of a simulation, borrowed under its lock.
pub(crate) struct Frame<'a> {
    pub scene: &'a hooke::Scene<f32>,
    pub positions: FramePositions<'a>,
}

/// Where the positions to draw are.
pub(crate) enum FramePositions<'a> {
    /// In a `gpu` simulation's buffer on this GPU (drawn without a copy).
    Device(hooke_gpu::PositionBuffer<'a>, &'a Gpu),
    /// In host memory (uploaded once per frame).
    Host(&'a hooke::Vec3s<f32>),
}

/// What the lock protects.
struct Inner {
    /// The config as it stands (parameter changes and swaps written back).
    config: SceneConfig,
    geometry: hooke::Geometry,
    /// The stiffness the simulation started with (`set_stiffness_scale(1)`).
    base_stiffness: f64,
    frame_time: f64,
    /// The simulated time the frames stepped so far ask for, s.
    target_time: f64,
    /// The scene, integrator, time-step rule and state, on whichever engine steps them.
    sim: Stepping,
    /// On `gpu`: `step` calls since the last blow-up check.
    unchecked_calls: u32,
    /// On `gpu-hybrid`: where a failed evaluation leaves its cause.
    hybrid_errors: Option<ErrorSlot>,
    /// What the latest successful `step` did (`Simulation::last_report`).
    last_report: Option<StepReport>,
}

/// Refuses, before anything is built, a pair that `hooke_gpu::support`
/// declares unsupported (the device backends' list; the CPU backends run every integrator).
///
/// # Errors
/// `InvalidConfig` naming the pair and why.
fn check_pair(kind: IntegratorKind, backend: Backend) -> Result<()> {
    let device = match backend {
        Backend::Gpu => DeviceBackend::Gpu,
        Backend::GpuHybrid => DeviceBackend::GpuHybrid,
        Backend::Serial | Backend::Threads | Backend::PaperMutex => return Ok(()),
    };
    hooke_gpu::support::check(kind, device).map_err(gpu_error)
}

fn saturate(n: u64) -> u32 {
    u32::try_from(n).unwrap_or(u32::MAX)
}

fn time_step(dt: Option<f64>) -> TimeStep {
    dt.map_or(TimeStep::Auto, TimeStep::Fixed)
}

impl Inner {
    fn new(mut config: SceneConfig) -> Result<Self> {
        let frame_time = config.frame_time()?;
        // The backend first: refusing a GPU backend should not cost a scene build.
        let engine = make_engine(config.backend, config.threads)?;
        let kind = config.integrator_kind()?;
        check_pair(kind, config.backend)?;
        let mut geometry = config.geometry()?;
        let scene = config.build(&mut geometry)?;
        check_solve(config.projective_settings()?, &scene.model, config.model)?;
        config.resolution = config.resolution_or_default().to_string();
        let ts = time_step(config.dt);
        let (sim, hybrid_errors) = match engine {
            Engine::Core { backend, errors } => {
                (Stepping::Cpu(hooke::Simulation::with_time_step(scene, kind, backend, ts)?), errors)
            }
            Engine::Device(gpu) => {
                (Stepping::Device(DeviceSimulation::new(&gpu, scene, kind, ts).map_err(gpu_error)?), None)
            }
        };
        let base_stiffness = config.stiffness.unwrap_or_else(|| geometry.default_stiffness());
        let inner = Self {
            config,
            geometry,
            base_stiffness,
            frame_time,
            target_time: 0.0,
            sim,
            unchecked_calls: 0,
            hybrid_errors,
            last_report: None,
        };
        inner.check_dt()?;
        log::info!(
            "simulation: {:?} {}, {} nodes, {} springs, {} on {}, dt {:.3e} s",
            inner.config.model,
            inner.config.resolution,
            inner.sim.scene().model.node_count(),
            inner.sim.scene().model.spring_count(),
            inner.sim.integrator().label(),
            inner.config.backend.name(),
            inner.sim.dt()
        );
        Ok(inner)
    }

    /// Refuses a step so small that a frame would take more than
    /// [`MAX_STEPS_PER_FRAME`] steps (a very stiff or very light scene).
    fn check_dt(&self) -> Result<()> {
        let per_frame = self.frame_time / self.sim.dt();
        if per_frame <= MAX_STEPS_PER_FRAME {
            Ok(())
        } else {
            Err(HookeError::invalid(format!(
                "dt = {:.3e} s would take {per_frame:.3e} steps per {} s frame (at most {MAX_STEPS_PER_FRAME}); \
                 use a larger dt, a softer stiffness or a larger density",
                self.sim.dt(),
                self.frame_time
            )))
        }
    }

    fn step(&mut self, frames: u32) -> Result<StepReport> {
        let dt = self.sim.dt();
        let target = self.target_time + f64::from(frames) * self.frame_time;
        // step(0) only reports; otherwise step to the target, which may be up
        // to half a step behind or ahead (dt need not divide the frame time).
        let steps = if frames == 0 { 0.0 } else { ((target - self.sim.time()) / dt).round().max(0.0) };
        if !steps.is_finite() || steps > MAX_STEPS_PER_CALL as f64 {
            return Err(HookeError::invalid(format!(
                "step({frames}) would take {steps:.3e} steps of {dt:.3e} s (at most {MAX_STEPS_PER_CALL} a call)"
            )));
        }
        let steps = steps as u64;
        self.target_time = target;
        // Both engines step through the one interface. A frame's run on the
        // CPU is checked once a display frame, as `Simulation::run` does; on
        // the device it is queued whole and checked below, at a lower rate.
        let every = match &self.sim {
            Stepping::Cpu(s) => s.steps_per_check(),
            Stepping::Device(_) => steps.max(1),
        };
        let on_device = self.sim.is_device();
        let stepper = self.sim.stepper();
        stepper.take_times();
        let start = Instant::now();
        let mut done = 0;
        let mut run = Ok(());
        while done < steps && run.is_ok() {
            let k = every.min(steps - done);
            run = stepper.advance(k).and_then(|()| if on_device { Ok(()) } else { stepper.check() });
            done += k;
        }
        // Waiting is part of the step: the report times work done, not work queued.
        let run = run.and_then(|()| stepper.finish());
        let wall = start.elapsed();
        let times = stepper.take_times();
        let stats = if steps > 0 { stepper.solver_stats() } else { None };
        let sleeping = stepper.sleeping_bodies().unwrap_or(0);
        if let Some(e) = self.hybrid_errors.as_ref().and_then(ErrorSlot::take) {
            log::warn!("gpu-hybrid: {e}");
            return Err(gpu_error(e));
        }
        if let Err(e) = run {
            log::warn!("{e}");
            return Err(e.into());
        }
        if on_device {
            self.unchecked_calls += 1;
            if self.config.report_energy || self.unchecked_calls >= GPU_CHECK_EVERY_CALLS {
                // The core's full check (runaway, strain) on the state read back.
                self.unchecked_calls = 0;
                self.sim.stepper().check()?;
            }
        }
        let work = times.map_or_else(hooke::Work::default, |t| t.work);
        let (force, integrate) = (times.map(|t| t.force), times.map(|t| t.integrate));
        let work = work.per_step(steps);
        let per_step = |d: Duration| if steps > 0 { d.as_secs_f64() * 1e3 / steps as f64 } else { 0.0 };
        let split = |d: Option<Duration>| d.map_or(f64::NAN, per_step);
        let seconds = wall.as_secs_f64();
        let report = StepReport {
            steps: steps as u32,
            dt,
            force_ms: split(force),
            integrate_ms: split(integrate),
            total_ms: per_step(wall),
            steps_per_second: if steps > 0 && seconds > 0.0 { steps as f64 / seconds } else { 0.0 },
            sim_time: self.sim.time(),
            energy: if self.config.report_energy { self.sim.energy()? } else { f64::NAN },
            springs_evaluated: work.springs_evaluated,
            nodes_integrated: work.nodes_integrated,
            collision_tests: work.collision_tests,
            sleeping_bodies: sleeping as u32,
            bodies: self.sim.scene().model.bodies.len() as u32,
            realtime_factor: if steps > 0 && seconds > 0.0 { steps as f64 * dt / seconds } else { 0.0 },
            iterations: stats.map_or(0, |s| saturate(s.iterations)),
            linear_iterations: stats.map_or(0, |s| saturate(s.linear_iterations)),
        };
        self.last_report = Some(report);
        Ok(report)
    }

    fn reset(&mut self) -> Result<()> {
        self.sim.reset()?;
        self.target_time = 0.0;
        self.unchecked_calls = 0;
        self.last_report = None;
        Ok(())
    }

    fn set_integrator(&mut self, integrator: Integrator) -> Result<()> {
        // The config's settings were checked when they were set.
        let kind = integrator.kind(self.config.projective_settings()?);
        check_pair(kind, self.config.backend)?;
        self.swap_integrator(kind)?;
        self.config.integrator = integrator;
        Ok(())
    }

    fn set_projective(
        &mut self,
        scheme: Option<Scheme>,
        global_solve: Option<GlobalSolve>,
        iterations: Option<u32>,
        anderson: Option<bool>,
    ) -> Result<()> {
        let config = SceneConfig { scheme, global_solve, iterations, anderson, ..self.config.clone() };
        let settings = config.projective_settings()?;
        check_solve(settings, &self.sim.scene().model, config.model)?;
        if config.integrator == Integrator::Projective {
            self.swap_integrator(IntegratorKind::Projective(settings))?;
        }
        self.config = config;
        Ok(())
    }

    /// Swaps the integrator, keeping the state; on failure the old one stays.
    ///
    /// # Errors
    /// `InvalidConfig` when the new auto step is too small or the device refuses the integrator.
    fn swap_integrator(&mut self, kind: IntegratorKind) -> Result<()> {
        let old = self.sim.integrator();
        self.sim.set_integrator(kind)?;
        if let Err(e) = self.check_dt() {
            self.sim.set_integrator(old)?;
            return Err(e);
        }
        Ok(())
    }

    fn set_backend(&mut self, backend: Backend) -> Result<()> {
        check_pair(self.sim.integrator(), backend)?;
        let engine = make_engine(backend, self.config.threads)?;
        // The latest state, wherever it is, becomes the new engine's.
        match engine {
            Engine::Core { backend: b, errors } => {
                self.sim.set_core_backend(b)?;
                self.hybrid_errors = errors;
            }
            Engine::Device(gpu) => {
                self.sim.set_device(&gpu)?;
                self.hybrid_errors = None;
            }
        }
        self.unchecked_calls = 0;
        self.config.backend = backend;
        Ok(())
    }

    fn set_dt(&mut self, dt: Option<f64>) -> Result<()> {
        let old = self.sim.time_step();
        self.sim.set_time_step(time_step(dt))?;
        if let Err(e) = self.check_dt() {
            // The old step was valid, so restoring it cannot fail.
            let _ = self.sim.set_time_step(old);
            return Err(e);
        }
        self.config.dt = dt;
        Ok(())
    }

    /// Rebuilds the model with a changed config, keeping the state.
    fn reconfigure(&mut self, change: impl FnOnce(&mut SceneConfig)) -> Result<()> {
        let mut config = self.config.clone();
        change(&mut config);
        let scene = config.build(&mut self.geometry)?;
        self.sim.set_scene(scene)?;
        if let Err(e) = self.check_dt() {
            // Back to the old parameters (they built before, so they build again).
            let old = self.config.build(&mut self.geometry)?;
            self.sim.set_scene(old)?;
            return Err(e);
        }
        self.config = config;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use std::panic::AssertUnwindSafe;

    use super::*;
    use crate::config::ModelKind;

    #[test]
    fn after_a_panic_calls_fail_typed_until_reset_rebuilds() {
        let config = SceneConfig::new(ModelKind::Cloth, "8x8", Integrator::Euler, Backend::Serial);
        let sim = Simulation::new(config).unwrap();
        sim.step(1).unwrap();
        // A panic while the lock is held, as a bug inside a call would leave it.
        let prev = std::panic::take_hook();
        std::panic::set_hook(Box::new(|_| {}));
        let _ = std::panic::catch_unwind(AssertUnwindSafe(|| {
            let _held = sim.inner.lock().unwrap();
            panic!("a bug");
        }));
        std::panic::set_hook(prev);
        assert!(matches!(sim.step(1), Err(HookeError::Internal { .. })));
        assert!(matches!(sim.set_drag(0.1), Err(HookeError::Internal { .. })));
        assert_eq!(sim.node_count(), 64, "reads still work");
        sim.reset().unwrap();
        assert_eq!(sim.step(0).unwrap().sim_time, 0.0);
        sim.step(1).unwrap();
    }
}
