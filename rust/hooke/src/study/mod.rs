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
pub mod spectrum;
pub mod stability;

use std::time::{Duration, Instant};

pub use accuracy::{AccuracyConfig, AccuracyReport, Curve, Method, Methods, Point, Recommendation, Reference};
pub use spectrum::{PowerIteration, Spectrum, gershgorin, spectrum};
pub use stability::{Bound, Prepared, StabilityConfig, StabilityResult, Trial, Verdict, bound, bound_for};

pub use crate::timestep::{AUTO_IMPLICIT_Y, AUTO_MAX_DT, AUTO_NEVER_Y, AUTO_SAFETY, auto_dt, auto_dt_for};

use crate::backend::Backend;
use crate::integrator::IntegratorKind;
use crate::model::Springs;
use crate::sim::{SimError, Simulation};
use crate::timestep::TimeStep;
use crate::{Model, Real, Scene, State, Vec3s};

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

/// The model with gravity off (a new version).
pub fn without_gravity<T: Real>(model: &Model<T>) -> Model<T> {
    let mut m = model.clone();
    m.gravity = [T::ZERO; 3];
    m.version = Model::<T>::next_version();
    m
}

/// The model with every dashpot and the air drag off (a new version).
pub fn without_damping<T: Real>(model: &Model<T>) -> Model<T> {
    let mut m = model.clone();
    match &mut m.springs {
        Springs::Grid(g) => {
            g.structural.c = T::ZERO;
            g.shear.c = T::ZERO;
            g.bending.c = T::ZERO;
        }
        Springs::List(l) => l.c.iter_mut().for_each(|c| *c = T::ZERO),
    }
    m.drag = T::ZERO;
    m.version = Model::<T>::next_version();
    m
}

/// Kinetic energy of the free nodes, J.
pub(crate) fn kinetic<T: Real>(model: &Model<T>, s: &State<T>) -> f64 {
    (0..s.node_count())
        .filter(|&i| model.node_inv_mass[i] > T::ZERO)
        .map(|i| {
            let v = s.vel.get(i);
            0.5 * model.node_mass[i] * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2])
        })
        .sum()
}

/// A model's springs as f64 arrays, for energies and strains measured many times.
pub(crate) struct SpringsF64 {
    a: Vec<u32>,
    b: Vec<u32>,
    rest: Vec<f64>,
    k: Vec<f64>,
}

impl SpringsF64 {
    pub(crate) fn new<T: Real>(model: &Model<T>) -> Self {
        let l = model.springs.as_list();
        Self {
            a: l.a.clone(),
            b: l.b.clone(),
            rest: l.rest.iter().map(|r| r.to_f64()).collect(),
            k: l.k.iter().map(|k| k.to_f64()).collect(),
        }
    }

    fn length<T: Real>(&self, pos: &Vec3s<T>, s: usize) -> f64 {
        let (p, q) = (pos.get(self.a[s] as usize), pos.get(self.b[s] as usize));
        ((q[0] - p[0]).powi(2) + (q[1] - p[1]).powi(2) + (q[2] - p[2]).powi(2)).sqrt()
    }

    /// Elastic energy, J.
    pub(crate) fn elastic<T: Real>(&self, pos: &Vec3s<T>) -> f64 {
        (0..self.a.len())
            .map(|s| {
                let e = self.length(pos, s) - self.rest[s];
                0.5 * self.k[s] * e * e
            })
            .sum()
    }

    /// Largest `|l/L − 1|` over the springs (NaN if any length is NaN).
    pub(crate) fn max_strain<T: Real>(&self, pos: &Vec3s<T>) -> f64 {
        let mut m = 0.0f64;
        for s in 0..self.a.len() {
            let e = (self.length(pos, s) / self.rest[s] - 1.0).abs();
            if e.is_nan() {
                return f64::NAN;
            }
            m = m.max(e);
        }
        m
    }

    /// Mean rest length, m.
    pub(crate) fn mean_rest(&self) -> f64 {
        if self.rest.is_empty() { 1.0 } else { self.rest.iter().sum::<f64>() / self.rest.len() as f64 }
    }
}
