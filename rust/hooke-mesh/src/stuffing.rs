// Long: one algorithm (lattice, cut points, warping, the stencil table), read top to bottom.
//! Isosurface stuffing of a body on a body-centred cubic (BCC) lattice.
//!
//! The method follows the idea of Labelle & Shewchuk (2007):
//!
//! 1. Evaluate the body's signed distance at every lattice vertex (corners of the cubes
//!    and their centres). The background tets are the BCC tets: for each pair of
//!    face-adjacent cube centres, the four tets spanned by the two centres and an edge of
//!    the square face between them.
//! 2. On every lattice edge whose ends have opposite signs there is a *cut point* where
//!    the edge meets the surface.
//! 3. *Warp*: a vertex that lies too close to a cut point on one of its edges (closer than
//!    a fixed fraction of that edge) moves onto the nearest such cut point and becomes a
//!    surface vertex; cut points on its edges disappear. This is what keeps the cut tets
//!    away from slivers.
//! 4. Fill every background tet that has an inside vertex with a small fixed pattern
//!    (*stencil*) of tets built from its inside and surface vertices and the cut points
//!    on its inside-outside edges. Tets without an inside vertex are left out.
//!
//! This replaces the simpler "keep the lattice tets whose centroid is inside, then snap
//! the boundary onto the surface" with something better: every boundary node lies on
//! the surface by construction (so no snapping can fail), tets are never flattened by
//! snapping, and flat faces that sit between lattice planes come out exactly flat.
//!
//! Quadrilaterals that two neighbouring stencils share are split along the diagonal
//! through their smaller vertex id, a rule both sides apply alike, so the stencils
//! conform; the same rule never makes a prism impossible to split into three tets.
//! Stencil tets are oriented exactly, from integer reference coordinates, and then
//! checked against their real shape; a tet that warping flattened or inverted would be
//! dropped and reported (the lattice search then picks another spacing).
//!
//! [`crate::snap`] finally pulls nodes onto the box's edges and corners.

use crate::mesh::{add, is_degenerate, scale, signed_volume, sub};
use crate::{MeshError, Shape, TetMesh};

/// Largest warp distance along a lattice axis edge, as a fraction of its length.
const ALPHA_LONG: f64 = 0.24999;
/// Largest warp distance along a lattice diagonal edge, as a fraction of its length.
const ALPHA_SHORT: f64 = 0.41189;
/// Most lattice vertices one stuffing may use; keeps every id within `u32`.
const MAX_LATTICE_VERTICES: usize = 1 << 26;

/// Which side of the surface a lattice vertex is on, after warping.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Sign {
    Inside,
    Surface,
    Outside,
}

/// A BCC lattice covering a body's bounding box with one cell of padding.
///
/// Corners sit at `(i + base) * h`, centres at `(i + 1/2 + base) * h`, per axis. Vertex ids
/// list all corners (x fastest), then all centres.
#[derive(Clone, Debug)]
pub(crate) struct Lattice {
    h: f64,
    base: [f64; 3],
    n: [usize; 3],
    corners: usize,
    total: usize,
}

impl Lattice {
    /// The lattice of spacing `h` whose corners are shifted by `offset * h` from the
    /// integer multiples of `h`.
    fn new(shape: Shape, h: f64, offset: [f64; 3]) -> Result<Lattice, MeshError> {
        if !(h.is_finite() && h > 0.0) {
            return Err(MeshError::Invalid(format!("lattice spacing must be positive, got {h}")));
        }
        let e = shape.half_extents();
        let mut base = [0.0; 3];
        let mut n = [0usize; 3];
        for a in 0..3 {
            // One extra cell on each side keeps all lattice-boundary vertices outside.
            let lo = (-e[a] / h - offset[a]).floor() - 1.0;
            let hi = (e[a] / h - offset[a]).ceil() + 1.0;
            let cells = hi - lo;
            if !(1.0..2e6).contains(&cells) {
                return Err(MeshError::Invalid(format!("lattice spacing {h} gives an unusable lattice")));
            }
            base[a] = lo + offset[a];
            n[a] = cells as usize;
        }
        let corners = (n[0] + 1) * (n[1] + 1) * (n[2] + 1);
        let total = corners + n[0] * n[1] * n[2];
        if total > MAX_LATTICE_VERTICES {
            return Err(MeshError::Invalid(format!(
                "lattice spacing {h} needs {total} lattice vertices, more than {MAX_LATTICE_VERTICES}"
            )));
        }
        Ok(Lattice { h, base, n, corners, total })
    }

