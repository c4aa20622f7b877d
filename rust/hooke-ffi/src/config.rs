//! What the apps choose (`SceneConfig`), and turning it into a core scene.

use hooke::{Geometry, IntegratorKind, Mass, Model, ProjectiveSettings, Scene, SceneKind, SceneParams, Size};

use crate::backend::Backend;
use crate::error::{HookeError, Result};

/// The scenes the apps can run.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, uniffi::Enum)]
pub enum ModelKind {
    /// The paper's hanging cloth; resolution `WxH` (e.g. "50x50").
    Cloth,
    /// A tetrahedral box dropped on the floor; resolution small | medium | large.
    Box,
    /// A tetrahedral sphere; resolution small | medium | large.
    Sphere,
    /// A tetrahedral torus; resolution small | medium | large.
    Torus,
    /// Several bodies in one solve; resolution a node count (e.g. "3858").
    Drop,
}

impl ModelKind {
    /// Every model, in the apps' order.
    pub const ALL: [ModelKind; 5] =
        [ModelKind::Cloth, ModelKind::Box, ModelKind::Sphere, ModelKind::Torus, ModelKind::Drop];

    /// The name the `hooke` command and the method table use.
    pub fn name(self) -> &'static str {
        SceneKind::from(self).name()
    }

    /// The resolution an empty `SceneConfig.resolution` stands for.
    pub fn default_resolution(self) -> &'static str {
        SceneKind::from(self).default_size()
    }
}

/// The time integrators (mirrors `hooke::IntegratorKind`; projective's
/// settings are `SceneConfig`'s `scheme`, `global_solve`, `iterations` and `anderson`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, uniffi::Enum)]
pub enum Integrator {
    /// Semi-implicit (symplectic) Euler: first order, one force evaluation.
    Euler,
    /// Explicit midpoint: second order, two evaluations.
    Midpoint,
    /// Classic 4th-order Runge-Kutta: four evaluations.
    Rk4,
    /// Velocity Verlet: second order, one evaluation.
    Verlet,
    /// Linearised implicit Euler: first order, stable at large steps.
    Implicit,
    /// Projective dynamics: local/global iterations on a constant matrix, stable
    /// at any step; its auto step is one 60 Hz display frame.
    Projective,
}

impl Integrator {
    /// Every integrator, in the apps' order.
    pub const ALL: [Integrator; 6] = [
        Integrator::Euler,
        Integrator::Midpoint,
        Integrator::Rk4,
        Integrator::Verlet,
        Integrator::Implicit,
        Integrator::Projective,
    ];

    /// The name the `hooke` command and the method table use.
    pub fn name(self) -> &'static str {
        self.kind(ProjectiveSettings::DEFAULT).name()
    }

    /// A label for pickers and tables.
    pub fn label(self) -> &'static str {
        match self {
            Integrator::Euler => "semi-implicit Euler",
            Integrator::Midpoint => "midpoint",
            Integrator::Rk4 => "RK4",
            Integrator::Verlet => "velocity Verlet",
            Integrator::Implicit => "implicit Euler",
            Integrator::Projective => "projective dynamics",
        }
    }

    /// The core's integrator, with `settings` for projective.
    pub fn kind(self, settings: ProjectiveSettings) -> IntegratorKind {
        match self {
            Integrator::Euler => IntegratorKind::Euler,
            Integrator::Midpoint => IntegratorKind::Midpoint,
            Integrator::Rk4 => IntegratorKind::Rk4,
            Integrator::Verlet => IntegratorKind::Verlet,
            Integrator::Implicit => IntegratorKind::Implicit,
            Integrator::Projective => IntegratorKind::Projective(settings),
        }
    }
}

/// Projective dynamics' time discretisation (mirrors `hooke::Scheme`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, uniffi::Enum)]
pub enum Scheme {
    /// First order; damps fast modes strongly.
    BackwardEuler,
    /// Second-order backward differentiation: far less numerical damping.
    Bdf2,
    /// Implicit midpoint: second order, symplectic, no numerical damping.
    Midpoint,
    /// TR-BDF2: a trapezoidal stage, then BDF2; two solves a step, a fifth of BDF2's error.
    TrBdf2,
}

