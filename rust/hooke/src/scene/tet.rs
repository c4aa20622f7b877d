//! Tetrahedral soft bodies dropped onto a floor; springs are the tet edges.

use hooke_mesh::{Resolution, Shape, TetMesh};

use super::{Scene, SceneError, check_fits, non_negative, positive, unit};
use crate::model::{Body, Floor, SpringList, Springs};
use crate::{Model, Real, State, Vec3s};

/// Material of the tet scenes (README, "Scenes"; fixed once published).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TetMaterial {
    /// Density, kg/m³. Default 200 (a soft foam).
    pub density: f64,
    /// Young's modulus, Pa; edge stiffness is `E · V_e / L²` with `V_e` a sixth of
    /// the volume of the tets around the edge. Default 2e4.
    pub young: f64,
    /// Stiffness-proportional dashpot, s: `c = β k` per spring. Default 1e-3.
    pub damping: f64,
    /// Floor restitution in [0, 1]. Default 0.5.
    pub restitution: f64,
    /// Floor friction coefficient. Default 0.4.
    pub friction: f64,
}

impl Default for TetMaterial {
    fn default() -> Self {
        Self { density: 200.0, young: 2.0e4, damping: 1.0e-3, restitution: 0.5, friction: 0.4 }
    }
}

/// Which nodes of a tet body are tested against the floor.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Contact {
    /// Every node. The default: a mass-spring tet body has no volume term,
    /// so on impact its interior can pass through its own bottom surface and
    /// the floor (measured, README "Skips": the small sphere's interior ends
    /// 0.22 m below the floor and is still moving at 4 s with surface-only tests).
    #[default]
    AllNodes,
    /// Surface nodes only (about half of a small body's): right for bodies
    /// stiff enough not to invert, and the cheaper test.
    Surface,
}

impl Contact {
    pub fn name(self) -> &'static str {
        match self {
            Contact::AllNodes => "all",
            Contact::Surface => "surface",
        }
    }

    pub fn parse(s: &str) -> Option<Self> {
        [Contact::AllNodes, Contact::Surface].into_iter().find(|c| c.name() == s)
    }
}

/// One or more tet meshes dropped onto the floor `y = 0`.
#[derive(Clone, Debug)]
pub struct TetSpec {
    /// Bodies with their names, each already placed in the world.
    pub bodies: Vec<(String, TetMesh)>,
    pub material: TetMaterial,
    /// Which nodes meet the floor. Default: all.
    pub contact: Contact,
    /// Gravity, m/s². Default (0, -9.81, 0).
    pub gravity: [f64; 3],
    /// Air drag, 1/s. Default 0.
    pub drag: f64,
}

/// Height of a body's lowest node above the floor at the start, metres.
pub const DROP_HEIGHT: f64 = 0.5;

impl TetSpec {
    /// A single body with its lowest node `DROP_HEIGHT` above the floor.
    pub fn single(name: &str, mut mesh: TetMesh) -> Self {
        let (lo, _) = mesh.bounds();
        mesh.translate([0.0, DROP_HEIGHT - lo[1], 0.0]);
        Self {
            bodies: vec![(name.to_string(), mesh)],
            material: TetMaterial::default(),
            contact: Contact::default(),
            gravity: [0.0, -9.81, 0.0],
            drag: 0.0,
        }
    }

    /// A built-in shape at a paper resolution.
    pub fn shape(shape: Shape, res: Resolution) -> Self {
        Self::single(&format!("{shape:?} {res:?}").to_lowercase(), hooke_mesh::stuffed(shape, res))
    }

