//! Tetrahedral meshes for Hooke.
//!
//! * [`TetMesh`]: node positions and positively oriented tets, with the queries a
//!   mass-spring model needs (edges, lumped node volumes, boundary faces).
//! * [`stuffed`] and [`stuffed_with_nodes`]: procedural meshes of the built-in bodies
//!   ([`Shape`]) by isosurface stuffing on a body-centred cubic lattice, in the spirit of
//!   Labelle & Shewchuk, "Isosurface stuffing: fast tetrahedral meshes with good dihedral
//!   angles" (2007).
//! * [`read_tetgen`], [`parse_tetgen`] and [`write_tetgen`]: TetGen `.node`/`.ele` files.
//!
//! ```
//! use hooke_mesh::{stuffed, Resolution, Shape};
//!
//! let mesh = stuffed(Shape::Sphere, Resolution::Small);
//! assert!(mesh.validate().is_ok());
//! let volume: f64 = mesh.node_volumes().iter().sum();
//! assert!((volume - Shape::Sphere.volume()).abs() < 0.05 * Shape::Sphere.volume());
//! ```

mod error;
mod mesh;
mod search;
mod shape;
mod snap;
mod stuffing;
mod tetgen;

pub use error::MeshError;
pub use mesh::{DEGENERATE_RATIO, TetMesh, signed_volume};
pub use shape::{Resolution, Shape};
pub use snap::mean_ratio;
pub use tetgen::{parse_tetgen, read_tetgen, write_tetgen};

/// Smallest node count [`stuffed_with_nodes`] accepts.
pub const MIN_TARGET_NODES: usize = 50;
/// Largest node count [`stuffed_with_nodes`] accepts.
pub const MAX_TARGET_NODES: usize = 5_000_000;
/// Largest relative difference between the requested and the produced node count.
pub const NODE_COUNT_TOLERANCE: f64 = 0.15;

/// The built-in body, centred at the origin, stuffed to the paper's Table 2 node count.
///
/// Box: cube of side 0.5 m; sphere: radius 0.3 m; torus: major radius 0.3 m, tube
/// radius 0.12 m, axis along y (lying flat, ring in the x-z plane). The node count is
/// within a few percent of [`Shape::target_nodes`]; the mesh is the same on every call.
pub fn stuffed(shape: Shape, res: Resolution) -> TetMesh {
    // The built-in targets are all reachable (the tests check each one), so the empty
    // fallback only keeps this function total.
    stuffed_with_nodes(shape, shape.target_nodes(res))
        .unwrap_or_else(|_| TetMesh { positions: Vec::new(), tets: Vec::new() })
}

/// Stuffs the shape with the lattice spacing whose node count is closest to `target_nodes`.
///
/// The spacing (and the lattice's shift) is found by a deterministic search, so equal
/// requests give identical meshes. Lattices whose stuffing would have to drop a flattened
/// tet, or whose boundary is not a closed surface of the body's topology, are passed
/// over. The result passes [`TetMesh::validate`].
///
/// # Errors
///
/// [`MeshError::Invalid`] when `target_nodes` is outside
/// [`MIN_TARGET_NODES`]`..=`[`MAX_TARGET_NODES`], or when no lattice gets within
/// [`NODE_COUNT_TOLERANCE`] of it with a good mesh (which happens for the coarsest
/// spheres and tori, below about 60 and 80 nodes).
pub fn stuffed_with_nodes(shape: Shape, target_nodes: usize) -> Result<TetMesh, MeshError> {
    if !(MIN_TARGET_NODES..=MAX_TARGET_NODES).contains(&target_nodes) {
        return Err(MeshError::Invalid(format!(
            "target node count {target_nodes} is outside {MIN_TARGET_NODES}..={MAX_TARGET_NODES}"
        )));
    }
    let candidates = search::candidates(shape, target_nodes);
    // A lattice that drops tets is unusual; the next few candidates are nearly as close.
    for c in candidates.iter().take(16) {
        if search::relative_error(c.nodes, target_nodes) > NODE_COUNT_TOLERANCE {
            break;
        }
        let Ok(stuffing) = stuffing::Stuffing::new(shape, c.spacing, c.offset) else {
            continue;
        };
        let built = stuffing.build();
        // Too coarse a lattice can pinch a torus's tube or fill its hole.
        let right_topology = built.mesh.surface_euler_characteristic() == Some(shape.surface_euler_characteristic());
        if built.dropped == 0 && right_topology && built.mesh.validate().is_ok() {
            return Ok(built.mesh);
        }
    }
    Err(MeshError::Invalid(format!(
        "cannot stuff {shape:?} with about {target_nodes} nodes: no lattice within {}% gives a valid mesh",
        NODE_COUNT_TOLERANCE * 100.0
    )))
}

/// Stuffs the shape on the lattice of spacing `spacing` metres with a corner at the origin.
///
/// Useful for meshes of a given resolution rather than a given node count.
///
/// # Errors
///
/// [`MeshError::Invalid`] when the spacing is not positive and finite, when the lattice
/// would be absurdly large, or when the result fails [`TetMesh::validate`] (a spacing so
/// coarse that nothing of the body is left, for instance).
pub fn stuffed_with_spacing(shape: Shape, spacing: f64) -> Result<TetMesh, MeshError> {
    let mesh = stuffing::Stuffing::new(shape, spacing, [0.0; 3])?.build().mesh;
    if mesh.tets.is_empty() {
        return Err(MeshError::Invalid(format!("spacing {spacing} m is too coarse to mesh {shape:?}")));
    }
    mesh.validate()?;
    Ok(mesh)
}