    fn corner(&self, i: usize, j: usize, k: usize) -> u32 {
        (i + (self.n[0] + 1) * (j + (self.n[1] + 1) * k)) as u32
    }

    fn centre(&self, i: usize, j: usize, k: usize) -> u32 {
        (self.corners + i + self.n[0] * (j + self.n[1] * k)) as u32
    }

    /// Whether `v` is a centre, and its cell indices.
    fn coords(&self, v: u32) -> (bool, [usize; 3]) {
        let v = v as usize;
        if v < self.corners {
            let (nx, ny) = (self.n[0] + 1, self.n[1] + 1);
            (false, [v % nx, (v / nx) % ny, v / (nx * ny)])
        } else {
            let c = v - self.corners;
            let (nx, ny) = (self.n[0], self.n[1]);
            (true, [c % nx, (c / nx) % ny, c / (nx * ny)])
        }
    }

    /// Lattice coordinates doubled, so that corners are even and centres odd.
    fn doubled(&self, v: u32) -> [i64; 3] {
        let (centre, c) = self.coords(v);
        c.map(|c| 2 * c as i64 + i64::from(centre))
    }

    /// Position along axis `a` of doubled lattice coordinate `d`.
    fn coordinate(&self, a: usize, d: i64) -> f64 {
        // Halves and small integers add exactly, so an unshifted lattice is exactly
        // symmetric about the origin.
        (d as f64 * 0.5 + self.base[a]) * self.h
    }

    /// Position of lattice vertex `v` in metres.
    fn position(&self, v: u32) -> [f64; 3] {
        let d = self.doubled(v);
        [0, 1, 2].map(|a| self.coordinate(a, d[a]))
    }

    /// Calls `f(position)` for all vertices in id order, with the same values as
    /// [`Lattice::position`] but without decoding each id.
    fn for_each_position(&self, mut f: impl FnMut([f64; 3])) {
        for (extra, parity) in [(1, 0), (0, 1)] {
            let [nx, ny, nz] = self.n.map(|n| n + extra);
            for k in 0..nz {
                let z = self.coordinate(2, 2 * k as i64 + parity);
                for j in 0..ny {
                    let y = self.coordinate(1, 2 * j as i64 + parity);
                    for i in 0..nx {
                        f([self.coordinate(0, 2 * i as i64 + parity), y, z]);
                    }
                }
            }
        }
    }

    /// Calls `f(a, b, long)` for every lattice edge whose owner satisfies `near`.
    ///
    /// `long` marks the axis-parallel edges. A corner owns its axis edges towards higher
    /// indices; a centre owns those and its eight diagonal edges.
    fn for_each_edge(&self, near: impl Fn(u32) -> bool, mut f: impl FnMut(u32, u32, bool)) {
        let [nx, ny, nz] = self.n;
        for k in 0..=nz {
            for j in 0..=ny {
                for i in 0..=nx {
                    let a = self.corner(i, j, k);
                    if !near(a) {
                        continue;
                    }
                    if i < nx {
                        f(a, self.corner(i + 1, j, k), true);
                    }
                    if j < ny {
                        f(a, self.corner(i, j + 1, k), true);
                    }
                    if k < nz {
                        f(a, self.corner(i, j, k + 1), true);
                    }
                }
            }
        }
        for k in 0..nz {
            for j in 0..ny {
                for i in 0..nx {
                    let c = self.centre(i, j, k);
                    if !near(c) {
                        continue;
                    }
                    if i + 1 < nx {
                        f(c, self.centre(i + 1, j, k), true);
                    }
                    if j + 1 < ny {
                        f(c, self.centre(i, j + 1, k), true);
                    }
                    if k + 1 < nz {
                        f(c, self.centre(i, j, k + 1), true);
                    }
                    for d in 0..8 {
                        let corner = self.corner(i + (d & 1), j + ((d >> 1) & 1), k + (d >> 2));
                        f(corner, c, false);
                    }
                }
            }
        }
    }

