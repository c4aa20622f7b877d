//! A running simulation: a scene, its state (two buffers where a step needs them), an integrator and a backend.
//! The runaway check is in [`guard`], sleeping in [`sleep`].

mod guard;
mod sleep;

use std::sync::OnceLock;

pub use guard::RUNAWAY_FACTOR;
pub use sleep::SleepPolicy;

pub use crate::timestep::TimeStep;

use crate::active::ActiveSet;
use crate::backend::{Backend, PhaseTimes};
use crate::integrator::{Integrator, IntegratorKind};
use crate::scene::Scene;
use crate::study::spectrum::{PowerIteration, Spectrum, spectrum};
use crate::timestep::{AUTO_MAX_DT, auto_dt};
use crate::{Model, Real, State};
use guard::Guard;
use sleep::Rest;

/// Why a simulation could not run.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum SimError {
    #[error("dt = {0}: must be a finite number > 0")]
    InvalidDt(f64),
    /// The state stopped being finite, or a node moved faster than the
    /// scene's energy allows (see [`Simulation::check`]).
    #[error(
        "unstable at step {step} (t = {time:.6} s): the state is no longer finite, is running away, or a spring has doubled or collapsed; try dt <= {suggested_dt:.3e} s"
    )]
    Unstable { step: u64, time: f64, suggested_dt: f64 },
    /// A device stepping the simulation failed (lost, out of memory, a readback).
    #[error("the device failed: {0}")]
    Device(String),
}

/// Steps a scene with a chosen integrator and backend, in place where both allow it, else
/// between two state buffers.
pub struct Simulation<T: Real> {
    scene: Scene<T>,
    states: [State<T>; 2],
    cur: usize,
    integrator: Box<dyn Integrator<T>>,
    backend: Box<dyn Backend<T>>,
    dt: T,
    time_step: TimeStep,
    /// The scene's stiffest mode, computed on first need (auto dt, a blow-up).
    spectrum: OnceLock<Spectrum>,
    guard: Guard,
    /// How far a spring may stretch before a projective state counts as unstable.
    strain_limit: crate::strain::StrainLimit,
    /// The nodes and springs steps work on (awake bodies, pinned nodes left out).
    active: ActiveSet,
    /// Whether the other state buffer holds the current one's values at the
    /// nodes steps leave out (they are copied over once after any change).
    synced: bool,
    sleep: Option<SleepPolicy>,
    rest: Vec<Rest>,
    /// Steps since bodies were last checked for sleep.
    unchecked_steps: u64,
}

impl<T: Real> Simulation<T> {
    /// # Errors
    /// `InvalidDt` for a non-finite or non-positive `dt` (None takes the scene's).
    pub fn new(
        scene: Scene<T>,
        integrator: IntegratorKind,
        backend: Box<dyn Backend<T>>,
        dt: Option<f64>,
    ) -> Result<Self, SimError> {
        Self::with_time_step(scene, integrator, backend, dt.map_or(TimeStep::Scene, TimeStep::Fixed))
    }

    /// A simulation whose step is the scene's, a fixed one, or `Auto`.
    ///
    /// # Errors
    /// `InvalidDt` for a non-finite or non-positive fixed dt (or scene dt).
    pub fn with_time_step(
        scene: Scene<T>,
        integrator: IntegratorKind,
        backend: Box<dyn Backend<T>>,
        time_step: TimeStep,
    ) -> Result<Self, SimError> {
        let initial = scene.initial.clone();
        let guard = Guard::new(&scene.model, &initial);
        let strain_limit = crate::strain::StrainLimit::new(&scene.model);
        let active = ActiveSet::all(&scene.model);
        let rest = vec![Rest::default(); scene.model.bodies.len()];
        let mut sim = Self {
            states: [initial, State::default()],
            active,
            synced: false,
            sleep: Some(SleepPolicy::default()),
            rest,
            unchecked_steps: 0,
            scene,
            cur: 0,
            integrator: integrator.make(),
            backend,
            dt: T::ZERO,
            time_step,
            spectrum: OnceLock::new(),
            strain_limit,
            guard,
        };
        sim.set_time_step(time_step)?;
        Ok(sim)
    }

    /// Sets how the step is chosen (and the step).
    ///
    /// # Errors
    /// `InvalidDt` as in [`Simulation::with_time_step`]; the step is unchanged then.
    pub fn set_time_step(&mut self, time_step: TimeStep) -> Result<(), SimError> {
        let dt = time_step
            .pick::<T>(self.integrator.kind(), self.scene.dt, || self.spectrum())
            .map_err(SimError::InvalidDt)?;
        self.dt = T::from_f64(dt);
        self.time_step = time_step;
        Ok(())
    }

    /// How the step is chosen.
    pub fn time_step(&self) -> TimeStep {
        self.time_step
    }

