//! Render vertices split along the surface's creases, so a box's edge is
//! shaded by each face's own normal and not one averaged across the fold.
//!
//! A corner of a triangle joins the corner of a neighbour at the same node
//! when the two share an edge at a dihedral angle below [`CREASE_ANGLE`] (at
//! rest). Each class of joined corners is one render vertex: a node gets one
//! per smooth fan of triangles around it. A mesh with no creases keeps one
//! render vertex per node, numbered as the nodes.

/// Dihedral angle between neighbouring triangles' rest normals above which
/// their shared edge is a crease, radians (45°: a cube's 90° edges are
/// creases, a tessellated sphere's few-degree folds are not).
pub(super) const CREASE_ANGLE: f64 = std::f64::consts::FRAC_PI_4;

/// The surface's render vertices.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(super) struct Split {
    /// The node each render vertex is drawn at. The first `n` are the nodes
    /// themselves (each node's first fan, so a mesh without creases maps to
    /// itself); a node's further fans follow.
    pub(super) node: Vec<u32>,
    /// The triangles in render vertices, in the scene's order and winding.
    pub(super) triangles: Vec<[u32; 3]>,
}

/// Splits the `n`-node surface `tris` (node indices below `n`) along its
/// creases at the rest positions `rest`.
pub(super) fn split(n: usize, tris: &[[u32; 3]], rest: impl Fn(usize) -> [f64; 3]) -> Split {
    let normal: Vec<Option<[f64; 3]>> = tris.iter().map(|t| unit_normal(t.map(|v| rest(v as usize)))).collect();
    let cos_max = CREASE_ANGLE.cos();
    // A triangle without a rest normal (zero area) stays apart: joining it
    // would let a sliver on an edge bridge the faces either side.
    let smooth = |a: usize, b: usize| match (normal[a], normal[b]) {
        (Some(p), Some(q)) => p[0] * q[0] + p[1] * q[1] + p[2] * q[2] >= cos_max,
        _ => false,
    };
    // Each edge once per triangle side: (low node, high node, corner at low, corner at high).
    let mut sides: Vec<(u32, u32, u32, u32)> = Vec::with_capacity(3 * tris.len());
    for (t, tri) in tris.iter().enumerate() {
        for c in 0..3 {
            let d = (c + 1) % 3;
            let (ka, kb) = ((3 * t + c) as u32, (3 * t + d) as u32);
            let (a, b) = (tri[c], tri[d]);
            sides.push(if a < b { (a, b, ka, kb) } else { (b, a, kb, ka) });
        }
    }
    sides.sort_unstable();
    let mut classes = Classes::new(3 * tris.len());
    for run in sides.chunk_by(|x, y| (x.0, x.1) == (y.0, y.1)) {
        for (i, s) in run.iter().enumerate() {
            for r in &run[i + 1..] {
                if smooth(s.2 as usize / 3, r.2 as usize / 3) {
                    classes.join(s.2, r.2);
                    classes.join(s.3, r.3);
                }
            }
        }
    }
    // Numbered by their lowest corner, so the numbering follows the triangle order.
    let mut node: Vec<u32> = (0..n as u32).collect();
    let mut taken = vec![false; n];
    let mut vertex = vec![u32::MAX; 3 * tris.len()];
    let mut triangles = tris.to_vec();
    for k in 0..3 * tris.len() {
        let root = classes.root(k as u32) as usize;
        if vertex[root] == u32::MAX {
            let v = tris[k / 3][k % 3];
            vertex[root] = if std::mem::replace(&mut taken[v as usize], true) {
                node.push(v);
                (node.len() - 1) as u32
            } else {
                v
            };
        }
        triangles[k / 3][k % 3] = vertex[root];
    }
    Split { node, triangles }
}

/// The unit normal of triangle `p` (counter-clockwise), `None` when it has no area.
fn unit_normal(p: [[f64; 3]; 3]) -> Option<[f64; 3]> {
    let u = [p[1][0] - p[0][0], p[1][1] - p[0][1], p[1][2] - p[0][2]];
    let w = [p[2][0] - p[0][0], p[2][1] - p[0][1], p[2][2] - p[0][2]];
    let c = [u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2], u[0] * w[1] - u[1] * w[0]];
    let len = (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]).sqrt();
    (len > 0.0 && len.is_finite()).then(|| c.map(|x| x / len))
}

/// Disjoint classes of corners (union-find with path halving).
struct Classes {
    parent: Vec<u32>,
}

impl Classes {
    fn new(len: usize) -> Self {
        Self { parent: (0..len as u32).collect() }
    }

