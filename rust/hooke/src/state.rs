//! What changes while stepping: positions, velocities, time.

use crate::{Real, Vec3s};

/// The changing part of a simulation.
///
/// Integrators read one `State` and write another (`step(model, in, out, dt)`),
/// so a step never reads what it is writing.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct State<T> {
    /// Node positions in metres (n x 3).
    pub pos: Vec3s<T>,
    /// Node velocities in m/s (n x 3).
    pub vel: Vec3s<T>,
    /// Simulated time in seconds.
    pub time: f64,
    /// Steps taken since the initial state.
    pub step: u64,
    /// Acceleration carried between steps by integrators that reuse it (velocity Verlet).
    pub accel: Vec3s<T>,
    /// Whether `accel` belongs to this state.
    pub accel_valid: bool,
}

impl<T: Real> State<T> {
    /// A state at rest at the given positions.
    pub fn at_rest(pos: Vec3s<T>) -> Self {
        let n = pos.len();
        Self { pos, vel: Vec3s::zeros(n), time: 0.0, step: 0, accel: Vec3s::default(), accel_valid: false }
    }

    pub fn node_count(&self) -> usize {
        self.pos.len()
    }

    /// Makes `self` the same shape as `other` (allocates only when it grows).
    pub fn match_shape(&mut self, other: &Self) {
        self.pos.resize(other.node_count());
        self.vel.resize(other.node_count());
    }

    /// Makes `self` a copy of `other`, reusing its allocations.
    pub fn copy_from(&mut self, other: &Self) {
        for (to, from) in [(&mut self.pos, &other.pos), (&mut self.vel, &other.vel), (&mut self.accel, &other.accel)] {
            to.x.clone_from(&from.x);
            to.y.clone_from(&from.y);
            to.z.clone_from(&from.z);
        }
        (self.time, self.step, self.accel_valid) = (other.time, other.step, other.accel_valid);
    }

    /// Converts the scalar type.
    pub fn cast<U: Real>(&self) -> State<U> {
        let c = |v: &Vec3s<T>| Vec3s {
            x: v.x.iter().map(|a| U::from_f64(a.to_f64())).collect(),
            y: v.y.iter().map(|a| U::from_f64(a.to_f64())).collect(),
            z: v.z.iter().map(|a| U::from_f64(a.to_f64())).collect(),
        };
        State {
            pos: c(&self.pos),
            vel: c(&self.vel),
            time: self.time,
            step: self.step,
            accel: Vec3s::default(),
            accel_valid: false,
        }
    }

    /// True when every position and velocity is finite.
    pub fn is_finite(&self) -> bool {
        self.pos.all_finite() && self.vel.all_finite()
    }
}