    /// The scene's stiffest mode at its initial positions ([`scene_spectrum`], computed once).
    pub fn spectrum(&self) -> &Spectrum {
        self.spectrum.get_or_init(|| scene_spectrum(&self.scene))
    }

    /// A time step to suggest after a blow-up: the auto step for this
    /// integrator, or a quarter of the current step if that is not clearly
    /// smaller: a step barely below the one that failed is no advice (and an
    /// f32 dt of one frame rounds above the f64 frame cap that auto steps have).
    pub fn suggested_dt(&self) -> f64 {
        crate::stepper::step_after_blowup(self.dt(), Some(auto_dt(self.integrator.kind(), self.spectrum())))
    }

    /// Steps per blow-up check in [`Simulation::run`]: one display frame's worth.
    pub fn steps_per_check(&self) -> u64 {
        let per = AUTO_MAX_DT / self.dt();
        if per.is_finite() { (per.ceil() as u64).clamp(1, 1 << 20) } else { 1 }
    }

    pub fn model(&self) -> &Model<T> {
        &self.scene.model
    }

    pub fn scene(&self) -> &Scene<T> {
        &self.scene
    }

    pub fn state(&self) -> &State<T> {
        &self.states[self.cur]
    }

    pub fn dt(&self) -> f64 {
        self.dt.to_f64()
    }

    pub fn integrator(&self) -> IntegratorKind {
        self.integrator.kind()
    }

    /// What the implicit integrators' solvers did (None for explicit ones).
    pub fn solver_stats(&self) -> Option<crate::integrator::SolverStats> {
        self.integrator.solver_stats()
    }

    pub fn backend(&self) -> &dyn Backend<T> {
        &*self.backend
    }

    /// One step of `dt`, unchecked (for timing loops): follow a run of steps
    /// with [`Simulation::check`], or use [`Simulation::run`], which checks
    /// once per frame.
    pub fn step(&mut self) {
        let (model, active, backend) = (&self.scene.model, &self.active, &mut *self.backend);
        if self.integrator.step_in_place(model, active, backend, &mut self.states[self.cur], self.dt) {
            // The other buffer now lags at the nodes a two-state step leaves out.
            self.synced = false;
        } else {
            let (a, b) = self.states.split_at_mut(1);
            let (s_in, s_out) = if self.cur == 0 { (&a[0], &mut b[0]) } else { (&b[0], &mut a[0]) };
            if !self.synced {
                s_out.copy_from(s_in);
                self.synced = true;
            }
            self.integrator.step(model, active, backend, s_in, s_out, self.dt);
            self.cur ^= 1;
        }
        if self.sleep.is_some() {
            self.unchecked_steps += 1;
            if self.unchecked_steps >= self.steps_per_check() {
                self.update_sleep();
            }
        }
    }

    /// What steps work on now.
    pub fn active(&self) -> &ActiveSet {
        &self.active
    }

    /// `steps` steps, checked for blow-up once per frame's worth of steps
    /// ([`Simulation::steps_per_check`]) and at the end; stops at the first
    /// failed check.
    ///
    /// # Errors
    /// `Unstable` when the state has become non-finite or runs away.
    pub fn run(&mut self, steps: u64) -> Result<(), SimError> {
        if steps == 0 {
            return self.check();
        }
        let every = self.steps_per_check();
        let mut done = 0;
        while done < steps {
            let chunk = every.min(steps - done);
            for _ in 0..chunk {
                self.step();
            }
            done += chunk;
            // Once per chunk, the last one included: a frame's run is checked once.
            self.check()?;
        }
        Ok(())
    }

    /// Checks the state: finite, and no node faster than the scene's energy
    /// allows (a physical ceiling, see [`RUNAWAY_FACTOR`]). Costs one pass
    /// over the velocities.
    ///
    /// # Errors
    /// `Unstable` with the step, time and a smaller dt to try (from `ω_max`).
    pub fn check(&self) -> Result<(), SimError> {
        let s = self.state();
        let kind = self.integrator.kind();
        if state_passes(&self.scene.model, s, &self.active, &self.guard, &self.strain_limit, kind) {
            Ok(())
        } else {
            Err(SimError::Unstable { step: s.step, time: s.time, suggested_dt: self.suggested_dt() })
        }
    }

    /// Takes the current state's energy as the runaway check's baseline
    /// (after an impulse or a parameter change adds energy).
    pub fn rebase_runaway_check(&mut self) {
        self.guard = Guard::new(&self.scene.model, &self.states[self.cur]);
    }

    /// Phase times since the last call.
    pub fn take_times(&mut self) -> PhaseTimes {
        self.backend.take_times()
    }

