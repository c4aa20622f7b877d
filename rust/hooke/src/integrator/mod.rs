//! Time integrators, each written once against [`Backend`].
//!
//! Every integrator is a pure step `(model, state_in) -> state_out` built from
//! force evaluations whose finished blocks it updates in place, and ends in the
//! shared finishing step ([`Finish`], [`advance`]): drag, floor contact, time.

mod euler;
mod implicit;
mod midpoint;
pub mod projective;
mod rk4;
mod verlet;

pub use euler::SymplecticEuler;
pub use implicit::ImplicitEuler;
pub use midpoint::Midpoint;
pub use projective::{GlobalSolve, Projective, ProjectiveSettings, Scheme};
pub use rk4::Rk4;
pub use verlet::VelocityVerlet;

use std::ops::Range;

use crate::backend::Backend;
use crate::model::Floor;
use crate::{ActiveSet, Model, Real, State, Vec3s};

/// The linear test equation `x'' = −w2 x − mu x'` at step `h`, on which the
/// stability analysis steps each integrator.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TestEquation {
    pub h: f64,
    pub w2: f64,
    pub mu: f64,
}

impl TestEquation {
    /// The acceleration at `(x, v)`.
    pub fn acc(&self, x: f64, v: f64) -> f64 {
        -self.w2 * x - self.mu * v
    }
}

/// The integrators, as the CLI and the FFI name them.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum IntegratorKind {
    /// Semi-implicit (symplectic) Euler: `v += dt a(x, v); x += dt v`. First order, one eval.
    Euler,
    /// Explicit midpoint. Second order, two evals.
    Midpoint,
    /// Classic 4th-order Runge-Kutta. Four evals.
    Rk4,
    /// Velocity Verlet with a velocity predictor for damping forces. Second order, one eval.
    Verlet,
    /// Linearised implicit Euler (Baraff–Witkin) with matrix-free conjugate
    /// gradients: first order, stable at large steps. One eval plus CG passes.
    Implicit,
    /// Projective dynamics (local/global iterations on a constant matrix):
    /// stable at any step, first or second order by its scheme.
    Projective(ProjectiveSettings),
}

impl IntegratorKind {
    /// Every integrator, the paper's three first (projective with its default settings).
    pub const ALL: [IntegratorKind; 6] = [
        IntegratorKind::Euler,
        IntegratorKind::Midpoint,
        IntegratorKind::Rk4,
        IntegratorKind::Verlet,
        IntegratorKind::Implicit,
        IntegratorKind::Projective(ProjectiveSettings::DEFAULT),
    ];

