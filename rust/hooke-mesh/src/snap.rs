// Long: one algorithm, its passes (corners, edges, faces, relaxation) in the order they run, each guarded the same way.
//! Guarded snapping of boundary nodes onto the body's sharp features and its surface.
//!
//! Stuffing puts every boundary node on the surface, but it rounds off sharp features:
//! where the lattice planes warped onto two faces of the box do not meet in a lattice
//! line, the nodes next to the box's edge lie alternately on one face and the other, a
//! little away from the edge, and the edge comes out as a saw-tooth of slanted
//! triangles. This pass moves nodes, never adding or removing any, features first:
//!
//! 1. Corners: the surface node nearest each of [`Shape::feature_points`] moves onto it.
//! 2. Edges: for each of [`Shape::feature_segments`], the cheapest path of surface edges
//!    between its two corner nodes, through nodes near the segment, moves onto the
//!    segment (each node straight to its nearest point there). The cost of a step is
//!    its length plus the distance of its ends from the segment, so a path never takes
//!    two sides of a surface triangle: the third side is always cheaper. No triangle
//!    then has all three nodes on the line, and every triangle beside the path lies on
//!    one face.
//! 3. Faces: a node that is still off the surface is Newton-projected onto it.
//! 4. Relaxation: moving a row of nodes onto an edge squashes the tets beside it, so the
//!    nodes near the moved feature nodes then move to raise the worst quality of their
//!    tets: inside nodes freely, face nodes along their face (clear of the features),
//!    edge nodes along their edge; corners stay.
//!
//! A move onto the surface is at most half a lattice spacing and is taken only if each
//! adjacent tet keeps at least [`MIN_VOLUME_RATIO`] of its original volume and a
//! mean-ratio quality of [`MIN_QUALITY`] (or its own quality, if that was lower
//! already); otherwise half, then a quarter of the move is tried, and failing that the
//! node stays. Moves onto features may go up to [`MAX_FEATURE_MOVE`] and down to
//! [`MIN_FEATURE_QUALITY`], which the relaxation then makes up for. Smooth bodies have
//! no features, so for them only step 3 does anything.

use std::cmp::Reverse;
use std::collections::BinaryHeap;

use crate::mesh::{add, dot, is_degenerate, norm, scale, signed_volume, sub};
use crate::{Shape, TetMesh};

/// Fraction of its original volume below which a move may not push a tet.
const MIN_VOLUME_RATIO: f64 = 0.05;
/// Mean-ratio quality that a move may not push a tet below (see [`mean_ratio`]).
const MIN_QUALITY: f64 = 0.5;
/// Longest move, in lattice spacings.
const MAX_MOVE: f64 = 0.5;
/// Longest move onto a feature, in lattice spacings: where the lattice planes warped onto
/// two faces are of different kinds, the nodes nearest their edge lie about 0.6 spacings
/// from it.
const MAX_FEATURE_MOVE: f64 = 0.75;
/// Mean-ratio quality that a move onto a feature may not push a tet below; relaxing the
/// nodes around the feature afterwards restores most of it.
const MIN_FEATURE_QUALITY: f64 = 0.05;
/// Rounds of relaxation around the features.
const RELAX_SWEEPS: usize = 8;
/// Rings of tets around the moved feature nodes whose other nodes are relaxed.
const RELAX_RINGS: usize = 2;
/// Distance from a feature, in lattice spacings, that relaxing may not bring a face node
/// within (if it was further away): it must stay on its own face.
const FACE_CLEARANCE: f64 = 0.25;
/// Quality at which relaxing a node stops: well-shaped tets are left as they are.
const RELAX_GOAL: f64 = 0.6;
/// First and last step of the relaxation's pattern search, in lattice spacings.
const PATTERN_START: f64 = 0.1;
const PATTERN_END: f64 = 0.01;
/// Fractions of a move tried in turn.
const STEPS: [f64; 3] = [1.0, 0.5, 0.25];
/// Weight of the distance from the segment in the cost of an edge path's step.
const PATH_DISTANCE_WEIGHT: f64 = 2.0;

