//! Classic 4th-order Runge-Kutta.

use super::{Finish, Integrator, IntegratorKind, advance, comp, fit};
use crate::backend::{Backend, Out};
use crate::{ActiveSet, Model, Real, State, Vec3s};

/// Classic RK4 on (x, v). Fourth order; stable on the imaginary axis for
/// `dt < 2√2/ω_max`. Stage states ping-pong between two scratch states so a
/// stage never writes what its evaluation reads.
#[derive(Clone, Debug, Default)]
pub struct Rk4<T> {
    x1: Vec3s<T>,
    v1: Vec3s<T>,
    x2: Vec3s<T>,
    v2: Vec3s<T>,
    /// Running weighted sums of the stage slopes: Σ wᵢ vᵢ and Σ wᵢ aᵢ.
    sum_v: Vec3s<T>,
    sum_a: Vec3s<T>,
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
        let Rk4 { x1, v1, x2, v2, sum_v, sum_a } = self;
        fit(&mut [&mut *x1, &mut *v1, &mut *x2, &mut *v2, &mut *sum_v, &mut *sum_a], n);
        let half = dt * T::from_f64(0.5);
        let two = T::from_f64(2.0);
        let sixth = dt / T::from_f64(6.0);
        let (x0, v0) = (&s_in.pos, &s_in.vel);

        // Stage 1 at (x0, v0) -> stage 2 input (x1, v1); sums = k1.
        {
            let (xs, vs, sv, sa) = (Out::new(x1), Out::new(v1), Out::new(sum_v), Out::new(sum_a));
            backend.eval(model, active, x0, v0, &|b, a| {
                let r = b.range();
                let [xs, vs, sv, sa] = b.split([&xs, &vs, &sv, &sa]);
                for c in 0..3 {
                    let (x0, v0) = (&comp(x0, c)[r.clone()], &comp(v0, c)[r.clone()]);
                    let (xs, vs, sv, sa, a) = (&mut *xs[c], &mut *vs[c], &mut *sv[c], &mut *sa[c], a[c]);
                    for i in 0..r.len() {
                        xs[i] = x0[i] + half * v0[i];
                        vs[i] = v0[i] + half * a[i];
                        sv[i] = v0[i];
                        sa[i] = a[i];
                    }
                }
            });
        }
        active.hold_fixed(x0, x1);
        active.hold_fixed(v0, v1);
        // Stages 2 and 3: evaluate at `input`, write the next stage to `output`.
        for (stage, step) in [(2, half), (3, dt)] {
            let (xin, vin, xout, vout) =
                if stage == 2 { (&*x1, &*v1, &mut *x2, &mut *v2) } else { (&*x2, &*v2, &mut *x1, &mut *v1) };
            let (xs, vs, sv, sa) = (Out::new(xout), Out::new(vout), Out::new(sum_v), Out::new(sum_a));
            backend.eval(model, active, xin, vin, &|b, a| {
                let r = b.range();
                let [xs, vs, sv, sa] = b.split([&xs, &vs, &sv, &sa]);
                for c in 0..3 {
                    let (x0, v0, vin) = (&comp(x0, c)[r.clone()], &comp(v0, c)[r.clone()], &comp(vin, c)[r.clone()]);
                    let (xs, vs, sv, sa, a) = (&mut *xs[c], &mut *vs[c], &mut *sv[c], &mut *sa[c], a[c]);
                    for i in 0..r.len() {
                        xs[i] = x0[i] + step * vin[i];
                        vs[i] = v0[i] + step * a[i];
                        sv[i] += two * vin[i];
                        sa[i] += two * a[i];
                    }
                }
            });
            active.hold_fixed(x0, xout);
            active.hold_fixed(v0, vout);
        }
        // Stage 4 at (x1, v1) -> the new state.
        let fin = Finish::new(model, dt);
        let (xo, vo) = (Out::new(&mut s_out.pos), Out::new(&mut s_out.vel));
        let (xin, vin, sum_v, sum_a) = (&*x1, &*v1, &*sum_v, &*sum_a);
        backend.eval(model, active, xin, vin, &|b, a| {
            let r = b.range();
            let [xo, vo] = b.split([&xo, &vo]);
            for c in 0..3 {
                let (x0, v0, v4) = (&comp(x0, c)[r.clone()], &comp(v0, c)[r.clone()], &comp(vin, c)[r.clone()]);
                let (sv, sa) = (&comp(sum_v, c)[r.clone()], &comp(sum_a, c)[r.clone()]);
                let (xo, vo, a) = (&mut *xo[c], &mut *vo[c], a[c]);
                for i in 0..r.len() {
                    xo[i] = x0[i] + sixth * (sv[i] + v4[i]);
                    vo[i] = v0[i] + sixth * (sa[i] + a[i]);
                }
            }
            let tests = fin.apply(r, xo, vo);
            b.add_contact_tests(tests);
        });
        advance(s_in, s_out, dt);
    }
}
