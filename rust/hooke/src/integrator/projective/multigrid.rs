// Long: one V-cycle solver; its grids, transfer operators and smoother only make sense together.
//! The `multigrid` global solve (regular grids): one geometric V-cycle per
//! local/global iteration instead of a sparse factor of the whole cloth.
//!
//! A direct solve of the 200x200 cloth costs about 8 ms (4 M factor values)
//! and of the 700x500 one about 130 ms (50 M), and Jacobi needs hundreds of
//! sweeps for the smooth modes at a frame-sized step; a V-cycle costs a few
//! fine-grid gathers and reaches every mode. Levels halve the grid in both
//! directions (node-centred, bilinear prolongation `P`, restriction `Pᵀ`,
//! Galerkin coarse matrices `Pᵀ A P`, so every level is symmetric positive
//! definite), down to a few thousand nodes, which are factored (faer). Each
//! level is smoothed by one damped Jacobi sweep before and after its coarse
//! correction; the fine level applies `A` by the operator's stencil, the
//! coarse ones by their assembled rows. Everything is a per-row gather over
//! blocks, so threads give the same bits as serial runs, and the V-cycle is
//! a fixed linear map: Anderson acceleration sees a consistent fixed point.

use std::ops::Range;
use std::sync::Mutex;
use std::time::Instant;

use faer::sparse::Triplet;

use super::direct::{Factor, FactorError};
use super::operator::Operator;
use crate::backend::{Backend, Block, Out};
use crate::{ActiveSet, Model, Real, Vec3s};

/// Levels stop coarsening at this many nodes, which are factored.
pub const COARSEST_NODES: usize = 700;

/// Damped Jacobi weight of the smoother (`2/3` damps the upper half of a
/// 2-D Laplacian's spectrum by at least 1/3 a sweep).
const JACOBI_WEIGHT: f64 = 2.0 / 3.0;

/// A sparse matrix by rows.
#[derive(Clone, Debug, Default)]
struct Csr<T> {
    offsets: Vec<u32>,
    cols: Vec<u32>,
    vals: Vec<T>,
}

impl<T: Real> Csr<T> {
    fn rows(&self) -> usize {
        self.offsets.len() - 1
    }

    fn row(&self, i: usize) -> (&[u32], &[T]) {
        let (a, b) = (self.offsets[i] as usize, self.offsets[i + 1] as usize);
        (&self.cols[a..b], &self.vals[a..b])
    }

    /// An empty matrix with room for `rows` rows and `entries` entries, filled
    /// row by row ([`Csr::end_row`]): the 700x500 cloth's hierarchy makes
    /// millions of entries, and a vector per row spent as long in the
    /// allocator as in the sums.
    fn with_capacity(rows: usize, entries: usize) -> Self {
        let mut offsets = Vec::with_capacity(rows + 1);
        offsets.push(0);
        Csr { offsets, cols: Vec::with_capacity(entries), vals: Vec::with_capacity(entries) }
    }

    /// Closes the row the entries pushed since the last call form.
    fn end_row(&mut self) {
        self.offsets.push(self.cols.len() as u32);
    }

    /// From rows of (column, value) pairs, summing repeated columns (f64 accumulation).
    fn from_rows(rows: Vec<Vec<(u32, f64)>>) -> Self {
        let mut m: Csr<T> = Csr::with_capacity(rows.len(), rows.iter().map(Vec::len).sum());
        for mut r in rows {
            r.sort_by_key(|e| e.0);
            let mut last: Option<u32> = None;
            for (c, v) in r {
                if last == Some(c) {
                    let k = m.vals.len() - 1;
                    m.vals[k] = T::from_f64(m.vals[k].to_f64() + v);
                } else {
                    m.cols.push(c);
                    m.vals.push(T::from_f64(v));
                    last = Some(c);
                }
            }
            m.end_row();
        }
        m
    }

    /// `self · b` (b has `b_cols` columns).
    fn mul(&self, b: &Csr<T>, b_cols: usize) -> Csr<T> {
        let mut acc = vec![0.0f64; b_cols];
        let mut mark = vec![u32::MAX; b_cols];
        let mut touched: Vec<u32> = Vec::new();
        let mut m: Csr<T> = Csr::with_capacity(self.rows(), 0);
        for i in 0..self.rows() {
            touched.clear();
            let (ca, va) = self.row(i);
            for (&k, &a) in ca.iter().zip(va) {
                let (cb, vb) = b.row(k as usize);
                for (&j, &bv) in cb.iter().zip(vb) {
                    if mark[j as usize] != i as u32 {
                        mark[j as usize] = i as u32;
                        acc[j as usize] = 0.0;
                        touched.push(j);
                    }
                    acc[j as usize] += a.to_f64() * bv.to_f64();
                }
            }
            touched.sort_unstable();
            for &j in &touched {
                m.cols.push(j);
                m.vals.push(T::from_f64(acc[j as usize]));
            }
            m.end_row();
        }
        m
    }

