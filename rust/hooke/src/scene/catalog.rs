//! The built-in scenes by name and size, and the parameters a user may set on
//! them, each in one unit: what the `hooke` command and the apps both offer.

use hooke_mesh::{Resolution, Shape};

use super::{ClothSpec, Contact, DropSpec, Scene, SceneError, TetMaterial, TetSpec};
use crate::Real;

/// A built-in scene.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum SceneKind {
    /// The paper's hanging cloth; size `WxH`.
    Cloth,
    /// Tetrahedral bodies dropped on the floor; size small | medium | large.
    Box,
    Sphere,
    Torus,
    /// Several bodies in one solve; size a node count.
    Drop,
}

impl SceneKind {
    pub const ALL: [SceneKind; 5] =
        [SceneKind::Cloth, SceneKind::Box, SceneKind::Sphere, SceneKind::Torus, SceneKind::Drop];

    /// The name the `hooke` command and the method table use.
    pub fn name(self) -> &'static str {
        match self {
            SceneKind::Cloth => "cloth",
            SceneKind::Box => "box",
            SceneKind::Sphere => "sphere",
            SceneKind::Torus => "torus",
            SceneKind::Drop => "drop",
        }
    }

    /// The scene called `name` (as [`SceneKind::name`] writes it, any case).
    pub fn parse(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|k| k.name().eq_ignore_ascii_case(name.trim()))
    }

    /// The size an unnamed one stands for.
    pub fn default_size(self) -> &'static str {
        match self {
            SceneKind::Cloth => "50x50",
            SceneKind::Drop => "3858",
            SceneKind::Box | SceneKind::Sphere | SceneKind::Torus => "small",
        }
    }

    /// What a size of this scene looks like, for error messages.
    pub fn size_form(self) -> &'static str {
        match self {
            SceneKind::Cloth => "WxH, e.g. 50x50",
            SceneKind::Drop => "a node count, e.g. 3858",
            SceneKind::Box | SceneKind::Sphere | SceneKind::Torus => "small, medium or large",
        }
    }

    /// The built-in shape of a single-body scene.
    fn shape(self) -> Option<Shape> {
        match self {
            SceneKind::Box => Some(Shape::Box),
            SceneKind::Sphere => Some(Shape::Sphere),
            SceneKind::Torus => Some(Shape::Torus),
            SceneKind::Cloth | SceneKind::Drop => None,
        }
    }
}

/// A scene's size.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Size {
    /// Cloth nodes across and down.
    Cloth(usize, usize),
    /// A built-in tetrahedral body.
    Body(Shape, Resolution),
    /// A drop scene's target node count.
    Drop(usize),
}

impl Size {
    /// Parses `size` for `kind`; an empty one is the kind's default. Limits
    /// (a cloth of at least 2x2, memory) are checked when the scene is built.
    ///
    /// # Errors
    /// `InvalidSize` naming the size and the form the kind expects.
    pub fn parse(kind: SceneKind, size: &str) -> Result<Self, SceneError> {
        let size = match size.trim() {
            "" => kind.default_size(),
            s => s,
        };
        let bad = || SceneError::InvalidSize {
            given: size.to_string(),
            reason: format!("a {} size is {}", kind.name(), kind.size_form()),
        };
        Ok(match kind {
            SceneKind::Cloth => {
                let (w, h) = ClothSpec::parse_size(size)?;
                Size::Cloth(w, h)
            }
            SceneKind::Drop => Size::Drop(size.parse().map_err(|_| bad())?),
            _ => {
                let res = match size.to_ascii_lowercase().as_str() {
                    "small" => Resolution::Small,
                    "medium" => Resolution::Medium,
                    "large" => Resolution::Large,
                    _ => return Err(bad()),
                };
                Size::Body(kind.shape().expect("a single-body scene"), res)
            }
        })
    }

    /// About how many nodes a scene of this size has (exact for the cloth).
    pub fn nodes(self) -> u64 {
        match self {
            Size::Cloth(w, h) => (w as u64).saturating_mul(h as u64),
            Size::Body(shape, res) => shape.target_nodes(res) as u64,
            Size::Drop(n) => n as u64,
        }
    }

    /// The size as written canonically: `50x50`, `small`, `3858`.
    pub fn canonical(self) -> String {
        match self {
            Size::Cloth(w, h) => format!("{w}x{h}"),
            Size::Body(_, Resolution::Small) => "small".into(),
            Size::Body(_, Resolution::Medium) => "medium".into(),
            Size::Body(_, Resolution::Large) => "large".into(),
            Size::Drop(n) => n.to_string(),
        }
    }
}

/// How much mass a scene carries.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Mass {
    /// Cloth: kg/m²; tetrahedral bodies: kg/m³.
    Density(f64),
    /// Cloth only: kg per node (the paper's parameter; density = m / spacing²).
    PerNode(f64),
}

