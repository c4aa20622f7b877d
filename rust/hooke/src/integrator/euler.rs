//! Semi-implicit (symplectic) Euler.

use super::{Finish, Integrator, IntegratorKind, TestEquation, advance, advance_in_place, comp};
use crate::backend::{Backend, Out};
use crate::lincomb::{add_scaled, axpy};
use crate::{ActiveSet, Model, Real, State};

/// `v₁ = v₀ + dt a(x₀, v₀)`, `x₁ = x₀ + dt v₁`: first order, symplectic for
/// conservative forces, stable for `dt < 2/ω_max`.
#[derive(Clone, Copy, Debug, Default)]
pub struct SymplecticEuler;

impl<T: Real> Integrator<T> for SymplecticEuler {
    fn kind(&self) -> IntegratorKind {
        IntegratorKind::Euler
    }

    fn step(
        &mut self,
        model: &Model<T>,
        active: &ActiveSet,
        backend: &mut dyn Backend<T>,
        s_in: &State<T>,
        s_out: &mut State<T>,
        dt: T,
    ) {
        s_out.match_shape(s_in);
        let fin = Finish::new(model, dt);
        let (xo, vo) = (Out::new(&mut s_out.pos), Out::new(&mut s_out.vel));
        backend.eval(model, active, &s_in.pos, &s_in.vel, &|b, a| {
            let r = b.range();
            let [x, v] = b.split([&xo, &vo]);
            for c in 0..3 {
                let (x0, v0) = (&comp(&s_in.pos, c)[r.clone()], &comp(&s_in.vel, c)[r.clone()]);
                axpy(v[c], v0, dt, a[c]);
                axpy(x[c], x0, dt, v[c]);
            }
            let tests = fin.apply(r, x, v);
            b.add_contact_tests(tests);
        });
        advance(s_in, s_out, dt);
    }

    /// Each node's update reads only its own position, velocity and
    /// acceleration, so it can overwrite them; the same sums in the same order
    /// as `step`, so the same bits.
    fn step_in_place(
        &mut self,
        model: &Model<T>,
        active: &ActiveSet,
        backend: &mut dyn Backend<T>,
        state: &mut State<T>,
        dt: T,
    ) -> bool {
        let fin = Finish::new(model, dt);
        let stepped = backend.eval_in_place(model, active, &mut state.pos, &mut state.vel, &|b, x, v, a| {
            for c in 0..3 {
                add_scaled(v[c], dt, a[c]);
                add_scaled(x[c], dt, v[c]);
            }
            let tests = fin.apply(b.range(), x, v);
            b.add_contact_tests(tests);
        });
        if stepped {
            advance_in_place(state, dt);
        }
        stepped
    }
}

/// One step on the linear test equation (the stability analysis reads it).
pub(crate) fn linear_step(eq: &TestEquation, x: f64, v: f64) -> (f64, f64) {
    let v1 = v + eq.h * eq.acc(x, v);
    (x + eq.h * v1, v1)
}