    /// The transpose (the result has `cols` rows), by counting its rows' lengths first.
    fn transpose(&self, cols: usize) -> Csr<T> {
        let mut offsets = vec![0u32; cols + 1];
        for &j in &self.cols {
            offsets[j as usize + 1] += 1;
        }
        for j in 0..cols {
            offsets[j + 1] += offsets[j];
        }
        let mut next: Vec<u32> = offsets[..cols].to_vec();
        let (mut out_cols, mut vals) = (vec![0u32; self.cols.len()], vec![T::ZERO; self.cols.len()]);
        // Rows in increasing order, so each transposed row's columns come sorted.
        for i in 0..self.rows() {
            let (c, v) = self.row(i);
            for (&j, &x) in c.iter().zip(v) {
                let at = next[j as usize] as usize;
                out_cols[at] = i as u32;
                vals[at] = x;
                next[j as usize] += 1;
            }
        }
        Csr { offsets, cols: out_cols, vals }
    }

    fn bytes(&self) -> usize {
        4 * (self.offsets.len() + self.cols.len()) + size_of::<T>() * self.vals.len()
    }
}

/// A square matrix by diagonals: `out_i = Σ_d coef_d[i] v[i + d]`. The
/// coarse levels of a grid are grids too, so their Galerkin matrices have a
/// fixed set of index offsets (a 5x5 stencil): stored so, every product is
/// a few dozen contiguous runs the compiler vectorises, instead of a sparse
/// row walk with three scattered loads per entry.
#[derive(Clone, Debug, Default)]
struct Diagonals<T> {
    offsets: Vec<isize>,
    /// One coefficient per row and offset (0 where the row has no such entry).
    coef: Vec<Vec<T>>,
    n: usize,
}

impl<T: Real> Diagonals<T> {
    fn from_csr(a: &Csr<T>) -> Self {
        let n = a.rows();
        let mut offsets: Vec<isize> = Vec::new();
        for i in 0..n {
            for &j in a.row(i).0 {
                let d = j as isize - i as isize;
                if let Err(p) = offsets.binary_search(&d) {
                    offsets.insert(p, d);
                }
            }
        }
        let mut coef = vec![vec![T::ZERO; n]; offsets.len()];
        // Row i scatters into column i of the diagonal its entries lie on.
        #[allow(clippy::needless_range_loop)]
        for i in 0..n {
            let (cols, vals) = a.row(i);
            for (&j, &v) in cols.iter().zip(vals) {
                let d = j as isize - i as isize;
                let k = offsets.binary_search(&d).expect("collected above");
                coef[k][i] += v;
            }
        }
        Self { offsets, coef, n }
    }

    fn bytes(&self) -> usize {
        self.coef.len() * self.n * size_of::<T>()
    }

    /// `out = A v` at rows `rows`.
    fn apply(&self, rows: Range<usize>, v: &Vec3s<T>, out: [&mut [T]; 3]) {
        let [ox, oy, oz] = out;
        for o in [&mut *ox, &mut *oy, &mut *oz] {
            o.fill(T::ZERO);
        }
        for (d, c) in self.offsets.iter().zip(&self.coef) {
            // Rows whose column i + d exists.
            let lo = rows.start.max((-d).max(0) as usize);
            let hi = rows.end.min((self.n as isize - d.max(&0)) as usize);
            if lo >= hi {
                continue;
            }
            let (j0, j1) = ((lo as isize + d) as usize, (hi as isize + d) as usize);
            let (k0, k1) = (lo - rows.start, hi - rows.start);
            diagonal_run(
                [&mut ox[k0..k1], &mut oy[k0..k1], &mut oz[k0..k1]],
                &c[lo..hi],
                [&v.x[j0..j1], &v.y[j0..j1], &v.z[j0..j1]],
            );
        }
    }
}

