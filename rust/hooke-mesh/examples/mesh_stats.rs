//! Prints size, volume, quality and timing of the built-in stuffed meshes.
//!
//! Run with `cargo run --release -p hooke-mesh --example mesh_stats`.

use std::time::Instant;

use hooke_mesh::{Resolution, Shape, mean_ratio, stuffed};

fn main() {
    println!("shape   res     target nodes  err%   tets  edges  e/n   volume    vol err%  min q  min dihedral  ms");
    for shape in Shape::ALL {
        for res in Resolution::ALL {
            let start = Instant::now();
            let mesh = stuffed(shape, res);
            let ms = start.elapsed().as_secs_f64() * 1e3;
            let target = shape.target_nodes(res);
            let n = mesh.node_count();
            let edges = mesh.edges().len();
            let volume = mesh.total_volume();
            let mut min_q = f64::INFINITY;
            let mut min_angle = f64::INFINITY;
            for t in 0..mesh.tets.len() {
                let Some(p) = mesh.tet_positions(t) else { continue };
                min_q = min_q.min(mean_ratio(p));
                min_angle = min_angle.min(min_dihedral_degrees(p));
            }
            println!(
                "{:<7} {:<7} {target:>6} {n:>5} {:>+6.2} {:>6} {edges:>6} {:.2} {volume:.6} {:>+7.3}  {min_q:.3}  {min_angle:>6.2}  {ms:>7.2}",
                format!("{shape:?}"),
                format!("{res:?}"),
                (n as f64 / target as f64 - 1.0) * 100.0,
                mesh.tets.len(),
                edges as f64 / n as f64,
                (volume / shape.volume() - 1.0) * 100.0,
            );
        }
    }
}

/// Smallest dihedral angle of a tet, in degrees.
fn min_dihedral_degrees(p: [[f64; 3]; 4]) -> f64 {
    let sub = |a: [f64; 3], b: [f64; 3]| [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
    let cross =
        |a: [f64; 3], b: [f64; 3]| [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
    let dot = |a: [f64; 3], b: [f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    let mut min = f64::INFINITY;
    for (i, j, k, l) in [(0, 1, 2, 3), (0, 2, 1, 3), (0, 3, 1, 2), (1, 2, 0, 3), (1, 3, 0, 2), (2, 3, 0, 1)] {
        let e = sub(p[j], p[i]);
        let n1 = cross(e, sub(p[k], p[i]));
        let n2 = cross(e, sub(p[l], p[i]));
        let c = dot(n1, n2) / (dot(n1, n1) * dot(n2, n2)).sqrt();
        min = min.min(c.clamp(-1.0, 1.0).acos().to_degrees());
    }
    min
}
