//! Element-wise linear combinations for integrator updates, compiled per SIMD level.

use crate::Real;
use crate::simd::multiversion;

multiversion! {
    /// `out[i] = y[i] + s * x[i]`.
    pub fn axpy<T: Real>(out: &mut [T], y: &[T], s: T, x: &[T]) => axpy_body
}

#[inline(always)]
fn axpy_body<T: Real>(out: &mut [T], y: &[T], s: T, x: &[T]) {
    let n = out.len();
    let (y, x) = (&y[..n], &x[..n]);
    for i in 0..n {
        out[i] = y[i] + s * x[i];
    }
}

multiversion! {
    /// `acc[i] += s * x[i]`.
    pub fn add_scaled<T: Real>(acc: &mut [T], s: T, x: &[T]) => add_scaled_body
}

#[inline(always)]
fn add_scaled_body<T: Real>(acc: &mut [T], s: T, x: &[T]) {
    let n = acc.len();
    let x = &x[..n];
    for i in 0..n {
        acc[i] += s * x[i];
    }
}

multiversion! {
    /// `out[i] = y[i] + s * (a[i] + b[i])`.
    pub fn axpy_sum<T: Real>(out: &mut [T], y: &[T], s: T, a: &[T], b: &[T]) => axpy_sum_body
}

#[inline(always)]
fn axpy_sum_body<T: Real>(out: &mut [T], y: &[T], s: T, a: &[T], b: &[T]) {
    let n = out.len();
    let (y, a, b) = (&y[..n], &a[..n], &b[..n]);
    for i in 0..n {
        out[i] = y[i] + s * (a[i] + b[i]);
    }
}

/// Lanes of the f64 accumulators in [`dot`]: independent partial sums the
/// compiler keeps in vector registers (a single running sum would force one
/// add at a time, since float additions are not reassociated).
const DOT_LANES: usize = 8;

multiversion! {
    /// `Σ a[i] b[i]` in f64, summed in a fixed order (lanes, then lanes in
    /// order), so every SIMD variant gives the same bits.
    pub fn dot<T: Real>(a: &[T], b: &[T]) -> f64 => dot_body
}

#[inline(always)]
fn dot_body<T: Real>(a: &[T], b: &[T]) -> f64 {
    let n = a.len().min(b.len());
    let (a, b) = (&a[..n], &b[..n]);
    let mut acc = [0.0f64; DOT_LANES];
    let (ac, bc) = (a.chunks_exact(DOT_LANES), b.chunks_exact(DOT_LANES));
    let (ar, br) = (ac.remainder(), bc.remainder());
    for (x, y) in ac.zip(bc) {
        for l in 0..DOT_LANES {
            acc[l] += x[l].to_f64() * y[l].to_f64();
        }
    }
    for (l, (x, y)) in ar.iter().zip(br).enumerate() {
        acc[l] += x.to_f64() * y.to_f64();
    }
    acc.iter().sum()
}

multiversion! {
    /// A Runge-Kutta step's first stage at a node: the next point
    /// `xn = x0 + s v0`, `vn = v0 + s a`, and the sums begun,
    /// `sx = x0 + dt v0 + wx a`, `sv = v0 + wv a`.
    pub fn rk_first<T: Real>(
        xn: &mut [T],
        vn: &mut [T],
        sx: &mut [T],
        sv: &mut [T],
        x0: &[T],
        v0: &[T],
        a: &[T],
        s: T,
        dt: T,
        wx: T,
        wv: T,
    ) => rk_first_body
}

#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn rk_first_body<T: Real>(
    xn: &mut [T],
    vn: &mut [T],
    sx: &mut [T],
    sv: &mut [T],
    x0: &[T],
    v0: &[T],
    a: &[T],
    s: T,
    dt: T,
    wx: T,
    wv: T,
) {
    let n = a.len();
    let (xn, vn, sx, sv, x0, v0) = (&mut xn[..n], &mut vn[..n], &mut sx[..n], &mut sv[..n], &x0[..n], &v0[..n]);
    for i in 0..n {
        xn[i] = x0[i] + s * v0[i];
        vn[i] = v0[i] + s * a[i];
        sx[i] = x0[i] + dt * v0[i] + wx * a[i];
        sv[i] = v0[i] + wv * a[i];
    }
}

multiversion! {
    /// A later Runge-Kutta stage at a node, evaluated at velocity `v`: the next
    /// point `xn = x0 + s v`, `vn = v0 + s a`, and the sums `sx += wx a`, `sv += wv a`.
    pub fn rk_stage<T: Real>(
        xn: &mut [T],
        vn: &mut [T],
        sx: &mut [T],
        sv: &mut [T],
        x0: &[T],
        v0: &[T],
        v: &[T],
        a: &[T],
        s: T,
        wx: T,
        wv: T,
    ) => rk_stage_body
}

#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn rk_stage_body<T: Real>(
    xn: &mut [T],
    vn: &mut [T],
    sx: &mut [T],
    sv: &mut [T],
    x0: &[T],
    v0: &[T],
    v: &[T],
    a: &[T],
    s: T,
    wx: T,
    wv: T,
) {
    let n = a.len();
    let (xn, vn, sx, sv) = (&mut xn[..n], &mut vn[..n], &mut sx[..n], &mut sv[..n]);
    let (x0, v0, v) = (&x0[..n], &v0[..n], &v[..n]);
    for i in 0..n {
        xn[i] = x0[i] + s * v[i];
        vn[i] = v0[i] + s * a[i];
        sx[i] += wx * a[i];
        sv[i] += wv * a[i];
    }
}

multiversion! {
    /// [`rk_stage`] over the stage's own point: `x = x0 + s v`, then `v = v0 + s a`.
    pub fn rk_stage_in_place<T: Real>(
        x: &mut [T],
        v: &mut [T],
        sx: &mut [T],
        sv: &mut [T],
        x0: &[T],
        v0: &[T],
        a: &[T],
        s: T,
        wx: T,
        wv: T,
    ) => rk_stage_in_place_body
}

#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn rk_stage_in_place_body<T: Real>(
    x: &mut [T],
    v: &mut [T],
    sx: &mut [T],
    sv: &mut [T],
    x0: &[T],
    v0: &[T],
    a: &[T],
    s: T,
    wx: T,
    wv: T,
) {
    let n = a.len();
    let (x, v, sx, sv, x0, v0) = (&mut x[..n], &mut v[..n], &mut sx[..n], &mut sv[..n], &x0[..n], &v0[..n]);
    for i in 0..n {
        x[i] = x0[i] + s * v[i];
        v[i] = v0[i] + s * a[i];
        sx[i] += wx * a[i];
        sv[i] += wv * a[i];
    }
}