/// What a user may set on a scene; `None` keeps the scene's default.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SceneParams {
    /// Cloth: structural and shear springs, N/m (bending follows at 1/5
    /// unless `bending` is set); default 50. Tet bodies: Young's modulus, Pa;
    /// default 2e4.
    pub stiffness: Option<f64>,
    /// Cloth: dashpot on every spring, N·s/m; default 0.002. Tet bodies:
    /// stiffness-proportional dashpot, s; default 1e-3.
    pub damping: Option<f64>,
    /// Default: cloth 0.1 kg/m², tet bodies 200 kg/m³.
    pub mass: Option<Mass>,
    /// Cloth only: bending springs, N/m; default 10 (1/5 of the stiffness);
    /// 0 removes them.
    pub bending: Option<f64>,
    /// Air drag, 1/s (`v *= exp(-drag dt)`); default 0.
    pub drag: Option<f64>,
    /// Gravity, m/s²; default (0, -9.81, 0).
    pub gravity: Option<[f64; 3]>,
    /// Tet bodies only: which nodes meet the floor; default all.
    pub contact: Option<Contact>,
}

/// A scene's geometry, chosen by kind and size once; the parameters are
/// applied on every build, so a parameter change rebuilds from it without
/// making the meshes again.
#[derive(Clone, Debug)]
pub enum Geometry {
    Cloth(ClothSpec),
    /// The bodies, and the spec's own material, gravity and drag (the defaults).
    Tet {
        spec: TetSpec,
        defaults: TetSpec,
    },
}

impl Geometry {
    /// The geometry of a built-in scene.
    ///
    /// # Errors
    /// `InvalidSize` for a drop whose node count cannot be met.
    pub fn new(size: Size) -> Result<Self, SceneError> {
        Ok(match size {
            Size::Cloth(w, h) => Geometry::Cloth(ClothSpec::new(w, h)),
            Size::Body(shape, res) => Self::tet(TetSpec::shape(shape, res)),
            Size::Drop(n) => Self::tet(DropSpec { target_nodes: n }.to_tet()?),
        })
    }

    /// The geometry of tet bodies of one's own (a TetGen mesh), with `spec`'s defaults.
    pub fn tet(spec: TetSpec) -> Self {
        let defaults = TetSpec { bodies: Vec::new(), ..spec.clone() };
        Geometry::Tet { spec, defaults }
    }

    /// The default stiffness (`SceneParams::stiffness` units).
    pub fn default_stiffness(&self) -> f64 {
        match self {
            Geometry::Cloth(base) => base.structural_k,
            Geometry::Tet { defaults, .. } => defaults.material.young,
        }
    }

    /// Builds the scene with `params` over the defaults.
    ///
    /// # Errors
    /// `NotApplicable` for a cloth-only parameter on tet bodies or the
    /// reverse; `InvalidParameter` for a NaN, negative or otherwise refused
    /// value; `InvalidSize` or `TooLarge` from the builders.
    pub fn build<T: Real>(&mut self, params: &SceneParams) -> Result<Scene<T>, SceneError> {
        if let Some(g) = params.gravity
            && let Some(&c) = g.iter().find(|c| !c.is_finite())
        {
            return Err(SceneError::InvalidParameter { name: "gravity", value: c, reason: "must be finite" });
        }
        match self {
            Geometry::Cloth(base) => {
                if params.contact.is_some() {
                    return Err(SceneError::NotApplicable {
                        name: "contact",
                        reason: "applies to tet bodies; the cloth meets no floor",
                    });
                }
                let mut spec = base.clone();
                if let Some(k) = params.stiffness {
                    (spec.structural_k, spec.shear_k, spec.bending_k) = (k, k, k / 5.0);
                }
                spec.bending_k = params.bending.unwrap_or(spec.bending_k);
                spec.damping = params.damping.unwrap_or(base.damping);
                spec.areal_density = match params.mass {
                    None => base.areal_density,
                    Some(Mass::Density(d)) => d,
                    Some(Mass::PerNode(m)) => m / (spec.spacing() * spec.spacing()),
                };
                spec.drag = params.drag.unwrap_or(base.drag);
                spec.gravity = params.gravity.unwrap_or(base.gravity);
                spec.build()
            }
            Geometry::Tet { spec, defaults } => {
                if params.bending.is_some() {
                    return Err(SceneError::NotApplicable {
                        name: "bending",
                        reason: "applies to the cloth; tet bodies have no bending springs",
                    });
                }
                let density = match params.mass {
                    None => defaults.material.density,
                    Some(Mass::Density(d)) => d,
                    Some(Mass::PerNode(_)) => {
                        return Err(SceneError::NotApplicable {
                            name: "node mass",
                            reason: "applies to the cloth; tet bodies take a density in kg/m³",
                        });
                    }
                };
                spec.material = TetMaterial {
                    young: params.stiffness.unwrap_or(defaults.material.young),
                    damping: params.damping.unwrap_or(defaults.material.damping),
                    density,
                    ..defaults.material
                };
                spec.gravity = params.gravity.unwrap_or(defaults.gravity);
                spec.drag = params.drag.unwrap_or(defaults.drag);
                spec.contact = params.contact.unwrap_or(defaults.contact);
                spec.build()
            }
        }
    }
}

