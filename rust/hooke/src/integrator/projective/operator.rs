//! The constant part of a projective step: spring weights, the matrix
//! diagonal, and the per-node gathers every global solve is built from.
//!
//! The global matrix is `A = M + β C + β² K` with `C` and `K` the graph
//! Laplacians weighted by the dashpots `c` and the stiffnesses `k`. Its
//! off-diagonal entry for a spring is `−w` with `w = β c + β² k`, its diagonal
//! `D_i = m_i + Σ w`. Nothing here depends on positions, so it is built once
//! per (model, β) and shared by every iteration of every step.
//!
//! All gathers run per node over its springs in a fixed order (each spring
//! evaluated from both ends), so any split of the nodes into blocks gives the
//! same bits. Grids use a 12-neighbour stencil over rows of contiguous
//! nodes, which the compiler vectorises; lists walk the incidence CSR.

use std::ops::Range;

use crate::model::{GridSprings, SpringList, SpringParams, Springs};
use crate::simd::multiversion;
use crate::{Model, Real, Vec3s};

/// Per-spring coefficients of one family of grid springs (or of one list spring).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct Weights<T> {
    /// Off-diagonal weight `w = β c + β² k`, kg.
    pub w: T,
    /// `β² k L`: the projection term's scale, kg·m.
    pub kl: T,
    /// `β c`: the dashpot weight of the inertial term, kg.
    pub c: T,
}

impl<T: Real> Weights<T> {
    fn of(beta: f64, k: f64, c: f64, rest: f64) -> Self {
        let b2k = beta * beta * k;
        Self { w: T::from_f64(beta * c + b2k), kl: T::from_f64(b2k * rest), c: T::from_f64(beta * c) }
    }
}

/// Neighbour offsets of a grid node with the family of the spring to it:
/// 0 structural, 1 shear, 2 bending.
const OFFSETS: [(isize, isize, usize); 12] = [
    (1, 0, 0),
    (-1, 0, 0),
    (0, 1, 0),
    (0, -1, 0),
    (1, 1, 1),
    (-1, -1, 1),
    (-1, 1, 1),
    (1, -1, 1),
    (2, 0, 2),
    (-2, 0, 2),
    (0, 2, 2),
    (0, -2, 2),
];

/// The springs as the gathers see them.
pub(crate) enum Layout<T> {
    /// A `w x h` grid: three families of constant weights; `bending` false when that family is absent.
    Grid { w: usize, h: usize, fam: [Weights<T>; 3], bending: bool },
    /// A spring list with per-spring weights.
    List { list: Box<SpringList<T>>, weights: Vec<Weights<T>> },
}

/// The constant operator of a projective step.
///
/// Spring lists evaluate each spring once per iteration into a per-spring
/// buffer ([`Operator::spring_pass`], the `pairs` layout of the force
/// evaluation), which the node gathers then sum with the incidence signs:
/// half the square roots and divisions of evaluating from both ends, and
/// the same bits on any split (each node sums its springs in a fixed order).
pub(crate) struct Operator<T> {
    /// Model version and `β` (as f64 bits) this operator was built for.
    pub key: (u64, u64),
    pub beta: f64,
    pub layout: Layout<T>,
    /// `m_i`, kg (1 at pinned nodes, which no pass updates).
    pub mass: Vec<T>,
    /// `D_i = m_i + Σ w`, kg.
    pub diag: Vec<T>,
    /// Whether any dashpot is present (the inertial term then has a `β C` part).
    pub damped: bool,
}

impl<T: Real> Operator<T> {
    /// The operator of `model` at `β` (`h` for backward Euler, `2h/3` for BDF2).
    pub fn new(model: &Model<T>, beta: f64) -> Self {
        let n = model.node_count();
        let mass: Vec<T> = (0..n)
            .map(|i| if model.node_inv_mass[i] > T::ZERO { T::from_f64(model.node_mass[i]) } else { T::ONE })
            .collect();
        let mut diag_f64: Vec<f64> = mass.iter().map(|m| m.to_f64()).collect();
        let mut damped = false;
        model.springs.for_each(|a, b, k, _, c| {
            let w = beta * c.to_f64() + beta * beta * k.to_f64();
            diag_f64[a] += w;
            diag_f64[b] += w;
            damped |= c != T::ZERO;
        });
        let layout = match &model.springs {
            Springs::Grid(g) => {
                let f = |p: &SpringParams<T>| Weights::of(beta, p.k.to_f64(), p.c.to_f64(), p.rest.to_f64());
                Layout::Grid {
                    w: g.w,
                    h: g.h,
                    fam: [f(&g.structural), f(&g.shear), f(&g.bending)],
                    bending: grid_has_bending(g),
                }
            }
            Springs::List(l) => {
                let weights = (0..l.len())
                    .map(|s| Weights::of(beta, l.k[s].to_f64(), l.c[s].to_f64(), l.rest[s].to_f64()))
                    .collect();
                Layout::List { list: Box::new(l.clone()), weights }
            }
        };
        Self {
            key: (model.version, beta.to_bits()),
            beta,
            layout,
            mass,
            diag: diag_f64.into_iter().map(T::from_f64).collect(),
            damped,
        }
    }