    /// Calls `f` with every lattice neighbour of `v` (the other ends of its edges).
    fn for_each_neighbour(&self, v: u32, mut f: impl FnMut(u32)) {
        let (centre, c) = self.coords(v);
        // Axis neighbours are of the same kind; corners have n + 1 per axis, centres n.
        let limit = self.n.map(|n| if centre { n } else { n + 1 });
        for a in 0..3 {
            for up in [false, true] {
                let mut q = c;
                if up && q[a] + 1 < limit[a] {
                    q[a] += 1;
                } else if !up && q[a] > 0 {
                    q[a] -= 1;
                } else {
                    continue;
                }
                f(if centre { self.centre(q[0], q[1], q[2]) } else { self.corner(q[0], q[1], q[2]) });
            }
        }
        // Diagonal neighbours: a centre's eight cube corners, or a corner's up to eight
        // surrounding cube centres.
        for d in 0..8usize {
            let off = [d & 1, (d >> 1) & 1, d >> 2];
            if centre {
                f(self.corner(c[0] + off[0], c[1] + off[1], c[2] + off[2]));
            } else if (0..3).all(|a| c[a] + off[a] >= 1 && c[a] + off[a] <= self.n[a]) {
                f(self.centre(c[0] + off[0] - 1, c[1] + off[1] - 1, c[2] + off[2] - 1));
            }
        }
    }

    /// Calls `f` with the four vertices of every background tet whose lower centre
    /// satisfies `keep`.
    fn for_each_tet(&self, keep: impl Fn(u32) -> bool, mut f: impl FnMut([u32; 4])) {
        let [nx, ny, nz] = self.n;
        for k in 0..nz {
            for j in 0..ny {
                for i in 0..nx {
                    if keep(self.centre(i, j, k)) {
                        self.centre_tets([i, j, k], &mut f);
                    }
                }
            }
        }
    }

    /// Calls `f` with the background tets between centre `c` and its three neighbours
    /// towards higher indices.
    ///
    /// Each pair of face-adjacent centres and each edge of the square face they share
    /// span one tet; the pair's lower centre comes first.
    fn centre_tets(&self, c: [usize; 3], f: &mut impl FnMut([u32; 4])) {
        // Corners of the shared square, in cyclic order, as offsets along the two axes
        // other than the pair's axis.
        const SQUARE: [(usize, usize); 4] = [(0, 0), (1, 0), (1, 1), (0, 1)];
        let [i, j, k] = c;
        let me = self.centre(i, j, k);
        for a in 0..3 {
            if c[a] + 1 >= self.n[a] {
                continue;
            }
            let mut up = c;
            up[a] += 1;
            let other = self.centre(up[0], up[1], up[2]);
            let (b, d) = ((a + 1) % 3, (a + 2) % 3);
            let q = SQUARE.map(|(u, v)| {
                let mut p = c;
                p[a] += 1;
                p[b] += u;
                p[d] += v;
                self.corner(p[0], p[1], p[2])
            });
            for e in 0..4 {
                f([me, other, q[e], q[(e + 1) % 4]]);
            }
        }
    }
}

/// A lattice edge `a`-`b` (`a < b`) that crosses the surface, with the crossing
/// bracketed: the signed distance changes sign between the edge parameters `lo` and
/// `hi` (0 at `a`, 1 at `b`), where it is `f_lo` and `f_hi`.
#[derive(Clone, Copy, Debug)]
struct Cut {
    a: u32,
    b: u32,
    lo: f64,
    f_lo: f64,
    hi: f64,
    f_hi: f64,
}

impl Cut {
    fn key(&self) -> u64 {
        edge_key(self.a, self.b)
    }

    /// The edge parameter of the crossing.
    fn parameter(&self, lattice: &Lattice, shape: Shape) -> f64 {
        let (pa, pb) = (lattice.position(self.a), lattice.position(self.b));
        find_root(shape, pa, pb, (self.lo, self.f_lo), (self.hi, self.f_hi), lattice.h)
    }

    /// The crossing point.
    fn position(&self, lattice: &Lattice, shape: Shape) -> [f64; 3] {
        let (pa, pb) = (lattice.position(self.a), lattice.position(self.b));
        add(pa, scale(sub(pb, pa), self.parameter(lattice, shape)))
    }
}

/// A vertex that warping moves, and one crossing that is close enough to it to be a
/// target; a vertex may have several, and it moves to the nearest.
#[derive(Clone, Copy, Debug)]
struct Violation {
    vertex: u32,
    cut: Cut,
    /// Length of the cut's edge.
    len: f64,
}

/// Order-independent key of the lattice edge `a`-`b`.
fn edge_key(a: u32, b: u32) -> u64 {
    (u64::from(a.min(b)) << 32) | u64::from(a.max(b))
}

