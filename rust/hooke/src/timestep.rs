//! The time-step rule: how a simulation picks its step, and the auto step
//! derived from the stability bounds. Outside [`crate::study`]'s top module,
//! which runs simulations, so [`crate::sim`] can use the rule without a cycle.

use crate::integrator::IntegratorKind;
use crate::study::spectrum::{PowerIteration, Spectrum, spectrum};
use crate::study::stability::{Bound, bound_for};
use crate::{Real, Scene};

/// How a simulation picks its time step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum TimeStep {
    /// The scene's own dt (the benchmark step for the benchmark scenes).
    Scene,
    /// A safe fraction of the chosen integrator's stability bound at the
    /// scene's `ω_max` ([`auto_dt`]); recomputed when the integrator
    /// changes. The apps' default.
    Auto,
    /// A fixed step, seconds (finite, > 0).
    Fixed(f64),
}

impl TimeStep {
    /// The step this rule picks for `kind` on a scene whose own step is
    /// `scene_dt`; `spectrum` is asked only under `Auto`.
    ///
    /// # Errors
    /// The step itself, where it is not a finite number > 0, also once
    /// rounded to `T` (a dt that f32 rounds to 0 or to infinity).
    pub fn pick<'s, T: Real>(
        self,
        kind: IntegratorKind,
        scene_dt: f64,
        spectrum: impl FnOnce() -> &'s Spectrum,
    ) -> Result<f64, f64> {
        let dt = match self {
            TimeStep::Scene => scene_dt,
            TimeStep::Fixed(dt) => dt,
            TimeStep::Auto => auto_dt(kind, spectrum()),
        };
        let rounded = T::from_f64(dt);
        if dt.is_finite() && dt > 0.0 && rounded > T::ZERO && rounded.is_finite() { Ok(dt) } else { Err(dt) }
    }
}

/// Fraction of an explicit integrator's stability bound the auto time step
/// takes. The bound is for the rest state; a stretched cloth stiffens (its
/// transverse stiffness `k(1 − L/l)` adds to `k uuᵀ`, up to 2x in `ω²` for
/// a spring at twice its length), so the step keeps a factor of 2 in hand.
pub const AUTO_SAFETY: f64 = 0.5;

/// Implicit Euler's auto step, as `ω_max dt`: ten times the undamped explicit
/// limit. It is stable at any step; beyond this its conjugate gradients need
/// more iterations than the explicit steps it saves, and its damping of the
/// stiff modes becomes visible.
pub const AUTO_IMPLICIT_Y: f64 = 20.0;

/// For an integrator with no stable step (undamped explicit midpoint), the
/// auto step keeps its energy growth per step at `y⁴/4 = 1e-6`.
pub const AUTO_NEVER_Y: f64 = 0.044_721_359_549_995_8; // (4e-6)^(1/4)

/// The longest auto step: one display frame, s.
pub const AUTO_MAX_DT: f64 = 1.0 / 60.0;

/// The auto time step of `kind` on a model with spectrum `spec`, s.
///
/// [`AUTO_SAFETY`] times the integrator's bound from [`bound_for`] (the test
/// equation at the stiffest mode, at the most damped mode and at their
/// corner, with velocity Verlet's carried acceleration accounted for); see
/// also [`AUTO_IMPLICIT_Y`] and [`AUTO_NEVER_Y`]. Capped at one frame; a
/// model without springs gets one frame. Property tests run 5000 random
/// scenes (stiffness 1e-2…1e6, any damping) a frame at this step without a
/// blow-up.
pub fn auto_dt(kind: IntegratorKind, spec: &Spectrum) -> f64 {
    let w = spec.w_max;
    // Projective dynamics is for real time: one step a display frame.
    if !(w > 0.0 && w.is_finite()) || kind.is_projective() {
        return AUTO_MAX_DT;
    }
    let dt = match bound_for(kind, spec) {
        Bound::Finite(dt) => AUTO_SAFETY * dt,
        Bound::Never => AUTO_NEVER_Y / w,
        Bound::Always => AUTO_IMPLICIT_Y / w,
    };
    dt.min(AUTO_MAX_DT)
}

/// The auto time step for a scene (spectrum at its initial positions), s.
pub fn auto_dt_for<T: Real>(kind: IntegratorKind, scene: &Scene<T>) -> f64 {
    auto_dt(kind, &spectrum(&scene.model, &scene.initial.pos, PowerIteration::default()))
}
