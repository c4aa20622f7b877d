//! The built-in bodies: their implicit functions, sizes and target resolutions.

use crate::mesh::{dot, norm, sub};

/// Half of the box's side in metres.
pub(crate) const BOX_HALF_SIDE: f64 = 0.25;
/// Radius of the sphere in metres.
pub(crate) const SPHERE_RADIUS: f64 = 0.3;
/// Distance from the torus's centre to the centre of its tube, in metres.
pub(crate) const TORUS_MAJOR_RADIUS: f64 = 0.3;
/// Radius of the torus's tube in metres.
pub(crate) const TORUS_TUBE_RADIUS: f64 = 0.12;

/// A built-in body, centred at the origin.
///
/// * `Box`: a cube of side 0.5 m with faces normal to the axes.
/// * `Sphere`: a ball of radius 0.3 m.
/// * `Torus`: major radius 0.3 m, tube radius 0.12 m, axis along y (the ring lies in the
///   x-z plane).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Shape {
    /// Cube of side 0.5 m.
    Box,
    /// Ball of radius 0.3 m.
    Sphere,
    /// Ring torus lying flat in the x-z plane.
    Torus,
}

/// One of the three mesh sizes of the paper's Table 2.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Resolution {
    /// The coarsest mesh (about 600 to 700 nodes).
    Small,
    /// The middle mesh (about 1000 to 1600 nodes).
    Medium,
    /// The finest mesh (about 2000 to 3000 nodes).
    Large,
}

impl Resolution {
    /// All resolutions, coarsest first.
    pub const ALL: [Resolution; 3] = [Resolution::Small, Resolution::Medium, Resolution::Large];
}

impl Shape {
    /// All built-in shapes.
    pub const ALL: [Shape; 3] = [Shape::Box, Shape::Sphere, Shape::Torus];

    /// Node counts of the paper's Table 2 that `stuffed(shape, res)` aims at.
    pub fn target_nodes(self, res: Resolution) -> usize {
        match (self, res) {
            (Shape::Box, Resolution::Small) => 700,
            (Shape::Box, Resolution::Medium) => 1579,
            (Shape::Box, Resolution::Large) => 2941,
            (Shape::Sphere, Resolution::Small) => 726,
            (Shape::Sphere, Resolution::Medium) => 1599,
            (Shape::Sphere, Resolution::Large) => 3002,
            (Shape::Torus, Resolution::Small) => 620,
            (Shape::Torus, Resolution::Medium) => 962,
            (Shape::Torus, Resolution::Large) => 1977,
        }
    }

    /// Signed distance from `p` to the body's surface: negative inside, positive outside.
    ///
    /// All three functions are exact Euclidean distances, so they are 1-Lipschitz and
    /// their gradient has unit length wherever it exists.
    pub fn signed_distance(self, p: [f64; 3]) -> f64 {
        match self {
            Shape::Box => {
                let q = p.map(|c| c.abs() - BOX_HALF_SIDE);
                let outside = norm(q.map(|c| c.max(0.0)));
                let inside = q[0].max(q[1]).max(q[2]).min(0.0);
                outside + inside
            }
            Shape::Sphere => norm(p) - SPHERE_RADIUS,
            Shape::Torus => {
                let ring = (p[0] * p[0] + p[2] * p[2]).sqrt() - TORUS_MAJOR_RADIUS;
                (ring * ring + p[1] * p[1]).sqrt() - TORUS_TUBE_RADIUS
            }
        }
    }

    /// Half the extent of the body's axis-aligned bounding box along each axis, in metres.
    pub fn half_extents(self) -> [f64; 3] {
        match self {
            Shape::Box => [BOX_HALF_SIDE; 3],
            Shape::Sphere => [SPHERE_RADIUS; 3],
            Shape::Torus => {
                let r = TORUS_MAJOR_RADIUS + TORUS_TUBE_RADIUS;
                [r, TORUS_TUBE_RADIUS, r]
            }
        }
    }

