//! A field of 3-vectors stored as three component arrays (structure of arrays).

use crate::Real;

/// One 3-vector per node, stored component-major: `x[i], y[i], z[i]`.
///
/// Structure of arrays lets the kernels vectorise along a row of nodes and
/// lets the GPU take each component as a plain buffer.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Vec3s<T> {
    pub x: Vec<T>,
    pub y: Vec<T>,
    pub z: Vec<T>,
}

impl<T: Real> Vec3s<T> {
    /// `n` zero vectors.
    pub fn zeros(n: usize) -> Self {
        Self { x: vec![T::ZERO; n], y: vec![T::ZERO; n], z: vec![T::ZERO; n] }
    }

    /// Builds from f64 triples (positions are computed in f64 and stored as `T`).
    pub fn from_f64(points: &[[f64; 3]]) -> Self {
        Self {
            x: points.iter().map(|p| T::from_f64(p[0])).collect(),
            y: points.iter().map(|p| T::from_f64(p[1])).collect(),
            z: points.iter().map(|p| T::from_f64(p[2])).collect(),
        }
    }

    pub fn len(&self) -> usize {
        self.x.len()
    }

    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }

    /// Node `i` as f64.
    pub fn get(&self, i: usize) -> [f64; 3] {
        [self.x[i].to_f64(), self.y[i].to_f64(), self.z[i].to_f64()]
    }

    /// Node `i` in the field's own scalar.
    pub fn get_t(&self, i: usize) -> [T; 3] {
        [self.x[i], self.y[i], self.z[i]]
    }

    pub fn set(&mut self, i: usize, p: [f64; 3]) {
        self.x[i] = T::from_f64(p[0]);
        self.y[i] = T::from_f64(p[1]);
        self.z[i] = T::from_f64(p[2]);
    }

    /// Resizes to `n` nodes, zero-filling; allocates only when growing.
    pub fn resize(&mut self, n: usize) {
        self.x.resize(n, T::ZERO);
        self.y.resize(n, T::ZERO);
        self.z.resize(n, T::ZERO);
    }

    /// The three components, read-only.
    pub fn components(&self) -> [&[T]; 3] {
        [&self.x, &self.y, &self.z]
    }

    /// The three components, writable.
    pub fn components_mut(&mut self) -> [&mut [T]; 3] {
        [&mut self.x, &mut self.y, &mut self.z]
    }

    /// The three components restricted to a node range.
    pub fn range(&self, r: std::ops::Range<usize>) -> [&[T]; 3] {
        [&self.x[r.clone()], &self.y[r.clone()], &self.z[r]]
    }

    /// Copies `other` into `self` (same length), without allocating.
    pub fn copy_from(&mut self, other: &Self) {
        self.x.copy_from_slice(&other.x);
        self.y.copy_from_slice(&other.y);
        self.z.copy_from_slice(&other.z);
    }

    /// Sum of every component, in f64, node order.
    pub fn sum_f64(&self) -> [f64; 3] {
        let s = |v: &[T]| v.iter().map(|a| a.to_f64()).sum::<f64>();
        [s(&self.x), s(&self.y), s(&self.z)]
    }

    /// True when every component of every node is finite.
    pub fn all_finite(&self) -> bool {
        self.components().iter().all(|c| c.iter().all(|a| a.is_finite()))
    }

    /// Interleaved little-endian `f32` bytes, x y z per node (for FFI and rendering).
    pub fn to_le_f32_bytes(&self) -> Vec<u8> {
        let mut out = Vec::with_capacity(self.len() * 12);
        for i in 0..self.len() {
            for c in [self.x[i], self.y[i], self.z[i]] {
                out.extend_from_slice(&(c.to_f64() as f32).to_le_bytes());
            }
        }
        out
    }
}