    /// Switches integrator, keeping the state (and, under `Auto`, picking its step).
    pub fn set_integrator(&mut self, kind: IntegratorKind) {
        if kind != self.integrator.kind() {
            self.integrator = kind.make();
            self.states[self.cur].accel_valid = false;
            if self.time_step == TimeStep::Auto {
                // The auto step is always valid (finite, > 0).
                let _ = self.set_time_step(TimeStep::Auto);
            }
        }
    }

    /// Switches backend, keeping the state.
    pub fn set_backend(&mut self, backend: Box<dyn Backend<T>>) {
        self.backend = backend;
    }

    /// # Errors
    /// `InvalidDt` as in [`Simulation::new`].
    pub fn set_dt(&mut self, dt: f64) -> Result<(), SimError> {
        self.set_time_step(TimeStep::Fixed(dt))
    }

    /// Back to the initial state, every body awake.
    pub fn reset(&mut self) {
        self.states[0] = self.scene.initial.clone();
        self.cur = 0;
        self.guard = Guard::new(&self.scene.model, &self.states[0]);
        self.wake_all();
    }

    /// Total energy in joules: kinetic, gravitational and spring potential.
    pub fn energy(&self) -> f64 {
        crate::energy::total(&self.scene.model, self.state())
    }
}

/// The scene's stiffest mode at its initial positions.
///
/// Power iteration costs a spring pass per iteration, so large scenes get
/// fewer: `4e7 / springs`, between 50 and 400 (the 700x500 cloth: 50, about
/// 1 s). Its Rayleigh quotient falls short of `ω_max` by about `1/(2n)` in
/// `ω²` after `n` iterations on the cloth: 0.5% in `ω` at 50, 0.1% at 400.
pub fn scene_spectrum<T: Real>(scene: &Scene<T>) -> Spectrum {
    let springs = scene.model.spring_count().max(1) as f64;
    let settings =
        PowerIteration { max_iterations: (4e7 / springs).clamp(50.0, 400.0) as usize, ..PowerIteration::default() };
    spectrum(&scene.model, &scene.initial.pos, settings)
}

/// The blow-up test of [`Simulation::check`] on the nodes `active`: finite,
/// no runaway past `guard`, and under projective dynamics no spring past `strain_limit`.
fn state_passes<T: Real>(
    model: &Model<T>,
    s: &State<T>,
    active: &ActiveSet,
    guard: &Guard,
    strain_limit: &crate::strain::StrainLimit,
    kind: IntegratorKind,
) -> bool {
    let finite = active.nodes().iter().all(|r| {
        [&s.pos.x, &s.pos.y, &s.pos.z, &s.vel.x, &s.vel.y, &s.vel.z]
            .iter()
            .all(|c| c[r.clone()].iter().all(|v| v.is_finite()))
    });
    // Projective steps stay finite at any dt; too few iterations to hold
    // the springs show as a spring stretched past anything the scene's
    // load can do instead ([`crate::strain::StrainLimit`], one spring
    // pass). Linearised implicit Euler overshoots for a step or two at
    // very large dt and then settles, so it is not checked.
    let strained = || {
        kind.is_projective() && !active.is_empty() && {
            let worst = strain_limit.worst_ratio(model, &s.pos);
            worst.is_nan() || worst > 1.0
        }
    };
    finite && !guard.runaway(s, active) && !strained()
}

// ---------------------------------------------------------------------------
// Added for the FFI (rust/hooke-ffi): append-only; edit above this
// block as usual, and add new FFI needs below.
// ---------------------------------------------------------------------------
impl<T: Real> Simulation<T> {
    /// Replaces the scene (a parameter change: stiffness, damping, drag,
    /// gravity), keeping the current positions, velocities and time when the
    /// node counts match and starting from the new scene's initial state
    /// otherwise. The step is chosen again as before (`Auto` recomputes it
    /// from the new scene's spectrum), and the runaway check is rebased.
    /// [`Simulation::reset`] returns to the new scene's initial state.
    ///
    /// # Errors
    /// `InvalidDt` when the step cannot be chosen for the new scene; the
    /// simulation is unchanged then.
    pub fn set_scene(&mut self, scene: Scene<T>) -> Result<(), SimError> {
        let old_scene = std::mem::replace(&mut self.scene, scene);
        let old_spectrum = std::mem::take(&mut self.spectrum);
        if let Err(e) = self.set_time_step(self.time_step) {
            self.scene = old_scene;
            self.spectrum = old_spectrum;
            return Err(e);
        }
        self.strain_limit = crate::strain::StrainLimit::new(&self.scene.model);
        if self.scene.initial.node_count() == self.states[self.cur].node_count() {
            self.states[self.cur].accel_valid = false;
            self.rebase_runaway_check();
            // The new model may pin other nodes: wake_all rebuilds the active set.
            self.wake_all();
        } else {
            self.reset();
        }
        Ok(())
    }