crate::simd::multiversion! {
    /// `o += c v` along one diagonal.
    fn diagonal_run<T: Real>(o: [&mut [T]; 3], c: &[T], v: [&[T]; 3]) => diagonal_body
}

#[inline(always)]
fn diagonal_body<T: Real>(o: [&mut [T]; 3], c: &[T], v: [&[T]; 3]) {
    for (oc, vc) in o.into_iter().zip(v) {
        let n = oc.len();
        let (c, vc) = (&c[..n], &vc[..n]);
        for k in 0..n {
            oc[k] += c[k] * vc[k];
        }
    }
}

/// Bilinear prolongation weights of fine index `i` on a coarse axis of `nc` nodes.
fn axis_weights(i: usize, nc: usize) -> [(usize, f64); 2] {
    if i.is_multiple_of(2) {
        [(i / 2, 1.0), (0, 0.0)]
    } else if i.div_ceil(2) < nc {
        [((i - 1) / 2, 0.5), (i.div_ceil(2), 0.5)]
    } else {
        [((i - 1) / 2, 1.0), (0, 0.0)]
    }
}

/// The prolongation from a `(w+1)/2 x (h+1)/2` grid to a `w x h` one; rows
/// of `zero_rows` (pinned nodes) stay empty.
fn prolongation<T: Real>(w: usize, h: usize, zero_rows: &[bool]) -> (Csr<T>, usize, usize) {
    let (wc, hc) = (w.div_ceil(2), h.div_ceil(2));
    let mut p: Csr<T> = Csr::with_capacity(w * h, 4 * w * h);
    for j in 0..h {
        for i in 0..w {
            if !zero_rows.get(j * w + i).copied().unwrap_or(false) {
                let mut r = [(0u32, 0.0f64); 4];
                let mut len = 0;
                for (ic, wi) in axis_weights(i, wc) {
                    for (jc, wj) in axis_weights(j, hc) {
                        if wi * wj > 0.0 {
                            r[len] = ((jc * wc + ic) as u32, wi * wj);
                            len += 1;
                        }
                    }
                }
                let r = &mut r[..len];
                r.sort_unstable_by_key(|e| e.0);
                for &(c, v) in &*r {
                    p.cols.push(c);
                    p.vals.push(T::from_f64(v));
                }
            }
            p.end_row();
        }
    }
    (p, wc, hc)
}

/// One level of the hierarchy.
struct Level<T> {
    /// This level's matrix; None at the fine level, whose operator is the stencil.
    a: Option<Diagonals<T>>,
    /// `ω / D_i`: the damped Jacobi step (0 at pinned nodes).
    step: Vec<T>,
    /// Prolongation from the next coarser level (rows: this level's nodes).
    p: Csr<T>,
    /// Restriction to the next coarser level, `Pᵀ` (rows: its nodes).
    r: Csr<T>,
    /// Right-hand side, correction, scratch.
    b: Vec3s<T>,
    e: Vec3s<T>,
    t: Vec3s<T>,
}

/// The hierarchy of one operator.
pub(crate) struct Multigrid<T> {
    pub key: (u64, u64),
    levels: Vec<Level<T>>,
    coarsest: Mutex<Factor<T>>,
    coarsest_n: usize,
    pub factor_ms: f64,
    pub bytes: usize,
}