impl From<Scheme> for hooke::Scheme {
    fn from(s: Scheme) -> Self {
        match s {
            Scheme::BackwardEuler => hooke::Scheme::BackwardEuler,
            Scheme::Bdf2 => hooke::Scheme::Bdf2,
            Scheme::Midpoint => hooke::Scheme::Midpoint,
            Scheme::TrBdf2 => hooke::Scheme::TrBdf2,
        }
    }
}

impl From<hooke::Scheme> for Scheme {
    fn from(s: hooke::Scheme) -> Self {
        match s {
            hooke::Scheme::BackwardEuler => Scheme::BackwardEuler,
            hooke::Scheme::Bdf2 => Scheme::Bdf2,
            hooke::Scheme::Midpoint => Scheme::Midpoint,
            hooke::Scheme::TrBdf2 => Scheme::TrBdf2,
        }
    }
}

/// Every integrator, in the pickers' order.
#[uniffi::export]
pub fn all_integrators() -> Vec<Integrator> {
    Integrator::ALL.to_vec()
}

/// The name the `hooke` command and the method table give `integrator` ("euler", "rk4", ...).
#[uniffi::export]
pub fn integrator_name(integrator: Integrator) -> String {
    integrator.name().to_string()
}

/// A label for pickers and tables ("semi-implicit Euler", "RK4", ...).
#[uniffi::export]
pub fn integrator_label(integrator: Integrator) -> String {
    integrator.label().to_string()
}

/// Every projective scheme, in the pickers' order.
#[uniffi::export]
pub fn projective_schemes() -> Vec<Scheme> {
    hooke::Scheme::ALL.into_iter().map(Scheme::from).collect()
}

/// The name the `hooke` command and the method table give `scheme` ("backward-euler", "tr-bdf2", ...).
#[uniffi::export]
pub fn scheme_name(scheme: Scheme) -> String {
    hooke::Scheme::from(scheme).name().to_string()
}

/// How projective dynamics solves its global system (mirrors `hooke::GlobalSolve`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, uniffi::Enum)]
pub enum GlobalSolve {
    /// A sparse Cholesky factor per body, made once per scene and step.
    Direct,
    /// Jacobi sweeps with Chebyshev acceleration: no factor.
    Chebyshev,
    /// A geometric multigrid V-cycle: regular grids only (the cloth).
    Multigrid,
}

impl From<GlobalSolve> for hooke::GlobalSolve {
    fn from(s: GlobalSolve) -> Self {
        match s {
            GlobalSolve::Direct => hooke::GlobalSolve::Direct,
            GlobalSolve::Chebyshev => hooke::GlobalSolve::Chebyshev,
            GlobalSolve::Multigrid => hooke::GlobalSolve::Multigrid,
        }
    }
}

impl From<hooke::GlobalSolve> for GlobalSolve {
    fn from(s: hooke::GlobalSolve) -> Self {
        match s {
            hooke::GlobalSolve::Direct => GlobalSolve::Direct,
            hooke::GlobalSolve::Chebyshev => GlobalSolve::Chebyshev,
            hooke::GlobalSolve::Multigrid => GlobalSolve::Multigrid,
        }
    }
}

/// The most local/global iterations a projective step may take (as `hooke bench` allows).
pub const MAX_ITERATIONS: u32 = 100_000;

/// A 3-vector (gravity, m/s²).
#[derive(Clone, Copy, Debug, PartialEq, uniffi::Record)]
pub struct Vector3 {
    pub x: f64,
    pub y: f64,
    pub z: f64,
}

