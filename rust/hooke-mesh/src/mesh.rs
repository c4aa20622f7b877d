// Long: one type, its queries (edges, volumes, surface, topology) and its validation, with their tests.
//! The tetrahedral mesh type and its topological and geometric queries.

use crate::MeshError;

/// Relative volume below which a tet counts as degenerate.
///
/// The volume is compared with the cube of the tet's longest edge, so the test does not
/// depend on the unit or the size of the mesh. A regular tet has ratio about 0.118.
pub const DEGENERATE_RATIO: f64 = 1e-12;

/// A tetrahedral mesh: node positions in metres and positively oriented tets.
///
/// Every tet is a quadruple of node indices whose signed volume
/// (see [`signed_volume`]) is positive. Constructors in this crate
/// ([`TetMesh::new`], the generators and the TetGen reader) establish that
/// orientation; [`TetMesh::validate`] checks it together with the other invariants.
#[derive(Clone, Debug, PartialEq)]
pub struct TetMesh {
    /// Node positions in metres.
    pub positions: Vec<[f64; 3]>,
    /// Tets as indices into `positions`, each with positive signed volume.
    pub tets: Vec<[u32; 4]>,
}

/// Signed volume of the tet `(a, b, c, d)`.
///
/// `det(b - a, c - a, d - a) / 6`: positive when `d` lies on the side of the plane
/// `(a, b, c)` from which `a, b, c` appear counter-clockwise.
pub fn signed_volume(a: [f64; 3], b: [f64; 3], c: [f64; 3], d: [f64; 3]) -> f64 {
    let u = sub(b, a);
    let v = sub(c, a);
    let w = sub(d, a);
    dot(u, cross(v, w)) / 6.0
}

/// The four boundary faces of a positively oriented tet `[a, b, c, d]`.
///
/// Each face is wound counter-clockwise when seen from outside the tet.
pub(crate) fn tet_faces(t: [u32; 4]) -> [[u32; 3]; 4] {
    let [a, b, c, d] = t;
    [[b, c, d], [a, d, c], [a, b, d], [a, c, b]]
}

impl TetMesh {
    /// Builds a mesh, flipping negatively oriented tets and validating the result.
    ///
    /// A tet with negative signed volume has its last two nodes swapped, which makes it
    /// positive without changing its shape.
    ///
    /// # Errors
    ///
    /// [`MeshError::Invalid`] when the mesh breaks an invariant checked by
    /// [`TetMesh::validate`] (after reorientation).
    pub fn new(positions: Vec<[f64; 3]>, tets: Vec<[u32; 4]>) -> Result<TetMesh, MeshError> {
        let mut mesh = TetMesh { positions, tets };
        mesh.orient();
        mesh.validate()?;
        Ok(mesh)
    }

    /// Swaps two nodes of every tet whose signed volume is negative.
    ///
    /// Tets with out-of-range indices or zero volume are left alone; `validate` reports them.
    pub fn orient(&mut self) {
        for t in 0..self.tets.len() {
            if self.tet_volume(t) < 0.0 {
                self.tets[t].swap(2, 3);
            }
        }
    }

    /// Number of nodes.
    pub fn node_count(&self) -> usize {
        self.positions.len()
    }

    /// Number of tets.
    pub fn tet_count(&self) -> usize {
        self.tets.len()
    }

    /// Positions of the four nodes of tet `t`, or `None` when `t` or one of its
    /// node indices is out of range.
    pub fn tet_positions(&self, t: usize) -> Option<[[f64; 3]; 4]> {
        let tet = self.tets.get(t)?;
        let p = |i: u32| self.positions.get(i as usize).copied();
        Some([p(tet[0])?, p(tet[1])?, p(tet[2])?, p(tet[3])?])
    }

    /// Signed volume of tet `t` in cubic metres.
    ///
    /// Positive for every tet of a valid mesh. Returns NaN when `t` or one of its node
    /// indices is out of range, so that a bad index cannot pass for a real volume.
    pub fn tet_volume(&self, t: usize) -> f64 {
        match self.tet_positions(t) {
            Some([a, b, c, d]) => signed_volume(a, b, c, d),
            None => f64::NAN,
        }
    }