impl<T: Real> Multigrid<T> {
    /// Builds the levels of `op` on a `w x h` grid model.
    ///
    /// # Errors
    /// `FactorError` when the coarsest level cannot be factored.
    pub fn new(model: &Model<T>, op: &Operator<T>, w: usize, h: usize) -> Result<Self, FactorError> {
        let start = Instant::now();
        let n = w * h;
        let pinned: Vec<bool> = (0..n).map(|i| model.node_inv_mass[i] <= T::ZERO).collect();
        // The fine matrix, assembled only to form the coarse ones (once per
        // hierarchy; its rows pre-sized, which measured faster than laying
        // them end to end in one buffer).
        let mut degree = vec![1usize; n];
        model.springs.for_each(|a, b, _, _, _| {
            if !(pinned[a] || pinned[b]) {
                degree[a] += 1;
                degree[b] += 1;
            }
        });
        let mut rows: Vec<Vec<(u32, f64)>> = (0..n)
            .map(|i| {
                let mut r = Vec::with_capacity(degree[i]);
                r.push((i as u32, if pinned[i] { 1.0 } else { op.diag[i].to_f64() }));
                r
            })
            .collect();
        let beta = op.beta;
        model.springs.for_each(|a, b, k, _, c| {
            if !(pinned[a] || pinned[b]) {
                let wt = beta * c.to_f64() + beta * beta * k.to_f64();
                rows[a].push((b as u32, -wt));
                rows[b].push((a as u32, -wt));
            }
        });
        let mut a: Csr<T> = Csr::from_rows(rows);
        let mut levels = Vec::new();
        let (mut lw, mut lh) = (w, h);
        let mut zero_rows = pinned.clone();
        let mut fine = true;
        let mut bytes = 0;
        while lw * lh > COARSEST_NODES && lw >= 3 && lh >= 3 {
            let (p, wc, hc) = prolongation::<T>(lw, lh, &zero_rows);
            let nc = wc * hc;
            let r = p.transpose(nc);
            let coarse = r.mul(&a.mul(&p, nc), nc);
            let nl = lw * lh;
            let step = (0..nl)
                .map(|i| {
                    if zero_rows[i] {
                        T::ZERO
                    } else {
                        let (c, v) = a.row(i);
                        let d = c.iter().zip(v).find(|(j, _)| **j as usize == i).map_or(1.0, |(_, d)| d.to_f64());
                        T::from_f64(JACOBI_WEIGHT / d)
                    }
                })
                .collect();
            let level = Level {
                a: if fine { None } else { Some(Diagonals::from_csr(&a)) },
                step,
                p,
                r,
                b: Vec3s::zeros(nl),
                e: Vec3s::zeros(nl),
                t: Vec3s::zeros(nl),
            };
            bytes +=
                level.p.bytes() + level.r.bytes() + level.a.as_ref().map_or(0, |m| m.bytes()) + 9 * nl * size_of::<T>();
            levels.push(level);
            a = coarse;
            (lw, lh) = (wc, hc);
            zero_rows = vec![false; nc];
            fine = false;
        }
        let nc = lw * lh;
        let mut lower = Vec::with_capacity(a.cols.len());
        for i in 0..nc {
            let (c, v) = a.row(i);
            for (&j, &x) in c.iter().zip(v) {
                if j as usize <= i {
                    lower.push(Triplet::new(i as u32, j, x));
                }
            }
        }
        let coarsest = Factor::new(&format!("multigrid coarsest level ({lw}x{lh})"), nc, &lower)?;
        bytes += coarsest.bytes();
        log::debug!("multigrid: {} levels above a {lw}x{lh} factor", levels.len());
        Ok(Self {
            key: op.key,
            levels,
            coarsest: Mutex::new(coarsest),
            coarsest_n: nc,
            factor_ms: start.elapsed().as_secs_f64() * 1e3,
            bytes,
        })
    }

