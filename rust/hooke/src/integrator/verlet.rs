//! Velocity Verlet.

use super::{Finish, Integrator, IntegratorKind, TestEquation, advance, comp, fit};
use crate::backend::{Backend, Out};
use crate::{ActiveSet, Model, Real, State, Vec3s};

/// Velocity Verlet with a velocity predictor:
///
/// `x₁ = x₀ + dt v₀ + dt²/2 a₀`, `v* = v₀ + dt a₀`, `a₁ = a(x₁, v*)`,
/// `v₁ = v₀ + dt/2 (a₀ + a₁)`.
///
/// For position-only forces this is exactly velocity Verlet; with dashpots the
/// predictor keeps it second order (plain Verlet would need `a(x₁, v₁)`, which
/// is implicit). `a₁` is carried in the output state, so a step costs one
/// force evaluation (two on the first step, or after another integrator).
#[derive(Clone, Debug, Default)]
pub struct VelocityVerlet<T> {
    a0: Vec3s<T>,
    x1: Vec3s<T>,
    vp: Vec3s<T>,
}

impl<T: Real> Integrator<T> for VelocityVerlet<T> {
    fn kind(&self) -> IntegratorKind {
        IntegratorKind::Verlet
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
        fit(&mut [&mut s_out.accel, &mut self.x1, &mut self.vp], n);
        let (x0, v0) = (&s_in.pos, &s_in.vel);
        let a0: &Vec3s<T> = if s_in.accel_valid && s_in.accel.len() == n {
            &s_in.accel
        } else {
            fit(&mut [&mut self.a0], n);
            let out = Out::new(&mut self.a0);
            backend.eval(model, active, x0, v0, &|b, a| {
                let [o] = b.split([&out]);
                for c in 0..3 {
                    o[c].copy_from_slice(a[c]);
                }
            });
            &self.a0
        };
        let half = dt * T::from_f64(0.5);
        {
            let (x1, vp) = (Out::new(&mut self.x1), Out::new(&mut self.vp));
            backend.pass(active.nodes(), &|b| {
                let r = b.range();
                let [x1, vp] = b.split([&x1, &vp]);
                for c in 0..3 {
                    let (x0, v0, a0) = (&comp(x0, c)[r.clone()], &comp(v0, c)[r.clone()], &comp(a0, c)[r.clone()]);
                    let (x1, vp) = (&mut *x1[c], &mut *vp[c]);
                    for i in 0..r.len() {
                        x1[i] = x0[i] + dt * (v0[i] + half * a0[i]);
                        vp[i] = v0[i] + dt * a0[i];
                    }
                }
            });
        }
        active.hold_fixed(x0, &mut self.x1);
        active.hold_fixed(v0, &mut self.vp);
        let fin = Finish::new(model, dt);
        let (xo, vo, ao) = (Out::new(&mut s_out.pos), Out::new(&mut s_out.vel), Out::new(&mut s_out.accel));
        let (x1, vp) = (&self.x1, &self.vp);
        backend.eval(model, active, x1, vp, &|b, a| {
            let r = b.range();
            let [xo, vo, ao] = b.split([&xo, &vo, &ao]);
            for c in 0..3 {
                let (x1, v0, a0) = (&comp(x1, c)[r.clone()], &comp(v0, c)[r.clone()], &comp(a0, c)[r.clone()]);
                let (xo, vo, ao, a) = (&mut *xo[c], &mut *vo[c], &mut *ao[c], a[c]);
                xo.copy_from_slice(x1);
                ao.copy_from_slice(a);
                for i in 0..r.len() {
                    vo[i] = v0[i] + half * (a0[i] + a[i]);
                }
            }
            let tests = fin.apply(r, xo, vo);
            b.add_contact_tests(tests);
        });
        advance(s_in, s_out, dt);
        s_out.accel_valid = true;
    }
}

/// One step on the linear test equation from a fresh state (the stability
/// analysis reads it; the carried acceleration has its own 3x3 analysis there).
pub(crate) fn linear_step(eq: &TestEquation, x: f64, v: f64) -> (f64, f64) {
    let h = eq.h;
    let a0 = eq.acc(x, v);
    let x1 = x + h * (v + 0.5 * h * a0);
    let a1 = eq.acc(x1, v + h * a0);
    (x1, v + 0.5 * h * (a0 + a1))
}