    /// Builds the scene.
    ///
    /// # Errors
    /// `InvalidParameter` for NaN/negative material values, `Mesh` for an invalid mesh.
    pub fn build<T: Real>(&self) -> Result<Scene<T>, SceneError> {
        let mat = &self.material;
        let rho = positive("density", mat.density)?;
        let young = positive("stiffness (Young's modulus)", mat.young)?;
        let beta = non_negative("damping", mat.damping)?;
        let e = unit("restitution", mat.restitution)?;
        let mu = non_negative("friction", mat.friction)?;
        non_negative("drag", self.drag)?;
        let nodes: usize = self.bodies.iter().map(|(_, m)| m.node_count()).sum();
        check_fits("tet scene", nodes as u128 * 400)?;
        let mut points = Vec::with_capacity(nodes);
        let mut mass = Vec::with_capacity(nodes);
        let (mut a, mut b, mut rest, mut k) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
        let mut bodies = Vec::new();
        let mut triangles = Vec::new();
        let mut surface = Vec::new();
        for (name, mesh) in &self.bodies {
            mesh.validate()?;
            let base = points.len();
            points.extend_from_slice(&mesh.positions);
            mass.extend(mesh.node_volumes().iter().map(|v| v * rho));
            let first_spring = a.len();
            let edges = mesh.edges();
            let edge_volume = edge_volumes(mesh, &edges);
            for (e, vol) in edges.iter().zip(edge_volume) {
                let (p, q) = (mesh.positions[e[0] as usize], mesh.positions[e[1] as usize]);
                let l2 = (0..3).map(|c| (q[c] - p[c]).powi(2)).sum::<f64>();
                a.push(base as u32 + e[0]);
                b.push(base as u32 + e[1]);
                rest.push(l2.sqrt());
                k.push(young * vol / l2);
            }
            triangles.extend(mesh.surface_triangles().iter().map(|t| t.map(|i| i + base as u32)));
            surface.extend(mesh.surface_nodes().iter().map(|&i| i + base as u32));
            bodies.push(Body { name: name.clone(), nodes: base..points.len(), springs: first_spring..a.len() });
        }
        // Gershgorin-style step as for the cloth: 0.1 sqrt(m_i / Σ_j k_ij), worst node.
        let mut ksum = vec![0.0; nodes];
        for s in 0..a.len() {
            ksum[a[s] as usize] += k[s];
            ksum[b[s] as usize] += k[s];
        }
        let dt = mass
            .iter()
            .zip(&ksum)
            .filter(|(_, k)| **k > 0.0)
            .map(|(m, k)| 0.1 * (m / k).sqrt())
            .fold(f64::INFINITY, f64::min);
        let dt = if dt.is_finite() { dt } else { 1e-3 };
        let cast = |v: &[f64]| v.iter().map(|&x| T::from_f64(x)).collect::<Vec<T>>();
        let c: Vec<f64> = k.iter().map(|k| beta * k).collect();
        let list = SpringList::new(nodes, a, b, cast(&rest), cast(&k), cast(&c));
        let model = Model {
            node_inv_mass: mass.iter().map(|m| T::from_f64(1.0 / m)).collect(),
            node_mass: mass,
            springs: Springs::List(list),
            floor: Some(Floor { height: T::ZERO, restitution: T::from_f64(e), friction: T::from_f64(mu) }),
            surface_nodes: (self.contact == Contact::Surface).then_some(surface),
            gravity: self.gravity.map(T::from_f64),
            drag: T::from_f64(self.drag),
            bodies,
            version: Model::<T>::next_version(),
        };
        Ok(Scene { model, initial: State::at_rest(Vec3s::from_f64(&points)), dt, triangles })
    }
}

/// A sixth of the volume of the tets around each edge (edges sorted as `TetMesh::edges`).
fn edge_volumes(mesh: &TetMesh, edges: &[[u32; 2]]) -> Vec<f64> {
    let mut vol = vec![0.0; edges.len()];
    for (t, tet) in mesh.tets.iter().enumerate() {
        let v = mesh.tet_volume(t).abs() / 6.0;
        for (i, j) in [(0, 1), (0, 2), (0, 3), (1, 2), (1, 3), (2, 3)] {
            let key = [tet[i].min(tet[j]), tet[i].max(tet[j])];
            if let Ok(e) = edges.binary_search(&key) {
                vol[e] += v;
            }
        }
    }
    vol
}

/// Several bodies in one solve, sized to a target node count (the paper's Table 3).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct DropSpec {
    pub target_nodes: usize,
}

impl DropSpec {
    /// Bodies of about 2,500 nodes each, cycling box, sphere, torus, on a grid
    /// 0.9 m apart (they never touch), lowest nodes 0.5 to 0.9 m above the floor.
    ///
    /// # Errors
    /// `InvalidSize` for fewer than 100 or more than 5,000,000 nodes.
    pub fn to_tet(&self) -> Result<TetSpec, SceneError> {
        let n = self.target_nodes;
        if !(100..=5_000_000).contains(&n) {
            return Err(SceneError::InvalidSize {
                given: n.to_string(),
                reason: "a drop scene needs between 100 and 5000000 nodes".into(),
            });
        }
        let count = (n as f64 / 2500.0).round().max(1.0) as usize;
        let shapes = [Shape::Box, Shape::Sphere, Shape::Torus];
        let meshes: Vec<TetMesh> = shapes
            .iter()
            .take(count.min(3))
            .map(|&s| hooke_mesh::stuffed_with_nodes(s, n / count))
            .collect::<Result<_, _>>()?;
        let side = (count as f64).sqrt().ceil() as usize;
        let mut bodies = Vec::with_capacity(count);
        for i in 0..count {
            let mut m = meshes[i % meshes.len()].clone();
            let (lo, _) = m.bounds();
            let (gx, gz) = ((i % side) as f64, (i / side) as f64);
            m.translate([gx * 0.9, DROP_HEIGHT + 0.2 * (i % 3) as f64 - lo[1], gz * 0.9]);
            bodies.push((format!("{:?} {}", shapes[i % 3], i).to_lowercase(), m));
        }
        Ok(TetSpec {
            bodies,
            material: TetMaterial::default(),
            contact: Contact::default(),
            gravity: [0.0, -9.81, 0.0],
            drag: 0.0,
        })
    }
}