    /// The name the CLI and the FFI use (projective's settings are reported apart).
    pub fn name(self) -> &'static str {
        match self {
            IntegratorKind::Euler => "euler",
            IntegratorKind::Midpoint => "midpoint",
            IntegratorKind::Rk4 => "rk4",
            IntegratorKind::Verlet => "verlet",
            IntegratorKind::Implicit => "implicit",
            IntegratorKind::Projective(_) => "projective",
        }
    }

    /// The integrator of that name (projective with its default settings).
    pub fn parse(s: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|k| k.name() == s)
    }

    /// A name that tells projective runs apart: `projective bdf2 direct x10`.
    pub fn label(self) -> String {
        match self {
            IntegratorKind::Projective(p) => {
                format!("projective {} {} x{}", p.scheme.name(), p.solve.name(), p.iterations)
            }
            other => other.name().to_string(),
        }
    }

    /// Whether this is projective dynamics (any settings).
    pub fn is_projective(self) -> bool {
        matches!(self, IntegratorKind::Projective(_))
    }

    /// Whether its steps are stable at any size (implicit and projective).
    pub fn is_implicit(self) -> bool {
        matches!(self, IntegratorKind::Implicit | IntegratorKind::Projective(_))
    }

    /// Order of accuracy (global error ~ dt^order).
    pub fn order(self) -> u32 {
        match self {
            IntegratorKind::Euler | IntegratorKind::Implicit => 1,
            IntegratorKind::Midpoint | IntegratorKind::Verlet => 2,
            IntegratorKind::Rk4 => 4,
            IntegratorKind::Projective(p) => p.scheme.order(),
        }
    }

    /// Force evaluations per step (Verlet reuses the last one after its first
    /// step; implicit adds its conjugate-gradient passes, which are not
    /// evaluations). Projective makes none: its local/global iterations each
    /// cost about one spring pass, counted here.
    pub fn evals_per_step(self) -> u32 {
        match self {
            IntegratorKind::Euler | IntegratorKind::Verlet | IntegratorKind::Implicit => 1,
            IntegratorKind::Midpoint => 2,
            IntegratorKind::Rk4 => 4,
            // TR-BDF2: two stages, and the force at x₀ for its trapezoid.
            IntegratorKind::Projective(p) if p.scheme == Scheme::TrBdf2 => 2 * p.iterations + 1,
            IntegratorKind::Projective(p) => p.iterations,
        }
    }

    /// One step of this integrator on the linear test equation `eq` from
    /// `(x, v)`: its update formulas on one scalar degree of freedom, which
    /// the stability analysis and the auto step read (tests check them
    /// against the integrators themselves).
    pub fn linear_step(self, eq: &TestEquation, x: f64, v: f64) -> (f64, f64) {
        match self {
            IntegratorKind::Euler => euler::linear_step(eq, x, v),
            IntegratorKind::Midpoint => midpoint::linear_step(eq, x, v),
            IntegratorKind::Rk4 => rk4::linear_step(eq, x, v),
            IntegratorKind::Verlet => verlet::linear_step(eq, x, v),
            IntegratorKind::Implicit => implicit::linear_step(eq, x, v),
            IntegratorKind::Projective(p) => projective::linear_step(p, eq, x, v),
        }
    }

    /// A fresh integrator of this kind (scratch is sized on first step).
    pub fn make<T: Real>(self) -> Box<dyn Integrator<T>> {
        match self {
            IntegratorKind::Euler => Box::new(SymplecticEuler),
            IntegratorKind::Midpoint => Box::<Midpoint<T>>::default(),
            IntegratorKind::Rk4 => Box::<Rk4<T>>::default(),
            IntegratorKind::Verlet => Box::<VelocityVerlet<T>>::default(),
            IntegratorKind::Implicit => Box::<ImplicitEuler<T>>::default(),
            IntegratorKind::Projective(p) => Box::new(Projective::<T>::new(p)),
        }
    }
}

/// One step of a time integrator.
pub trait Integrator<T: Real>: Send {
    fn kind(&self) -> IntegratorKind;

    /// What the last step's solver did, for iterative integrators (None for explicit ones).
    fn solver_stats(&self) -> Option<SolverStats> {
        None
    }

    /// Advances the active nodes of `s_in` by `dt` seconds into `s_out` (which
    /// is resized as needed); `s_out` must already hold `s_in`'s values at
    /// every other node, which the step leaves as they are.
    fn step(
        &mut self,
        model: &Model<T>,
        active: &ActiveSet,
        backend: &mut dyn Backend<T>,
        s_in: &State<T>,
        s_out: &mut State<T>,
        dt: T,
    );

    /// Advances the active nodes of `state` by `dt` seconds, rewriting it in
    /// place, where this integrator and `backend` can (the same bits as
    /// [`Integrator::step`]). Returns false, having done nothing, where they
    /// cannot; then step into a second state.
    fn step_in_place(
        &mut self,
        _model: &Model<T>,
        _active: &ActiveSet,
        _backend: &mut dyn Backend<T>,
        _state: &mut State<T>,
        _dt: T,
    ) -> bool {
        false
    }
}

/// What an implicit integrator's solver did: iterations and the cost of its factorisations.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SolverStats {
    /// Outer iterations of the last step (local/global iterations; Newton steps).
    pub iterations: u64,
    /// Inner linear-solver iterations of the last step (CG, Jacobi or V-cycles); 0 for a direct solve.
    pub linear_iterations: u64,
    /// Numerical factorisations made since the integrator was created.
    pub factorizations: u64,
    /// Wall time of the last factorisation, ms (0 where none).
    pub factor_ms: f64,
    /// Memory the current factors hold, MB (0 where none).
    pub factor_mb: f64,
}