/// The result of stuffing one lattice before it is turned into a [`TetMesh`].
pub(crate) struct Built {
    /// The mesh, with boundary nodes snapped to sharp features where that was safe.
    pub(crate) mesh: TetMesh,
    /// Stencil tets left out because warping made them flat or inverted (normally none).
    pub(crate) dropped: usize,
}

/// A body stuffed into one lattice: vertex signs after warping and the cut points.
///
/// Only what decides the mesh's combinatorics is computed here (signs, which vertices
/// warp, which cut points remain); where exactly cut points and warped vertices lie is
/// worked out by [`Stuffing::build`], so that counting nodes stays cheap.
pub(crate) struct Stuffing {
    shape: Shape,
    lattice: Lattice,
    sign: Vec<Sign>,
    /// All (vertex, violating crossing) pairs, sorted by vertex.
    violations: Vec<Violation>,
    /// Cut points on edges whose ends are still inside and outside, sorted by edge key.
    cuts: Vec<Cut>,
}

/// Where the nodes that are not plain lattice vertices lie.
struct Placement {
    /// Position of each remaining cut point, in the order of `Stuffing::cuts`.
    cuts: Vec<[f64; 3]>,
    /// Warped vertices and their new positions, sorted by vertex.
    warps: Vec<(u32, [f64; 3])>,
}

impl Stuffing {
    /// Evaluates the body on the lattice of spacing `h` shifted by `offset * h`, finds
    /// the crossing edges and decides which vertices warp.
    ///
    /// A vertex warps when a crossing on one of its edges lies within `alpha` of the
    /// edge's length from it ([`ALPHA_LONG`] for axis edges, [`ALPHA_SHORT`] for
    /// diagonal ones). Whether it does is read off the sign of the distance function at
    /// that fraction of the edge, without locating the crossing.
    ///
    /// # Errors
    ///
    /// [`MeshError::Invalid`] for a spacing that is not positive and finite, or that
    /// needs an impossibly large lattice.
    pub(crate) fn new(shape: Shape, h: f64, offset: [f64; 3]) -> Result<Stuffing, MeshError> {
        let lattice = Lattice::new(shape, h, offset)?;
        let mut phi = Vec::with_capacity(lattice.total);
        lattice.for_each_position(|p| phi.push(shape.signed_distance(p)));
        let mut sign: Vec<Sign> = phi
            .iter()
            .map(|&f| {
                if f < 0.0 {
                    Sign::Inside
                } else if f > 0.0 {
                    Sign::Outside
                } else {
                    Sign::Surface
                }
            })
            .collect();

        // The distance function is 1-Lipschitz and an edge is at most `h` long, so both
        // ends of a crossing edge lie within `h` of the surface.
        let near = |v: u32| phi[v as usize].abs() <= h;
        let mut cuts = Vec::new();
        let mut violations = Vec::new();
        let short_len = 0.5 * 3f64.sqrt() * h;
        lattice.for_each_edge(near, |a, b, long| {
            let (a, b) = (a.min(b), a.max(b));
            let (fa, fb) = (phi[a as usize], phi[b as usize]);
            if !((fa < 0.0 && fb > 0.0) || (fa > 0.0 && fb < 0.0)) {
                return;
            }
            let (alpha, len) = if long { (ALPHA_LONG, h) } else { (ALPHA_SHORT, short_len) };
            let mut cut = Cut { a, b, lo: 0.0, f_lo: fa, hi: 1.0, f_hi: fb };
            let (pa, pb) = (lattice.position(a), lattice.position(b));
            let at = |t: f64| shape.signed_distance(add(pa, scale(sub(pb, pa), t)));
            // Lipschitz again: the crossing is at least |fa| from `a` and |fb| from `b`,
            // which usually settles the question without evaluating anything.
            if fa.abs() < alpha * len {
                let f = at(alpha);
                if (f < 0.0) == (fa < 0.0) && f != 0.0 {
                    (cut.lo, cut.f_lo) = (alpha, f);
                } else {
                    (cut.hi, cut.f_hi) = (alpha, f);
                    violations.push(Violation { vertex: a, cut, len });
                }
            }
            if fb.abs() < alpha * len && cut.hi == 1.0 {
                let f = at(1.0 - alpha);
                if (f < 0.0) == (fb < 0.0) && f != 0.0 {
                    (cut.hi, cut.f_hi) = (1.0 - alpha, f);
                } else if cut.lo < 1.0 - alpha {
                    (cut.lo, cut.f_lo) = (1.0 - alpha, f);
                    violations.push(Violation { vertex: b, cut, len });
                }
            }
            cuts.push(cut);
        });

        for v in &violations {
            sign[v.vertex as usize] = Sign::Surface;
        }
        violations.sort_by_key(|v| v.vertex);
        // An edge with a warped end now touches the surface there, so its cut point goes.
        cuts.retain(|c| sign[c.a as usize] != Sign::Surface && sign[c.b as usize] != Sign::Surface);
        cuts.sort_unstable_by_key(Cut::key);

        Ok(Stuffing { shape, lattice, sign, violations, cuts })
    }

