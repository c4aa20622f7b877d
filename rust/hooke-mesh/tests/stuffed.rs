//! Properties of the built-in stuffed meshes, with the real numbers printed.
//!
//! Run with `cargo test -p hooke-mesh --test stuffed -- --nocapture` to see them.

use std::sync::OnceLock;

use hooke_mesh::{
    MeshError, Resolution, Shape, TetMesh, mean_ratio, stuffed, stuffed_with_nodes, stuffed_with_spacing,
};

/// All nine built-in meshes, generated once for the whole test binary.
fn meshes() -> &'static [(Shape, Resolution, TetMesh)] {
    static MESHES: OnceLock<Vec<(Shape, Resolution, TetMesh)>> = OnceLock::new();
    MESHES.get_or_init(|| {
        let mut all = Vec::new();
        for shape in Shape::ALL {
            for res in Resolution::ALL {
                all.push((shape, res, stuffed(shape, res)));
            }
        }
        all
    })
}

/// Box meshes: the three built-in ones and one body of each published drop scene size.
fn boxes() -> &'static [(String, TetMesh)] {
    static BOXES: OnceLock<Vec<(String, TetMesh)>> = OnceLock::new();
    BOXES.get_or_init(|| {
        let mut all: Vec<(String, TetMesh)> = meshes()
            .iter()
            .filter(|(shape, _, _)| *shape == Shape::Box)
            .map(|(_, res, mesh)| (format!("{res:?}"), mesh.clone()))
            .collect();
        // A drop scene of n nodes has round(n / 2500) bodies of n / bodies nodes each.
        for size in [3858usize, 4737, 7282, 10223, 20587, 38233] {
            let bodies = (size as f64 / 2500.0).round().max(1.0) as usize;
            let mesh = stuffed_with_nodes(Shape::Box, size / bodies).expect("reachable target");
            all.push((format!("of drop {size}"), mesh));
        }
        all
    })
}

#[test]
fn node_counts_are_close_to_table_2() {
    for (shape, res, mesh) in meshes() {
        let target = shape.target_nodes(*res);
        let n = mesh.node_count();
        let err = n as f64 / target as f64 - 1.0;
        println!(
            "{shape:?} {res:?}: {n} nodes (target {target}, {:+.2}%), {} tets, {} edges",
            err * 100.0,
            mesh.tets.len(),
            mesh.edges().len()
        );
        assert!(err.abs() <= 0.15, "{shape:?} {res:?}: {n} vs {target}");
        // The search does much better than the required 15 %.
        assert!(err.abs() <= 0.03, "{shape:?} {res:?}: {n} vs {target}");
        if *shape == Shape::Box {
            assert!(err.abs() <= 0.011, "box {res:?}: {n} vs {target}");
        }
    }
}

#[test]
fn meshes_are_valid_and_positive() {
    for (shape, res, mesh) in meshes() {
        mesh.validate().unwrap_or_else(|e| panic!("{shape:?} {res:?}: {e}"));
        let mut min_quality = f64::INFINITY;
        for t in 0..mesh.tets.len() {
            assert!(mesh.tet_volume(t) > 0.0, "{shape:?} {res:?} tet {t}");
            let p = mesh.tet_positions(t).expect("indices in range");
            min_quality = min_quality.min(mean_ratio(p));
        }
        println!("{shape:?} {res:?}: worst mean-ratio quality {min_quality:.3}");
        // Isosurface stuffing keeps every tet well away from a sliver.
        assert!(min_quality > 0.25, "{shape:?} {res:?}: {min_quality}");
    }
}

#[test]
fn box_tets_stay_well_shaped_after_snapping_to_the_edges() {
    // Pulling rows of nodes onto the box's edges squashes the tets beside them; the
    // relaxation that follows must leave them as good as plain stuffing makes them.
    for (label, mesh) in boxes() {
        let mut worst_quality = f64::INFINITY;
        let mut worst_angle = f64::INFINITY;
        for t in 0..mesh.tets.len() {
            let p = mesh.tet_positions(t).expect("indices in range");
            worst_quality = worst_quality.min(mean_ratio(p));
            worst_angle = worst_angle.min(min_dihedral_degrees(p));
        }
        println!("box {label}: worst mean ratio {worst_quality:.3}, smallest dihedral angle {worst_angle:.2} degrees");
        assert!(worst_quality > 0.5, "box {label}: {worst_quality}");
        assert!(worst_angle > 20.0, "box {label}: {worst_angle}");
    }
}

