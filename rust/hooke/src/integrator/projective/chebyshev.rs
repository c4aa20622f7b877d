//! The `chebyshev` global solve: Jacobi sweeps on `A`, accelerated across
//! the local/global iterations by Chebyshev semi-iteration (Wang 2015).
//!
//! Each iteration is one fused pass: the local step, one Jacobi sweep of the
//! global system, then `x_{k+1} = ω_{k+1} (x̃ − x_{k−1}) + x_{k−1}` with the
//! weights `ω_1 = 1, ω_2 = 2/(2 − ρ²), ω_{k+1} = 4/(4 − ρ² ω_k)` once the
//! first [`PLAIN_ITERATIONS`] plain sweeps have settled the local step. `ρ`
//! is the spectral radius of the Jacobi iteration `D⁻¹ W`, estimated once per
//! (model, β) by power iteration from a smooth start. No factorisation, only
//! per-node gathers: the method the GPU runs.

use super::operator::Operator;
use crate::{Model, Real, Vec3s};

/// Plain Jacobi sweeps before the acceleration starts: the first iterations
/// move the local step's projections most, and a Chebyshev weight taken then
/// overshoots.
pub const PLAIN_ITERATIONS: u32 = 2;

/// Power iterations for the spectral radius.
const POWER_ITERATIONS: usize = 60;

/// `ρ` is taken this much below the estimate's top, so the weights never
/// exceed those of the true radius by round-off (too large a `ρ` diverges).
const RADIUS_MARGIN: f64 = 1e-7;

/// The estimated spectral radius of one operator.
pub(crate) struct Chebyshev {
    pub key: (u64, u64),
    /// Spectral radius of `D⁻¹ W` over the free nodes.
    pub rho: f64,
}

impl Chebyshev {
    /// Estimates `ρ` for `op` (serial: a few dozen gathers, once per operator).
    pub fn new<T: Real>(model: &Model<T>, op: &Operator<T>) -> Self {
        let rho = spectral_radius(model, op);
        log::debug!("chebyshev: spectral radius {rho}");
        Self { key: op.key, rho }
    }

    /// The weight of iteration `k` (0-based) given the previous weight.
    pub fn omega(&self, k: u32, previous: f64) -> f64 {
        let r2 = self.rho * self.rho;
        match k.cmp(&PLAIN_ITERATIONS) {
            std::cmp::Ordering::Less => 1.0,
            std::cmp::Ordering::Equal => 2.0 / (2.0 - r2),
            std::cmp::Ordering::Greater => 4.0 / (4.0 - r2 * previous),
        }
    }
}

/// Largest eigenvalue of the Jacobi iteration `D⁻¹ W` restricted to free
/// nodes (pinned ones are held at zero). `D⁻¹ W` is similar to the symmetric
/// `D^{-1/2} W D^{-1/2}` with non-negative entries, so its top eigenvalue is
/// the spectral radius, its eigenvector is smooth (a start of all ones is
/// close to it), and the Rayleigh quotient `vᵀWv / vᵀDv` converges
/// quadratically faster than the iterate itself.
fn spectral_radius<T: Real>(model: &Model<T>, op: &Operator<T>) -> f64 {
    let n = model.node_count();
    let free: Vec<bool> = (0..n).map(|i| model.node_inv_mass[i] > T::ZERO).collect();
    let mut v = Vec3s::<T>::zeros(n);
    for (i, _) in free.iter().enumerate().filter(|(_, f)| **f) {
        // A smooth start with every component, so no mode is missing by symmetry.
        let s = T::from_f64(1.0 + 1e-3 * (i % 7) as f64);
        (v.x[i], v.y[i], v.z[i]) = (s, s, s);
    }
    let mut wv = Vec3s::<T>::zeros(n);
    let mut rho = 0.0f64;
    for _ in 0..POWER_ITERATIONS {
        {
            let [x, y, z] = wv.components_mut();
            op.gather_linear(0..n, &v, [x, y, z]);
        }
        let (mut num, mut den) = (0.0f64, 0.0f64);
        for i in (0..n).filter(|&i| free[i]) {
            let d = op.diag[i].to_f64();
            for (a, b) in v.get(i).into_iter().zip(wv.get(i)) {
                num += a * b;
                den += d * a * a;
            }
        }
        if !(den > 0.0 && num.is_finite()) {
            break;
        }
        rho = num / den;
        // Next iterate D⁻¹ W v, normalised to keep f32 in range.
        let mut scale = 0.0f64;
        for i in (0..n).filter(|&i| free[i]) {
            let d = op.diag[i];
            let p = [wv.x[i] / d, wv.y[i] / d, wv.z[i] / d];
            (v.x[i], v.y[i], v.z[i]) = (p[0], p[1], p[2]);
            scale = scale.max(p.iter().map(|c| c.to_f64().abs()).fold(0.0, f64::max));
        }
        if !(scale > 0.0 && scale.is_finite()) {
            break;
        }
        let inv = T::from_f64(1.0 / scale);
        for c in v.components_mut() {
            c.iter_mut().for_each(|a| *a *= inv);
        }
    }
    // Gershgorin: no eigenvalue exceeds the largest row sum of D⁻¹ W.
    let mut row = vec![0.0f64; n];
    model.springs.for_each(|a, b, k, _, c| {
        let w = op.beta * c.to_f64() + op.beta * op.beta * k.to_f64();
        if free[a] && free[b] {
            row[a] += w;
            row[b] += w;
        }
    });
    let bound = (0..n).filter(|&i| free[i]).map(|i| row[i] / op.diag[i].to_f64()).fold(0.0, f64::max);
    (rho.min(bound) - RADIUS_MARGIN).clamp(0.0, 1.0 - 1e-12)
}
