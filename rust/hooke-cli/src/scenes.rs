//! Turning `--scene/--size/--mesh` and `--backend` into a scene and a backend.

use std::path::PathBuf;

use clap::Args;
use hooke::hooke_mesh::{self, Resolution, Shape};
use hooke::{Backend, ClothSpec, Cpu, DropSpec, Layout, PaperMutex, Real, Scene, TetSpec};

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
    /// Mass: cloth node mass in kg; tet density in kg/m³
    #[arg(long, allow_negative_numbers = true)]
    pub mass: Option<f64>,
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

pub const SCENES: [&str; 5] = ["cloth", "box", "sphere", "torus", "drop"];

impl SceneArgs {
    pub fn label(&self) -> SceneLabel {
        if let Some(mesh) = &self.mesh {
            return SceneLabel { scene: "mesh".into(), size: mesh.display().to_string() };
        }
        let size = self.size.clone().unwrap_or_else(|| {
            match self.scene.as_str() {
                "cloth" => "50x50",
                "drop" => "3858",
                _ => "small",
            }
            .to_string()
        });
        SceneLabel { scene: self.scene.clone(), size }
    }

    /// Builds the scene in scalar `T`.
    pub fn build<T: Real>(&self) -> Result<Scene<T>, CliError> {
        let label = self.label();
        if let Some(mesh) = &self.mesh {
            let m = hooke_mesh::read_tetgen(mesh).map_err(hooke::SceneError::from)?;
            return Ok(self.material(TetSpec::single("mesh", m))?.build()?);
        }
        let size = label.size.as_str();
        match self.scene.as_str() {
            "cloth" => {
                let (w, h) = ClothSpec::parse_size(size).map_err(|e| CliError::option("--size", e.to_string()))?;
                let mut spec = ClothSpec::new(w, h);
                if let Some(k) = self.stiffness {
                    (spec.structural_k, spec.shear_k, spec.bending_k) = (k, k, k / 5.0);
                }
                if let Some(c) = self.damping {
                    spec.damping = c;
                }
                if let Some(m) = self.mass {
                    // Node mass m on a grid of spacing h: areal density m / h².
                    spec.areal_density = m / (spec.spacing() * spec.spacing());
                }
                if let Some(k) = self.bending {
                    spec.bending_k = k;
                }
                if let Some(d) = self.drag {
                    spec.drag = d;
                }
                if let Some(g) = self.gravity_vector()? {
                    spec.gravity = g;
                }
                if self.contact.is_some() {
                    return Err(CliError::option("--contact", "applies to tet bodies, not the cloth (no floor)"));
                }
                spec.build().map_err(|e| match e {
                    hooke::SceneError::InvalidSize { reason, .. } => {
                        CliError::option("--size", format!("{size}: {reason}"))
                    }
                    other => other.into(),
                })
            }
            "box" | "sphere" | "torus" => {
                let shape = match self.scene.as_str() {
                    "box" => Shape::Box,
                    "sphere" => Shape::Sphere,
                    _ => Shape::Torus,
                };
                let res = match size {
                    "small" => Resolution::Small,
                    "medium" => Resolution::Medium,
                    "large" => Resolution::Large,
                    _ => {
                        return Err(CliError::option(
                            "--size",
                            format!("{size}: {} sizes are small, medium or large", self.scene),
                        ));
                    }
                };
                Ok(self.material(TetSpec::shape(shape, res))?.build()?)
            }
            "drop" => {
                let n: usize = size.parse().map_err(|_| {
                    CliError::option("--size", format!("{size}: a drop size is a node count, e.g. 3858"))
                })?;
                let spec =
                    DropSpec { target_nodes: n }.to_tet().map_err(|e| CliError::option("--size", e.to_string()))?;
                Ok(self.material(spec)?.build()?)
            }
            other => Err(CliError::option("--scene", format!("{other}: expected one of {}", SCENES.join(", ")))),
        }
    }
}

impl SceneArgs {
    /// `--gravity` as a vector, checked.
    fn gravity_vector(&self) -> Result<Option<[f64; 3]>, CliError> {
        match self.gravity {
            None => Ok(None),
            Some(g) if g.is_finite() => Ok(Some([0.0, -g, 0.0])),
            Some(g) => Err(CliError::option("--gravity", format!("{g}: must be a finite number"))),
        }
    }

    /// Applies --stiffness/--damping/--mass/--drag/--gravity/--contact to a tet scene.
    fn material(&self, mut spec: TetSpec) -> Result<TetSpec, CliError> {
        if self.bending.is_some() {
            return Err(CliError::option("--bending", "applies to the cloth; tet bodies have no bending springs"));
        }
        if let Some(d) = self.drag {
            spec.drag = d;
        }
        if let Some(g) = self.gravity_vector()? {
            spec.gravity = g;
        }
        if let Some(c) = &self.contact {
            spec.contact = hooke::Contact::parse(c)
                .ok_or_else(|| CliError::option("--contact", format!("{c}: expected all or surface")))?;
        }
        if let Some(e) = self.stiffness {
            spec.material.young = e;
        }
        if let Some(b) = self.damping {
            spec.material.damping = b;
        }
        if let Some(rho) = self.mass {
            spec.material.density = rho;
        }
        Ok(spec)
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
