//! Explicit midpoint.

use super::{Finish, Integrator, IntegratorKind, TestEquation, advance, advance_in_place, comp, fit};
use crate::backend::{Backend, Block, Chain, ChainRows, Out};
use crate::lincomb::{add_scaled, axpy};
use crate::{ActiveSet, Model, Real, State, Vec3s};

/// Explicit midpoint (RK2): evaluate at the half step, advance with that slope.
/// Second order; without damping unstable at every dt (|R(iy)|² = 1 + y⁴/4).
#[derive(Clone, Debug, Default)]
pub struct Midpoint<T> {
    xm: Vec3s<T>,
    vm: Vec3s<T>,
}

impl<T: Real> Integrator<T> for Midpoint<T> {
    fn kind(&self) -> IntegratorKind {
        IntegratorKind::Midpoint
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
        self.half_step(model, active, backend, s_in, dt);
        let (xm, vm) = (&self.xm, &self.vm);
        let (x0, v0) = (&s_in.pos, &s_in.vel);
        let fin = Finish::new(model, dt);
        let (xo, vo) = (Out::new(&mut s_out.pos), Out::new(&mut s_out.vel));
        backend.eval(model, active, xm, vm, &|b, a| {
            let r = b.range();
            let [x1, v1] = b.split([&xo, &vo]);
            for c in 0..3 {
                let (x0, v0, vm) = (&comp(x0, c)[r.clone()], &comp(v0, c)[r.clone()], &comp(vm, c)[r.clone()]);
                axpy(x1[c], x0, dt, vm);
                axpy(v1[c], v0, dt, a[c]);
            }
            let tests = fin.apply(r, x1, v1);
            b.add_contact_tests(tests);
        });
        advance(s_in, s_out, dt);
    }

    /// The second evaluation reads only the half step, and each node's update
    /// only its own values, so the result can go over the state on any
    /// backend (the same sums, so the same bits as `step`).
    fn step_in_place(
        &mut self,
        model: &Model<T>,
        active: &ActiveSet,
        backend: &mut dyn Backend<T>,
        state: &mut State<T>,
        dt: T,
    ) -> bool {
        if chained(model, active, backend, state, dt) {
            return true;
        }
        self.half_step(model, active, backend, state, dt);
        let (xm, vm) = (&self.xm, &self.vm);
        let fin = Finish::new(model, dt);
        let (xo, vo) = (Out::new(&mut state.pos), Out::new(&mut state.vel));
        backend.eval(model, active, xm, vm, &|b, a| {
            let r = b.range();
            let [x, v] = b.split([&xo, &vo]);
            for c in 0..3 {
                add_scaled(x[c], dt, &comp(vm, c)[r.clone()]);
                add_scaled(v[c], dt, a[c]);
            }
            let tests = fin.apply(r, x, v);
            b.add_contact_tests(tests);
        });
        advance_in_place(state, dt);
        true
    }
}

impl<T: Real> Midpoint<T> {
    /// The half step `(x₀ + h/2 v₀, v₀ + h/2 a₀)` into `xm`, `vm`.
    fn half_step(&mut self, model: &Model<T>, active: &ActiveSet, backend: &mut dyn Backend<T>, s: &State<T>, dt: T) {
        fit(&mut [&mut self.xm, &mut self.vm], s.node_count());
        let half = dt * T::from_f64(0.5);
        let (x0, v0) = (&s.pos, &s.vel);
        let (xm, vm) = (Out::new(&mut self.xm), Out::new(&mut self.vm));
        backend.eval(model, active, x0, v0, &|b, a| {
            let r = b.range();
            let [xm, vm] = b.split([&xm, &vm]);
            for c in 0..3 {
                let (x0, v0) = (&comp(x0, c)[r.clone()], &comp(v0, c)[r.clone()]);
                axpy(xm[c], x0, half, v0);
                axpy(vm[c], v0, half, a[c]);
            }
        });
        active.hold_fixed(x0, &mut self.xm);
        active.hold_fixed(v0, &mut self.vm);
    }
}

/// Both evaluations as one pass where the backend can (the half step then
/// lives for a few rows only); the same sums as `step`, so the same bits.
fn chained<T: Real>(
    model: &Model<T>,
    active: &ActiveSet,
    backend: &mut dyn Backend<T>,
    state: &mut State<T>,
    dt: T,
) -> bool {
    let half = dt * T::from_f64(0.5);
    let fin = Finish::new(model, dt);
    let update = |b: &mut Block, r: ChainRows<T>| {
        let ChainRows { x, v, at, next, a, .. } = r;
        if let Some([xm, vm]) = next {
            // Stage 0: the half step.
            for c in 0..3 {
                axpy(xm[c], x[c], half, v[c]);
                axpy(vm[c], v[c], half, a[c]);
            }
        } else if let Some([_, vm]) = at {
            // Stage 1: the step with the half step's slope.
            for c in 0..3 {
                add_scaled(x[c], dt, vm[c]);
                add_scaled(v[c], dt, a[c]);
            }
            let tests = fin.apply(b.range(), x, v);
            b.add_contact_tests(tests);
        }
    };
    let chain = Chain { stages: 2, carried: 0, update: &update };
    if !backend.eval_chain(model, active, &mut state.pos, &mut state.vel, &chain) {
        return false;
    }
    advance_in_place(state, dt);
    true
}

/// One step on the linear test equation (the stability analysis reads it).
pub(crate) fn linear_step(eq: &TestEquation, x: f64, v: f64) -> (f64, f64) {
    let h = eq.h;
    let (xm, vm) = (x + 0.5 * h * v, v + 0.5 * h * eq.acc(x, v));
    (x + h * vm, v + h * eq.acc(xm, vm))
}