/// Everything that chooses a simulation. Optional fields left out (null/nil)
/// take the scene's defaults.
#[derive(Clone, Debug, PartialEq, uniffi::Record)]
pub struct SceneConfig {
    pub model: ModelKind,
    /// Cloth: `WxH` ("50x50"); box/sphere/torus: small | medium | large; drop:
    /// a node count ("3858"). Empty: the model's default (those examples).
    pub resolution: String,
    pub integrator: Integrator,
    pub backend: Backend,
    /// Worker threads of the threaded backends (1 to 256). Default every core.
    #[uniffi(default)]
    pub threads: Option<u32>,
    /// Cloth: structural and shear stiffness, N/m (bending keeps 1/5 of it);
    /// default 50. Tet bodies: Young's modulus, Pa; default 2e4.
    #[uniffi(default)]
    pub stiffness: Option<f64>,
    /// Cloth: dashpot on every spring, N·s/m; default 0.002. Tet bodies:
    /// stiffness-proportional dashpot, s; default 1e-3.
    #[uniffi(default)]
    pub damping: Option<f64>,
    /// Cloth: mass per area, kg/m²; default 0.1. Tet bodies: density, kg/m³; default 200.
    #[uniffi(default)]
    pub density: Option<f64>,
    /// Air drag, 1/s (v *= exp(-drag dt)); default 0.
    #[uniffi(default)]
    pub drag: Option<f64>,
    /// Gravity, m/s²; default (0, -9.81, 0).
    #[uniffi(default)]
    pub gravity: Option<Vector3>,
    /// Time step, s. Default (null): auto, a safe fraction of the integrator's
    /// stability limit for this scene, recomputed when the integrator changes.
    #[uniffi(default)]
    pub dt: Option<f64>,
    /// Simulated time one `step(1)` advances, s (0 < frame_time <= 1); default 1/60.
    #[uniffi(default)]
    pub frame_time: Option<f64>,
    /// Projective dynamics' scheme; default (null) BDF2. Kept, and checked,
    /// under any integrator, for a later swap to projective.
    #[uniffi(default)]
    pub scheme: Option<Scheme>,
    /// Projective dynamics' global solve; default (null) direct. Multigrid
    /// needs the cloth's regular grid.
    #[uniffi(default)]
    pub global_solve: Option<GlobalSolve>,
    /// Projective dynamics' local/global iterations per step, 1 to 100000; default (null) 10.
    #[uniffi(default)]
    pub iterations: Option<u32>,
    /// Anderson acceleration of projective dynamics' iterations (direct and
    /// multigrid solves); default (null) on.
    #[uniffi(default)]
    pub anderson: Option<bool>,
    /// Whether `StepReport.energy` is computed (one pass over the springs
    /// per call: about 50 µs on a 50x50 cloth, milliseconds on the largest
    /// scenes). Default true; when false the report's energy is NaN.
    #[uniffi(default = true)]
    pub report_energy: bool,
}

/// The default frame time: one 60 Hz display frame, s.
pub const DEFAULT_FRAME_TIME: f64 = 1.0 / 60.0;

/// The most steps one frame may take (a smaller dt is refused as a config error).
pub const MAX_STEPS_PER_FRAME: f64 = 100_000.0;

impl SceneConfig {
    /// A config with every optional field at its default (for Rust callers;
    /// Kotlin and Swift get the same from the record's default arguments).
    pub fn new(model: ModelKind, resolution: &str, integrator: Integrator, backend: Backend) -> Self {
        Self {
            model,
            resolution: resolution.into(),
            integrator,
            backend,
            threads: None,
            stiffness: None,
            damping: None,
            density: None,
            drag: None,
            gravity: None,
            dt: None,
            frame_time: None,
            scheme: None,
            global_solve: None,
            iterations: None,
            anderson: None,
            report_energy: true,
        }
    }

    /// The resolution, or the model's default when empty.
    pub fn resolution_or_default(&self) -> &str {
        let r = self.resolution.trim();
        if r.is_empty() { self.model.default_resolution() } else { r }
    }