    /// Exact volume of the body in cubic metres.
    pub fn volume(self) -> f64 {
        use std::f64::consts::PI;
        match self {
            Shape::Box => (2.0 * BOX_HALF_SIDE).powi(3),
            Shape::Sphere => 4.0 / 3.0 * PI * SPHERE_RADIUS.powi(3),
            Shape::Torus => 2.0 * PI * PI * TORUS_MAJOR_RADIUS * TORUS_TUBE_RADIUS.powi(2),
        }
    }

    /// Exact surface area of the body in square metres.
    pub fn area(self) -> f64 {
        use std::f64::consts::PI;
        match self {
            Shape::Box => 6.0 * (2.0 * BOX_HALF_SIDE).powi(2),
            Shape::Sphere => 4.0 * PI * SPHERE_RADIUS.powi(2),
            Shape::Torus => 4.0 * PI * PI * TORUS_MAJOR_RADIUS * TORUS_TUBE_RADIUS,
        }
    }

    /// Euler characteristic of the body's surface (2 for a sphere-like surface, 0 for a torus).
    pub fn surface_euler_characteristic(self) -> i64 {
        match self {
            Shape::Box | Shape::Sphere => 2,
            Shape::Torus => 0,
        }
    }

    /// The body's sharp corners, where three or more faces meet (only the box has any).
    ///
    /// The mesher puts a node on each, so that the corners are not rounded off.
    pub fn feature_points(self) -> Vec<[f64; 3]> {
        if self != Shape::Box {
            return Vec::new();
        }
        let a = BOX_HALF_SIDE;
        // Corner k has bit `axis` of k set where its coordinate on that axis is +a.
        (0..8).map(|k| [k & 1, (k >> 1) & 1, k >> 2].map(|b| if b == 1 { a } else { -a })).collect()
    }

    /// The body's sharp edges, as straight segments between two of its
    /// [`Shape::feature_points`] (given by their indices there); none for smooth bodies.
    ///
    /// The mesher lays a chain of mesh edges along each, so that the edges come out as
    /// straight lines rather than zig-zags.
    pub fn feature_segments(self) -> Vec<[usize; 2]> {
        if self != Shape::Box {
            return Vec::new();
        }
        // The box's 12 edges join the corners whose indices differ in one bit.
        let mut segments = Vec::with_capacity(12);
        for k in 0..8usize {
            for axis in 0..3 {
                let other = k | (1 << axis);
                if other != k {
                    segments.push([k, other]);
                }
            }
        }
        segments
    }

    /// Finite-difference gradient of [`Shape::signed_distance`] at `p` with step `eps`.
    pub(crate) fn gradient(self, p: [f64; 3], eps: f64) -> [f64; 3] {
        let mut g = [0.0; 3];
        for (axis, gi) in g.iter_mut().enumerate() {
            let mut hi = p;
            let mut lo = p;
            hi[axis] += eps;
            lo[axis] -= eps;
            *gi = (self.signed_distance(hi) - self.signed_distance(lo)) / (2.0 * eps);
        }
        g
    }

    /// Newton projection of `p` onto the surface along the gradient.
    ///
    /// A few steps of `p -= phi(p) * grad / |grad|^2`; returns `None` where the gradient
    /// vanishes (e.g. on the medial axis) or the iteration does not settle.
    pub(crate) fn project(self, p: [f64; 3], h: f64) -> Option<[f64; 3]> {
        let mut q = p;
        let tol = 1e-12 * h;
        for _ in 0..8 {
            let f = self.signed_distance(q);
            if f.abs() <= tol {
                return Some(q);
            }
            let g = self.gradient(q, 1e-6 * h);
            let gg = dot(g, g);
            if gg.is_nan() || gg <= 1e-12 {
                return None;
            }
            q = sub(q, g.map(|c| c * f / gg));
        }
        (self.signed_distance(q).abs() <= 1e-9 * h).then_some(q)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: [f64; 3], b: [f64; 3]) -> bool {
        norm(sub(a, b)) < 1e-9
    }