/// Mean-ratio quality of a tet: 1 when regular, towards 0 when flat, negative if inverted.
///
/// `12 (3 |V|)^(2/3) / sum of squared edge lengths`, signed like the volume.
pub fn mean_ratio(p: [[f64; 3]; 4]) -> f64 {
    let v = signed_volume(p[0], p[1], p[2], p[3]);
    let mut sum = 0.0;
    for i in 0..4 {
        for j in i + 1..4 {
            let d = sub(p[i], p[j]);
            sum += dot(d, d);
        }
    }
    if sum.is_nan() || sum <= 0.0 {
        return 0.0;
    }
    12.0 * (3.0 * v.abs()).powf(2.0 / 3.0) / sum * v.signum()
}

/// Snaps boundary nodes of a freshly stuffed `mesh` (lattice spacing `h`) as described
/// in the module documentation.
pub(crate) fn snap_boundary(mesh: &mut TetMesh, shape: Shape, h: f64) {
    let triangles = mesh.surface_triangles();
    if triangles.is_empty() {
        return;
    }
    let n = mesh.positions.len();
    let guard = Guard::new(mesh, h);
    let surface_graph = Graph::new(n, triangles.iter().flat_map(|f| [[f[0], f[1]], [f[1], f[2]], [f[2], f[0]]]));
    let surface: Vec<u32> = (0..n as u32).filter(|&v| surface_graph.degree(v) > 0).collect();
    // Which feature each node was given to; later features route around taken nodes.
    let mut role = vec![Role::Free; n];
    // Feature nodes that actually moved: the seeds of the relaxation.
    let mut seeds = Vec::new();

    let points = shape.feature_points();
    let mut corner_node = vec![None; points.len()];
    for (c, &p) in points.iter().enumerate() {
        let nearest = surface
            .iter()
            .filter(|&&v| role[v as usize] == Role::Free)
            .map(|&v| (norm(sub(mesh.positions[v as usize], p)), v))
            .min_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        if let Some((_, v)) = nearest
            && guard.try_feature_move(mesh, v as usize, p, &mut seeds)
        {
            role[v as usize] = Role::Corner;
            corner_node[c] = Some(v);
        }
    }

    let segments: Vec<Segment> =
        shape.feature_segments().into_iter().map(|[i, j]| Segment { a: points[i], b: points[j] }).collect();
    for (k, [i, j]) in shape.feature_segments().into_iter().enumerate() {
        let (Some(from), Some(to)) = (corner_node[i], corner_node[j]) else {
            continue;
        };
        let segment = &segments[k];
        let near = |v: u32| segment.distance(mesh.positions[v as usize]) <= MAX_FEATURE_MOVE * h;
        let allowed = |v: u32| v == to || (role[v as usize] == Role::Free && near(v));
        let cost = |u: u32, v: u32| segment.step_cost(mesh.positions[u as usize], mesh.positions[v as usize]);
        let Some(path) = surface_graph.shortest_path(from, to, allowed, cost) else {
            continue;
        };
        // A path that doubles back would fold its triangles over once straightened.
        let along: Vec<f64> = path.iter().map(|&v| segment.parameter(mesh.positions[v as usize])).collect();
        if !along.windows(2).all(|w| w[0] < w[1]) {
            continue;
        }
        for &v in &path[1..path.len() - 1] {
            let target = segment.nearest(mesh.positions[v as usize]);
            // A node that falls short still belongs to the edge: it must not be taken
            // for a face node, and the relaxation may slide it along.
            guard.try_feature_move(mesh, v as usize, target, &mut seeds);
            role[v as usize] = Role::Edge(k);
        }
    }

    for &v in &surface {
        let p = mesh.positions[v as usize];
        if role[v as usize] != Role::Free || shape.signed_distance(p).abs() <= 1e-9 * h {
            continue;
        }
        if let Some(q) = shape.project(p, h) {
            guard.try_move(mesh, v as usize, q);
        }
    }

    if !seeds.is_empty() {
        let corners: Vec<Segment> = points.iter().map(|&p| Segment { a: p, b: p }).collect();
        let relax = Relax {
            shape,
            h,
            guard: &guard,
            surface: &surface_graph,
            segments: &segments,
            corners: &corners,
            role: &role,
        };
        relax.run(mesh, &seeds);
    }
}

/// What snapping made of a node.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Role {
    /// Not a feature node: it may move along the surface (or freely, inside).
    Free,
    /// On a feature point, where it stays.
    Corner,
    /// On the feature segment with this index, along which it may slide.
    Edge(usize),
}

