//! Anderson acceleration of the local/global fixed-point iteration.
//!
//! Plain projective iterations converge linearly and slowly for stiff
//! springs (tens of iterations to halve the error on the benchmark cloth).
//! Anderson acceleration (type II, window `m`) replaces each new iterate
//! `g_k = G(x_k)` by the combination of the last `m + 1` that best cancels
//! their residuals `f = G(x) − x`:
//!
//! `γ = argmin ‖f_k − ΔF γ‖`, `x_{k+1} = g_k − ΔG γ`,
//!
//! with `ΔF`, `ΔG` the differences of successive residuals and iterates.
//! The least-squares problem is `m x m` (normal equations in f64, lightly
//! regularised); its dot products are summed per block in block order, so
//! threaded runs give the same bits as serial ones. When a residual grows
//! past the last one the window restarts (a plain step), which keeps the
//! iteration from following a bad extrapolation.

use super::sums::BlockSums;
use crate::backend::{Backend, Block, Out};
use crate::lincomb::dot;
use crate::{ActiveSet, Real, Vec3s};

/// Most differences kept.
pub const WINDOW: usize = 5;

/// Relative Tikhonov regularisation of the normal equations.
const REGULARISATION: f64 = 1e-10;

/// A residual this many times larger than the last restarts the window.
const RESTART_GROWTH: f64 = 1.0;

/// Anderson acceleration state for one step's iterations.
#[derive(Default)]
pub(crate) struct Anderson<T> {
    /// The current iterate's image `g_k` and residual `f_k`, written by the caller.
    pub g: Vec3s<T>,
    pub f: Vec3s<T>,
    g_prev: Vec3s<T>,
    f_prev: Vec3s<T>,
    df: Vec<Vec3s<T>>,
    dg: Vec<Vec3s<T>>,
    /// Differences stored (at most WINDOW) and the ring slot of the newest.
    count: usize,
    newest: usize,
    has_prev: bool,
    /// Gram matrix of the stored ΔF (by ring slot).
    gram: [[f64; WINDOW]; WINDOW],
    last_norm: f64,
    partial: BlockSums<{ 2 * WINDOW + 2 }>,
}

impl<T: Real> Anderson<T> {
    /// Sizes the buffers and forgets the last step.
    pub fn start(&mut self, n: usize) {
        for f in [&mut self.g, &mut self.f, &mut self.g_prev, &mut self.f_prev] {
            if f.len() != n {
                f.resize(n);
            }
        }
        if self.df.len() != WINDOW || self.df[0].len() != n {
            self.df = (0..WINDOW).map(|_| Vec3s::zeros(n)).collect();
            self.dg = (0..WINDOW).map(|_| Vec3s::zeros(n)).collect();
        }
        self.count = 0;
        self.has_prev = false;
        self.last_norm = f64::INFINITY;
    }