    /// For the nodes of `block`: `out_i = Σ_j (w_ij − β² k_ij L_ij / |e_ij|) e_ij` with
    /// `e_ij = x_j − x_i`: the local step (each spring's projection onto its
    /// rest length) and the off-diagonal part of the global step in one
    /// pass, so that the global residual is `M (y − x) + β C x̂-terms + out`.
    /// Written in differences, so f32 round-off is relative to the residual,
    /// not to `D x` (about 3000 times larger on the 50x50 cloth). A spring of
    /// zero length projects nothing. Returns the spring terms evaluated.
    ///
    /// With dashpots, `xhat` is the step's `x̂` and each term adds
    /// `β c (I − uuᵀ)(δ_i − δ_j)` with `δ = x − x̂` and `u` the spring's
    /// direction at `x`: the matrix carries the dashpot isotropically
    /// (constant), and this lagged correction removes its transverse part,
    /// so the iterations converge to the model's axial dashpot. The
    /// isotropic form alone would damp rigid rotation of the cloth's swing.
    ///
    /// Spring lists pass `springs`, the terms [`Operator::spring_pass`]
    /// evaluated at `x`: this then only sums them.
    pub fn gather_projected(
        &self,
        block: Range<usize>,
        x: &Vec3s<T>,
        xhat: &Vec3s<T>,
        springs: Option<&Vec3s<T>>,
        out: [&mut [T]; 3],
    ) -> u64 {
        if let (Layout::List { list, .. }, Some(t)) = (&self.layout, springs) {
            return sum_incident(list, block, t, out);
        }
        if self.damped {
            self.gather(block, x, out, Edge::ProjectedDamped(xhat))
        } else {
            self.gather(block, x, out, Edge::Projected)
        }
    }

    /// `out_i = Σ_j w_ij x_j`: the off-diagonal part of `A x` (negated), for
    /// residuals of the linear system and the Jacobi spectral radius.
    pub fn gather_linear(&self, block: Range<usize>, x: &Vec3s<T>, out: [&mut [T]; 3]) -> u64 {
        self.gather(block, x, out, Edge::Linear)
    }

    /// Springs of a spring list (0 for a grid, which needs no per-spring pass).
    pub fn list_springs(&self) -> usize {
        match &self.layout {
            Layout::List { list, .. } => list.len(),
            Layout::Grid { .. } => 0,
        }
    }

    /// Spring lists: the term of each spring of `springs` at `x`, from end
    /// `a` (end `b` gets its negation), into `out` (indexed from
    /// `springs.start`). Returns the springs evaluated.
    pub fn spring_pass(&self, springs: Range<usize>, x: &Vec3s<T>, xhat: &Vec3s<T>, out: [&mut [T]; 3]) -> u64 {
        let Layout::List { list, weights } = &self.layout else { return 0 };
        let [tx, ty, tz] = out;
        for (k, s) in springs.clone().enumerate() {
            let (a, b) = (list.a[s] as usize, list.b[s] as usize);
            let wt = weights[s];
            let d = [x.x[b] - x.x[a], x.y[b] - x.y[a], x.z[b] - x.z[a]];
            let l2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
            let pos = l2 > T::ZERO;
            let sc = if pos { wt.w - wt.kl / l2.sqrt() } else { wt.w };
            let mut o = [sc * d[0], sc * d[1], sc * d[2]];
            if self.damped {
                let inv2 = if pos { T::ONE / l2 } else { T::ZERO };
                let dl = [
                    (x.x[a] - xhat.x[a]) - (x.x[b] - xhat.x[b]),
                    (x.y[a] - xhat.y[a]) - (x.y[b] - xhat.y[b]),
                    (x.z[a] - xhat.z[a]) - (x.z[b] - xhat.z[b]),
                ];
                let along = (d[0] * dl[0] + d[1] * dl[1] + d[2] * dl[2]) * inv2;
                for c in 0..3 {
                    o[c] += wt.c * (dl[c] - along * d[c]);
                }
            }
            (tx[k], ty[k], tz[k]) = (o[0], o[1], o[2]);
        }
        springs.len() as u64
    }

