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