    #[test]
    fn signed_distances() {
        assert!((Shape::Box.signed_distance([0.0; 3]) + 0.25).abs() < 1e-15);
        assert!((Shape::Box.signed_distance([0.5, 0.0, 0.0]) - 0.25).abs() < 1e-15);
        // Outside a corner the distance is Euclidean.
        assert!((Shape::Box.signed_distance([0.35, 0.35, 0.25]) - 0.1 * 2f64.sqrt()).abs() < 1e-12);
        assert!((Shape::Sphere.signed_distance([0.0, 0.4, 0.0]) - 0.1).abs() < 1e-15);
        // The torus's tube is centred on the circle of radius 0.3 in the x-z plane.
        assert!((Shape::Torus.signed_distance([0.0, 0.0, 0.3]) + 0.12).abs() < 1e-15);
        assert!((Shape::Torus.signed_distance([0.0; 3]) - 0.18).abs() < 1e-15);
        assert!((Shape::Torus.signed_distance([0.3, 0.12, 0.0])).abs() < 1e-15);
    }

    #[test]
    fn newton_projection() {
        let h = 0.05;
        let q = Shape::Sphere.project([0.1, 0.2, 0.0], h).expect("regular point");
        assert!(Shape::Sphere.signed_distance(q).abs() < 1e-12);
        assert!(close(q, [0.1, 0.2, 0.0].map(|c| c * 0.3 / 0.05f64.sqrt())));
        let q = Shape::Torus.project([0.45, 0.0, 0.0], h).expect("regular point");
        assert!(close(q, [0.42, 0.0, 0.0]));
        let q = Shape::Box.project([0.3, 0.1, 0.0], h).expect("regular point");
        assert!(close(q, [0.25, 0.1, 0.0]));
        // The sphere's centre has no direction to go.
        assert_eq!(Shape::Sphere.project([0.0; 3], h), None);
    }

    #[test]
    fn box_features() {
        let points = Shape::Box.feature_points();
        let segments = Shape::Box.feature_segments();
        assert_eq!(points.len(), 8);
        assert_eq!(segments.len(), 12);
        for p in &points {
            assert!(p.iter().all(|c| c.abs() == BOX_HALF_SIDE));
            assert_eq!(Shape::Box.signed_distance(*p), 0.0);
        }
        let mut uses = [0; 8];
        for &[i, j] in &segments {
            // Each edge is a full side of the cube along one axis...
            assert!((norm(sub(points[i], points[j])) - 2.0 * BOX_HALF_SIDE).abs() < 1e-15);
            // ...and lies on the surface all along.
            for t in [0.25, 0.5, 0.75] {
                let q = [0, 1, 2].map(|a| points[i][a] + t * (points[j][a] - points[i][a]));
                assert_eq!(Shape::Box.signed_distance(q), 0.0);
            }
            uses[i] += 1;
            uses[j] += 1;
        }
        // Three edges meet at every corner.
        assert_eq!(uses, [3; 8]);
        for smooth in [Shape::Sphere, Shape::Torus] {
            assert!(smooth.feature_points().is_empty() && smooth.feature_segments().is_empty());
        }
    }

    #[test]
    fn sizes() {
        for shape in Shape::ALL {
            let e = shape.half_extents();
            // The bounding box corner is never inside.
            assert!(shape.signed_distance(e) >= 0.0);
            assert!(shape.volume() > 0.0 && shape.area() > 0.0);
        }
        assert_eq!(Shape::Torus.half_extents(), [0.42, 0.12, 0.42]);
        assert_eq!(Shape::Box.target_nodes(Resolution::Large), 2941);
        assert_eq!(Shape::Torus.target_nodes(Resolution::Small), 620);
    }
}
