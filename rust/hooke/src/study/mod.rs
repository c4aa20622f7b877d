//! Accuracy and stability studies, and the time step derived from them.
//!
//! - [`spectrum`]: `ω_max` by power iteration on `M⁻¹K`, the Gershgorin bound,
//!   the top mode's damping ratio.
//! - [`stability`]: each integrator's bound on the test equation at `ω_max`,
//!   and the largest stable dt measured by bisection (NaN-safe).
//! - [`accuracy`]: work-precision runs against a converged float64 reference,
//!   observed orders of convergence, the Pareto front.
//! - [`auto_dt`]: a safe fraction of the bound, the apps' default time step;
//!   [`real_time_factor`]: simulated seconds per wall second at that step.

pub mod accuracy;
mod measure;
pub mod spectrum;
pub mod stability;

use std::time::{Duration, Instant};

pub use accuracy::{AccuracyConfig, AccuracyReport, Curve, Method, Methods, Point, Recommendation, Reference};
pub use measure::{without_damping, without_gravity};
pub use spectrum::{PowerIteration, Spectrum, gershgorin, spectrum};
pub use stability::{Bound, Prepared, StabilityConfig, StabilityResult, Trial, Verdict, bound, bound_for};

pub use crate::timestep::{AUTO_IMPLICIT_Y, AUTO_MAX_DT, AUTO_NEVER_Y, AUTO_SAFETY, auto_dt, auto_dt_for};

use crate::backend::Backend;
use crate::integrator::IntegratorKind;
use crate::sim::{SimError, Simulation};
use crate::timestep::TimeStep;
use crate::{Real, Scene};

/// Simulated seconds per wall second of one integrator at its auto step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RealTime {
    pub integrator: IntegratorKind,
    /// The auto time step used, s.
    pub dt: f64,
    /// Steps timed.
    pub steps: u64,
    /// Simulated time covered, s.
    pub sim_seconds: f64,
    /// Wall time taken, s.
    pub wall_seconds: f64,
    /// `sim_seconds / wall_seconds`: above 1 runs faster than real time.
    pub factor: f64,
}

/// Runs `scene` with `kind` at its auto step on `backend` for about `budget`
/// of wall time (at least 10 steps after one warm-up step) and reports the
/// real-time factor of the scene in motion: sleeping is off, because a body
/// at rest costs almost nothing and the factor would then depend on how long
/// the run lasts (README, "Skips").
///
/// For `hooke paper` and the README: `real_time_factor(&scene, kind,
/// Box::new(Cpu::serial()), Duration::from_millis(500))`.
///
/// # Errors
/// `Unstable` if the run blows up (it should not at the auto step).
pub fn real_time_factor<T: Real>(
    scene: &Scene<T>,
    kind: IntegratorKind,
    backend: Box<dyn Backend<T>>,
    budget: Duration,
) -> Result<RealTime, SimError> {
    let mut sim = Simulation::with_time_step(scene.clone(), kind, backend, TimeStep::Auto)?;
    sim.set_sleep(None);
    sim.step();
    let start = Instant::now();
    let mut steps = 0u64;
    while steps < 10 || start.elapsed() < budget {
        sim.step();
        steps += 1;
    }
    let wall = start.elapsed().as_secs_f64();
    sim.check()?;
    let dt: f64 = sim.dt();
    Ok(RealTime {
        integrator: kind,
        dt,
        steps,
        sim_seconds: dt * steps as f64,
        wall_seconds: wall,
        factor: dt * steps as f64 / wall,
    })
}