    fn root(&mut self, mut k: u32) -> u32 {
        while self.parent[k as usize] != k {
            let up = self.parent[self.parent[k as usize] as usize];
            self.parent[k as usize] = up;
            k = up;
        }
        k
    }

    fn join(&mut self, a: u32, b: u32) {
        let (ra, rb) = (self.root(a), self.root(b));
        // The lower root wins, so a class's root is its lowest corner.
        if ra != rb {
            self.parent[ra.max(rb) as usize] = ra.min(rb);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use hooke::hooke_mesh::{Resolution, Shape};
    use hooke::{ClothSpec, Scene, TetSpec};

    fn split_scene(scene: &Scene<f64>) -> Split {
        split(scene.initial.pos.len(), &scene.triangles, |i| scene.initial.pos.get(i))
    }

    /// How many render vertices each node has on the drawn surface.
    fn fans(s: &Split, n: usize) -> Vec<usize> {
        let mut vertices: Vec<u32> = s.triangles.iter().flatten().copied().collect();
        vertices.sort_unstable();
        vertices.dedup();
        let mut count = vec![0; n];
        for v in vertices {
            count[s.node[v as usize] as usize] += 1;
        }
        count
    }

    #[test]
    fn a_box_splits_in_three_at_corners_in_two_along_edges_and_not_on_faces() {
        let scene = TetSpec::shape(Shape::Box, Resolution::Small).build::<f64>().unwrap();
        let n = scene.initial.pos.len();
        let s = split_scene(&scene);
        let count = fans(&s, n);
        let (lo, hi) = (0..n).fold(([f64::MAX; 3], [f64::MIN; 3]), |(lo, hi), i| {
            let p = scene.initial.pos.get(i);
            (std::array::from_fn(|c| lo[c].min(p[c])), std::array::from_fn(|c| hi[c].max(p[c])))
        });
        let tol = 1e-9 * (hi[0] - lo[0]);
        let mut seen = [0usize; 4];
        for v in scene.triangles.iter().flatten().map(|&v| v as usize) {
            let p = scene.initial.pos.get(v);
            // Faces of the box the node lies on: 1 inside a face, 2 on an edge, 3 at a corner.
            let faces = (0..3).filter(|&c| (p[c] - lo[c]).abs() < tol || (p[c] - hi[c]).abs() < tol).count();
            assert!(faces >= 1, "surface node {v} at {p:?} is on no face of the box");
            assert_eq!(count[v], faces, "node {v} at {p:?}");
            seen[faces] += 1;
        }
        assert!(seen[1] > 0 && seen[2] > 0 && seen[3] > 0, "{seen:?}");
        let corners = (0..n).filter(|&v| count[v] == 3).count();
        assert_eq!(corners, 8);
        // Every render vertex draws its node's position: the split triangles are the scene's, node for node.
        for (t, r) in scene.triangles.iter().zip(&s.triangles) {
            assert_eq!(*t, r.map(|v| s.node[v as usize]));
        }
        assert!(s.node.len() > n);
        assert_eq!(&s.node[..n], &(0..n as u32).collect::<Vec<_>>()[..]);
    }

    #[test]
    fn smooth_surfaces_keep_one_render_vertex_per_node() {
        let mut scenes: Vec<Scene<f64>> =
            [Shape::Sphere, Shape::Torus].map(|s| TetSpec::shape(s, Resolution::Small).build().unwrap()).into();
        scenes.push(ClothSpec::new(12, 9).build().unwrap());
        for scene in &scenes {
            let s = split_scene(scene);
            assert_eq!(s.node.len(), scene.initial.pos.len());
            assert_eq!(s.triangles, scene.triangles);
        }
    }

    #[test]
    fn a_fold_sharper_than_the_crease_angle_splits_and_a_gentler_one_does_not() {
        // Two triangles hinged on the edge 0-1, the second lifted by `angle` out of the first's plane.
        let hinge = |angle: f64| {
            let p = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.5, -1.0, 0.0], [0.5, angle.cos(), angle.sin()]];
            split(4, &[[0, 2, 1], [0, 1, 3]], |i| p[i])
        };
        let gentle = hinge(CREASE_ANGLE - 0.01);
        assert_eq!(gentle.node, [0, 1, 2, 3]);
        let sharp = hinge(CREASE_ANGLE + 0.01);
        // Nodes 0 and 1 get a second render vertex each, for the second triangle.
        assert_eq!(sharp.node, [0, 1, 2, 3, 0, 1]);
        assert_eq!(sharp.triangles, [[0, 2, 1], [4, 5, 3]]);
    }
}
