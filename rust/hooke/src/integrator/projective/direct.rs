//! The `direct` global solve: a sparse Cholesky factor of `A` per body,
//! computed once per (model, β) and reused by every iteration of every step.
//!
//! Bodies share no springs, so `A` is block diagonal and each body is
//! factored and solved on its own: independent tasks that threads share out,
//! each giving the same bits on any thread (the solves run sequentially
//! inside, so serial and threaded runs agree bit for bit). Pinned nodes keep
//! identity rows (their correction is zero), so a body's system is indexed
//! like its nodes and the right-hand side needs no renumbering. The factor
//! (faer: AMD ordering, simplicial or supernodal) and the solve's scratch
//! are allocated when the factor is built, never while stepping.

use std::ops::Range;
use std::sync::Mutex;
use std::time::Instant;

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::sparse::linalg::cholesky::{
    CholeskySymbolicParams, LltRef, SymbolicCholesky, SymbolicCholeskyRaw, SymmetricOrdering,
    factorize_symbolic_cholesky,
};
use faer::sparse::{SparseColMat, Triplet};
use faer::{Conj, MatMut, Par, Side};

use super::operator::Operator;
use crate::{Model, Real, Vec3s};

/// Why a factor could not be built.
#[derive(Debug, thiserror::Error, Clone, PartialEq, Eq)]
pub enum FactorError {
    #[error("{what}: the matrix could not be assembled: {reason}")]
    Assemble { what: String, reason: String },
    #[error("{what}: the factorisation failed: {reason}")]
    Factor { what: String, reason: String },
}

/// The Cholesky factor of one symmetric positive definite matrix and its
/// solve scratch for three right-hand sides.
pub(crate) struct Factor<T> {
    symbolic: SymbolicCholesky<u32>,
    values: Vec<T>,
    /// Right-hand sides in, solutions out: `n x 3`, column-major.
    pub rhs: Vec<T>,
    stack: MemBuffer,
    n: usize,
}

// SAFETY: MemBuffer is plain owned memory, used only through `&mut self`.
unsafe impl<T: Send> Send for Factor<T> {}

impl<T: Real> Factor<T> {
    /// Factors the `n x n` matrix whose lower triangle `lower` lists (row ≥ column;
    /// duplicates are summed). `what` names it in errors.
    ///
    /// # Errors
    /// `FactorError` when faer refuses the matrix, it is not positive
    /// definite, or memory runs out.
    pub fn new(what: &str, n: usize, lower: &[Triplet<u32, u32, T>]) -> Result<Self, FactorError> {
        let fail = |reason: String| FactorError::Assemble { what: what.to_string(), reason };
        let a = SparseColMat::<u32, T>::try_new_from_triplets(n, n, lower).map_err(|e| fail(format!("{e:?}")))?;
        let symbolic = factorize_symbolic_cholesky(
            a.symbolic(),
            Side::Lower,
            SymmetricOrdering::Amd,
            CholeskySymbolicParams::default(),
        )
        .map_err(|e| fail(format!("{e:?}")))?;
        let mut values = Vec::new();
        values.try_reserve_exact(symbolic.len_val()).map_err(|e| fail(e.to_string()))?;
        values.resize(symbolic.len_val(), T::ZERO);
        let numeric_scratch = symbolic.factorize_numeric_llt_scratch::<T>(Par::Seq, Default::default());
        let mut scratch = MemBuffer::try_new(numeric_scratch).map_err(|e| fail(format!("{e:?}")))?;
        symbolic
            .factorize_numeric_llt::<T>(
                &mut values,
                a.as_ref(),
                Side::Lower,
                Default::default(),
                Par::Seq,
                MemStack::new(&mut scratch),
                Default::default(),
            )
            .map_err(|e| FactorError::Factor { what: what.to_string(), reason: format!("{e:?}") })?;
        let stack = MemBuffer::try_new(symbolic.solve_in_place_scratch::<T>(3, Par::Seq))
            .map_err(|e| fail(format!("{e:?}")))?;
        log::debug!("{what}: {n} unknowns, {} factor values", values.len());
        Ok(Self { symbolic, values, rhs: vec![T::ZERO; 3 * n], stack, n })
    }

    /// Solves in place for the three columns of `rhs`.
    pub fn solve(&mut self) {
        let rhs = MatMut::from_column_major_slice_mut(&mut self.rhs, self.n, 3);
        LltRef::<u32, T>::new(&self.symbolic, &self.values).solve_in_place_with_conj(
            Conj::No,
            rhs,
            Par::Seq,
            MemStack::new(&mut self.stack),
        );
    }

