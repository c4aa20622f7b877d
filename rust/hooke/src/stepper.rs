//! The one interface a driver steps any simulation through, wherever it runs.

use crate::backend::PhaseTimes;
use crate::integrator::{IntegratorKind, SolverStats};
use crate::sim::{SimError, Simulation};
use crate::{Real, State};

/// What a driver (the `hooke` command's timing loops, a frame loop) asks of
/// a simulation. The CPU [`Simulation`] implements it and so does the
/// device-resident GPU simulation, so each loop is written once; what a
/// stepper does not measure it reports as `None`.
pub trait Stepper<T: Real> {
    fn integrator(&self) -> IntegratorKind;
    /// The time step, s.
    fn dt(&self) -> f64;
    /// Changes the time step.
    ///
    /// # Errors
    /// `InvalidDt` for a step that is not a finite number > 0 (nothing changes then).
    fn set_dt(&mut self, dt: f64) -> Result<(), SimError>;
    /// Simulated time, s (of the last step queued, on a device).
    fn time(&self) -> f64;
    /// Advances `steps` steps without checking them ([`Stepper::check`]
    /// does); a device may only queue them ([`Stepper::finish`] waits).
    ///
    /// # Errors
    /// `Device` when a device fails.
    fn advance(&mut self, steps: u64) -> Result<(), SimError>;
    /// Waits until every queued step has run (at once on the CPU).
    ///
    /// # Errors
    /// `Device` when a device fails.
    fn finish(&mut self) -> Result<(), SimError>;
    /// The blow-up check of the current state.
    ///
    /// # Errors
    /// `Unstable` with a smaller step to try; `Device` when a readback fails.
    fn check(&mut self) -> Result<(), SimError>;
    /// The current state (read back from a device).
    ///
    /// # Errors
    /// `Device` when a readback fails.
    fn read_state(&mut self) -> Result<State<T>, SimError>;
    /// Force and update times, evaluations and work since the last call;
    /// `None` where they are not measured (a device runs whole batches).
    fn take_times(&mut self) -> Option<PhaseTimes>;
    /// Force evaluations a step makes, where [`Stepper::take_times`] does not count them.
    fn evals_per_step(&self) -> f64;
    /// Steps per timing sample: one on the CPU, a batch on a device, whose
    /// per-step time is only seen over several submits.
    fn steps_per_sample(&self, steps: u64) -> u64;
    /// What an implicit integrator's solver did (`None` for explicit ones, or unmeasured).
    fn solver_stats(&self) -> Option<SolverStats>;
    /// Bodies asleep (`None` where bodies never sleep).
    fn sleeping_bodies(&self) -> Option<usize>;
}

/// The step to suggest after a blow-up at `dt`: `auto` (the integrator's
/// auto step) where it is clearly smaller, else a quarter of `dt`. A step
/// barely below the one that failed is no advice.
pub fn step_after_blowup(dt: f64, auto: Option<f64>) -> f64 {
    match auto {
        Some(a) if a < 0.9 * dt => a,
        _ => dt / 4.0,
    }
}

impl<T: Real> Stepper<T> for Simulation<T> {
    fn integrator(&self) -> IntegratorKind {
        Simulation::integrator(self)
    }

    fn dt(&self) -> f64 {
        Simulation::dt(self)
    }

    fn set_dt(&mut self, dt: f64) -> Result<(), SimError> {
        Simulation::set_dt(self, dt)
    }

    fn time(&self) -> f64 {
        self.state().time
    }

    fn advance(&mut self, steps: u64) -> Result<(), SimError> {
        for _ in 0..steps {
            self.step();
        }
        Ok(())
    }

    fn finish(&mut self) -> Result<(), SimError> {
        Ok(())
    }

    fn check(&mut self) -> Result<(), SimError> {
        Simulation::check(self)
    }

    fn read_state(&mut self) -> Result<State<T>, SimError> {
        Ok(self.state().clone())
    }

    fn take_times(&mut self) -> Option<PhaseTimes> {
        Some(Simulation::take_times(self))
    }

    fn evals_per_step(&self) -> f64 {
        f64::NAN
    }

    fn steps_per_sample(&self, _steps: u64) -> u64 {
        1
    }

    fn solver_stats(&self) -> Option<SolverStats> {
        Simulation::solver_stats(self)
    }

    fn sleeping_bodies(&self) -> Option<usize> {
        Some(Simulation::sleeping_bodies(self))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{ClothSpec, Cpu};

    #[test]
    fn a_blowup_suggests_the_auto_step_only_when_clearly_smaller() {
        assert_eq!(step_after_blowup(1e-3, Some(2e-4)), 2e-4);
        assert_eq!(step_after_blowup(1e-3, Some(9.5e-4)), 2.5e-4);
        assert_eq!(step_after_blowup(1e-3, None), 2.5e-4);
    }

    #[test]
    fn the_cpu_stepper_steps_as_the_simulation_does() {
        let scene = ClothSpec::new(8, 8).build::<f64>().unwrap();
        let mut a = Simulation::new(scene.clone(), IntegratorKind::Rk4, Box::new(Cpu::serial()), None).unwrap();
        let mut b = Simulation::new(scene, IntegratorKind::Rk4, Box::new(Cpu::serial()), None).unwrap();
        let s: &mut dyn Stepper<f64> = &mut a;
        s.take_times();
        s.advance(7).unwrap();
        s.finish().unwrap();
        s.check().unwrap();
        let times = s.take_times().expect("the CPU measures");
        assert_eq!(times.evals, 28, "RK4: four evaluations a step");
        b.run(7).unwrap();
        assert_eq!(s.read_state().unwrap().pos.y, b.state().pos.y);
        assert_eq!(s.time(), b.state().time);
        assert_eq!(s.steps_per_sample(100), 1);
        assert!(s.set_dt(f64::NAN).is_err());
    }
}