/// A straight feature segment from `a` to `b`.
struct Segment {
    a: [f64; 3],
    b: [f64; 3],
}

impl Segment {
    /// Parameter of the point of the segment's line nearest `p`: 0 at `a`, 1 at `b`.
    fn parameter(&self, p: [f64; 3]) -> f64 {
        let d = sub(self.b, self.a);
        let dd = dot(d, d);
        // A segment of length zero stands for a feature point.
        if dd == 0.0 { 0.0 } else { dot(sub(p, self.a), d) / dd }
    }

    /// The point of the segment nearest `p`.
    fn nearest(&self, p: [f64; 3]) -> [f64; 3] {
        let t = self.parameter(p).clamp(0.0, 1.0);
        // Exact ends, so that a node snapped near a corner does not miss it by round-off.
        match t {
            0.0 => self.a,
            1.0 => self.b,
            _ => add(self.a, scale(sub(self.b, self.a), t)),
        }
    }

    fn distance(&self, p: [f64; 3]) -> f64 {
        norm(sub(p, self.nearest(p)))
    }

    /// Cost of a path along the segment stepping from `p` to `q`: the step's length plus
    /// the distances of its ends from the segment.
    ///
    /// Both terms obey the triangle inequality over a detour, so a cheapest path never
    /// reaches a node through another one it could have stepped over directly.
    fn step_cost(&self, p: [f64; 3], q: [f64; 3]) -> f64 {
        norm(sub(p, q)) + PATH_DISTANCE_WEIGHT * (self.distance(p) + self.distance(q))
    }
}

/// The checks every move must pass, with what they need: the tets around each node
/// (compressed rows) and each tet's volume before snapping.
struct Guard {
    start: Vec<usize>,
    adjacent: Vec<usize>,
    original: Vec<f64>,
    h: f64,
}

impl Guard {
    fn new(mesh: &TetMesh, h: f64) -> Guard {
        let (start, adjacent) = node_tets(mesh);
        let original = (0..mesh.tets.len()).map(|t| mesh.tet_volume(t)).collect();
        Guard { start, adjacent, original, h }
    }

    fn tets_of(&self, v: usize) -> &[usize] {
        &self.adjacent[self.start[v]..self.start[v + 1]]
    }

    /// The lowest mean-ratio quality of the tets around `v`.
    fn worst_quality(&self, mesh: &TetMesh, v: usize) -> f64 {
        self.tets_of(v)
            .iter()
            .map(|&t| mesh.tet_positions(t).map_or(f64::NEG_INFINITY, mean_ratio))
            .fold(f64::INFINITY, f64::min)
    }

    /// Moves node `v` towards `target` by the largest of [`STEPS`] that keeps every tet
    /// around it at [`MIN_VOLUME_RATIO`] of its volume and at `min_quality` (or its own
    /// quality, if lower); a move longer than `max_move` spacings is not tried. Returns
    /// the fraction of the move made (0 if none).
    fn attempt(&self, mesh: &mut TetMesh, v: usize, target: [f64; 3], max_move: f64, min_quality: f64) -> f64 {
        let from = mesh.positions[v];
        let step = sub(target, from);
        let dist = norm(step);
        if dist.is_nan() || dist > max_move * self.h {
            return 0.0;
        }
        if dist == 0.0 {
            return 1.0;
        }
        let adj = self.tets_of(v);
        let quality: Vec<f64> = adj.iter().map(|&t| mesh.tet_positions(t).map_or(0.0, mean_ratio)).collect();
        for frac in STEPS {
            mesh.positions[v] = if frac == 1.0 { target } else { add(from, scale(step, frac)) };
            let acceptable = adj.iter().zip(&quality).all(|(&t, &q)| {
                let Some(p) = mesh.tet_positions(t) else {
                    return false;
                };
                let vol = signed_volume(p[0], p[1], p[2], p[3]);
                vol >= MIN_VOLUME_RATIO * self.original[t]
                    && !is_degenerate(p, vol)
                    && mean_ratio(p) >= min_quality.min(q)
            });
            if acceptable {
                return frac;
            }
            mesh.positions[v] = from;
        }
        0.0
    }

    /// A move onto a surface point (see [`Guard::attempt`]); whether it got there.
    fn try_move(&self, mesh: &mut TetMesh, v: usize, target: [f64; 3]) -> bool {
        self.attempt(mesh, v, target, MAX_MOVE, MIN_QUALITY) == 1.0
    }

