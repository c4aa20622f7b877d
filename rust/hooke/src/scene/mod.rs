//! Scene builders: the paper's cloth, tetrahedral soft bodies, multi-body drops.
//!
//! A builder computes what can be derived (rest lengths, masses, dt) and
//! validates once, returning `Result<Scene, SceneError>`.

pub mod catalog;
mod cloth;
mod tet;

pub use catalog::{Geometry, Mass, SceneKind, SceneParams, Size};
pub use cloth::ClothSpec;
pub use tet::{Contact, DropSpec, TetMaterial, TetSpec};

use crate::{Model, Real, State};

/// A built scene: the fixed model, its initial state and its time step.
#[derive(Clone, Debug)]
pub struct Scene<T> {
    pub model: Model<T>,
    pub initial: State<T>,
    /// The scene's own time step in seconds.
    pub dt: f64,
    /// Surface triangles for rendering (node indices, counter-clockwise from outside).
    pub triangles: Vec<[u32; 3]>,
}

impl<T: Real> Scene<T> {
    /// Converts the scalar type (an f64 reference of an f32 scene).
    pub fn cast<U: Real>(&self) -> Scene<U> {
        Scene { model: self.model.cast(), initial: self.initial.cast(), dt: self.dt, triangles: self.triangles.clone() }
    }
}

/// Why a scene could not be built.
#[derive(Debug, thiserror::Error)]
pub enum SceneError {
    #[error("size {given}: {reason}")]
    InvalidSize { given: String, reason: String },
    #[error("{name} = {value}: {reason}")]
    InvalidParameter { name: &'static str, value: f64, reason: &'static str },
    #[error("{name}: {reason}")]
    NotApplicable { name: &'static str, reason: &'static str },
    #[error("{what} needs about {need_mb} MB but only {available_mb} MB of memory is available")]
    TooLarge { what: String, need_mb: u64, available_mb: u64 },
    #[error(transparent)]
    Mesh(#[from] hooke_mesh::MeshError),
}

/// Checks a parameter is finite and > 0.
pub(crate) fn positive(name: &'static str, value: f64) -> Result<f64, SceneError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(SceneError::InvalidParameter { name, value, reason: "must be a finite number > 0" })
    }
}

/// Checks a parameter is finite and ≥ 0.
pub(crate) fn non_negative(name: &'static str, value: f64) -> Result<f64, SceneError> {
    if value.is_finite() && value >= 0.0 {
        Ok(value)
    } else {
        Err(SceneError::InvalidParameter { name, value, reason: "must be a finite number >= 0" })
    }
}

/// Checks a parameter is finite and in [0, 1].
pub(crate) fn unit(name: &'static str, value: f64) -> Result<f64, SceneError> {
    if value.is_finite() && (0.0..=1.0).contains(&value) {
        Ok(value)
    } else {
        Err(SceneError::InvalidParameter { name, value, reason: "must be between 0 and 1" })
    }
}

/// Refuses scenes whose arrays would not fit in memory, before allocating them.
pub(crate) fn check_fits(what: &str, bytes: u128) -> Result<(), SceneError> {
    let available = available_memory();
    // Leave room for the integrator's scratch and everything else.
    if bytes > available as u128 / 2 || bytes > u64::MAX as u128 {
        return Err(SceneError::TooLarge {
            what: what.to_string(),
            need_mb: (bytes / 1_000_000).min(u64::MAX as u128) as u64,
            available_mb: available / 1_000_000,
        });
    }
    Ok(())
}

/// Available memory in bytes (`MemAvailable` on Linux; a 4 GB guess elsewhere).
fn available_memory() -> u64 {
    std::fs::read_to_string("/proc/meminfo")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("MemAvailable:"))
                .and_then(|l| l.split_whitespace().nth(1)?.parse::<u64>().ok())
        })
        .map_or(4_000_000_000, |kb| kb * 1024)
}
