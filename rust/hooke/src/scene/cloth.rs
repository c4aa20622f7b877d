//! The paper's hanging cloth (the benchmark scene, exactly as the paper builds it).

use super::{Scene, SceneError, check_fits, non_negative, positive};
use crate::model::{Body, GridSprings, SpringParams, Springs};
use crate::{Model, Real, State, Vec3s};

/// A `w x h` cloth: node (i, j) (index `j*w + i`) starts at `(i h, 0, j h)`,
/// `h = 1/(w-1)` m. The defaults are the benchmark cloth.
#[derive(Clone, Debug, PartialEq)]
pub struct ClothSpec {
    pub w: usize,
    pub h: usize,
    /// Structural stiffness, N/m. Default 50.
    pub structural_k: f64,
    /// Shear stiffness, N/m. Default 50.
    pub shear_k: f64,
    /// Bending stiffness, N/m. Default 10.
    pub bending_k: f64,
    /// Dashpot on every spring, N·s/m. Default 0.002.
    pub damping: f64,
    /// Mass per unit area, kg/m² (node mass = density · spacing²). Default 0.1.
    pub areal_density: f64,
    /// Gravity, m/s². Default (0, -9.81, 0).
    pub gravity: [f64; 3],
    /// Air drag, 1/s. Default 0.
    pub drag: f64,
    /// Pin nodes (0, 0) and (w-1, 0). Default true.
    pub pin_corners: bool,
}

impl ClothSpec {
    /// The benchmark cloth of the given size.
    pub fn new(w: usize, h: usize) -> Self {
        Self {
            w,
            h,
            structural_k: 50.0,
            shear_k: 50.0,
            bending_k: 10.0,
            damping: 0.002,
            areal_density: 0.1,
            gravity: [0.0, -9.81, 0.0],
            drag: 0.0,
            pin_corners: true,
        }
    }

    /// Parses `WxH` (e.g. "50x50").
    pub fn parse_size(s: &str) -> Result<(usize, usize), SceneError> {
        let bad = |reason: &str| SceneError::InvalidSize { given: s.to_string(), reason: reason.to_string() };
        let (w, h) = s.split_once(['x', 'X']).ok_or_else(|| bad("expected WxH, e.g. 50x50"))?;
        let num =
            |t: &str| t.trim().parse::<usize>().map_err(|_| bad("width and height must be whole numbers, e.g. 50x50"));
        Ok((num(w)?, num(h)?))
    }

    /// Node spacing in metres.
    pub fn spacing(&self) -> f64 {
        1.0 / (self.w as f64 - 1.0)
    }

    /// Node mass in kg.
    pub fn node_mass(&self) -> f64 {
        self.areal_density * self.spacing() * self.spacing()
    }

    /// The benchmark time step: `0.1 sqrt(m / (4 (k_s + k_sh + k_b)))`.
    pub fn dt(&self) -> f64 {
        0.1 * (self.node_mass() / (4.0 * (self.structural_k + self.shear_k + self.bending_k))).sqrt()
    }

    /// Builds the cloth.
    ///
    /// # Errors
    /// `InvalidSize` below 2x2 or too many nodes for u32 indices, `TooLarge`
    /// past available memory, `InvalidParameter` for NaN or negative coefficients.
    pub fn build<T: Real>(&self) -> Result<Scene<T>, SceneError> {
        let (w, h) = (self.w, self.h);
        let given = format!("{w}x{h}");
        if w < 2 || h < 2 {
            return Err(SceneError::InvalidSize { given, reason: "cloth width and height must be at least 2".into() });
        }
        let nodes = (w as u128) * (h as u128);
        if nodes > u32::MAX as u128 / 2 {
            return Err(SceneError::InvalidSize { given, reason: "more nodes than 32-bit indices allow".into() });
        }
        // Two states of positions and velocities plus masses.
        check_fits(&format!("cloth {given}"), nodes * (12 * std::mem::size_of::<T>() as u128 + 16))?;
        let ks = positive("structural stiffness", self.structural_k)?;
        let ksh = non_negative("shear stiffness", self.shear_k)?;
        let kb = non_negative("bending stiffness", self.bending_k)?;
        let c = non_negative("damping", self.damping)?;
        let rho = positive("areal density", self.areal_density)?;
        non_negative("drag", self.drag)?;
        for g in self.gravity {
            if !g.is_finite() {
                return Err(SceneError::InvalidParameter { name: "gravity", value: g, reason: "must be finite" });
            }
        }
        let (w, h) = (w, h);
        let n = w * h;
        let sp = self.spacing();
        let m = rho * sp * sp;
        let mut points = Vec::with_capacity(n);
        for j in 0..h {
            for i in 0..w {
                points.push([i as f64 * sp, 0.0, j as f64 * sp]);
            }
        }
        let pos = Vec3s::<T>::from_f64(&points);
        drop(points);
        let mut inv = vec![T::from_f64(1.0 / m); n];
        if self.pin_corners {
            inv[0] = T::ZERO;
            inv[w - 1] = T::ZERO;
        }
        let params = |k: f64, rest: f64| SpringParams { k: T::from_f64(k), rest: T::from_f64(rest), c: T::from_f64(c) };
        let springs = GridSprings {
            w,
            h,
            structural: params(ks, sp),
            shear: params(ksh, sp * std::f64::consts::SQRT_2),
            // Zero bending stiffness means no bending springs (their dashpots go too).
            bending: if kb == 0.0 {
                SpringParams { k: T::ZERO, rest: T::from_f64(2.0 * sp), c: T::ZERO }
            } else {
                params(kb, 2.0 * sp)
            },
        };
        let mut triangles = Vec::with_capacity(2 * (w - 1) * (h - 1));
        for j in 0..h - 1 {
            for i in 0..w - 1 {
                let q = |di: usize, dj: usize| ((j + dj) * w + i + di) as u32;
                triangles.push([q(0, 0), q(0, 1), q(1, 0)]);
                triangles.push([q(1, 0), q(0, 1), q(1, 1)]);
            }
        }
        let model = Model {
            node_inv_mass: inv,
            node_mass: vec![m; n],
            springs: Springs::Grid(springs),
            floor: None,
            surface_nodes: None,
            gravity: self.gravity.map(T::from_f64),
            drag: T::from_f64(self.drag),
            bodies: vec![Body { name: format!("cloth {given}"), nodes: 0..n, springs: 0..springs.count() }],
            version: Model::<T>::next_version(),
        };
        Ok(Scene { model, initial: State::at_rest(pos), dt: self.dt(), triangles })
    }
}