    /// A move onto a feature, which may go further and leave worse tets than
    /// [`Guard::try_move`]; a node that moved at all is added to `seeds`. Whether it got
    /// there.
    fn try_feature_move(&self, mesh: &mut TetMesh, v: usize, target: [f64; 3], seeds: &mut Vec<u32>) -> bool {
        let before = mesh.positions[v];
        let frac = self.attempt(mesh, v, target, MAX_FEATURE_MOVE, MIN_FEATURE_QUALITY);
        if mesh.positions[v] != before {
            seeds.push(v as u32);
        }
        frac == 1.0
    }
}

/// Relaxation of the nodes near the moved feature nodes, other than the feature nodes
/// themselves: each node in turn moves to raise the worst quality of its tets, first
/// towards the mean of its neighbours, then by a pattern search along the axes.
/// Surface nodes move only along the surface (and stay clear of the features).
struct Relax<'a> {
    shape: Shape,
    h: f64,
    guard: &'a Guard,
    surface: &'a Graph,
    segments: &'a [Segment],
    corners: &'a [Segment],
    role: &'a [Role],
}

impl Relax<'_> {
    fn run(&self, mesh: &mut TetMesh, seeds: &[u32]) {
        let n = mesh.positions.len();
        let mut near = vec![false; n];
        let mut frontier = seeds.to_vec();
        for &v in seeds {
            near[v as usize] = true;
        }
        for _ in 0..RELAX_RINGS {
            let mut next = Vec::new();
            for &v in &frontier {
                for &t in self.guard.tets_of(v as usize) {
                    for &w in &mesh.tets[t] {
                        if !near[w as usize] {
                            near[w as usize] = true;
                            next.push(w);
                        }
                    }
                }
            }
            frontier = next;
        }
        let nodes: Vec<usize> = (0..n).filter(|&v| near[v] && self.role[v] != Role::Corner).collect();
        // Only the relaxed nodes' neighbours are needed: the edges of their tets.
        let edges = nodes.iter().flat_map(|&v| self.guard.tets_of(v)).flat_map(|&t| {
            let q = mesh.tets[t];
            [[q[0], q[1]], [q[0], q[2]], [q[0], q[3]], [q[1], q[2]], [q[1], q[3]], [q[2], q[3]]]
        });
        let all = Graph::new(n, edges);
        for _ in 0..RELAX_SWEEPS {
            let mut improved = false;
            for &v in &nodes {
                improved |= self.improve(mesh, &all, v);
            }
            if !improved {
                break;
            }
        }
    }

    /// Distance from `p` to the nearest feature.
    fn clearance(&self, p: [f64; 3]) -> f64 {
        self.segments.iter().chain(self.corners).map(|s| s.distance(p)).fold(f64::INFINITY, f64::min)
    }

    /// Where a move of node `v` from `from` by `step` ends: an edge node slides along
    /// its segment (short of its ends), a surface node moves along the tangent plane and
    /// is projected back onto the surface. `None` if the move would take a surface node
    /// off its face or close to a feature.
    fn destination(&self, v: usize, from: [f64; 3], step: [f64; 3], normal: Option<[f64; 3]>) -> Option<[f64; 3]> {
        if let Role::Edge(k) = self.role[v] {
            let segment = &self.segments[k];
            let t = segment.parameter(add(from, step));
            return (t > 0.0 && t < 1.0).then(|| segment.nearest(add(from, step)));
        }
        let Some(g) = normal else {
            return Some(add(from, step));
        };
        let tangent = sub(step, scale(g, dot(step, g) / dot(g, g)));
        let moved = add(from, tangent);
        let q = if self.shape.signed_distance(moved) == 0.0 { moved } else { self.shape.project(moved, self.h)? };
        // On a flat face a tangent move stays on the surface; one that needs projecting
        // back by much went round an edge onto another face.
        if norm(sub(q, moved)) > 0.1 * norm(tangent) {
            return None;
        }
        let keep = self.clearance(from).min(FACE_CLEARANCE * self.h);
        (self.clearance(q) >= keep).then_some(q)
    }

    /// Whether the tets around `v` are all positive and not degenerate.
    fn valid_around(&self, mesh: &TetMesh, v: usize) -> bool {
        self.guard.tets_of(v).iter().all(|&t| {
            mesh.tet_positions(t).is_some_and(|p| {
                let vol = signed_volume(p[0], p[1], p[2], p[3]);
                vol > 0.0 && !is_degenerate(p, vol)
            })
        })
    }

    /// Moves node `v` as described for [`Relax`]; whether it moved.
    fn improve(&self, mesh: &mut TetMesh, all: &Graph, v: usize) -> bool {
        let on_surface = self.surface.degree(v as u32) > 0;
        let nb = if on_surface { self.surface.neighbours(v as u32) } else { all.neighbours(v as u32) };
        if nb.is_empty() {
            return false;
        }
        let start = mesh.positions[v];
        let normal = (on_surface && self.role[v] == Role::Free).then(|| self.shape.gradient(start, 1e-6 * self.h));
        // Where the gradient is not a unit normal (on a kink), there is no tangent plane.
        if normal.is_some_and(|g| dot(g, g).is_nan() || dot(g, g) <= 0.5) {
            return false;
        }
        let mut best = self.guard.worst_quality(mesh, v);
        let initial = best;
        if initial >= RELAX_GOAL {
            return false;
        }
        let try_step = |mesh: &mut TetMesh, step: [f64; 3], best: &mut f64| -> bool {
            let from = mesh.positions[v];
            let Some(q) = self.destination(v, from, step, normal) else {
                return false;
            };
            mesh.positions[v] = q;
            // A margin, so that sweeps stop instead of creeping by round-off. The
            // quality is cheaper to check first, and most tries fail there.
            let w = self.guard.worst_quality(mesh, v);
            if w > *best + 1e-6 && self.valid_around(mesh, v) {
                *best = w;
                return true;
            }
            mesh.positions[v] = from;
            false
        };
        let sum = nb.iter().fold([0.0; 3], |s, &w| add(s, mesh.positions[w as usize]));
        let laplacian = sub(scale(sum, 1.0 / nb.len() as f64), start);
        for frac in STEPS {
            if try_step(mesh, scale(laplacian, frac), &mut best) {
                break;
            }
        }
        let mut delta = PATTERN_START * self.h;
        while delta >= PATTERN_END * self.h && best < RELAX_GOAL {
            let mut moved = false;
            for axis in 0..3 {
                for sign in [1.0, -1.0] {
                    let mut step = [0.0; 3];
                    step[axis] = sign * delta;
                    moved |= try_step(mesh, step, &mut best);
                }
            }
            if !moved {
                delta *= 0.5;
            }
        }
        best > initial
    }
}

