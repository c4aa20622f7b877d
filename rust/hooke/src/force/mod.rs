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

use crate::{Real, Vec3s, model::SpringParams};

/// Force on end `a` of a spring with `d = x_b - x_a`, `dv = v_b - v_a`:
/// `(k (l - L) + c dv·u) u` with `u = d / l`. End `b` gets the negation.
#[inline(always)]
pub(crate) fn spring_force<T: Real>(d: [T; 3], dv: [T; 3], k: T, rest: T, c: T) -> [T; 3] {
    let l2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
    let l = l2.sqrt();
    // A zero-length spring (crushed body) has no direction: no force rather than NaN.
    let inv = if l > T::ZERO { T::ONE / l } else { T::ZERO };
    let dvd = d[0] * dv[0] + d[1] * dv[1] + d[2] * dv[2];
    let coef = (k * (l - rest) + c * dvd * inv) * inv;
    [coef * d[0], coef * d[1], coef * d[2]]
}

/// Forces on end `a` of springs `a[i]`–`b[i]` given as matching contiguous slices.
#[inline(always)]
pub(crate) fn spring_forces_into<T: Real>(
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
        let dv = [vb0[i] - va0[i], vb1[i] - va1[i], vb2[i] - va2[i]];
        let f = spring_force(d, dv, p.k, p.rest, p.c);
        o0[i] = f[0];
        o1[i] = f[1];
        o2[i] = f[2];
    }
}

/// Acceleration of a node from its net spring force: zero when pinned.
#[inline(always)]
pub(crate) fn accel<T: Real>(inv_mass: T, f: T, g: T) -> T {
    if inv_mass > T::ZERO { inv_mass * f + g } else { T::ZERO }
}

/// Writes node `l`'s acceleration from its net force `f` (zero when pinned).
#[inline(always)]
pub(crate) fn set_accel<T: Real>(a: &mut Vec3s<T>, l: usize, inv_mass: T, f: [T; 3], g: [T; 3]) {
    a.x[l] = accel(inv_mass, f[0], g[0]);
    a.y[l] = accel(inv_mass, f[1], g[1]);
    a.z[l] = accel(inv_mass, f[2], g[2]);
}

/// Nodes per block handed to an update: small enough to stay in L1/L2.
pub(crate) const BLOCK_NODES: usize = 2048;

/// Below this many nodes a scene is not split across threads by default
/// (threading costs more than it saves; see the README's threshold measurement).
pub const PAR_MIN_NODES: usize = 6000;
