//! The stiffest mode of a model: `ω_max` by power iteration on `M⁻¹K`, the
//! Gershgorin bound, and the modal damping ratio of that mode.
//!
//! `K` is the tangent stiffness of the springs at given positions: per spring
//! `k uuᵀ + k max(0, 1 − L/l) (I − uuᵀ)`, which at rest (`l = L`) is the
//! `k uuᵀ` of the spring model. The geometric term is clamped at zero (a compressed
//! spring's negative transverse stiffness lowers frequencies, it never raises
//! the largest one), so `K` is positive semi-definite and so is `M⁻¹K` in the
//! mass inner product. Pinned nodes (inverse mass 0) are constrained and do
//! not take part.

use crate::model::SpringList;
use crate::{Model, Real, Vec3s};

/// The stiffest mode of a model at given positions.
#[derive(Clone, Debug, PartialEq)]
pub struct Spectrum {
    /// Largest angular frequency in rad/s: the Rayleigh quotient of the power
    /// iteration on `M⁻¹K` (a lower bound that converges to the sharp value).
    pub w_max: f64,
    /// Gershgorin upper bound on `ω_max`, rad/s: `sqrt(max_i 2 Σ_j k_ij / m_i)`.
    pub w_gershgorin: f64,
    /// Damping ratio of the top mode: `ζ = vᵀDv / (2 ω_max vᵀMv)`, with
    /// `D = Σ c uuᵀ` the dashpots' damping matrix. (Air drag is left out: it
    /// is applied exactly, `v *= exp(−drag dt)`, and only ever contracts.)
    pub zeta: f64,
    /// Largest damping rate of the dashpots, 1/s: power iteration on `M⁻¹D`.
    /// In an overdamped model this mode, not the stiffest one, limits the step.
    pub damping_rate: f64,
    /// Angular frequency of that most-damped mode, rad/s (`sqrt(dᵀKd / dᵀMd)`).
    pub damping_w: f64,
    /// The top mode shape, metres per node (n x 3), scaled to a largest node
    /// displacement of 1; zero at pinned nodes.
    pub mode: Vec<[f64; 3]>,
    /// Power iterations run.
    pub iterations: usize,
}

/// Settings of the power iteration.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PowerIteration {
    /// Most iterations. Default 400.
    pub max_iterations: usize,
    /// Stop once the Rayleigh quotient changes by less than this, relatively,
    /// over 10 iterations. Default 1e-7.
    pub tolerance: f64,
}

impl Default for PowerIteration {
    fn default() -> Self {
        Self { max_iterations: 400, tolerance: 1e-7 }
    }
}

/// Per-spring tangent data at given positions, in f64.
struct Tangent {
    a: Vec<u32>,
    b: Vec<u32>,
    /// Unit direction a → b.
    u: Vec<[f64; 3]>,
    /// Axial stiffness `k`, N/m.
    k: Vec<f64>,
    /// Transverse (geometric) stiffness `k max(0, 1 − L/l)`, N/m.
    g: Vec<f64>,
    /// Dashpot, N·s/m.
    c: Vec<f64>,
}

impl Tangent {
    fn new<T: Real>(list: &SpringList<T>, pos: &Vec3s<T>) -> Self {
        let s = list.len();
        let mut t = Tangent {
            a: list.a.clone(),
            b: list.b.clone(),
            u: Vec::with_capacity(s),
            k: Vec::with_capacity(s),
            g: Vec::with_capacity(s),
            c: Vec::with_capacity(s),
        };
        for i in 0..s {
            let (p, q) = (pos.get(list.a[i] as usize), pos.get(list.b[i] as usize));
            let d = [q[0] - p[0], q[1] - p[1], q[2] - p[2]];
            let l = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
            let k = list.k[i].to_f64();
            // A zero-length spring has no direction: leave it out (u = 0).
            let (u, g) = if l > 0.0 && l.is_finite() {
                ([d[0] / l, d[1] / l, d[2] / l], k * (1.0 - list.rest[i].to_f64() / l).max(0.0))
            } else {
                ([0.0; 3], 0.0)
            };
            t.u.push(u);
            t.k.push(k);
            t.g.push(g);
            t.c.push(list.c[i].to_f64());
        }
        t
    }

    /// `out = K w` (stiffness, positive semi-definite) or `out = D w`
    /// (dashpots), spring by spring.
    fn apply(&self, damping: bool, w: &[[f64; 3]], out: &mut [[f64; 3]]) {
        out.iter_mut().for_each(|o| *o = [0.0; 3]);
        for s in 0..self.a.len() {
            let (a, b) = (self.a[s] as usize, self.b[s] as usize);
            let d = [w[a][0] - w[b][0], w[a][1] - w[b][1], w[a][2] - w[b][2]];
            let u = self.u[s];
            let ud = u[0] * d[0] + u[1] * d[1] + u[2] * d[2];
            let (g, kg) = if damping { (0.0, self.c[s]) } else { (self.g[s], self.k[s] - self.g[s]) };
            for c in 0..3 {
                let t = g * d[c] + kg * ud * u[c];
                out[a][c] += t;
                out[b][c] -= t;
            }
        }
    }

    /// `vᵀ D v` (dashpots) or `vᵀ K v` (stiffness).
    fn form(&self, damping: bool, v: &[[f64; 3]]) -> f64 {
        (0..self.a.len())
            .map(|s| {
                let (a, b) = (self.a[s] as usize, self.b[s] as usize);
                let u = self.u[s];
                let d = [v[a][0] - v[b][0], v[a][1] - v[b][1], v[a][2] - v[b][2]];
                let ud = u[0] * d[0] + u[1] * d[1] + u[2] * d[2];
                if damping {
                    self.c[s] * ud * ud
                } else {
                    let dd = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
                    self.g[s] * dd + (self.k[s] - self.g[s]) * ud * ud
                }
            })
            .sum()
    }
}

