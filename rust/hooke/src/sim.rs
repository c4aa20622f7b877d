//! A running simulation: a scene, two states, an integrator and a backend.

use crate::backend::{Backend, PhaseTimes};
use crate::integrator::{Integrator, IntegratorKind};
use crate::scene::Scene;
use crate::{Model, Real, State};

/// Why a simulation could not run.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum SimError {
    #[error("dt = {0}: must be a finite number > 0")]
    InvalidDt(f64),
    #[error("unstable at step {step} (t = {time:.6} s): the state is no longer finite; try dt <= {suggested_dt:.3e} s")]
    Unstable { step: u64, time: f64, suggested_dt: f64 },
}

/// Steps a scene with a chosen integrator and backend, double-buffering the state.
pub struct Simulation<T: Real> {
    scene: Scene<T>,
    states: [State<T>; 2],
    cur: usize,
    integrator: Box<dyn Integrator<T>>,
    backend: Box<dyn Backend<T>>,
    dt: T,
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
        let dt = dt.unwrap_or(scene.dt);
        if !(dt.is_finite() && dt > 0.0) {
            return Err(SimError::InvalidDt(dt));
        }
        let initial = scene.initial.clone();
        Ok(Self {
            states: [initial, State::default()],
            scene,
            cur: 0,
            integrator: integrator.make(),
            backend,
            dt: T::from_f64(dt),
        })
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

    pub fn backend(&self) -> &dyn Backend<T> {
        &*self.backend
    }

    /// One step of `dt`.
    pub fn step(&mut self) {
        let (a, b) = self.states.split_at_mut(1);
        let (s_in, s_out) = if self.cur == 0 { (&a[0], &mut b[0]) } else { (&b[0], &mut a[0]) };
        self.integrator.step(&self.scene.model, &mut *self.backend, s_in, s_out, self.dt);
        self.cur ^= 1;
    }

    /// `steps` steps, then a finiteness check.
    ///
    /// # Errors
    /// `Unstable` when the state has become non-finite.
    pub fn run(&mut self, steps: u64) -> Result<(), SimError> {
        for _ in 0..steps {
            self.step();
        }
        self.check()
    }

    /// Checks the state is finite.
    ///
    /// # Errors
    /// `Unstable` with the step, time and a smaller dt to try.
    pub fn check(&self) -> Result<(), SimError> {
        let s = self.state();
        if s.is_finite() {
            Ok(())
        } else {
            Err(SimError::Unstable { step: s.step, time: s.time, suggested_dt: self.dt() / 2.0 })
        }
    }

    /// Phase times since the last call.
    pub fn take_times(&mut self) -> PhaseTimes {
        self.backend.take_times()
    }

    /// Switches integrator, keeping the state.
    pub fn set_integrator(&mut self, kind: IntegratorKind) {
        if kind != self.integrator.kind() {
            self.integrator = kind.make();
            self.states[self.cur].accel_valid = false;
        }
    }

    /// Switches backend, keeping the state.
    pub fn set_backend(&mut self, backend: Box<dyn Backend<T>>) {
        self.backend = backend;
    }

    /// # Errors
    /// `InvalidDt` as in [`Simulation::new`].
    pub fn set_dt(&mut self, dt: f64) -> Result<(), SimError> {
        if !(dt.is_finite() && dt > 0.0) {
            return Err(SimError::InvalidDt(dt));
        }
        self.dt = T::from_f64(dt);
        Ok(())
    }

    /// Back to the initial state.
    pub fn reset(&mut self) {
        self.states[0] = self.scene.initial.clone();
        self.cur = 0;
    }

    /// Total energy in joules: kinetic, gravitational and spring potential.
    pub fn energy(&self) -> f64 {
        crate::energy::total(&self.scene.model, self.state())
    }
}