    /// `out_i = Σ_j w_ij (x_j − x_i)`: the off-diagonal part of `A x` minus
    /// its diagonal spring part, so that `A x = M x − out` (in differences).
    pub fn gather_linear_diff(&self, block: Range<usize>, x: &Vec3s<T>, out: [&mut [T]; 3]) -> u64 {
        self.gather(block, x, out, Edge::LinearDiff)
    }

    /// `out_i = Σ_j β c_ij (x_i − x_j)`: the dashpots' part of the inertial term.
    pub fn gather_damping(&self, block: Range<usize>, x: &Vec3s<T>, out: [&mut [T]; 3]) -> u64 {
        self.gather(block, x, out, Edge::Damping)
    }

    fn gather(&self, block: Range<usize>, x: &Vec3s<T>, out: [&mut [T]; 3], edge: Edge<'_, T>) -> u64 {
        let mut terms = 0u64;
        let [ox, oy, oz] = out;
        for o in [&mut *ox, &mut *oy, &mut *oz] {
            o.fill(T::ZERO);
        }
        match &self.layout {
            Layout::Grid { w, h, fam, bending } => {
                let (w, h) = (*w, *h);
                let offsets = if *bending { &OFFSETS[..] } else { &OFFSETS[..8] };
                let (r0, r1) = (block.start / w, block.end.div_ceil(w));
                for j in r0..r1 {
                    let row = j * w;
                    let (i0, i1) = (block.start.max(row) - row, block.end.min(row + w) - row);
                    for &(di, dj, f) in offsets {
                        let jj = j as isize + dj;
                        if jj < 0 || jj >= h as isize {
                            continue;
                        }
                        // Columns whose neighbour (i + di) exists.
                        let lo = i0.max((-di).max(0) as usize);
                        let hi = i1.min((w as isize - di.max(0)) as usize);
                        if lo >= hi {
                            continue;
                        }
                        let me = row + lo;
                        let other = (jj as usize * w) as isize + lo as isize + di;
                        let other = other as usize;
                        let len = hi - lo;
                        terms += len as u64;
                        let at = me - block.start;
                        let wt = fam[f];
                        let xi = [&x.x[me..me + len], &x.y[me..me + len], &x.z[me..me + len]];
                        let xj = [&x.x[other..other + len], &x.y[other..other + len], &x.z[other..other + len]];
                        let o = [&mut ox[at..at + len], &mut oy[at..at + len], &mut oz[at..at + len]];
                        match edge {
                            Edge::Projected => projected_run(o, xi, xj, wt.w, wt.kl),
                            Edge::ProjectedDamped(xh) => {
                                let hi = [&xh.x[me..me + len], &xh.y[me..me + len], &xh.z[me..me + len]];
                                let hj =
                                    [&xh.x[other..other + len], &xh.y[other..other + len], &xh.z[other..other + len]];
                                projected_damped_run(o, xi, xj, hi, hj, wt.w, wt.kl, wt.c)
                            }
                            Edge::Linear => linear_run(o, xj, wt.w),
                            // Σ w (x_j − x_i) is −(damping with weight w).
                            Edge::LinearDiff => damping_run(o, xj, xi, wt.w),
                            Edge::Damping => damping_run(o, xi, xj, wt.c),
                        }
                    }
                }
            }
            Layout::List { list, weights } => {
                for (k, i) in block.clone().enumerate() {
                    let (lo, hi) = (list.offsets[i] as usize, list.offsets[i + 1] as usize);
                    terms += (hi - lo) as u64;
                    let xi = [x.x[i], x.y[i], x.z[i]];
                    let mut acc = [T::ZERO; 3];
                    for e in lo..hi {
                        let s = (list.incidence[e] & !crate::model::INCIDENCE_B) as usize;
                        let j = list.incidence_other[e] as usize;
                        let wt = weights[s];
                        let xj = [x.x[j], x.y[j], x.z[j]];
                        match edge {
                            Edge::Projected => {
                                let d = [xj[0] - xi[0], xj[1] - xi[1], xj[2] - xi[2]];
                                let l2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
                                let s = if l2 > T::ZERO { wt.w - wt.kl / l2.sqrt() } else { wt.w };
                                for c in 0..3 {
                                    acc[c] += s * d[c];
                                }
                            }
                            Edge::ProjectedDamped(xh) => {
                                let d = [xj[0] - xi[0], xj[1] - xi[1], xj[2] - xi[2]];
                                let l2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
                                let (s, inv2) = if l2 > T::ZERO {
                                    (wt.w - wt.kl / l2.sqrt(), T::ONE / l2)
                                } else {
                                    (wt.w, T::ZERO)
                                };
                                let dl = [
                                    (xi[0] - xh.x[i]) - (xj[0] - xh.x[j]),
                                    (xi[1] - xh.y[i]) - (xj[1] - xh.y[j]),
                                    (xi[2] - xh.z[i]) - (xj[2] - xh.z[j]),
                                ];
                                let along = (d[0] * dl[0] + d[1] * dl[1] + d[2] * dl[2]) * inv2;
                                for c in 0..3 {
                                    acc[c] += s * d[c] + wt.c * (dl[c] - along * d[c]);
                                }
                            }
                            Edge::Linear => {
                                for c in 0..3 {
                                    acc[c] += wt.w * xj[c];
                                }
                            }
                            Edge::LinearDiff => {
                                for c in 0..3 {
                                    acc[c] += wt.w * (xj[c] - xi[c]);
                                }
                            }
                            Edge::Damping => {
                                for c in 0..3 {
                                    acc[c] += wt.c * (xi[c] - xj[c]);
                                }
                            }
                        }
                    }
                    (ox[k], oy[k], oz[k]) = (acc[0], acc[1], acc[2]);
                }
            }
        }
        terms
    }

