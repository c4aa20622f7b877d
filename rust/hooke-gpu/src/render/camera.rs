//! Camera maths: the box a scene moves in, the orbit camera that frames it,
//! and picking a node under a pixel.

use glam::{Mat4, Vec3, Vec4};
use hooke::{Scene, Vec3s};

/// An axis-aligned box, m.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bounds {
    pub min: [f64; 3],
    pub max: [f64; 3],
}

impl Bounds {
    /// The box around `points` (a unit box at the origin when there are none or they are not finite).
    pub fn of<T: hooke::Real>(points: &Vec3s<T>) -> Self {
        let (mut min, mut max) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
        for i in 0..points.len() {
            let p = points.get(i);
            if p.iter().all(|v| v.is_finite()) {
                for c in 0..3 {
                    min[c] = min[c].min(p[c]);
                    max[c] = max[c].max(p[c]);
                }
            }
        }
        if min.iter().chain(&max).all(|v| v.is_finite()) {
            Self { min, max }
        } else {
            Self { min: [-0.5; 3], max: [0.5; 3] }
        }
    }

    /// The box the scene's motion stays in, from its model and initial state:
    /// the initial positions; below them as far as the widest side when nodes
    /// are pinned (the body will hang); down to the floor when there is one
    /// (the body will fall). Fixed per scene, so the camera does not follow the body.
    pub fn framing<T: hooke::Real>(scene: &Scene<T>) -> Self {
        let mut b = Self::of(&scene.initial.pos);
        if scene.model.node_inv_mass.iter().any(|m| *m <= T::ZERO) {
            let wide = (b.max[0] - b.min[0]).max(b.max[2] - b.min[2]);
            b.min[1] -= wide;
        }
        if let Some(floor) = &scene.model.floor {
            b.min[1] = b.min[1].min(floor.height.to_f64());
        }
        b
    }

    pub fn center(&self) -> [f64; 3] {
        std::array::from_fn(|c| 0.5 * (self.min[c] + self.max[c]))
    }

    /// Half the diagonal, m (at least 1 mm).
    pub fn radius(&self) -> f64 {
        let d2: f64 = (0..3).map(|c| (self.max[c] - self.min[c]).powi(2)).sum();
        (0.5 * d2.sqrt()).max(1e-3)
    }
}

/// An orbit camera: it looks at `target` from `distance` away, at `yaw`
/// about the vertical axis and `pitch` above the horizon.
///
/// At yaw 0 the camera is on the +z side looking towards -z; positive yaw
/// moves it towards +x; positive pitch raises it. The vertical field of view
/// is `fov_y` in landscape frames and applies to the horizontal in portrait
/// ones, so the fitted scene stays in view on a phone held upright.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OrbitCamera {
    /// Radians; default [`OrbitCamera::DEFAULT_YAW`].
    pub yaw: f64,
    /// Radians, within ±[`OrbitCamera::MAX_PITCH`]; default [`OrbitCamera::DEFAULT_PITCH`].
    pub pitch: f64,
    /// Metres from the target; [`OrbitCamera::fit`] sets it so the scene fills the view.
    pub distance: f64,
    /// The point looked at, m.
    pub target: [f64; 3],
    /// Field of view of the frame's shorter side, radians; default 45°.
    pub fov: f64,
    /// The scene radius the near and far planes are set from, m.
    pub scene_radius: f64,
}

impl Default for OrbitCamera {
    fn default() -> Self {
        Self::fit(&Bounds { min: [-0.5; 3], max: [0.5; 3] })
    }
}

impl OrbitCamera {
    pub const DEFAULT_YAW: f64 = 0.5;
    pub const DEFAULT_PITCH: f64 = 0.35;
    /// Pitch stays short of straight up or down, where the view's up vector degenerates.
    pub const MAX_PITCH: f64 = 1.50;
    pub const DEFAULT_FOV: f64 = std::f64::consts::FRAC_PI_4;

    /// The default view of a box: its centre as target, far enough that its
    /// bounding sphere fits the field of view.
    pub fn fit(bounds: &Bounds) -> Self {
        let mut cam = Self {
            yaw: Self::DEFAULT_YAW,
            pitch: Self::DEFAULT_PITCH,
            distance: 1.0,
            target: bounds.center(),
            fov: Self::DEFAULT_FOV,
            scene_radius: bounds.radius(),
        };
        cam.refit(bounds);
        cam
    }

    /// Keeps yaw and pitch; target and distance fit `bounds`.
    pub fn refit(&mut self, bounds: &Bounds) {
        self.target = bounds.center();
        self.scene_radius = bounds.radius();
        self.distance = 1.05 * self.scene_radius / (0.5 * self.fov).sin();
    }