/// An undirected graph on the mesh's nodes, as compressed rows of neighbours.
struct Graph {
    start: Vec<usize>,
    neighbours: Vec<u32>,
}

impl Graph {
    /// The graph of the given edges (in any order, repeats allowed) on `n` nodes.
    fn new(n: usize, edges: impl IntoIterator<Item = [u32; 2]>) -> Graph {
        let mut pairs: Vec<[u32; 2]> = edges.into_iter().flat_map(|[a, b]| [[a, b], [b, a]]).collect();
        pairs.sort_unstable();
        pairs.dedup();
        let mut start = vec![0usize; n + 1];
        for &[a, _] in &pairs {
            start[a as usize + 1] += 1;
        }
        for i in 0..n {
            start[i + 1] += start[i];
        }
        Graph { start, neighbours: pairs.into_iter().map(|[_, b]| b).collect() }
    }

    fn neighbours(&self, v: u32) -> &[u32] {
        &self.neighbours[self.start[v as usize]..self.start[v as usize + 1]]
    }

    fn degree(&self, v: u32) -> usize {
        self.neighbours(v).len()
    }

    /// The cheapest path from `from` to `to` through nodes that `allowed` accepts, with
    /// non-negative step costs `cost(u, v)` (Dijkstra's algorithm; ties go to lower ids,
    /// so the result is deterministic).
    fn shortest_path(
        &self,
        from: u32,
        to: u32,
        allowed: impl Fn(u32) -> bool,
        cost: impl Fn(u32, u32) -> f64,
    ) -> Option<Vec<u32>> {
        use std::collections::HashMap;
        // Only the few nodes along one feature are visited, so maps beat arrays here.
        let mut best: HashMap<u32, (f64, u32)> = HashMap::new();
        let mut heap = BinaryHeap::new();
        best.insert(from, (0.0, from));
        // Non-negative costs order like their bit patterns.
        heap.push(Reverse((0f64.to_bits(), from)));
        while let Some(Reverse((bits, u))) = heap.pop() {
            let d = f64::from_bits(bits);
            if best.get(&u).is_some_and(|&(b, _)| b < d) {
                continue;
            }
            if u == to {
                let mut path = vec![to];
                let mut v = to;
                while v != from {
                    v = best[&v].1;
                    path.push(v);
                }
                path.reverse();
                return Some(path);
            }
            for &w in self.neighbours(u) {
                if !allowed(w) {
                    continue;
                }
                let c = cost(u, w);
                if c.is_nan() || c < 0.0 {
                    continue;
                }
                let dw = d + c;
                if best.get(&w).is_none_or(|&(b, _)| dw < b) {
                    best.insert(w, (dw, u));
                    heap.push(Reverse((dw.to_bits(), w)));
                }
            }
        }
        None
    }
}