#[test]
fn box_edges_are_straight_and_corners_are_nodes() {
    let points = Shape::Box.feature_points();
    let segments = Shape::Box.feature_segments();
    for (label, mesh) in boxes() {
        let faces = mesh.surface_triangles();
        for c in &points {
            assert!(mesh.positions.contains(c), "box {label} lacks corner {c:?}");
        }
        // No triangle cuts across an edge: each lies in one face of the cube.
        for f in &faces {
            let p = f.map(|v| mesh.positions[v as usize]);
            let in_a_face =
                (0..3).any(|axis| [-0.25, 0.25].iter().any(|&side| p.iter().all(|q| (q[axis] - side).abs() <= 1e-12)));
            assert!(in_a_face, "box {label}: triangle {p:?} cuts across an edge");
        }
        let mut edge_lengths = 0.0;
        let mut edge_count = 0;
        for f in &faces {
            for k in 0..3 {
                edge_lengths += dist(mesh.positions[f[k] as usize], mesh.positions[f[(k + 1) % 3] as usize]);
                edge_count += 1;
            }
        }
        let mean_edge = edge_lengths / edge_count as f64;
        let surface = mesh.surface_nodes();
        let mut on_edges = 0;
        for &[i, j] in &segments {
            let (a, b) = (points[i], points[j]);
            // Every surface node close to the edge is on it: nothing is left a little off
            // it, which is what draws a saw-tooth.
            let mut worst: f64 = 0.0;
            for &v in &surface {
                let d = distance_to_segment(mesh.positions[v as usize], a, b);
                if d < 0.25 * mean_edge {
                    worst = worst.max(d);
                    on_edges += 1;
                }
            }
            assert!(worst <= 1e-12, "box {label}: a node {worst} m off the edge {a:?}-{b:?}");
            // And the surface edges along it run the whole way from corner to corner.
            let mut along = 0.0;
            let mut seen = std::collections::BTreeSet::new();
            for f in &faces {
                for k in 0..3 {
                    let (u, w) = (f[k].min(f[(k + 1) % 3]), f[k].max(f[(k + 1) % 3]));
                    let (pu, pw) = (mesh.positions[u as usize], mesh.positions[w as usize]);
                    let on = |p| distance_to_segment(p, a, b) <= 1e-12;
                    if on(pu) && on(pw) && seen.insert((u, w)) {
                        along += dist(pu, pw);
                    }
                }
            }
            assert!((along - dist(a, b)).abs() <= 1e-12, "box {label}: {along} m of mesh edges along {a:?}-{b:?}");
        }
        println!(
            "box {label}: {} nodes, {on_edges} surface nodes on the 12 edges, mean surface edge {mean_edge:.4} m",
            mesh.node_count()
        );
    }
}

#[test]
fn volumes_match_the_bodies() {
    use std::f64::consts::PI;
    let exact = |shape: Shape| match shape {
        Shape::Box => 0.125,
        Shape::Sphere => 4.0 / 3.0 * PI * 0.3f64.powi(3),
        Shape::Torus => 2.0 * PI * PI * 0.3 * 0.12 * 0.12,
    };
    for (shape, res, mesh) in meshes() {
        let v = mesh.total_volume();
        let rel = v / exact(*shape) - 1.0;
        println!("{shape:?} {res:?}: volume {v:.6} m^3 ({:+.3}%)", rel * 100.0);
        let tolerance = match shape {
            // The box's surface is its six faces exactly: corners and edges are meshed.
            Shape::Box => 1e-12,
            Shape::Sphere => 0.05,
            Shape::Torus => 0.08,
        };
        assert!(rel.abs() <= tolerance, "{shape:?} {res:?}: {v}");
        // Boundary nodes lie on the surface, so the mesh is inscribed and never larger.
        assert!(v <= exact(*shape) * (1.0 + 1e-9), "{shape:?} {res:?}: {v}");
        assert!((exact(*shape) - shape.volume()).abs() < 1e-15);
    }
}

#[test]
fn node_volumes_sum_to_the_total() {
    for (shape, res, mesh) in meshes() {
        let lumped: f64 = mesh.node_volumes().iter().sum();
        let total = mesh.total_volume();
        assert!((lumped - total).abs() <= 1e-12 * total, "{shape:?} {res:?}: {lumped} vs {total}");
        assert!(mesh.node_volumes().iter().all(|&v| v > 0.0));
    }
}