    /// Locates the remaining cut points and moves each warped vertex to its nearest
    /// violating crossing.
    fn place(&self) -> Placement {
        let (lattice, shape) = (&self.lattice, self.shape);
        let cuts = self.cuts.iter().map(|c| c.position(lattice, shape)).collect();
        let mut warps: Vec<(u32, [f64; 3])> = Vec::new();
        let mut best = f64::INFINITY;
        for v in &self.violations {
            let t = v.cut.parameter(lattice, shape);
            let dist = if v.vertex == v.cut.a { t } else { 1.0 - t } * v.len;
            let (pa, pb) = (lattice.position(v.cut.a), lattice.position(v.cut.b));
            let pos = add(pa, scale(sub(pb, pa), t));
            match warps.last_mut() {
                Some(last) if last.0 == v.vertex => {
                    if dist < best {
                        (last.1, best) = (pos, dist);
                    }
                }
                _ => {
                    warps.push((v.vertex, pos));
                    best = dist;
                }
            }
        }
        Placement { cuts, warps }
    }

    /// Position of raw id `r`: a lattice vertex (warped or not), or `total + i` for cut `i`.
    fn raw_position(&self, r: u32, placement: &Placement) -> [f64; 3] {
        let total = self.lattice.total as u32;
        if r >= total {
            return placement.cuts[(r - total) as usize];
        }
        let warp = match self.sign[r as usize] {
            Sign::Surface => placement.warps.binary_search_by_key(&r, |w| w.0).ok(),
            _ => None,
        };
        if let Some(i) = warp {
            return placement.warps[i].1;
        }
        self.lattice.position(r)
    }