    /// `Σ_s ½ β² k_s (|x_b − x_a| − L_s)²`: the springs' part of the objective, J·s².
    pub fn spring_energy(&self, model: &Model<T>, x: &Vec3s<T>) -> f64 {
        let b2 = self.beta * self.beta;
        let mut e = 0.0;
        model.springs.for_each(|a, b, k, rest, _| {
            let (p, q) = (x.get(a), x.get(b));
            let l = ((q[0] - p[0]).powi(2) + (q[1] - p[1]).powi(2) + (q[2] - p[2]).powi(2)).sqrt();
            e += 0.5 * b2 * k.to_f64() * (l - rest.to_f64()).powi(2);
        });
        e
    }
}

/// `out_i = Σ_s sign_s t_s` over the springs of each node of `block` (no
/// spring is evaluated here: the terms count where they were made).
fn sum_incident<T: Real>(list: &SpringList<T>, block: Range<usize>, t: &Vec3s<T>, out: [&mut [T]; 3]) -> u64 {
    let [ox, oy, oz] = out;
    for (k, i) in block.clone().enumerate() {
        let (lo, hi) = (list.offsets[i] as usize, list.offsets[i + 1] as usize);
        let mut acc = [T::ZERO; 3];
        for e in lo..hi {
            let s = (list.incidence[e] & !crate::model::INCIDENCE_B) as usize;
            let sign = list.incidence_sign[e];
            acc[0] += sign * t.x[s];
            acc[1] += sign * t.y[s];
            acc[2] += sign * t.z[s];
        }
        (ox[k], oy[k], oz[k]) = (acc[0], acc[1], acc[2]);
    }
    0
}

#[derive(Clone, Copy)]
enum Edge<'a, T> {
    Projected,
    /// With the dashpots' transverse correction; the step's `x̂`.
    ProjectedDamped(&'a Vec3s<T>),
    Linear,
    LinearDiff,
    Damping,
}

fn grid_has_bending<T: Real>(g: &GridSprings<T>) -> bool {
    g.bending.k != T::ZERO || g.bending.c != T::ZERO
}

multiversion! {
    /// `o += (w − kl/|e|) e`, `e = x_j − x_i`, along a run of node pairs.
    fn projected_run<T: Real>(o: [&mut [T]; 3], xi: [&[T]; 3], xj: [&[T]; 3], w: T, kl: T) => projected_body
}