#[test]
fn surfaces_are_closed_with_the_right_topology() {
    for (shape, res, mesh) in meshes() {
        let faces = mesh.surface_triangles();
        // Count how many boundary triangles share each boundary edge.
        let mut edges: Vec<[u32; 2]> = faces
            .iter()
            .flat_map(|f| [[f[0], f[1]], [f[1], f[2]], [f[2], f[0]]])
            .map(|[a, b]| [a.min(b), a.max(b)])
            .collect();
        edges.sort_unstable();
        let uses = edges.len();
        edges.dedup();
        assert_eq!(uses, 2 * edges.len(), "{shape:?} {res:?}: open surface");
        let v = mesh.surface_nodes().len() as i64;
        let chi = v - edges.len() as i64 + faces.len() as i64;
        println!("{shape:?} {res:?}: surface V={v} E={} F={} chi={chi}", edges.len(), faces.len());
        let expected = if *shape == Shape::Torus { 0 } else { 2 };
        assert_eq!(chi, expected, "{shape:?} {res:?}");
        assert_eq!(mesh.surface_euler_characteristic(), Some(expected));
        // Each directed edge appears once: neighbours' windings agree.
        let mut directed: Vec<[u32; 2]> =
            faces.iter().flat_map(|f| [[f[0], f[1]], [f[1], f[2]], [f[2], f[0]]]).collect();
        directed.sort_unstable();
        let n = directed.len();
        directed.dedup();
        assert_eq!(n, directed.len(), "{shape:?} {res:?}: inconsistent winding");
    }
}

#[test]
fn surface_is_wound_outwards_and_lies_on_the_body() {
    for (shape, res, mesh) in meshes() {
        let faces = mesh.surface_triangles();
        // The divergence theorem: sum of (centroid . area normal) / 3 is the volume,
        // which is positive only if normals point outwards.
        let mut enclosed = 0.0;
        for f in &faces {
            let [a, b, c] = f.map(|v| mesh.positions[v as usize]);
            let n = cross(sub(b, a), sub(c, a));
            let centroid = [0, 1, 2].map(|k| (a[k] + b[k] + c[k]) / 3.0);
            enclosed += dot(centroid, n) / 6.0;
        }
        let total = mesh.total_volume();
        assert!((enclosed - total).abs() <= 1e-9 * total, "{shape:?} {res:?}: {enclosed} vs {total}");
        let worst = mesh
            .surface_nodes()
            .iter()
            .map(|&v| shape.signed_distance(mesh.positions[v as usize]).abs())
            .fold(0.0, f64::max);
        assert!(worst < 1e-9, "{shape:?} {res:?}: surface node {worst} m off");
    }
}

#[test]
fn edges_are_unique_and_consistent() {
    for (shape, res, mesh) in meshes() {
        let edges = mesh.edges();
        assert!(edges.windows(2).all(|w| w[0] < w[1]), "sorted and unique");
        assert!(edges.iter().all(|&[a, b]| a < b));
        let n = mesh.node_count() as u32;
        assert!(edges.iter().all(|&[_, b]| b < n));
        // Every tet edge is listed.
        for t in &mesh.tets {
            for (i, j) in [(0, 1), (0, 2), (0, 3), (1, 2), (1, 3), (2, 3)] {
                let e = [t[i].min(t[j]), t[i].max(t[j])];
                assert!(edges.binary_search(&e).is_ok());
            }
        }
        // Euler's formula for a ball triangulation: V - E + F - T = 1 (torus: 0).
        let faces = interior_and_boundary_faces(mesh);
        let chi = mesh.node_count() as i64 - edges.len() as i64 + faces as i64 - mesh.tets.len() as i64;
        assert_eq!(chi, if *shape == Shape::Torus { 0 } else { 1 });
        let ratio = edges.len() as f64 / mesh.node_count() as f64;
        println!("{shape:?} {res:?}: {} edges per node", ratio);
        // A BCC interior node has 14 neighbours (7 edges per node); the boundary
        // layer lowers the average in these small meshes.
        assert!(ratio > 5.0 && ratio < 7.0, "{shape:?} {res:?}: {ratio}");
    }
}

#[test]
fn edges_per_node_approach_the_bcc_value() {
    // Every interior BCC vertex has 14 neighbours, i.e. 7 edges per node; the boundary
    // layer's share shrinks as the mesh grows.
    let mut last = 0.0;
    for target in [1000, 12000] {
        let mesh = stuffed_with_nodes(Shape::Box, target).expect("reachable target");
        let ratio = mesh.edges().len() as f64 / mesh.node_count() as f64;
        println!("box with {} nodes: {ratio:.3} edges per node", mesh.node_count());
        assert!(ratio > last && ratio < 7.0);
        last = ratio;
    }
    assert!(last > 6.2, "{last}");
}

#[test]
fn generation_is_deterministic() {
    for (shape, res, mesh) in meshes() {
        let again = stuffed(*shape, *res);
        assert_eq!(&again, mesh, "{shape:?} {res:?}");
        // Bit for bit, not just within tolerance.
        let bits = |m: &TetMesh| -> Vec<u64> { m.positions.iter().flatten().map(|c| c.to_bits()).collect() };
        assert_eq!(bits(&again), bits(mesh));
    }
}