    /// Writes `x_{k+1}` into `out` from the `g` and `f` the caller filled in.
    /// Returns whether the step was accelerated (false: a plain step).
    pub fn step(&mut self, backend: &mut dyn Backend<T>, active: &ActiveSet, out: &mut Vec3s<T>) -> bool {
        // 1. The new differences (into the next ring slot) and the dot products
        //    ⟨ΔF_new, ΔF_i⟩, ⟨ΔF_i, f⟩ over stored i, and ‖f‖².
        let slot = if self.count == 0 { 0 } else { (self.newest + 1) % WINDOW };
        let stored = if self.has_prev { (self.count + 1).min(WINDOW) } else { 0 };
        let slots: [usize; WINDOW] = std::array::from_fn(|j| (slot + WINDOW - j) % WINDOW);
        {
            let (g, f, gp, fp) = (&self.g, &self.f, &self.g_prev, &self.f_prev);
            let has_prev = self.has_prev;
            // The new slot is written; the others are only read.
            let mut by_slot: [Option<&Vec3s<T>>; WINDOW] = [None; WINDOW];
            let mut new_df = None;
            for (i, d) in self.df.iter_mut().enumerate() {
                if i == slot {
                    new_df = Some(Out::new(d));
                } else {
                    by_slot[i] = Some(&*d);
                }
            }
            let new_df = new_df.expect("slot < WINDOW");
            let new_dg = Out::new(&mut self.dg[slot]);
            let others: [Option<&Vec3s<T>>; WINDOW] =
                std::array::from_fn(|j| if j >= 1 && j < stored { by_slot[slots[j]] } else { None });
            let partial = &self.partial;
            backend.pass(active.nodes(), &|blk: &mut Block| {
                let r = blk.range();
                let mut acc = [0.0f64; 2 * WINDOW + 2];
                let [ndf, ndg] = blk.split([&new_df, &new_dg]);
                for c in 0..3 {
                    let (gc, fc) = (&super::super::comp(g, c)[r.clone()], &super::super::comp(f, c)[r.clone()]);
                    if has_prev {
                        let (gpc, fpc) = (&super::super::comp(gp, c)[r.clone()], &super::super::comp(fp, c)[r.clone()]);
                        for k in 0..r.len() {
                            ndf[c][k] = fc[k] - fpc[k];
                            ndg[c][k] = gc[k] - gpc[k];
                        }
                        acc[0] += dot(ndf[c], ndf[c]);
                        acc[WINDOW] += dot(ndf[c], fc);
                        for (j, d) in others.iter().enumerate() {
                            let Some(d) = d else { continue };
                            let dc = &super::super::comp(d, c)[r.clone()];
                            acc[j] += dot(ndf[c], dc);
                            acc[WINDOW + j] += dot(dc, fc);
                        }
                    }
                    acc[2 * WINDOW] += dot(fc, fc);
                }
                partial.push(r.start, acc);
            });
        }
        let s = self.partial.take();
        let norm = s[2 * WINDOW];
        if self.has_prev {
            self.newest = slot;
            self.count = stored;
            // Gram row of the new slot against every stored one (slots[j], j = 0 is itself).
            for j in 0..stored {
                let (a, b) = (slots[0], slots[j]);
                self.gram[a][b] = s[j];
                self.gram[b][a] = s[j];
            }
        }
        // Restart on growth: keep only the newest difference out of the solve.
        let grew = norm > RESTART_GROWTH * self.last_norm;
        self.last_norm = norm;
        let m = if grew || !self.has_prev { 0 } else { self.count };
        let gamma = if m > 0 { solve(&self.gram, &slots[..m], &s[WINDOW..WINDOW + m]) } else { None };
        if grew {
            self.count = 0;
        }

        // 2. x_{k+1} = g − Σ γ_j ΔG_j.
        {
            let g = &self.g;
            let dgs: [&Vec3s<T>; WINDOW] = std::array::from_fn(|j| &self.dg[slots[j]]);
            let dgs = &dgs[..m];
            let xo = Out::new(out);
            let gamma = gamma.unwrap_or([0.0; WINDOW]);
            let coef: [T; WINDOW] = std::array::from_fn(|j| T::from_f64(gamma[j]));
            let accelerated = gamma.iter().any(|&v| v != 0.0);
            backend.pass(active.nodes(), &|blk: &mut Block| {
                let r = blk.range();
                let [o] = blk.split([&xo]);
                for (c, oc) in o.into_iter().enumerate() {
                    oc.copy_from_slice(&super::super::comp(g, c)[r.clone()]);
                    if accelerated {
                        for (j, d) in dgs.iter().enumerate() {
                            let dc = &super::super::comp(d, c)[r.clone()];
                            for (ov, dv) in oc.iter_mut().zip(dc) {
                                *ov -= coef[j] * *dv;
                            }
                        }
                    }
                }
            });
        }
        std::mem::swap(&mut self.g, &mut self.g_prev);
        std::mem::swap(&mut self.f, &mut self.f_prev);
        self.has_prev = true;
        m > 0 && gamma.is_some()
    }
}

/// `γ` solving the regularised normal equations on the slots `use_slots`
/// with right-hand side `rhs` (by position in `use_slots`); None when singular.
#[allow(clippy::needless_range_loop)] // dense Cholesky reads clearest with indices
fn solve(gram: &[[f64; WINDOW]; WINDOW], use_slots: &[usize], rhs: &[f64]) -> Option<[f64; WINDOW]> {
    let m = use_slots.len();
    let mut a = [[0.0f64; WINDOW]; WINDOW];
    let mut b = [0.0f64; WINDOW];
    let trace: f64 = (0..m).map(|i| gram[use_slots[i]][use_slots[i]]).sum();
    if !(trace > 0.0 && trace.is_finite()) {
        return None;
    }
    for i in 0..m {
        for j in 0..m {
            a[i][j] = gram[use_slots[i]][use_slots[j]];
        }
        a[i][i] += REGULARISATION * trace;
        b[i] = rhs[i];
    }
    // Cholesky in place (the matrix is symmetric positive definite after regularisation).
    for j in 0..m {
        let mut d = a[j][j];
        for k in 0..j {
            d -= a[j][k] * a[j][k];
        }
        if d.is_nan() || d <= 0.0 {
            return None;
        }
        let d = d.sqrt();
        a[j][j] = d;
        for i in j + 1..m {
            let mut s = a[i][j];
            for k in 0..j {
                s -= a[i][k] * a[j][k];
            }
            a[i][j] = s / d;
        }
    }
    for i in 0..m {
        let mut s = b[i];
        for k in 0..i {
            s -= a[i][k] * b[k];
        }
        b[i] = s / a[i][i];
    }
    for i in (0..m).rev() {
        let mut s = b[i];
        for k in i + 1..m {
            s -= a[k][i] * b[k];
        }
        b[i] = s / a[i][i];
    }
    b.iter().all(|v| v.is_finite()).then_some(b)
}