/// The per-node part of the finishing step: drag, then floor contact.
#[derive(Clone, Copy, Debug)]
pub struct Finish<'a, T> {
    drag_factor: Option<T>,
    floor: Option<Floor<T>>,
    /// Nodes tested against the floor (sorted); `None`: all.
    surface: Option<&'a [u32]>,
}

impl<'a, T: Real> Finish<'a, T> {
    pub fn new(model: &'a Model<T>, dt: T) -> Self {
        let drag = model.drag.to_f64();
        Self {
            drag_factor: (drag != 0.0).then(|| T::from_f64((-drag * dt.to_f64()).exp())),
            floor: model.floor,
            surface: model.surface_nodes.as_deref(),
        }
    }

    /// Floor contact alone, for an intermediate stage (drag acts once a step).
    pub fn contact_only(model: &'a Model<T>) -> Self {
        Self { drag_factor: None, floor: model.floor, surface: model.surface_nodes.as_deref() }
    }

    /// Applies drag and floor contact to the new positions and velocities of
    /// `nodes` (the slices start at `nodes.start`); returns the floor tests made.
    #[inline]
    pub fn apply(&self, nodes: Range<usize>, x: [&mut [T]; 3], v: [&mut [T]; 3]) -> u64 {
        let [_, y, _] = x;
        let [vx, vy, vz] = v;
        if let Some(f) = self.drag_factor {
            for c in [&mut *vx, &mut *vy, &mut *vz] {
                c.iter_mut().for_each(|a| *a *= f);
            }
        }
        let Some(floor) = self.floor else { return 0 };
        match self.surface {
            None => {
                let n = y.len();
                let (vx, vy, vz) = (&mut vx[..n], &mut vy[..n], &mut vz[..n]);
                for i in 0..n {
                    contact(&floor, &mut y[i], &mut vx[i], &mut vy[i], &mut vz[i]);
                }
                n as u64
            }
            Some(surface) => {
                let lo = surface.partition_point(|&i| (i as usize) < nodes.start);
                let hi = lo + surface[lo..].partition_point(|&i| (i as usize) < nodes.end);
                for &i in &surface[lo..hi] {
                    let l = i as usize - nodes.start;
                    contact(&floor, &mut y[l], &mut vx[l], &mut vy[l], &mut vz[l]);
                }
                (hi - lo) as u64
            }
        }
    }
}

/// Projects a node below the floor onto it, reflects its normal velocity with
/// restitution and removes tangential speed by Coulomb friction on that impulse.
#[inline(always)]
fn contact<T: Real>(floor: &Floor<T>, y: &mut T, vx: &mut T, vy: &mut T, vz: &mut T) {
    if *y < floor.height {
        *y = floor.height;
        if *vy < T::ZERO {
            let vn = -*vy;
            *vy = floor.restitution * vn;
            let vt = (*vx * *vx + *vz * *vz).sqrt();
            let dv = floor.friction * (T::ONE + floor.restitution) * vn;
            let keep = if vt > dv { (vt - dv) / vt } else { T::ZERO };
            *vx *= keep;
            *vz *= keep;
        }
    }
}

/// The shared end of every step: time and step count.
pub fn advance<T: Real>(s_in: &State<T>, s_out: &mut State<T>, dt: T) {
    s_out.time = s_in.time + dt.to_f64();
    s_out.step = s_in.step + 1;
    s_out.accel_valid = false;
}

/// The time, step count and acceleration cache after a step taken in place.
pub fn advance_in_place<T: Real>(state: &mut State<T>, dt: T) {
    state.time += dt.to_f64();
    state.step += 1;
    state.accel_valid = false;
}

/// Component `c` of a field.
#[inline(always)]
pub(crate) fn comp<T>(f: &Vec3s<T>, c: usize) -> &[T] {
    match c {
        0 => &f.x,
        1 => &f.y,
        _ => &f.z,
    }
}

/// Resizes scratch fields to `n` nodes.
pub(crate) fn fit<T: Real>(fields: &mut [&mut Vec3s<T>], n: usize) {
    for f in fields {
        if f.len() != n {
            f.resize(n);
        }
    }
}
