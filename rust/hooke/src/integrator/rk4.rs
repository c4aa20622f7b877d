//! Classic 4th-order Runge-Kutta.

use super::{Finish, Integrator, IntegratorKind, TestEquation, advance, advance_in_place, comp, fit};
use crate::backend::{Backend, Block, Chain, ChainRows, Out};
use crate::lincomb::{add_scaled, axpy, rk_first, rk_stage, rk_stage_in_place};
use crate::{ActiveSet, Model, Real, State, Vec3s};

/// Classic RK4 on (x, v). Fourth order; stable on the imaginary axis for
/// `dt < 2√2/ω_max`.
///
/// Where the backend runs a [`Chain`] (the serial stencil), the four stages
/// go as one pass over the rows and the stage points and sums live for a few
/// rows: the step streams the state once, as Euler's does. Elsewhere stages
/// 2 and 3 write the next stage over their own where the backend evaluates
/// in place, else into a second scratch state, so a stage never writes what
/// its evaluation still reads.
///
/// The weighted slope sums are folded into the output state as the stages
/// go: with `vᵢ = v₀ + cᵢ dt aᵢ₋₁`, the position update
/// `dt/6 (v₁ + 2v₂ + 2v₃ + v₄)` is `dt v₀ + dt²/6 (a₁ + a₂ + a₃)`, so no
/// velocity sum is kept and no separate sum arrays are streamed: six node
/// arrays in all with stages in place, eight without, instead of ten.
#[derive(Clone, Debug, Default)]
pub struct Rk4<T> {
    x1: Vec3s<T>,
    v1: Vec3s<T>,
    x2: Vec3s<T>,
    v2: Vec3s<T>,
}

impl<T: Real> Integrator<T> for Rk4<T> {
    fn kind(&self) -> IntegratorKind {
        IntegratorKind::Rk4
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
        let n = s_in.node_count();
        s_out.match_shape(s_in);
        let Rk4 { x1, v1, x2, v2 } = self;
        fit(&mut [&mut *x1, &mut *v1], n);
        let half = dt * T::from_f64(0.5);
        let sixth = dt / T::from_f64(6.0);
        let third = dt / T::from_f64(3.0);
        let dt2_6 = dt * sixth;
        let (x0, v0) = (&s_in.pos, &s_in.vel);

        // Stage 1 at (x0, v0) -> stage 2 input (x1, v1); the output starts its sums.
        {
            let (xs, vs) = (Out::new(x1), Out::new(v1));
            let (xo, vo) = (Out::new(&mut s_out.pos), Out::new(&mut s_out.vel));
            backend.eval(model, active, x0, v0, &|b, a| {
                let r = b.range();
                let [xs, vs, xo, vo] = b.split([&xs, &vs, &xo, &vo]);
                for c in 0..3 {
                    let (x0, v0) = (&comp(x0, c)[r.clone()], &comp(v0, c)[r.clone()]);
                    rk_first(xs[c], vs[c], xo[c], vo[c], x0, v0, a[c], half, dt, dt2_6, sixth);
                }
            });
        }
        active.hold_fixed(x0, x1);
        active.hold_fixed(v0, v1);
        // Stages 2 and 3: evaluate at the stage, write the next one over it in
        // place where the backend can (x₂ = x₀ + h v, v₂ = v₀ + h a read only the
        // node's own values), else into the other stage pair.
        let mut stage_in_x1 = true;
        for step in [half, dt] {
            let (xo, vo) = (Out::new(&mut s_out.pos), Out::new(&mut s_out.vel));
            let (xs, vs, xt, vt) = if stage_in_x1 {
                (&mut *x1, &mut *v1, &mut *x2, &mut *v2)
            } else {
                (&mut *x2, &mut *v2, &mut *x1, &mut *v1)
            };
            let in_place = backend.eval_in_place(model, active, xs, vs, &|b, xs, vs, a| {
                let r = b.range();
                let [xo, vo] = b.split([&xo, &vo]);
                for c in 0..3 {
                    let (x0, v0) = (&comp(x0, c)[r.clone()], &comp(v0, c)[r.clone()]);
                    rk_stage_in_place(xs[c], vs[c], xo[c], vo[c], x0, v0, a[c], step, dt2_6, third);
                }
            });
            if in_place {
                continue;
            }
            fit(&mut [&mut *xt, &mut *vt], n);
            let (xin, vin) = (&*xs, &*vs);
            let (xto, vto) = (Out::new(&mut *xt), Out::new(&mut *vt));
            backend.eval(model, active, xin, vin, &|b, a| {
                let r = b.range();
                let [xt, vt, xo, vo] = b.split([&xto, &vto, &xo, &vo]);
                for c in 0..3 {
                    let (x0, v0, vin) = (&comp(x0, c)[r.clone()], &comp(v0, c)[r.clone()], &comp(vin, c)[r.clone()]);
                    rk_stage(xt[c], vt[c], xo[c], vo[c], x0, v0, vin, a[c], step, dt2_6, third);
                }
            });
            active.hold_fixed(x0, xt);
            active.hold_fixed(v0, vt);
            stage_in_x1 = !stage_in_x1;
        }
        let (x4, v4) = if stage_in_x1 { (&*x1, &*v1) } else { (&*x2, &*v2) };
        // Stage 4 completes the velocity sum; then the finishing step.
        let fin = Finish::new(model, dt);
        let (xo, vo) = (Out::new(&mut s_out.pos), Out::new(&mut s_out.vel));
        backend.eval(model, active, x4, v4, &|b, a| {
            let r = b.range();
            let [xo, vo] = b.split([&xo, &vo]);
            for c in 0..3 {
                add_scaled(vo[c], sixth, a[c]);
            }
            let tests = fin.apply(r, xo, vo);
            b.add_contact_tests(tests);
        });
        advance(s_in, s_out, dt);
    }

