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
