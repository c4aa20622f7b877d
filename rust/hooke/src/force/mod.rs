//! Race-free spring force evaluation in several memory layouts.
//!
//! - [`stencil`]: regular grids; each spring once, row by row, no index arrays.
//! - [`list`]: spring lists; `Pairs` evaluates each spring once into a per-spring
//!   buffer and gathers per node through the incidence CSR, `Gather` evaluates
//!   each spring from both ends and needs no buffer.
//!
//! Every layout sums a node's forces in a fixed order, so results do not depend
//! on how the work is split across threads.

pub(crate) mod list;

pub(crate) mod stencil;
mod stencil_avx512;
mod stencil_neon;

use crate::model::{SpringParams, Springs};
use crate::{Model, Real, Vec3s};

/// The force terms a model has. Kernels are compiled once per combination
/// (const generics), so a zero coefficient removes its work instead of
/// multiplying by zero in the hot loop.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Terms {
    /// Some spring has a dashpot (c ≠ 0): velocities are read.
    pub damping: bool,
    /// A grid's bending springs exist (k or c ≠ 0); lists always evaluate theirs.
    pub bending: bool,
    /// Gravity is not zero.
    pub gravity: bool,
}

impl Terms {
    pub fn of<T: Real>(model: &Model<T>) -> Self {
        let gravity = model.gravity.iter().any(|g| *g != T::ZERO);
        match &model.springs {
            Springs::Grid(g) => Terms {
                damping: [g.structural.c, g.shear.c, g.bending.c].iter().any(|c| *c != T::ZERO),
                bending: g.bending.k != T::ZERO || g.bending.c != T::ZERO,
                gravity,
            },
            Springs::List(l) => Terms { damping: l.c.iter().any(|c| *c != T::ZERO), bending: true, gravity },
        }
    }
}

/// Calls `$f::<$T, DAMP, BEND, GRAV>(args)` with the flags of `$terms` as constants.
macro_rules! specialised {
    ($terms:expr, $f:ident::<$T:ty>($($arg:expr),* $(,)?)) => {{
        let t: $crate::force::Terms = $terms;
        match (t.damping, t.bending, t.gravity) {
            (true, true, true) => $f::<$T, true, true, true>($($arg),*),
            (true, true, false) => $f::<$T, true, true, false>($($arg),*),
            (true, false, true) => $f::<$T, true, false, true>($($arg),*),
            (true, false, false) => $f::<$T, true, false, false>($($arg),*),
            (false, true, true) => $f::<$T, false, true, true>($($arg),*),
            (false, true, false) => $f::<$T, false, true, false>($($arg),*),
            (false, false, true) => $f::<$T, false, false, true>($($arg),*),
            (false, false, false) => $f::<$T, false, false, false>($($arg),*),
        }
    }};
}
pub(crate) use specialised;

/// Force on end `a` of a spring with `d = x_b - x_a`, `dv = v_b - v_a`:
/// `(k (l - L) + c dv·u) u` with `u = d / l`. End `b` gets the negation.
/// Without `DAMP` the dashpot term (and `dv`) is left out; for finite input
/// that gives the same bits as `c = 0` with it.
#[inline(always)]
pub(crate) fn spring_force<T: Real, const DAMP: bool>(d: [T; 3], dv: [T; 3], k: T, rest: T, c: T) -> [T; 3] {
    let l2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
    let l = l2.sqrt();
    // A zero-length spring (crushed body) has no direction: no force rather than NaN.
    let inv = if l > T::ZERO { T::ONE / l } else { T::ZERO };
    let coef = if DAMP {
        let dvd = d[0] * dv[0] + d[1] * dv[1] + d[2] * dv[2];
        (k * (l - rest) + c * dvd * inv) * inv
    } else {
        (k * (l - rest)) * inv
    };
    [coef * d[0], coef * d[1], coef * d[2]]
}

/// Forces on end `a` of springs `a[i]`–`b[i]` given as matching contiguous
/// slices (the velocities are not read without `DAMP`).
#[inline(always)]
pub(crate) fn spring_forces_into<T: Real, const DAMP: bool>(
    xa: [&[T]; 3],
    xb: [&[T]; 3],
    va: [&[T]; 3],
    vb: [&[T]; 3],
    p: SpringParams<T>,
    out: [&mut [T]; 3],
) {
    let [o0, o1, o2] = out;
    let n = o0.len();
    let (o1, o2) = (&mut o1[..n], &mut o2[..n]);
    let (xa0, xa1, xa2) = (&xa[0][..n], &xa[1][..n], &xa[2][..n]);
    let (xb0, xb1, xb2) = (&xb[0][..n], &xb[1][..n], &xb[2][..n]);
    let (va0, va1, va2) = (&va[0][..n], &va[1][..n], &va[2][..n]);
    let (vb0, vb1, vb2) = (&vb[0][..n], &vb[1][..n], &vb[2][..n]);
    for i in 0..n {
        let d = [xb0[i] - xa0[i], xb1[i] - xa1[i], xb2[i] - xa2[i]];
        let dv = if DAMP { [vb0[i] - va0[i], vb1[i] - va1[i], vb2[i] - va2[i]] } else { [T::ZERO; 3] };
        let f = spring_force::<T, DAMP>(d, dv, p.k, p.rest, p.c);
        o0[i] = f[0];
        o1[i] = f[1];
        o2[i] = f[2];
    }
}

/// Acceleration of a node from its net spring force: zero when pinned (no
/// gravity term without `GRAV`).
#[inline(always)]
pub(crate) fn accel<T: Real, const GRAV: bool>(inv_mass: T, f: T, g: T) -> T {
    let a = if GRAV { inv_mass * f + g } else { inv_mass * f };
    if inv_mass > T::ZERO { a } else { T::ZERO }
}

/// Writes node `l`'s acceleration from its net force `f` (zero when pinned).
#[inline(always)]
pub(crate) fn set_accel<T: Real, const GRAV: bool>(a: &mut Vec3s<T>, l: usize, inv_mass: T, f: [T; 3], g: [T; 3]) {
    a.x[l] = accel::<T, GRAV>(inv_mass, f[0], g[0]);
    a.y[l] = accel::<T, GRAV>(inv_mass, f[1], g[1]);
    a.z[l] = accel::<T, GRAV>(inv_mass, f[2], g[2]);
}

/// Nodes per block handed to an update: small enough to stay in L1/L2.
pub(crate) const BLOCK_NODES: usize = 2048;

/// Below this many nodes a scene is not split across threads by default
/// (threading costs more than it saves; see the README's threshold measurement).
pub const PAR_MIN_NODES: usize = 6000;

#[cfg(test)]
mod tests {
    use super::spring_force;

    /// Leaving the dashpot out gives the bits of `c = 0` with it.
    #[test]
    fn undamped_kernel_matches_zero_damping() {
        let mut seed = 12345u64;
        let mut rnd = || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (seed >> 40) as f32 / (1u64 << 24) as f32 - 0.5
        };
        for _ in 0..10_000 {
            let d = [rnd(), rnd(), rnd()];
            let dv = [rnd(), rnd(), rnd()];
            let (k, rest) = (50.0 * (rnd() + 1.0), rnd() + 0.5);
            let a = spring_force::<f32, true>(d, dv, k, rest, 0.0);
            let b = spring_force::<f32, false>(d, dv, k, rest, 0.0);
            assert_eq!(a.map(f32::to_bits), b.map(f32::to_bits));
        }
    }
}