/// A deterministic pseudo-random number in [-1, 1) (SplitMix64), for start vectors and perturbations.
pub(crate) fn splitmix(state: &mut u64) -> f64 {
    *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^= z >> 31;
    (z >> 11) as f64 / (1u64 << 52) as f64 - 1.0
}

/// Gershgorin bound on `ω_max`, rad/s: `sqrt(max_i 2 Σ_j k_ij / m_i)` over free nodes.
///
/// Cheap (one pass over the springs) and never below the sharp value at rest.
pub fn gershgorin<T: Real>(model: &Model<T>) -> f64 {
    let list = model.springs.as_list();
    gershgorin_list(model, &list)
}

fn gershgorin_list<T: Real>(model: &Model<T>, list: &SpringList<T>) -> f64 {
    let n = model.node_count();
    let mut sum = vec![0.0f64; n];
    for s in 0..list.len() {
        let k = list.k[s].to_f64();
        sum[list.a[s] as usize] += k;
        sum[list.b[s] as usize] += k;
    }
    (0..n).map(|i| 2.0 * sum[i] * model.node_inv_mass[i].to_f64()).fold(0.0, f64::max).sqrt()
}

/// The stiffest mode of `model` at positions `pos` (usually the rest state),
/// and its most damped one.
///
/// Power iteration on the symmetric form `M^{-1/2} K M^{-1/2}` (same
/// eigenvalues as `M⁻¹K`), and likewise on `M⁻¹D`, from a fixed pseudo-random
/// start, so results are reproducible. Returns `w_max = 0` for a model with
/// no free, sprung node.
pub fn spectrum<T: Real>(model: &Model<T>, pos: &Vec3s<T>, settings: PowerIteration) -> Spectrum {
    let list = model.springs.as_list();
    let tangent = Tangent::new(&list, pos);
    let w_gershgorin = gershgorin_list(model, &list);
    let sqrt_inv: Vec<f64> = model.node_inv_mass.iter().map(|m| m.to_f64().max(0.0).sqrt()).collect();
    let (lambda, mode, iterations) = power(&tangent, false, &sqrt_inv, settings);
    let mass_form = |v: &[[f64; 3]]| -> f64 {
        (0..v.len())
            .filter(|&i| sqrt_inv[i] > 0.0)
            .map(|i| model.node_mass[i] * (v[i][0].powi(2) + v[i][1].powi(2) + v[i][2].powi(2)))
            .sum()
    };
    let w_max = lambda.max(0.0).sqrt();
    let vmv = mass_form(&mode);
    let rate = if vmv > 0.0 { tangent.form(true, &mode) / vmv } else { 0.0 };
    let zeta = if w_max > 0.0 { rate / (2.0 * w_max) } else { 0.0 };
    let (damping_rate, damping_w) = if tangent.c.iter().any(|&c| c > 0.0) {
        let (mu, dmode, _) = power(&tangent, true, &sqrt_inv, settings);
        let dmd = mass_form(&dmode);
        let w2 = if dmd > 0.0 { tangent.form(false, &dmode) / dmd } else { 0.0 };
        (mu.max(0.0), w2.max(0.0).sqrt())
    } else {
        (0.0, 0.0)
    };
    let peak = mode.iter().map(|p| (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt()).fold(0.0, f64::max);
    let mode = if peak > 0.0 { mode.iter().map(|p| p.map(|c| c / peak)).collect() } else { mode };
    Spectrum { w_max, w_gershgorin, zeta, damping_rate, damping_w, mode, iterations }
}

/// Power iteration on `M^{-1/2} K M^{-1/2}` (or with `D`): the largest
/// eigenvalue (Rayleigh quotient), its mode in displacements `M^{-1/2} z`,
/// and the iterations run.
fn power(t: &Tangent, damping: bool, sqrt_inv: &[f64], settings: PowerIteration) -> (f64, Vec<[f64; 3]>, usize) {
    let n = sqrt_inv.len();
    let mut seed = 0x5EED_u64;
    let mut z: Vec<[f64; 3]> = (0..n)
        .map(|i| {
            let r = [splitmix(&mut seed), splitmix(&mut seed), splitmix(&mut seed)];
            if sqrt_inv[i] > 0.0 { r } else { [0.0; 3] }
        })
        .collect();
    let mut w = vec![[0.0; 3]; n];
    let mut kw = vec![[0.0; 3]; n];
    let norm = |z: &[[f64; 3]]| z.iter().map(|p| p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sum::<f64>().sqrt();
    let mut history = Vec::with_capacity(settings.max_iterations + 1);
    let (mut iterations, mut lambda) = (0, 0.0);
    for it in 0..settings.max_iterations.max(1) {
        let nz = norm(&z);
        if !(nz > 0.0 && nz.is_finite()) {
            break;
        }
        for i in 0..n {
            for c in 0..3 {
                z[i][c] /= nz;
                w[i][c] = z[i][c] * sqrt_inv[i];
            }
        }
        t.apply(damping, &w, &mut kw);
        // Bz = M^{-1/2} K M^{-1/2} z; the Rayleigh quotient z·Bz (|z| = 1).
        let mut rq = 0.0;
        for i in 0..n {
            for c in 0..3 {
                let bz = kw[i][c] * sqrt_inv[i];
                rq += z[i][c] * bz;
                z[i][c] = bz;
            }
        }
        lambda = rq;
        history.push(rq);
        iterations = it + 1;
        if it >= 10 && (rq - history[it - 10]).abs() <= settings.tolerance * rq.abs() {
            break;
        }
    }
    (lambda, w, iterations)
}