#[inline(always)]
fn projected_body<T: Real>(o: [&mut [T]; 3], xi: [&[T]; 3], xj: [&[T]; 3], w: T, kl: T) {
    let [ox, oy, oz] = o;
    let n = ox.len();
    let (oy, oz) = (&mut oy[..n], &mut oz[..n]);
    let (ax, ay, az) = (&xi[0][..n], &xi[1][..n], &xi[2][..n]);
    let (bx, by, bz) = (&xj[0][..n], &xj[1][..n], &xj[2][..n]);
    for k in 0..n {
        let (dx, dy, dz) = (bx[k] - ax[k], by[k] - ay[k], bz[k] - az[k]);
        let l2 = dx * dx + dy * dy + dz * dz;
        // Zero length: no direction to project onto (the select keeps the loop branch-free).
        let s = if l2 > T::ZERO { w - kl / l2.sqrt() } else { w };
        ox[k] += s * dx;
        oy[k] += s * dy;
        oz[k] += s * dz;
    }
}

multiversion! {
    /// [`projected_run`] plus the dashpots' transverse correction
    /// `c (δ − u (u·δ))`, `δ = (x_i − x̂_i) − (x_j − x̂_j)`.
    fn projected_damped_run<T: Real>(o: [&mut [T]; 3], xi: [&[T]; 3], xj: [&[T]; 3], hi: [&[T]; 3], hj: [&[T]; 3], w: T, kl: T, c: T) => projected_damped_body
}

#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn projected_damped_body<T: Real>(
    o: [&mut [T]; 3],
    xi: [&[T]; 3],
    xj: [&[T]; 3],
    hi: [&[T]; 3],
    hj: [&[T]; 3],
    w: T,
    kl: T,
    c: T,
) {
    let [ox, oy, oz] = o;
    let n = ox.len();
    let (oy, oz) = (&mut oy[..n], &mut oz[..n]);
    let (ax, ay, az) = (&xi[0][..n], &xi[1][..n], &xi[2][..n]);
    let (bx, by, bz) = (&xj[0][..n], &xj[1][..n], &xj[2][..n]);
    let (pax, pay, paz) = (&hi[0][..n], &hi[1][..n], &hi[2][..n]);
    let (pbx, pby, pbz) = (&hj[0][..n], &hj[1][..n], &hj[2][..n]);
    for k in 0..n {
        let (dx, dy, dz) = (bx[k] - ax[k], by[k] - ay[k], bz[k] - az[k]);
        let l2 = dx * dx + dy * dy + dz * dz;
        let pos = l2 > T::ZERO;
        let s = if pos { w - kl / l2.sqrt() } else { w };
        let inv2 = if pos { T::ONE / l2 } else { T::ZERO };
        let (ex, ey, ez) = (
            (ax[k] - pax[k]) - (bx[k] - pbx[k]),
            (ay[k] - pay[k]) - (by[k] - pby[k]),
            (az[k] - paz[k]) - (bz[k] - pbz[k]),
        );
        let along = (dx * ex + dy * ey + dz * ez) * inv2;
        ox[k] += s * dx + c * (ex - along * dx);
        oy[k] += s * dy + c * (ey - along * dy);
        oz[k] += s * dz + c * (ez - along * dz);
    }
}

multiversion! {
    /// `o += w x_j` along a run.
    fn linear_run<T: Real>(o: [&mut [T]; 3], xj: [&[T]; 3], w: T) => linear_body
}

#[inline(always)]
fn linear_body<T: Real>(o: [&mut [T]; 3], xj: [&[T]; 3], w: T) {
    for (oc, xc) in o.into_iter().zip(xj) {
        let n = oc.len();
        let xc = &xc[..n];
        for k in 0..n {
            oc[k] += w * xc[k];
        }
    }
}

multiversion! {
    /// `o += c (x_i − x_j)` along a run.
    fn damping_run<T: Real>(o: [&mut [T]; 3], xi: [&[T]; 3], xj: [&[T]; 3], c: T) => damping_body
}

#[inline(always)]
fn damping_body<T: Real>(o: [&mut [T]; 3], xi: [&[T]; 3], xj: [&[T]; 3], c: T) {
    for ((oc, ac), bc) in o.into_iter().zip(xi).zip(xj) {
        let n = oc.len();
        let (ac, bc) = (&ac[..n], &bc[..n]);
        for k in 0..n {
            oc[k] += c * (ac[k] - bc[k]);
        }
    }
}