#[test]
fn bodies_are_centred_with_the_documented_size() {
    for (shape, res, mesh) in meshes() {
        let (lo, hi) = mesh.bounds();
        let half = match shape {
            Shape::Box => [0.25; 3],
            Shape::Sphere => [0.3; 3],
            Shape::Torus => [0.42, 0.12, 0.42],
        };
        for k in 0..3 {
            assert!(hi[k] <= half[k] + 1e-9 && lo[k] >= -half[k] - 1e-9);
            // Within a lattice spacing or so of the extremes.
            assert!(hi[k] > 0.8 * half[k] && lo[k] < -0.8 * half[k], "{shape:?} {res:?}");
        }
        if *shape == Shape::Box {
            // The box keeps its corners and its flat faces.
            for corner in 0..8 {
                let c = [corner & 1, (corner >> 1) & 1, corner >> 2].map(|b| if b == 1 { 0.25 } else { -0.25 });
                assert!(mesh.positions.iter().any(|p| dist(*p, c) < 1e-12), "box {res:?} lacks corner {c:?}");
            }
            assert_eq!(lo, [-0.25; 3]);
            assert_eq!(hi, [0.25; 3]);
        }
    }
}

#[test]
fn translate_moves_the_bounds() {
    let mut mesh = meshes()[0].2.clone();
    let (lo, hi) = mesh.bounds();
    mesh.translate([1.0, -2.0, 0.5]);
    let (lo2, hi2) = mesh.bounds();
    for k in 0..3 {
        let d = [1.0, -2.0, 0.5][k];
        assert!((lo2[k] - lo[k] - d).abs() < 1e-12 && (hi2[k] - hi[k] - d).abs() < 1e-12);
    }
    assert!(mesh.validate().is_ok());
}

#[test]
fn other_node_counts() {
    for shape in Shape::ALL {
        for target in [100, 400, 4000] {
            let mesh = stuffed_with_nodes(shape, target).expect("reachable target");
            let n = mesh.node_count();
            println!("{shape:?} for {target}: {n} nodes");
            assert!((n as f64 / target as f64 - 1.0).abs() <= 0.15);
            assert!(mesh.validate().is_ok());
        }
    }
}

#[test]
fn out_of_range_targets_are_rejected() {
    for target in [0, 10, 49, 5_000_001, usize::MAX] {
        match stuffed_with_nodes(Shape::Box, target) {
            Err(MeshError::Invalid(msg)) => assert!(msg.contains("outside"), "{msg}"),
            other => panic!("target {target}: {other:?}"),
        }
    }
}

#[test]
fn explicit_spacing() {
    let mesh = stuffed_with_spacing(Shape::Sphere, 0.05).expect("valid spacing");
    assert!(mesh.validate().is_ok());
    let (_, hi) = mesh.bounds();
    assert!((hi[0] - 0.3).abs() < 1e-9, "symmetric lattice reaches the poles");
    for bad in [0.0, -1.0, f64::NAN, f64::INFINITY, 1e-9, 10.0] {
        assert!(stuffed_with_spacing(Shape::Sphere, bad).is_err(), "{bad}");
    }
}

fn interior_and_boundary_faces(mesh: &TetMesh) -> usize {
    let mut faces: Vec<[u32; 3]> = mesh
        .tets
        .iter()
        .flat_map(|t| [[t[0], t[1], t[2]], [t[0], t[1], t[3]], [t[0], t[2], t[3]], [t[1], t[2], t[3]]])
        .map(|mut f| {
            f.sort_unstable();
            f
        })
        .collect();
    faces.sort_unstable();
    faces.dedup();
    faces.len()
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn dist(a: [f64; 3], b: [f64; 3]) -> f64 {
    dot(sub(a, b), sub(a, b)).sqrt()
}

fn distance_to_segment(p: [f64; 3], a: [f64; 3], b: [f64; 3]) -> f64 {
    let d = sub(b, a);
    let t = (dot(sub(p, a), d) / dot(d, d)).clamp(0.0, 1.0);
    dist(p, [a[0] + t * d[0], a[1] + t * d[1], a[2] + t * d[2]])
}

/// The smallest of a tet's six dihedral angles, in degrees.
fn min_dihedral_degrees(p: [[f64; 3]; 4]) -> f64 {
    let mut smallest = f64::INFINITY;
    for (i, j, k, l) in [(0, 1, 2, 3), (0, 2, 1, 3), (0, 3, 1, 2), (1, 2, 0, 3), (1, 3, 0, 2), (2, 3, 0, 1)] {
        // The angle at edge i-j between the faces through k and through l.
        let e = sub(p[j], p[i]);
        let n1 = cross(e, sub(p[k], p[i]));
        let n2 = cross(e, sub(p[l], p[i]));
        let cos = dot(n1, n2) / (dot(n1, n1) * dot(n2, n2)).sqrt();
        smallest = smallest.min(cos.clamp(-1.0, 1.0).acos().to_degrees());
    }
    smallest
}