/// Builds the built-in scene `kind` of `size` with `params`.
///
/// # Errors
/// As [`Size::parse`] and [`Geometry::build`].
pub fn build<T: Real>(kind: SceneKind, size: &str, params: &SceneParams) -> Result<Scene<T>, SceneError> {
    Geometry::new(Size::parse(kind, size)?)?.build(params)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_and_sizes_default() {
        for k in SceneKind::ALL {
            assert_eq!(SceneKind::parse(k.name()), Some(k));
            assert_eq!(SceneKind::parse(&k.name().to_uppercase()), Some(k));
            assert_eq!(Size::parse(k, "").unwrap().canonical(), k.default_size());
        }
        assert_eq!(SceneKind::parse("cube"), None);
        assert_eq!(Size::parse(SceneKind::Torus, "Medium").unwrap(), Size::Body(Shape::Torus, Resolution::Medium));
        assert_eq!(Size::parse(SceneKind::Cloth, "20x30").unwrap().nodes(), 600);
    }

    #[test]
    fn a_bad_size_names_the_form() {
        let e = Size::parse(SceneKind::Sphere, "huge").unwrap_err().to_string();
        assert!(e.contains("huge") && e.contains("small, medium or large"), "{e}");
        let e = Size::parse(SceneKind::Drop, "many").unwrap_err().to_string();
        assert!(e.contains("node count"), "{e}");
        assert!(Size::parse(SceneKind::Cloth, "50").is_err());
    }

    #[test]
    fn node_mass_and_density_agree_on_the_cloth() {
        let spacing = 1.0 / 49.0;
        let by_node = build::<f64>(
            SceneKind::Cloth,
            "50x50",
            &SceneParams { mass: Some(Mass::PerNode(0.002)), ..Default::default() },
        )
        .unwrap();
        let by_density = build::<f64>(
            SceneKind::Cloth,
            "50x50",
            &SceneParams { mass: Some(Mass::Density(0.002 / (spacing * spacing))), ..Default::default() },
        )
        .unwrap();
        assert!((by_node.model.node_mass[7] - 0.002).abs() < 1e-15);
        assert_eq!(by_node.model.node_mass, by_density.model.node_mass);
        assert_eq!(by_node.dt, by_density.dt);
    }

    #[test]
    fn stiffness_sets_bending_to_a_fifth_unless_bending_is_given() {
        let k = |p: SceneParams| {
            let s = build::<f64>(SceneKind::Cloth, "4x4", &p).unwrap();
            // The scene's dt follows 0.1 sqrt(m / 4 (k_s + k_sh + k_b)).
            let m = s.model.node_mass[5];
            m / (4.0 * (s.dt / 0.1).powi(2))
        };
        assert!((k(SceneParams { stiffness: Some(100.0), ..Default::default() }) - 220.0).abs() < 1e-9);
        assert!(
            (k(SceneParams { stiffness: Some(100.0), bending: Some(0.0), ..Default::default() }) - 200.0).abs() < 1e-9
        );
    }

    #[test]
    fn parameters_of_the_other_kind_are_refused_by_name() {
        let cloth_only = SceneParams { bending: Some(1.0), ..Default::default() };
        let e = build::<f32>(SceneKind::Box, "small", &cloth_only).unwrap_err();
        assert!(matches!(e, SceneError::NotApplicable { name: "bending", .. }), "{e}");
        let per_node = SceneParams { mass: Some(Mass::PerNode(0.1)), ..Default::default() };
        assert!(matches!(build::<f32>(SceneKind::Torus, "small", &per_node), Err(SceneError::NotApplicable { .. })));
        let contact = SceneParams { contact: Some(Contact::Surface), ..Default::default() };
        assert!(matches!(build::<f32>(SceneKind::Cloth, "4x4", &contact), Err(SceneError::NotApplicable { .. })));
        let nan = SceneParams { gravity: Some([0.0, f64::NAN, 0.0]), ..Default::default() };
        assert!(matches!(
            build::<f32>(SceneKind::Cloth, "4x4", &nan),
            Err(SceneError::InvalidParameter { name: "gravity", .. })
        ));
    }

    #[test]
    fn a_rebuild_applies_the_new_parameters_to_the_same_bodies() {
        let mut g = Geometry::new(Size::parse(SceneKind::Box, "small").unwrap()).unwrap();
        let soft: Scene<f64> = g.build(&SceneParams::default()).unwrap();
        let stiff: Scene<f64> = g.build(&SceneParams { stiffness: Some(8e4), ..Default::default() }).unwrap();
        assert_eq!(soft.initial.pos.y, stiff.initial.pos.y);
        assert!(stiff.dt < soft.dt, "a stiffer body takes a smaller step: {} vs {}", stiff.dt, soft.dt);
        let again: Scene<f64> = g.build(&SceneParams::default()).unwrap();
        assert_eq!(again.dt, soft.dt);
        assert_eq!(g.default_stiffness(), 2e4);
    }
}