    /// One V-cycle for `A Δ = r` (`r` at the active fine nodes), leaving Δ
    /// for [`Multigrid::write_step`].
    pub fn cycle(&mut self, op: &Operator<T>, backend: &mut dyn Backend<T>, active: &ActiveSet, r: &Vec3s<T>) {
        let depth = self.levels.len();
        if depth == 0 {
            // The whole grid is the coarsest level.
            let mut f = self.coarsest.lock().unwrap_or_else(|e| e.into_inner());
            let n = self.coarsest_n;
            for (c, comp) in r.components().into_iter().enumerate() {
                f.rhs[c * n..(c + 1) * n].copy_from_slice(&comp[..n]);
            }
            f.solve();
            return;
        }
        // Down: smooth from zero, residual, restrict.
        for l in 0..depth {
            let whole = 0..self.levels[l].step.len();
            let ranges: &[Range<usize>] = if l == 0 { active.nodes() } else { std::slice::from_ref(&whole) };
            let (head, tail) = self.levels.split_at_mut(l + 1);
            let lv = &mut head[l];
            let b: &Vec3s<T> = if l == 0 { r } else { &lv.b };
            {
                let (step, eo) = (&lv.step, Out::new(&mut lv.e));
                backend.pass(ranges, &|blk: &mut Block| {
                    let rg = blk.range();
                    let [e] = blk.split([&eo]);
                    for (ec, bc) in e.into_iter().zip(b.range(rg.clone())) {
                        for ((ev, bv), s) in ec.iter_mut().zip(bc).zip(&step[rg.clone()]) {
                            *ev = *bv * *s;
                        }
                    }
                });
            }
            {
                let (a, e, to) = (&lv.a, &lv.e, Out::new(&mut lv.t));
                backend.pass(ranges, &|blk: &mut Block| {
                    let rg = blk.range();
                    let [[tx, ty, tz]] = blk.split([&to]);
                    apply(op, a.as_ref(), rg.clone(), e, [&mut *tx, &mut *ty, &mut *tz]);
                    for (tc, bc) in [tx, ty, tz].into_iter().zip(b.range(rg)) {
                        for (tv, bv) in tc.iter_mut().zip(bc) {
                            *tv = *bv - *tv;
                        }
                    }
                });
            }
            // Restrict into the next level's right-hand side (or the factor's).
            let (rr, t) = (&lv.r, &lv.t);
            if l + 1 < depth {
                let next = &mut tail[0];
                let bo = Out::new(&mut next.b);
                let nn = next.step.len();
                backend.pass(std::slice::from_ref(&(0..nn)), &|blk: &mut Block| {
                    let rg = blk.range();
                    let [bb] = blk.split([&bo]);
                    gather_rows(rr, rg, t, bb);
                });
            } else {
                let mut f = self.coarsest.lock().unwrap_or_else(|e| e.into_inner());
                let n = self.coarsest_n;
                // The factor's right-hand side is one n x 3 column-major buffer.
                let (cx, rest) = f.rhs.split_at_mut(n);
                let (cy, cz) = rest.split_at_mut(n);
                gather_rows(rr, 0..n, t, [cx, cy, cz]);
                f.solve();
            }
        }
        // Up: prolong the coarse correction, smooth once more.
        for l in (0..depth).rev() {
            let whole = 0..self.levels[l].step.len();
            let ranges: &[Range<usize>] = if l == 0 { active.nodes() } else { std::slice::from_ref(&whole) };
            let (head, tail) = self.levels.split_at_mut(l + 1);
            let lv = &mut head[l];
            let guard;
            let coarse: [&[T]; 3] = if l + 1 < depth {
                let c = &tail[0].e;
                [&c.x[..], &c.y[..], &c.z[..]]
            } else {
                guard = self.coarsest.lock().unwrap_or_else(|e| e.into_inner());
                let n = self.coarsest_n;
                [&guard.rhs[..n], &guard.rhs[n..2 * n], &guard.rhs[2 * n..3 * n]]
            };
            {
                let (p, eo) = (&lv.p, Out::new(&mut lv.e));
                backend.pass(ranges, &|blk: &mut Block| {
                    let rg = blk.range();
                    let [e] = blk.split([&eo]);
                    for (k, i) in rg.enumerate() {
                        let (cols, vals) = p.row(i);
                        for c in 0..3 {
                            let mut s = T::ZERO;
                            for (&j, &v) in cols.iter().zip(vals) {
                                s += v * coarse[c][j as usize];
                            }
                            e[c][k] += s;
                        }
                    }
                });
            }
            let b: &Vec3s<T> = if l == 0 { r } else { &lv.b };
            {
                let (a, step, e, to) = (&lv.a, &lv.step, &lv.e, Out::new(&mut lv.t));
                backend.pass(ranges, &|blk: &mut Block| {
                    let rg = blk.range();
                    let [[tx, ty, tz]] = blk.split([&to]);
                    apply(op, a.as_ref(), rg.clone(), e, [&mut *tx, &mut *ty, &mut *tz]);
                    for (c, tc) in [tx, ty, tz].into_iter().enumerate() {
                        let (bc, ec) = (&super::super::comp(b, c)[rg.clone()], &super::super::comp(e, c)[rg.clone()]);
                        for k in 0..tc.len() {
                            tc[k] = ec[k] + step[rg.start + k] * (bc[k] - tc[k]);
                        }
                    }
                });
            }
            std::mem::swap(&mut lv.e, &mut lv.t);
        }
    }

    /// `g = x + Δ` and `f = Δ` over fine `nodes`, with Δ the last cycle's correction.
    pub fn write_step(&self, nodes: Range<usize>, x: [&[T]; 3], g: [&mut [T]; 3], f: [&mut [T]; 3]) {
        let guard;
        let delta: [&[T]; 3] = match self.levels.first() {
            Some(l0) => {
                let e = &l0.e;
                [&e.x[nodes.clone()], &e.y[nodes.clone()], &e.z[nodes.clone()]]
            }
            None => {
                guard = self.coarsest.lock().unwrap_or_else(|e| e.into_inner());
                let n = self.coarsest_n;
                let r = nodes.clone();
                [
                    &guard.rhs[r.start..r.end],
                    &guard.rhs[n + r.start..n + r.end],
                    &guard.rhs[2 * n + r.start..2 * n + r.end],
                ]
            }
        };
        for (((gc, fc), xc), dc) in g.into_iter().zip(f).zip(x).zip(delta) {
            fc.copy_from_slice(dc);
            for k in 0..gc.len() {
                gc[k] = xc[k] + dc[k];
            }
        }
    }
}