    /// Integer reference coordinates of raw id `r`, in quarters of the lattice spacing.
    ///
    /// Lattice vertices sit at their unwarped places and cut points at their edges'
    /// midpoints. There every stencil tet is a proper tet, so its orientation can be
    /// read off exactly, whatever warping later does to its shape.
    fn reference(&self, r: u32) -> [i64; 3] {
        let total = self.lattice.total as u32;
        if r < total {
            self.lattice.doubled(r).map(|c| 2 * c)
        } else {
            let cut = self.cuts[(r - total) as usize];
            let (a, b) = (self.lattice.doubled(cut.a), self.lattice.doubled(cut.b));
            [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
        }
    }

    /// Raw id of the cut point on edge `a`-`b`.
    fn cut(&self, a: u32, b: u32) -> Option<u32> {
        let key = edge_key(a, b);
        let idx = self.cuts.binary_search_by_key(&key, Cut::key).ok()?;
        Some(self.lattice.total as u32 + idx as u32)
    }

    /// Number of nodes that [`Stuffing::build`] will produce, computed without building.
    ///
    /// Every inside vertex and every remaining cut point ends up in the mesh. A surface
    /// vertex does when some background tet with an inside vertex contains it, that is
    /// when it has an inside neighbour: every lattice edge within the padding lies in
    /// some tet, and any two vertices of a tet share an edge.
    pub(crate) fn node_count(&self) -> usize {
        let mut nodes = self.cuts.len();
        for (v, s) in self.sign.iter().enumerate() {
            match s {
                Sign::Inside => nodes += 1,
                Sign::Surface => {
                    let mut inside_neighbour = false;
                    self.lattice.for_each_neighbour(v as u32, |u| {
                        inside_neighbour |= self.sign[u as usize] == Sign::Inside;
                    });
                    nodes += usize::from(inside_neighbour);
                }
                Sign::Outside => {}
            }
        }
        nodes
    }

    /// Emits the stencil tets of background tet `t` in raw ids, in any orientation.
    ///
    /// Inside vertices are kept, outside ones replaced by cut points on the edges that
    /// lead to them; surface vertices are kept as they are. Returns `false` if the
    /// stencil could not be filled (a cut point missing, which construction rules out);
    /// nothing is emitted then.
    fn stencil(&self, t: [u32; 4], emit: &mut dyn FnMut([u32; 4])) -> bool {
        let s = t.map(|v| self.sign[v as usize]);
        // Without an inside vertex nothing of the tet is inside. That includes tets with
        // all four vertices warped onto the surface: slivers hugging it, whose removal
        // only moves the boundary onto their inner faces.
        if !s.contains(&Sign::Inside) {
            return true;
        }
        let of = |want: Sign| {
            let mut out = [0u32; 4];
            let mut n = 0;
            for (v, x) in t.into_iter().zip(s) {
                if x == want {
                    out[n] = v;
                    n += 1;
                }
            }
            (out, n)
        };
        let (i, ni) = of(Sign::Inside);
        let (o, no) = of(Sign::Outside);
        let (z, nz) = of(Sign::Surface);
        if no == 0 {
            emit(t);
            return true;
        }
        let c = |a: u32, b: u32| self.cut(a, b);
        let fill = |emit: &mut dyn FnMut([u32; 4])| -> Option<()> {
            match (ni, no, nz) {
                (1, 3, 0) => emit([i[0], c(i[0], o[0])?, c(i[0], o[1])?, c(i[0], o[2])?]),
                (1, 2, 1) => emit([i[0], z[0], c(i[0], o[0])?, c(i[0], o[1])?]),
                (1, 1, 2) => emit([i[0], z[0], z[1], c(i[0], o[0])?]),
                (2, 2, 0) => {
                    let p = [i[0], c(i[0], o[0])?, c(i[0], o[1])?, i[1], c(i[1], o[0])?, c(i[1], o[1])?];
                    split_prism(p, emit);
                }
                (2, 1, 1) => {
                    let base = [i[0], i[1], c(i[1], o[0])?, c(i[0], o[0])?];
                    split_pyramid(z[0], base, emit);
                }
                (3, 1, 0) => {
                    let p = [i[0], i[1], i[2], c(i[0], o[0])?, c(i[1], o[0])?, c(i[2], o[0])?];
                    split_prism(p, emit);
                }
                _ => {}
            }
            Some(())
        };
        // Collect first, so that a stencil is emitted whole or not at all.
        let mut count = 0;
        let mut out = [[0u32; 4]; 3];
        let complete = fill(&mut |st| {
            if let Some(slot) = out.get_mut(count) {
                *slot = st;
            }
            count += 1;
        });
        if complete.is_none() || count > out.len() {
            return false;
        }
        for st in &out[..count] {
            emit(*st);
        }
        true
    }

    /// Builds the mesh: stencils, removal of bad tets, dense renumbering, feature snapping.
    pub(crate) fn build(&self) -> Built {
        let total = self.lattice.total;
        let placement = self.place();
        let mut tets = Vec::new();
        let mut dropped = 0;
        self.lattice.for_each_tet(
            |_| true,
            |t| {
                let filled = self.stencil(t, &mut |st| {
                    // Orient by the exact reference volume, then check the real shape.
                    let r = st.map(|v| self.reference(v));
                    let st = match det(r).signum() {
                        1 => st,
                        -1 => [st[0], st[1], st[3], st[2]],
                        _ => {
                            dropped += 1;
                            return;
                        }
                    };
                    let p = st.map(|v| self.raw_position(v, &placement));
                    let v = signed_volume(p[0], p[1], p[2], p[3]);
                    if v < 0.0 || is_degenerate(p, v) {
                        dropped += 1;
                    } else {
                        tets.push(st);
                    }
                });
                dropped += usize::from(!filled);
            },
        );
        // Dense ids in raw order: lattice vertices by lattice id, then cut points by edge.
        let mut new_id = vec![u32::MAX; total + self.cuts.len()];
        for t in &tets {
            for &r in t {
                new_id[r as usize] = 0;
            }
        }
        let mut positions = Vec::new();
        for (r, id) in new_id.iter_mut().enumerate() {
            if *id == 0 {
                *id = positions.len() as u32;
                positions.push(self.raw_position(r as u32, &placement));
            }
        }
        for t in &mut tets {
            *t = t.map(|r| new_id[r as usize]);
        }
        let mut mesh = TetMesh { positions, tets };
        crate::snap::snap_boundary(&mut mesh, self.shape, self.lattice.h);
        Built { mesh, dropped }
    }
}

/// Splits the triangular prism `[a0, a1, a2, b0, b1, b2]` (`ai`-`bi` are its side edges).
///
/// Each quadrilateral side is cut along the diagonal through its smallest id, which
/// neighbouring stencils agree on and which never forms a cycle around the prism.
fn split_prism(p: [u32; 6], emit: &mut dyn FnMut([u32; 4])) {
    // Relabel so that the smallest id is vertex 0 of the bottom triangle.
    let m = (0..6).min_by_key(|&k| p[k]).unwrap_or(0);
    let (bottom, top) = if m < 3 { (0, 3) } else { (3, 0) };
    let r = m % 3;
    let q = [
        p[bottom + r],
        p[bottom + (r + 1) % 3],
        p[bottom + (r + 2) % 3],
        p[top + r],
        p[top + (r + 1) % 3],
        p[top + (r + 2) % 3],
    ];
    // Vertex 0 is the smallest of both quads through it, so their diagonals meet at 0.
    emit([q[0], q[3], q[4], q[5]]);
    split_pyramid(q[0], [q[1], q[2], q[5], q[4]], emit);
}

/// Splits the pyramid with apex `apex` over the quadrilateral `base` (in cyclic order)
/// along the base diagonal through the base's smallest id.
fn split_pyramid(apex: u32, base: [u32; 4], emit: &mut dyn FnMut([u32; 4])) {
    let m = (0..4).min_by_key(|&k| base[k]).unwrap_or(0);
    let (a, b, c, d) = (base[m], base[(m + 1) % 4], base[(m + 2) % 4], base[(m + 3) % 4]);
    emit([apex, a, b, c]);
    emit([apex, a, c, d]);
}

/// Six times the signed volume of a tet with integer corners.
fn det(p: [[i64; 3]; 4]) -> i64 {
    let u = [p[1][0] - p[0][0], p[1][1] - p[0][1], p[1][2] - p[0][2]];
    let v = [p[2][0] - p[0][0], p[2][1] - p[0][1], p[2][2] - p[0][2]];
    let w = [p[3][0] - p[0][0], p[3][1] - p[0][1], p[3][2] - p[0][2]];
    u[0] * (v[1] * w[2] - v[2] * w[1]) - u[1] * (v[0] * w[2] - v[2] * w[0]) + u[2] * (v[0] * w[1] - v[1] * w[0])
}

/// Edge parameter in `[lo.0, hi.0]` where the segment `pa + t (pb - pa)` meets the
/// surface, given the signed distances `lo.1` and `hi.1` of opposite signs (or zero) at
/// the ends of the bracket.
///
/// Secant steps, which converge in a few iterations on the nearly linear distance
/// functions, safeguarded by bisection so that the root stays bracketed.
fn find_root(shape: Shape, pa: [f64; 3], pb: [f64; 3], lo: (f64, f64), hi: (f64, f64), h: f64) -> f64 {
    let d = sub(pb, pa);
    let ((mut t_lo, mut f_lo), (mut t_hi, f_hi)) = (lo, hi);
    if f_lo == 0.0 {
        return t_lo;
    }
    if f_hi == 0.0 {
        return t_hi;
    }
    let (mut t_prev, mut f_prev, mut t_cur, mut f_cur) = (t_lo, f_lo, t_hi, f_hi);
    let mut t = 0.5 * (t_lo + t_hi);
    for _ in 0..100 {
        t = t_cur - f_cur * (t_cur - t_prev) / (f_cur - f_prev);
        // Also catches the NaN of a flat secant.
        if !(t > t_lo && t < t_hi) {
            t = 0.5 * (t_lo + t_hi);
        }
        let f = shape.signed_distance(add(pa, scale(d, t)));
        if f.abs() <= 1e-10 * h {
            break;
        }
        if (f < 0.0) == (f_lo < 0.0) {
            (t_lo, f_lo) = (t, f);
        } else {
            t_hi = t;
        }
        if t_hi - t_lo <= 1e-12 {
            break;
        }
        (t_prev, f_prev, t_cur, f_cur) = (t_cur, f_cur, t, f);
    }
    // Keep the cut point strictly inside its edge whatever the function does.
    t.clamp(1e-9, 1.0 - 1e-9)
}