    /// Sum of the signed volumes of all tets (NaN if any tet has a bad index).
    pub fn total_volume(&self) -> f64 {
        (0..self.tets.len()).map(|t| self.tet_volume(t)).sum()
    }

    /// Unique edges of all tets, each as `[a, b]` with `a < b`, sorted lexicographically.
    ///
    /// Node indices that are out of range are still reported (the mesh is not validated
    /// here); repeated nodes within a tet produce no self-edge.
    pub fn edges(&self) -> Vec<[u32; 2]> {
        let mut pairs = Vec::with_capacity(self.tets.len() * 6);
        for t in &self.tets {
            for (i, j) in [(0, 1), (0, 2), (0, 3), (1, 2), (1, 3), (2, 3)] {
                let (a, b) = (t[i].min(t[j]), t[i].max(t[j]));
                if a != b {
                    pairs.push((a, b));
                }
            }
        }
        let n = self.positions.len();
        if pairs.iter().any(|&(_, b)| b as usize >= n) {
            // Indices beyond the nodes: a plain sort, which needs no table per node.
            pairs.sort_unstable();
            pairs.dedup();
            return pairs.into_iter().map(|(a, b)| [a, b]).collect();
        }
        // Bucket each edge under its smaller node, so sorting happens in short lists.
        let buckets = Buckets::new(n, &pairs, |&(a, _)| a as usize);
        let mut edges = Vec::with_capacity(pairs.len() / 3);
        let mut others = Vec::new();
        for a in 0..n {
            others.clear();
            others.extend(buckets.get(a).iter().map(|&k| pairs[k].1));
            others.sort_unstable();
            others.dedup();
            edges.extend(others.iter().map(|&b| [a as u32, b]));
        }
        edges
    }

    /// Lumped volume per node: a quarter of the signed volume of each adjacent tet.
    ///
    /// The entries sum to [`TetMesh::total_volume`]. Tets with out-of-range indices are
    /// skipped.
    pub fn node_volumes(&self) -> Vec<f64> {
        let mut volumes = vec![0.0; self.positions.len()];
        for t in 0..self.tets.len() {
            let v = self.tet_volume(t);
            if v.is_nan() {
                continue;
            }
            for &i in &self.tets[t] {
                volumes[i as usize] += 0.25 * v;
            }
        }
        volumes
    }

    /// Boundary faces: faces used by exactly one tet, wound counter-clockwise from outside.
    ///
    /// The order is deterministic: sorted by the face's sorted node triple, each face
    /// rotated so that its smallest node comes first. Tets with out-of-range indices are
    /// ignored; negatively oriented tets contribute their faces with reversed winding.
    pub fn surface_triangles(&self) -> Vec<[u32; 3]> {
        // Only tets whose nodes all exist contribute, so node ids stay below `n`.
        let n = self.positions.len();
        let mut faces: Vec<[u32; 3]> = Vec::with_capacity(self.tets.len() * 4);
        for t in 0..self.tets.len() {
            let v = self.tet_volume(t);
            if v.is_nan() {
                continue;
            }
            for mut f in tet_faces(self.tets[t]) {
                if v < 0.0 {
                    f.swap(1, 2);
                }
                faces.push(rotate_min_first(f));
            }
        }
        // After rotation the first node is the smallest; group faces by it.
        let buckets = Buckets::new(n, &faces, |f| f[0] as usize);
        let mut out = Vec::new();
        let mut group: Vec<([u32; 2], [u32; 3])> = Vec::new();
        for a in 0..n {
            group.clear();
            group.extend(buckets.get(a).iter().map(|&k| {
                let f = faces[k];
                ([f[1].min(f[2]), f[1].max(f[2])], f)
            }));
            group.sort_unstable_by_key(|&(key, _)| key);
            let mut i = 0;
            while i < group.len() {
                let mut j = i + 1;
                while j < group.len() && group[j].0 == group[i].0 {
                    j += 1;
                }
                if j - i == 1 {
                    out.push(group[i].1);
                }
                i = j;
            }
        }
        out
    }

