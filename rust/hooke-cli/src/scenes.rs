//! Turning `--scene/--size/--mesh` and `--backend` into a scene and a backend.

use std::path::PathBuf;

use clap::Args;
use hooke::hooke_mesh;
use hooke::{
    Backend, Cpu, Geometry, Layout, Mass, PaperMutex, Real, Scene, SceneError, SceneKind, SceneParams, Size, TetSpec,
};

use crate::error::CliError;

/// Which scene to build.
#[derive(Args, Clone, Debug, Default)]
pub struct SceneArgs {
    /// cloth (size WxH), box | sphere | torus (size small|medium|large), drop (size = node count)
    #[arg(long, default_value = "cloth")]
    pub scene: String,
    /// Scene size; default 50x50 for cloth, small for tet bodies, 3858 for drop
    #[arg(long)]
    pub size: Option<String>,
    /// A TetGen mesh (FILE.node with FILE.ele beside it), dropped onto the floor; replaces --scene/--size
    #[arg(long)]
    pub mesh: Option<PathBuf>,
    /// Stiffness: cloth structural and shear springs in N/m (bending keeps 1/5 of it); tet Young's modulus in Pa
    #[arg(long, allow_negative_numbers = true)]
    pub stiffness: Option<f64>,
    /// Damping: cloth dashpot in N·s/m; tet stiffness-proportional dashpot in s
    #[arg(long, allow_negative_numbers = true)]
    pub damping: Option<f64>,
    /// Cloth node mass in kg (the paper's parameter; the density is m / spacing²)
    #[arg(long, allow_negative_numbers = true)]
    pub mass: Option<f64>,
    /// Density: cloth kg/m² (default 0.1), tet bodies kg/m³ (default 200)
    #[arg(long, allow_negative_numbers = true)]
    pub density: Option<f64>,
    /// Cloth bending stiffness in N/m (default 10, or 1/5 of --stiffness); 0 removes the bending springs
    #[arg(long, allow_negative_numbers = true)]
    pub bending: Option<f64>,
    /// Air drag in 1/s (v *= exp(-drag dt)); default 0
    #[arg(long, allow_negative_numbers = true)]
    pub drag: Option<f64>,
    /// Gravity in m/s², pointing down (default 9.81; 0 turns it off)
    #[arg(long, allow_negative_numbers = true)]
    pub gravity: Option<f64>,
    /// Tet bodies: nodes tested against the floor, all (default) or surface
    #[arg(long)]
    pub contact: Option<String>,
}

/// The scene name and size as reported.
#[derive(Clone, Debug)]
pub struct SceneLabel {
    pub scene: String,
    pub size: String,
}

/// The built-in scenes' names, in the catalogue's order.
pub fn scene_names() -> Vec<&'static str> {
    SceneKind::ALL.iter().map(|k| k.name()).collect()
}

impl SceneArgs {
    pub fn label(&self) -> SceneLabel {
        if let Some(mesh) = &self.mesh {
            return SceneLabel { scene: "mesh".into(), size: mesh.display().to_string() };
        }
        let size = self
            .size
            .clone()
            .unwrap_or_else(|| SceneKind::parse(&self.scene).map_or("small", SceneKind::default_size).to_string());
        SceneLabel { scene: self.scene.clone(), size }
    }

    /// Builds the scene in scalar `T` from the core's catalogue.
    pub fn build<T: Real>(&self) -> Result<Scene<T>, CliError> {
        let params = self.params()?;
        let mut geometry = if let Some(mesh) = &self.mesh {
            let m = hooke_mesh::read_tetgen(mesh).map_err(hooke::SceneError::from)?;
            Geometry::tet(TetSpec::single("mesh", m))
        } else {
            let kind = SceneKind::parse(&self.scene).ok_or_else(|| {
                CliError::option("--scene", format!("{}: expected one of {}", self.scene, scene_names().join(", ")))
            })?;
            let size = self.label().size;
            let size_error = |e: SceneError| match e {
                SceneError::InvalidSize { given, reason } => CliError::option("--size", format!("{given}: {reason}")),
                other => other.into(),
            };
            Size::parse(kind, &size).and_then(Geometry::new).map_err(size_error)?
        };
        geometry.build(&params).map_err(|e| match e {
            SceneError::InvalidSize { given, reason } => CliError::option("--size", format!("{given}: {reason}")),
            SceneError::NotApplicable { name, reason } => CliError::option(option_of(name), reason.to_string()),
            other => other.into(),
        })
    }