/// `out = A e` at rows `rows`: the stencil at the fine level (`a` None), assembled rows above it.
fn apply<T: Real>(op: &Operator<T>, a: Option<&Diagonals<T>>, rows: Range<usize>, e: &Vec3s<T>, out: [&mut [T]; 3]) {
    match a {
        None => {
            let [ox, oy, oz] = out;
            op.gather_linear_diff(rows.clone(), e, [&mut *ox, &mut *oy, &mut *oz]);
            // A e = M e − Σ w (e_j − e_i).
            for (c, oc) in [ox, oy, oz].into_iter().enumerate() {
                let ec = &super::super::comp(e, c)[rows.clone()];
                let m = &op.mass[rows.clone()];
                for k in 0..oc.len() {
                    oc[k] = m[k] * ec[k] - oc[k];
                }
            }
        }
        Some(a) => a.apply(rows, e, out),
    }
}

/// `out_i = Σ_j m_ij v_j` for the rows `rows` of `m`.
fn gather_rows<T: Real>(m: &Csr<T>, rows: Range<usize>, v: &Vec3s<T>, out: [&mut [T]; 3]) {
    let [ox, oy, oz] = out;
    for (k, i) in rows.enumerate() {
        let (cols, vals) = m.row(i);
        let (mut sx, mut sy, mut sz) = (T::ZERO, T::ZERO, T::ZERO);
        for (&j, &w) in cols.iter().zip(vals) {
            let j = j as usize;
            sx += w * v.x[j];
            sy += w * v.y[j];
            sz += w * v.z[j];
        }
        (ox[k], oy[k], oz[k]) = (sx, sy, sz);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dense(m: &Csr<f64>, cols: usize) -> Vec<Vec<f64>> {
        (0..m.rows())
            .map(|i| {
                let mut r = vec![0.0; cols];
                let (c, v) = m.row(i);
                for (&j, &x) in c.iter().zip(v) {
                    r[j as usize] += x;
                }
                r
            })
            .collect()
    }

    #[test]
    fn products_and_transposes_match_dense_ones() {
        // A 5x5 grid's prolongation from 3x3, with one empty (pinned) row, and
        // a matrix with repeated entries summed on assembly.
        let mut pinned = vec![false; 25];
        pinned[7] = true;
        let (p, wc, hc) = prolongation::<f64>(5, 5, &pinned);
        assert_eq!((wc, hc), (3, 3));
        let pd = dense(&p, 9);
        assert!(pd[7].iter().all(|&x| x == 0.0));
        // Every other row's weights sum to one (bilinear interpolation).
        for (i, r) in pd.iter().enumerate().filter(|(i, _)| *i != 7) {
            assert!((r.iter().sum::<f64>() - 1.0).abs() < 1e-15, "row {i}");
        }
        let rows: Vec<Vec<(u32, f64)>> = (0..25u32)
            .map(|i| vec![(i, 4.0 + i as f64), ((i + 5) % 25, -1.0), ((i + 5) % 25, -0.5), ((i * 7) % 25, 0.25)])
            .collect();
        let a = Csr::<f64>::from_rows(rows);
        let ad = dense(&a, 25);
        assert_eq!(ad[3][8], -1.5);
        let ap = dense(&a.mul(&p, 9), 9);
        let r = p.transpose(9);
        let rd = dense(&r, 25);
        for i in 0..25 {
            for j in 0..9 {
                assert_eq!(rd[j][i], pd[i][j]);
                let want: f64 = (0..25).map(|k| ad[i][k] * pd[k][j]).sum();
                assert!((ap[i][j] - want).abs() < 1e-12, "({i}, {j})");
            }
        }
        // Rows come out with sorted, distinct columns.
        for m in [&a, &p, &r, &a.mul(&p, 9)] {
            for i in 0..m.rows() {
                assert!(m.row(i).0.windows(2).all(|w| w[0] < w[1]));
            }
        }
    }
}
