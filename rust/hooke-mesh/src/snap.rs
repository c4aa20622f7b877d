//! Guarded snapping of boundary nodes onto the surface and onto sharp features.
//!
//! Stuffing puts every boundary node on the surface, but it rounds off sharp features:
//! where two lattice planes warped onto two faces of the box do not meet in a lattice
//! line, the box's edge is cut by a strip of slanted triangles. This pass pulls the
//! nodes of such triangles onto the edge (and the nearest nodes onto the corners). A
//! node that is somehow off a smooth surface is Newton-projected back onto it.
//!
//! Every move is at most half a lattice spacing and is taken only if each adjacent tet
//! keeps at least [`MIN_VOLUME_RATIO`] of its original volume and a mean-ratio quality
//! of [`MIN_QUALITY`] (or its own quality, if that was lower already). Otherwise half,
//! then a quarter of the move is tried, and failing that the node stays.

use crate::mesh::{add, dot, is_degenerate, norm, scale, signed_volume, sub};
use crate::{Shape, TetMesh};

/// Fraction of its original volume below which a move may not push a tet.
const MIN_VOLUME_RATIO: f64 = 0.05;
/// Mean-ratio quality that a move may not push a tet below (see [`mean_ratio`]).
const MIN_QUALITY: f64 = 0.5;
/// Longest move, in lattice spacings.
const MAX_MOVE: f64 = 0.5;
/// Fractions of a move tried in turn.
const STEPS: [f64; 3] = [1.0, 0.5, 0.25];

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

/// A proposed move of one node; lower `rank` goes first, then shorter moves.
struct Move {
    rank: u8,
    dist: f64,
    node: u32,
    target: [f64; 3],
}

/// Snaps boundary nodes of a freshly stuffed `mesh` (lattice spacing `h`) as described
/// in the module documentation.
pub(crate) fn snap_boundary(mesh: &mut TetMesh, shape: Shape, h: f64) {
    let surface = mesh.surface_nodes();
    if surface.is_empty() {
        return;
    }
    let n = mesh.positions.len();
    let (start, adjacent) = node_tets(mesh);
    let original: Vec<f64> = (0..mesh.tets.len()).map(|t| mesh.tet_volume(t)).collect();

    // Nodes of boundary triangles that do not lie on a single face cut across an edge.
    let mut on_chamfer = vec![false; n];
    for f in mesh.surface_triangles() {
        let p = f.map(|v| mesh.positions[v as usize]);
        if !shape.on_one_face(p, 1e-9 * h) {
            for v in f {
                on_chamfer[v as usize] = true;
            }
        }
    }

    let mut moves = Vec::new();
    let corners = shape.corners();
    let mut nearest_to_corner = vec![(f64::INFINITY, u32::MAX); corners.len()];
    for &v in &surface {
        let p = mesh.positions[v as usize];
        for (c, best) in corners.iter().zip(nearest_to_corner.iter_mut()) {
            let d = norm(sub(p, *c));
            if d < best.0 {
                *best = (d, v);
            }
        }
        if let Some(q) = shape.nearest_edge_point(p) {
            if on_chamfer[v as usize] {
                moves.push(Move { rank: 1, dist: norm(sub(p, q)), node: v, target: q });
            }
        } else if shape.signed_distance(p).abs() > 1e-9 * h {
            let projected = shape.project(p, h);
            moves.extend(projected.map(|q| Move { rank: 2, dist: norm(sub(p, q)), node: v, target: q }));
        }
    }
    for (c, (dist, node)) in corners.iter().zip(nearest_to_corner) {
        moves.push(Move { rank: 0, dist, node, target: *c });
    }
    moves.sort_by(|a, b| a.rank.cmp(&b.rank).then(a.dist.total_cmp(&b.dist)).then(a.node.cmp(&b.node)));

    let mut moved = vec![false; n];
    for m in moves {
        let v = m.node as usize;
        if m.dist.is_nan() || m.dist > MAX_MOVE * h || moved.get(v).is_none_or(|&done| done) {
            continue;
        }
        let adj = &adjacent[start[v]..start[v + 1]];
        let quality: Vec<f64> = adj.iter().map(|&t| mesh.tet_positions(t).map_or(0.0, mean_ratio)).collect();
        let from = mesh.positions[v];
        let step = sub(m.target, from);
        for frac in STEPS {
            mesh.positions[v] = add(from, scale(step, frac));
            let acceptable = adj.iter().zip(&quality).all(|(&t, &q)| {
                let Some(p) = mesh.tet_positions(t) else {
                    return false;
                };
                let vol = signed_volume(p[0], p[1], p[2], p[3]);
                vol >= MIN_VOLUME_RATIO * original[t] && !is_degenerate(p, vol) && mean_ratio(p) >= MIN_QUALITY.min(q)
            });
            if acceptable {
                moved[v] = true;
                break;
            }
            mesh.positions[v] = from;
        }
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