/// For each node, the tets that use it, as compressed rows `(start, tets)`.
fn node_tets(mesh: &TetMesh) -> (Vec<usize>, Vec<usize>) {
    let n = mesh.positions.len();
    let mut start = vec![0usize; n + 1];
    for t in &mesh.tets {
        for &v in t {
            if let Some(s) = start.get_mut(v as usize + 1) {
                *s += 1;
            }
        }
    }
    for i in 0..n {
        start[i + 1] += start[i];
    }
    let mut fill = start.clone();
    let mut tets = vec![0usize; start[n]];
    for (ti, t) in mesh.tets.iter().enumerate() {
        for &v in t {
            if let Some(slot) = fill.get_mut(v as usize) {
                tets[*slot] = ti;
                *slot += 1;
            }
        }
    }
    (start, tets)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn edge_paths_never_cut_a_corner_of_a_triangle() {
        // A strip of triangles along the x axis between a row at y = 0.3 and a
        // staggered one at y = -0.2, as beside a box edge whose nodes lie alternately
        // on its two faces.
        let mut positions = Vec::new();
        for i in 0..6 {
            positions.push([i as f64, 0.3, 0.0]);
            positions.push([i as f64 + 0.5, -0.2, 0.0]);
        }
        let (a, b) = (|i: u32| 2 * i, |i: u32| 2 * i + 1);
        let mut triangles = Vec::new();
        for i in 0..5 {
            triangles.push([a(i), a(i + 1), b(i)]);
            triangles.push([b(i), b(i + 1), a(i + 1)]);
        }
        let graph =
            Graph::new(positions.len(), triangles.iter().flat_map(|f| [[f[0], f[1]], [f[1], f[2]], [f[2], f[0]]]));
        let segment = Segment { a: [0.0; 3], b: [5.0, 0.0, 0.0] };
        let path = graph
            .shortest_path(a(0), a(5), |_| true, |u, v| segment.step_cost(positions[u as usize], positions[v as usize]))
            .expect("the strip is connected");
        assert_eq!((path[0], path[path.len() - 1]), (a(0), a(5)));
        // No two path nodes but consecutive ones share an edge, so no triangle has all
        // three corners on the path (it would go flat on the line).
        for i in 0..path.len() {
            for j in i + 2..path.len() {
                assert!(!graph.neighbours(path[i]).contains(&path[j]), "{path:?} skips from {i} to {j}");
            }
        }
        // It follows the nearer row, which moves least onto the line.
        assert!(path[1..path.len() - 1].iter().all(|&v| v % 2 == 1), "{path:?}");
    }

    #[test]
    fn nodes_land_exactly_on_axis_edges() {
        let segment = Segment { a: [0.25, 0.25, -0.25], b: [0.25, 0.25, 0.25] };
        let q = segment.nearest([0.2317, 0.249, 0.1234]);
        assert_eq!((q[0], q[1]), (0.25, 0.25));
        assert!((q[2] - 0.1234).abs() < 1e-15);
        // Beyond an end the nearest point is the corner itself.
        assert_eq!(segment.nearest([0.3, 0.2, 0.4]), segment.b);
        assert_eq!(segment.distance([0.25, 0.25, 0.0]), 0.0);
        let corner = Segment { a: [0.25; 3], b: [0.25; 3] };
        assert!((corner.distance([0.25, 0.25, 0.0]) - 0.25).abs() < 1e-15);
    }
}