    /// Sorted unique nodes of the boundary faces.
    pub fn surface_nodes(&self) -> Vec<u32> {
        let mut nodes: Vec<u32> = self.surface_triangles().into_iter().flatten().collect();
        nodes.sort_unstable();
        nodes.dedup();
        nodes
    }

    /// Euler characteristic `V - E + F` of the boundary surface, if it is closed.
    ///
    /// Returns `None` when some boundary edge is not shared by exactly two boundary
    /// triangles (an open or non-manifold surface). A closed surface of genus `g` gives
    /// `2 - 2g` per connected component: 2 for a ball, 0 for a solid torus.
    pub fn surface_euler_characteristic(&self) -> Option<i64> {
        let faces = self.surface_triangles();
        let mut edges: Vec<[u32; 2]> = faces
            .iter()
            .flat_map(|f| [[f[0], f[1]], [f[1], f[2]], [f[2], f[0]]])
            .map(|[a, b]| [a.min(b), a.max(b)])
            .collect();
        edges.sort_unstable();
        let mut unique = 0i64;
        let mut i = 0;
        while i < edges.len() {
            let mut j = i + 1;
            while j < edges.len() && edges[j] == edges[i] {
                j += 1;
            }
            if j - i != 2 {
                return None;
            }
            unique += 1;
            i = j;
        }
        let mut nodes: Vec<u32> = faces.iter().flatten().copied().collect();
        nodes.sort_unstable();
        nodes.dedup();
        Some(nodes.len() as i64 - unique + faces.len() as i64)
    }

    /// Moves every node by `d` metres.
    pub fn translate(&mut self, d: [f64; 3]) {
        for p in &mut self.positions {
            *p = add(*p, d);
        }
    }

    /// Axis-aligned bounding box of the nodes as `(min, max)`; all zeros for an empty mesh.
    pub fn bounds(&self) -> ([f64; 3], [f64; 3]) {
        let Some(&first) = self.positions.first() else {
            return ([0.0; 3], [0.0; 3]);
        };
        self.positions.iter().fold((first, first), |(lo, hi), p| {
            ([lo[0].min(p[0]), lo[1].min(p[1]), lo[2].min(p[2])], [hi[0].max(p[0]), hi[1].max(p[1]), hi[2].max(p[2])])
        })
    }

    /// Checks the mesh invariants.
    ///
    /// Every position is finite, every tet index is in range, no tet repeats a node, every
    /// tet has positive volume larger than [`DEGENERATE_RATIO`] times the cube of its
    /// longest edge, and every node is used by some tet.
    ///
    /// # Errors
    ///
    /// [`MeshError::Invalid`] describing the first violation found, e.g.
    /// "tet 12 is degenerate: flat, …" or "node 5 is not used by any tet".
    pub fn validate(&self) -> Result<(), MeshError> {
        let n = self.positions.len();
        if let Some(i) = self.positions.iter().position(|p| !p.iter().all(|c| c.is_finite())) {
            return Err(MeshError::Invalid(format!("node {i} has a non-finite position")));
        }
        let mut used = vec![false; n];
        for (t, tet) in self.tets.iter().enumerate() {
            for &i in tet {
                if i as usize >= n {
                    return Err(MeshError::Invalid(format!(
                        "tet {t} refers to node {i}, but there are only {n} nodes"
                    )));
                }
                used[i as usize] = true;
            }
            if let Some(i) = repeated_node(*tet) {
                return Err(MeshError::Invalid(format!("tet {t} uses node {i} twice")));
            }
            let p = tet.map(|i| self.positions[i as usize]);
            let v = signed_volume(p[0], p[1], p[2], p[3]);
            if is_degenerate(p, v) {
                return Err(MeshError::Invalid(format!("tet {t} is degenerate: {}", degeneracy(p, v))));
            }
            if v < 0.0 {
                return Err(MeshError::Invalid(format!("tet {t} is inverted (volume {v:e})")));
            }
        }
        if let Some(i) = used.iter().position(|&u| !u) {
            return Err(MeshError::Invalid(format!("node {i} is not used by any tet")));
        }
        Ok(())
    }
}

/// The first node that occurs twice in `t`, if any.
pub(crate) fn repeated_node(t: [u32; 4]) -> Option<u32> {
    for i in 0..4 {
        for j in i + 1..4 {
            if t[i] == t[j] {
                return Some(t[i]);
            }
        }
    }
    None
}