    /// The four stages as one pass where the backend can, the stage points
    /// and the two sums living for a few rows; the same sums as `step`, so the
    /// same bits. Elsewhere RK4 steps into a second state.
    fn step_in_place(
        &mut self,
        model: &Model<T>,
        active: &ActiveSet,
        backend: &mut dyn Backend<T>,
        state: &mut State<T>,
        dt: T,
    ) -> bool {
        let half = dt * T::from_f64(0.5);
        let sixth = dt / T::from_f64(6.0);
        let third = dt / T::from_f64(3.0);
        let dt2_6 = dt * sixth;
        let fin = Finish::new(model, dt);
        let update = |b: &mut Block, r: ChainRows<T>| {
            let ChainRows { stage, x, v, at, next, carried: [xo, vo], a } = r;
            match (at, next) {
                // Stage 1: the stage-2 point, and the sums begun.
                (None, Some([xs, vs])) => {
                    for c in 0..3 {
                        rk_first(xs[c], vs[c], xo[c], vo[c], x[c], v[c], a[c], half, dt, dt2_6, sixth);
                    }
                }
                // Stages 2 and 3: the next point, and the sums.
                (Some([_, v_at]), Some([xs, vs])) => {
                    let step = if stage == 1 { half } else { dt };
                    for c in 0..3 {
                        rk_stage(xs[c], vs[c], xo[c], vo[c], x[c], v[c], v_at[c], a[c], step, dt2_6, third);
                    }
                }
                // Stage 4: the velocity sum completed, over the state, then the finishing step.
                (Some(_), None) => {
                    for c in 0..3 {
                        x[c].copy_from_slice(xo[c]);
                        axpy(v[c], vo[c], sixth, a[c]);
                    }
                    let tests = fin.apply(b.range(), x, v);
                    b.add_contact_tests(tests);
                }
                (None, None) => {}
            }
        };
        let chain = Chain { stages: 4, carried: 2, update: &update };
        if !backend.eval_chain(model, active, &mut state.pos, &mut state.vel, &chain) {
            return false;
        }
        advance_in_place(state, dt);
        true
    }
}

/// One step on the linear test equation (the stability analysis reads it).
pub(crate) fn linear_step(eq: &TestEquation, x: f64, v: f64) -> (f64, f64) {
    let (h, acc) = (eq.h, |x, v| eq.acc(x, v));
    let (k1x, k1v) = (v, acc(x, v));
    let (k2x, k2v) = (v + 0.5 * h * k1v, acc(x + 0.5 * h * k1x, v + 0.5 * h * k1v));
    let (k3x, k3v) = (v + 0.5 * h * k2v, acc(x + 0.5 * h * k2x, v + 0.5 * h * k2v));
    let (k4x, k4v) = (v + h * k3v, acc(x + h * k3x, v + h * k3v));
    (x + h / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x), v + h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v))
}