    /// The options as the catalogue's parameters (checked when the scene is built).
    fn params(&self) -> Result<SceneParams, CliError> {
        let mass = match (self.mass, self.density) {
            (Some(_), Some(_)) => return Err(CliError::option("--mass", "give --mass or --density, not both")),
            (Some(m), None) => Some(Mass::PerNode(m)),
            (None, d) => d.map(Mass::Density),
        };
        let contact = match &self.contact {
            None => None,
            Some(c) => Some(
                hooke::Contact::parse(c)
                    .ok_or_else(|| CliError::option("--contact", format!("{c}: expected all or surface")))?,
            ),
        };
        let gravity = match self.gravity {
            None => None,
            Some(g) if g.is_finite() => Some([0.0, -g, 0.0]),
            Some(g) => return Err(CliError::option("--gravity", format!("{g}: must be a finite number"))),
        };
        Ok(SceneParams {
            stiffness: self.stiffness,
            damping: self.damping,
            mass,
            bending: self.bending,
            drag: self.drag,
            gravity,
            contact,
        })
    }
}

/// The option that sets a catalogue parameter.
fn option_of(parameter: &str) -> &'static str {
    match parameter {
        "bending" => "--bending",
        "contact" => "--contact",
        "node mass" => "--mass",
        _ => "--scene",
    }
}

pub const BACKENDS: [&str; 5] = ["serial", "threads", "paper-mutex", "gpu", "gpu-hybrid"];

/// Why a backend cannot run here, if it cannot.
pub fn unavailable(backend: &str) -> Option<String> {
    match backend {
        "gpu" | "gpu-hybrid" => crate::gpu::unavailable(),
        _ => None,
    }
}

/// Makes a backend by its CLI name.
pub fn make_backend<T: Real>(
    name: &str,
    threads: usize,
    layout: Option<Layout>,
    min_parallel: Option<usize>,
) -> Result<Box<dyn Backend<T>>, CliError> {
    let cpu = |c: Cpu<T>| {
        let c = c.with_layout(layout);
        match min_parallel {
            Some(n) => c.with_min_parallel(n),
            None => c,
        }
    };
    if let Some(reason) = unavailable(name) {
        return Err(CliError::BackendUnavailable { backend: name.into(), reason });
    }
    Ok(match name {
        "serial" => Box::new(cpu(Cpu::serial())),
        "threads" => Box::new(cpu(Cpu::threads(threads)?)),
        "paper-mutex" => Box::new(PaperMutex::new(threads)?),
        // `gpu` is not a core backend: bench and paper run it through crate::gpu.
        "gpu" => return Err(crate::gpu::not_a_backend()),
        "gpu-hybrid" => crate::gpu::hybrid::<T>(threads, layout, min_parallel)?,
        other => {
            return Err(CliError::option(
                "--backend",
                format!("{other}: expected one of {}, or all", BACKENDS.join(", ")),
            ));
        }
    })
}

/// Default thread count: every core.
pub fn default_threads() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

/// The worker threads to run with: `--threads` (at least 1), at most one per core, or every
/// core by default. More threads than cores only take turns on them, so a larger request is
/// capped, with a warning, and the records report the threads that ran.
///
/// # Errors
/// `--threads` 0.
pub fn threads(requested: Option<usize>) -> Result<usize, CliError> {
    let cores = default_threads();
    match requested {
        None => Ok(cores),
        Some(0) => Err(CliError::option("--threads", "must be at least 1")),
        Some(n) if n > cores => {
            eprintln!("hooke: warning: --threads {n}: this machine has {cores} cores; using {cores}");
            Ok(cores)
        }
        Some(n) => Ok(n),
    }
}