    /// Turns the camera about the target (radians); pitch is clamped to ±`MAX_PITCH`.
    pub fn orbit(&mut self, d_yaw: f64, d_pitch: f64) {
        if d_yaw.is_finite() {
            self.yaw = (self.yaw + d_yaw).rem_euclid(std::f64::consts::TAU);
        }
        if d_pitch.is_finite() {
            self.pitch = (self.pitch + d_pitch).clamp(-Self::MAX_PITCH, Self::MAX_PITCH);
        }
    }

    /// Multiplies the distance by `factor` (< 1 moves closer), within
    /// 1/100 and 100 scene radii; a factor that is not finite and > 0 is ignored.
    pub fn zoom(&mut self, factor: f64) {
        if factor.is_finite() && factor > 0.0 {
            let r = self.scene_radius;
            self.distance = (self.distance * factor).clamp(0.01 * r, 100.0 * r);
        }
    }

    /// The camera's position, m.
    pub fn eye(&self) -> [f64; 3] {
        let (sy, cy) = self.yaw.sin_cos();
        let (sp, cp) = self.pitch.sin_cos();
        let t = self.target;
        [t[0] + self.distance * cp * sy, t[1] + self.distance * sp, t[2] + self.distance * cp * cy]
    }

    /// The vertical field of view for a frame of this aspect (width / height).
    pub fn fov_y(&self, aspect: f64) -> f64 {
        if aspect >= 1.0 { self.fov } else { 2.0 * ((0.5 * self.fov).tan() / aspect).atan() }
    }

    /// World to clip space (wgpu's: depth 0..1, y up), right-handed, for a frame of `aspect`.
    pub fn view_proj(&self, aspect: f64) -> Mat4 {
        let v = |a: [f64; 3]| Vec3::new(a[0] as f32, a[1] as f32, a[2] as f32);
        let view = Mat4::look_at_rh(v(self.eye()), v(self.target), Vec3::Y);
        let near = (self.distance - 2.0 * self.scene_radius).max(self.distance * 1e-3).max(1e-4);
        let far = self.distance + 4.0 * self.scene_radius;
        let proj = Mat4::perspective_rh(self.fov_y(aspect) as f32, aspect as f32, near as f32, far as f32);
        proj * view
    }

    /// Where `p` lands in a `width` x `height` frame, in pixels (x right, y
    /// down, pixel centres at +0.5); `None` behind the camera.
    pub fn project(&self, p: [f64; 3], width: u32, height: u32) -> Option<[f64; 2]> {
        let clip = self.view_proj(width as f64 / height as f64) * Vec4::new(p[0] as f32, p[1] as f32, p[2] as f32, 1.0);
        if clip.w <= 0.0 {
            return None;
        }
        let (x, y) = (clip.x / clip.w, clip.y / clip.w);
        Some([(x as f64 + 1.0) * 0.5 * width as f64, (1.0 - y as f64) * 0.5 * height as f64])
    }

    /// The ray through pixel `(x, y)` of a `width` x `height` frame: origin
    /// (the eye) and unit direction.
    pub fn ray(&self, x: f64, y: f64, width: u32, height: u32) -> ([f64; 3], [f64; 3]) {
        let inv = self.view_proj(width as f64 / height as f64).inverse();
        let ndc = Vec3::new((2.0 * x / width as f64 - 1.0) as f32, (1.0 - 2.0 * y / height as f64) as f32, 1.0);
        let far = inv.project_point3(ndc);
        let eye = self.eye();
        let d = [far.x as f64 - eye[0], far.y as f64 - eye[1], far.z as f64 - eye[2]];
        let len = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt().max(f64::MIN_POSITIVE);
        (eye, [d[0] / len, d[1] / len, d[2] / len])
    }
}

/// The node of `positions` nearest the camera among the `candidates` within
/// `radius` of the ray `(origin, dir)` (unit), if any: what a touch picks.
pub fn pick_node(
    positions: &Vec3s<f32>,
    candidates: &[u32],
    origin: [f64; 3],
    dir: [f64; 3],
    radius: f64,
) -> Option<usize> {
    let mut best: Option<(f64, usize)> = None;
    for &i in candidates {
        let i = i as usize;
        if i >= positions.len() {
            continue;
        }
        let p = positions.get(i);
        let d = [p[0] - origin[0], p[1] - origin[1], p[2] - origin[2]];
        let along = d[0] * dir[0] + d[1] * dir[1] + d[2] * dir[2];
        let off2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2] - along * along;
        if along > 0.0 && off2 <= radius * radius && best.is_none_or(|(t, _)| along < t) {
            best = Some((along, i));
        }
    }
    best.map(|(_, i)| i)
}