fn longest_edge(p: [[f64; 3]; 4]) -> f64 {
    let mut longest: f64 = 0.0;
    for i in 0..4 {
        for j in i + 1..4 {
            longest = longest.max(norm(sub(p[i], p[j])));
        }
    }
    longest
}

/// Whether a tet with corners `p` and signed volume `v` is too flat to be used.
pub(crate) fn is_degenerate(p: [[f64; 3]; 4], v: f64) -> bool {
    let longest = longest_edge(p);
    v.is_nan() || v.abs() <= DEGENERATE_RATIO * longest * longest * longest
}

/// What is wrong with a tet that [`is_degenerate`] refuses, for its error message: a
/// volume alone does not say it (a needle 1e30 m long has a large one).
pub(crate) fn degeneracy(p: [[f64; 3]; 4], v: f64) -> String {
    let longest = longest_edge(p);
    if !(v.is_finite() && longest.is_finite()) {
        format!("its coordinates are too large to compute its volume (volume {v:e}, longest edge {longest:e})")
    } else if v == 0.0 {
        "flat: its four corners lie in one plane (volume 0)".to_string()
    } else {
        // Divided one edge at a time: the cube of a long edge alone can overflow.
        let ratio = v.abs() / longest / longest / longest;
        format!(
            "badly shaped for its edge lengths: volume {:.3e} is {ratio:.1e} times its longest edge \
             ({longest:.3e}) cubed, and a usable tet needs more than {DEGENERATE_RATIO:e}",
            v.abs()
        )
    }
}

/// Rotates a triangle (keeping its winding) so that its smallest node is first.
fn rotate_min_first(f: [u32; 3]) -> [u32; 3] {
    if f[1] < f[0] && f[1] < f[2] {
        [f[1], f[2], f[0]]
    } else if f[2] < f[0] && f[2] < f[1] {
        [f[2], f[0], f[1]]
    } else {
        f
    }
}

/// Items grouped by a small integer key (compressed sparse rows of item indices).
struct Buckets {
    start: Vec<usize>,
    items: Vec<usize>,
}

impl Buckets {
    /// Groups `items` by `key(item) < n`, preserving the items' order within a group.
    fn new<T>(n: usize, items: &[T], key: impl Fn(&T) -> usize) -> Buckets {
        let mut start = vec![0usize; n + 1];
        for it in items {
            start[key(it) + 1] += 1;
        }
        for i in 0..n {
            start[i + 1] += start[i];
        }
        let mut fill = start.clone();
        let mut idx = vec![0usize; items.len()];
        for (k, it) in items.iter().enumerate() {
            let slot = &mut fill[key(it)];
            idx[*slot] = k;
            *slot += 1;
        }
        Buckets { start, items: idx }
    }

    /// Indices of the items with key `k`.
    fn get(&self, k: usize) -> &[usize] {
        &self.items[self.start[k]..self.start[k + 1]]
    }
}

pub(crate) fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

pub(crate) fn add(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

pub(crate) fn scale(a: [f64; 3], s: f64) -> [f64; 3] {
    [a[0] * s, a[1] * s, a[2] * s]
}

pub(crate) fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

pub(crate) fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}