    /// Adds an impulse `impulse` (N·s) to the free nodes within `radius`
    /// metres of `center`, spread with weights `w_i = 1 - d_i/radius` so that
    /// the momentum added is exactly `impulse`: `Δv_i = impulse w_i / Σ_k w_k m_k`.
    /// Pinned nodes do not move. Rebases the runaway check (the impulse adds
    /// energy). Returns the number of nodes moved; a non-finite input or a
    /// radius that is not > 0 moves none.
    pub fn apply_impulse(&mut self, center: [f64; 3], radius: f64, impulse: [f64; 3]) -> usize {
        let touched = apply_impulse(&self.scene.model, &mut self.states[self.cur], center, radius, impulse);
        if touched.is_empty() {
            return 0;
        }
        // Touched nodes are active (the next step writes them) or asleep: waking
        // their body syncs the other buffer.
        self.wake_nodes(touched.iter().copied());
        self.rebase_runaway_check();
        touched.len()
    }

    /// Replaces the current state with one stepped elsewhere (a device-resident
    /// GPU simulation handing its state back), keeping the scene, the step and
    /// the runaway check's baseline (the state continues the same run).
    /// Every body wakes: the other stepper moved them all. Returns false,
    /// changing nothing, when the node count differs.
    pub fn set_state(&mut self, state: State<T>) -> bool {
        if state.node_count() != self.states[self.cur].node_count() || state.vel.len() != state.node_count() {
            return false;
        }
        self.states[self.cur] = State { accel_valid: false, ..state };
        self.wake_all();
        true
    }
}

/// Adds `impulse` (N·s) to the free nodes of `state` within `radius` metres
/// of `center`, spread as [`Simulation::apply_impulse`] describes; returns the
/// nodes moved (none for a non-finite input or a radius that is not > 0).
pub fn apply_impulse<T: Real>(
    model: &Model<T>,
    s: &mut State<T>,
    center: [f64; 3],
    radius: f64,
    impulse: [f64; 3],
) -> Vec<usize> {
    let finite = center.iter().chain(&impulse).all(|c| c.is_finite());
    if !(finite && radius.is_finite() && radius > 0.0) {
        return Vec::new();
    }
    let mut touched = Vec::new();
    let mut weighted_mass = 0.0;
    for i in 0..s.node_count() {
        if model.node_inv_mass[i] <= T::ZERO {
            continue;
        }
        let p = s.pos.get(i);
        let d = ((p[0] - center[0]).powi(2) + (p[1] - center[1]).powi(2) + (p[2] - center[2]).powi(2)).sqrt();
        if d < radius {
            let w = 1.0 - d / radius;
            weighted_mass += w * model.node_mass[i];
            touched.push((i, w));
        }
    }
    // A sum of positive terms (NaN positions are never within the radius).
    if weighted_mass <= 0.0 {
        return Vec::new();
    }
    for &(i, w) in &touched {
        let v = s.vel.get(i);
        let k = w / weighted_mass;
        s.vel.set(i, [v[0] + impulse[0] * k, v[1] + impulse[1] * k, v[2] + impulse[2] * k]);
    }
    s.accel_valid = false;
    touched.into_iter().map(|(i, _)| i).collect()
}

/// The blow-up check of [`Simulation::check`] for a state stepped elsewhere
/// (a device-resident simulation's readback), on every free node: the same
/// runaway ceiling, strain limit and `Unstable` error.
#[derive(Clone, Debug)]
pub struct StateCheck {
    guard: Guard,
    strain_limit: crate::strain::StrainLimit,
    active: ActiveSet,
}

impl StateCheck {
    /// A check whose runaway ceiling starts from `baseline`.
    pub fn new<T: Real>(model: &Model<T>, baseline: &State<T>) -> Self {
        Self {
            guard: Guard::new(model, baseline),
            strain_limit: crate::strain::StrainLimit::new(model),
            active: ActiveSet::all(model),
        }
    }

    /// Takes `state`'s energy as the runaway ceiling's baseline (after an impulse adds energy).
    pub fn rebase<T: Real>(&mut self, model: &Model<T>, state: &State<T>) {
        self.guard = Guard::new(model, state);
    }

    /// Checks `s`, stepped by `kind` on `model`.
    ///
    /// # Errors
    /// `Unstable` with the step, time and `suggested_dt()` (asked only on a failure).
    pub fn check<T: Real>(
        &self,
        model: &Model<T>,
        s: &State<T>,
        kind: IntegratorKind,
        suggested_dt: impl FnOnce() -> f64,
    ) -> Result<(), SimError> {
        if state_passes(model, s, &self.active, &self.guard, &self.strain_limit, kind) {
            Ok(())
        } else {
            Err(SimError::Unstable { step: s.step, time: s.time, suggested_dt: suggested_dt() })
        }
    }
}