    /// Bytes held: factor values and indices, right-hand sides.
    pub fn bytes(&self) -> usize {
        let indices = match self.symbolic.raw() {
            SymbolicCholeskyRaw::Simplicial(s) => 4 * (s.col_ptr().len() + s.row_idx().len()),
            SymbolicCholeskyRaw::Supernodal(s) => 4 * (s.row_idx().len() + 4 * s.n_supernodes()),
        };
        self.values.len() * size_of::<T>() + self.rhs.len() * size_of::<T>() + indices + 8 * self.n
    }
}

/// Factors of every body of a model at one β.
pub(crate) struct Direct<T> {
    pub key: (u64, u64),
    bodies: Vec<Mutex<Factor<T>>>,
    /// Each body's nodes (the factors' index ranges).
    ranges: Vec<Range<usize>>,
    /// Wall time of building the factors, ms.
    pub factor_ms: f64,
    /// Bytes the factors and their scratch hold.
    pub bytes: usize,
}

impl<T: Real> Direct<T> {
    /// Factors `op`'s matrix body by body.
    ///
    /// # Errors
    /// `FactorError` when faer refuses a body's matrix or runs out of memory.
    pub fn new(model: &Model<T>, op: &Operator<T>) -> Result<Self, FactorError> {
        let start = Instant::now();
        let nb = model.bodies.len();
        let mut entries: Vec<Vec<Triplet<u32, u32, T>>> = vec![Vec::new(); nb];
        let body_of = |i: usize| model.bodies.partition_point(|b| b.nodes.end <= i);
        let free = |i: usize| model.node_inv_mass[i] > T::ZERO;
        let beta = op.beta;
        model.springs.for_each(|a, b, k, _, c| {
            if !(free(a) && free(b)) {
                return;
            }
            let body = body_of(a);
            let base = model.bodies[body].nodes.start;
            let (p, q) = ((a - base) as u32, (b - base) as u32);
            let w = T::from_f64(beta * c.to_f64() + beta * beta * k.to_f64());
            entries[body].push(Triplet::new(p.max(q), p.min(q), -w));
        });
        let mut bodies = Vec::with_capacity(nb);
        let mut bytes = 0;
        for (bi, body) in model.bodies.iter().enumerate() {
            let e = &mut entries[bi];
            for i in body.nodes.clone() {
                let d = if free(i) { op.diag[i] } else { T::ONE };
                let l = (i - body.nodes.start) as u32;
                e.push(Triplet::new(l, l, d));
            }
            let f = Factor::new(&format!("body {bi} ({})", body.name), body.nodes.len(), e)?;
            bytes += f.bytes();
            bodies.push(Mutex::new(f));
        }
        let ranges = model.bodies.iter().map(|b| b.nodes.clone()).collect();
        Ok(Self { key: op.key, bodies, ranges, factor_ms: start.elapsed().as_secs_f64() * 1e3, bytes })
    }

    /// Solves body `b`'s system for `r` (read at its nodes; zero at pinned
    /// ones), keeping the solution for [`Direct::write_step`].
    pub fn solve(&self, b: usize, r: &Vec3s<T>) {
        let mut f = self.bodies[b].lock().unwrap_or_else(|e| e.into_inner());
        let nodes = self.ranges[b].clone();
        let n = nodes.len();
        for (c, comp) in r.components().into_iter().enumerate() {
            f.rhs[c * n..(c + 1) * n].copy_from_slice(&comp[nodes.clone()]);
        }
        f.solve();
    }

    /// `g = x + Δ` and `f = Δ` over `nodes` (within one or more bodies),
    /// with Δ the last solutions.
    pub fn write_step(&self, nodes: Range<usize>, x: [&[T]; 3], g: [&mut [T]; 3], f: [&mut [T]; 3]) {
        let [gx, gy, gz] = g;
        let [fx, fy, fz] = f;
        let mut b = self.ranges.partition_point(|r| r.end <= nodes.start);
        let mut at = nodes.start;
        while at < nodes.end && b < self.bodies.len() {
            let body = &self.ranges[b];
            let fac = self.bodies[b].lock().unwrap_or_else(|e| e.into_inner());
            let n = body.len();
            let end = nodes.end.min(body.end);
            let (lo, hi) = (at - body.start, end - body.start);
            let (k0, k1) = (at - nodes.start, end - nodes.start);
            for (c, (go, fo)) in
                [&mut *gx, &mut *gy, &mut *gz].into_iter().zip([&mut *fx, &mut *fy, &mut *fz]).enumerate()
            {
                let d = &fac.rhs[c * n + lo..c * n + hi];
                fo[k0..k1].copy_from_slice(d);
                for ((o, &x), &d) in go[k0..k1].iter_mut().zip(&x[c][k0..k1]).zip(d) {
                    *o = x + d;
                }
            }
            at = end;
            b += 1;
        }
    }
}