pub(crate) fn norm(a: [f64; 3]) -> f64 {
    dot(a, a).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The unit corner tet, positively oriented.
    fn unit_tet() -> TetMesh {
        TetMesh {
            positions: vec![[0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
            tets: vec![[0, 1, 2, 3]],
        }
    }

    /// Two tets sharing the face (1, 2, 3).
    fn two_tets() -> TetMesh {
        let mut m = unit_tet();
        m.positions.push([1.0, 1.0, 1.0]);
        m.tets.push([4, 3, 2, 1]);
        m.orient();
        m
    }

    fn face_normal(m: &TetMesh, f: [u32; 3]) -> [f64; 3] {
        let p = f.map(|v| m.positions[v as usize]);
        cross(sub(p[1], p[0]), sub(p[2], p[0]))
    }

    #[test]
    fn volume_and_orientation() {
        let m = unit_tet();
        assert!((m.tet_volume(0) - 1.0 / 6.0).abs() < 1e-15);
        assert!(m.tet_volume(1).is_nan());
        let mut flipped = TetMesh { positions: m.positions.clone(), tets: vec![[0, 2, 1, 3]] };
        assert!(flipped.tet_volume(0) < 0.0);
        assert!(flipped.validate().unwrap_err().to_string().contains("inverted"));
        flipped.orient();
        assert!((flipped.tet_volume(0) - 1.0 / 6.0).abs() < 1e-15);
        assert!(TetMesh::new(m.positions.clone(), vec![[0, 2, 1, 3]]).is_ok());
    }

    #[test]
    fn edges_are_unique_and_sorted() {
        let m = two_tets();
        let e = m.edges();
        assert_eq!(e.len(), 9);
        assert!(e.windows(2).all(|w| w[0] < w[1]));
        assert!(e.iter().all(|[a, b]| a < b));
        assert_eq!(e[0], [0, 1]);
    }

    #[test]
    fn node_volumes_sum_to_total() {
        let m = two_tets();
        let total: f64 = m.node_volumes().iter().sum();
        assert!((total - m.total_volume()).abs() < 1e-15);
        assert!((m.node_volumes()[0] - 0.25 / 6.0).abs() < 1e-15);
    }

    #[test]
    fn surface_faces_point_outwards() {
        let m = two_tets();
        let faces = m.surface_triangles();
        // 8 faces in all, the shared one is interior.
        assert_eq!(faces.len(), 6);
        let centre = [0.4, 0.4, 0.4];
        for f in &faces {
            let n = face_normal(&m, *f);
            let c = m.positions[f[0] as usize];
            assert!(dot(n, sub(c, centre)) > 0.0, "face {f:?} points inwards");
            assert!(f[0] < f[1] && f[0] < f[2], "smallest node first");
        }
        assert_eq!(m.surface_nodes(), vec![0, 1, 2, 3, 4]);
        assert_eq!(m.surface_euler_characteristic(), Some(2));
    }

    #[test]
    fn translate_and_bounds() {
        let mut m = unit_tet();
        m.translate([1.0, 2.0, 3.0]);
        assert_eq!(m.bounds(), ([1.0, 2.0, 3.0], [2.0, 3.0, 4.0]));
        let empty = TetMesh { positions: vec![], tets: vec![] };
        assert_eq!(empty.bounds(), ([0.0; 3], [0.0; 3]));
        assert!(empty.validate().is_ok());
        assert!(empty.edges().is_empty());
        assert!(empty.surface_triangles().is_empty());
    }

    #[test]
    fn validate_reports_each_problem() {
        let base = unit_tet();
        let err = |m: TetMesh| m.validate().unwrap_err().to_string();

        let mut m = base.clone();
        m.tets[0][3] = 7;
        assert_eq!(err(m), "tet 0 refers to node 7, but there are only 4 nodes");

        let mut m = base.clone();
        m.tets[0][3] = 1;
        assert_eq!(err(m), "tet 0 uses node 1 twice");

        let mut m = base.clone();
        m.positions[3] = [0.5, 0.5, 0.0];
        assert!(err(m).starts_with("tet 0 is degenerate"));

        let mut m = base.clone();
        m.positions.push([5.0, 5.0, 5.0]);
        assert_eq!(err(m), "node 4 is not used by any tet");

        let mut m = base.clone();
        m.positions[2][1] = f64::NAN;
        assert_eq!(err(m), "node 2 has a non-finite position");
    }

    #[test]
    fn queries_tolerate_bad_indices() {
        let m = TetMesh { positions: vec![[0.0; 3]; 2], tets: vec![[0, 1, 5, 9], [0, 0, 1, 1], [0, 1, u32::MAX, 3]] };
        // No panics; bad tets are skipped or reported as they are.
        assert!(m.total_volume().is_nan());
        assert_eq!(m.node_volumes(), vec![0.0, 0.0]);
        // Huge indices must not make the queries allocate a table per possible node.
        assert!(m.edges().contains(&[1, u32::MAX]));
        let _ = m.surface_triangles();
        assert!(m.validate().is_err());
    }
}