    /// The projective settings the config names (the core's defaults where null).
    ///
    /// # Errors
    /// `InvalidConfig` naming `iterations` outside 1..=[`MAX_ITERATIONS`].
    pub fn projective_settings(&self) -> Result<ProjectiveSettings> {
        let mut p = ProjectiveSettings::DEFAULT;
        if let Some(s) = self.scheme {
            p.scheme = s.into();
        }
        if let Some(s) = self.global_solve {
            p.solve = s.into();
        }
        if let Some(n) = self.iterations {
            if !(1..=MAX_ITERATIONS).contains(&n) {
                return Err(HookeError::invalid(format!("iterations = {n}: must be between 1 and {MAX_ITERATIONS}")));
            }
            p.iterations = n;
        }
        if let Some(a) = self.anderson {
            p.anderson = a;
        }
        Ok(p)
    }

    /// The core integrator the config names, its projective settings checked
    /// (whatever the integrator: they are kept for a later swap).
    ///
    /// # Errors
    /// As [`SceneConfig::projective_settings`].
    pub fn integrator_kind(&self) -> Result<IntegratorKind> {
        Ok(self.integrator.kind(self.projective_settings()?))
    }

    /// The frame time, s.
    ///
    /// # Errors
    /// `InvalidConfig` unless finite and in (0, 1].
    pub fn frame_time(&self) -> Result<f64> {
        let t = self.frame_time.unwrap_or(DEFAULT_FRAME_TIME);
        if t.is_finite() && t > 0.0 && t <= 1.0 {
            Ok(t)
        } else {
            Err(HookeError::invalid(format!("frame_time = {t}: must be a number of seconds in (0, 1]")))
        }
    }
}

/// Refuses projective settings that cannot run on `model` (multigrid needs a
/// regular grid), whatever the integrator, so that a later swap cannot fail on them.
///
/// # Errors
/// `InvalidConfig` naming `global_solve`.
pub(crate) fn check_solve(settings: ProjectiveSettings, model: &Model<f32>, kind: ModelKind) -> Result<()> {
    if settings.solve.supports(model) {
        Ok(())
    } else {
        Err(HookeError::invalid(format!(
            "global_solve = {}: needs a regular grid (the cloth); {kind:?} is a tetrahedral mesh \
             (use direct or chebyshev)",
            settings.solve.name()
        )))
    }
}

impl From<ModelKind> for SceneKind {
    fn from(m: ModelKind) -> Self {
        match m {
            ModelKind::Cloth => SceneKind::Cloth,
            ModelKind::Box => SceneKind::Box,
            ModelKind::Sphere => SceneKind::Sphere,
            ModelKind::Torus => SceneKind::Torus,
            ModelKind::Drop => SceneKind::Drop,
        }
    }
}

/// `resolution` for `model`, from the core's catalogue (not yet checked
/// against the limits a build applies).
///
/// # Errors
/// `InvalidConfig` naming the resolution when it is not of the model's form.
pub(crate) fn size(model: ModelKind, resolution: &str) -> Result<Size> {
    Size::parse(model.into(), resolution)
        .map_err(|e| HookeError::invalid(format!("resolution {resolution:?} for {model:?}: {e}")))
}

impl SceneConfig {
    /// The geometry of `model` at `resolution` (the parameters come at each build).
    ///
    /// # Errors
    /// `InvalidConfig` for an unknown or out-of-range resolution.
    pub(crate) fn geometry(&self) -> Result<Geometry> {
        Ok(Geometry::new(size(self.model, self.resolution_or_default())?)?)
    }

    /// The catalogue's parameters this config sets.
    pub(crate) fn params(&self) -> SceneParams {
        SceneParams {
            stiffness: self.stiffness,
            damping: self.damping,
            mass: self.density.map(Mass::Density),
            gravity: self.gravity.map(|g| [g.x, g.y, g.z]),
            drag: self.drag,
            ..SceneParams::default()
        }
    }

    /// Builds the scene on `geometry` with this config's parameters (f32, as the apps run).
    ///
    /// # Errors
    /// `InvalidConfig` for a NaN, negative or otherwise refused parameter, or
    /// a scene too large for memory.
    pub(crate) fn build(&self, geometry: &mut Geometry) -> Result<Scene<f32>> {
        Ok(geometry.build(&self.params())?)
    }
}
