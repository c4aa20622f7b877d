//! The runaway check: a ceiling on node speeds from the energy a scene can
//! release, so a blow-up is caught while the state is still finite.

use crate::active::ActiveSet;
use crate::{Model, Real, State};

/// How many times faster than the scene's energy allows a node may move
/// before the state counts as running away.
pub const RUNAWAY_FACTOR: f64 = 10.0;

/// A physical ceiling on node speeds: no node's kinetic energy can exceed the
/// energy the scene can release, `E₀ + M |g| Δh(t)` (initial kinetic plus
/// elastic energy, plus the work gravity can do on the whole mass falling
/// `Δh(t) = size + v₀ t + |g| t²/2`), plus a floor of `M (1 m/s)²/2` so that
/// a scene at rest has a ceiling too. Checked speed: `|v_i|` against
/// `RUNAWAY_FACTOR · sqrt(2 E(t) / m_min)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Guard {
    e0: f64,
    mass: f64,
    min_mass: f64,
    g: f64,
    size: f64,
    v0: f64,
}

impl Guard {
    pub(super) fn new<T: Real>(model: &Model<T>, s: &State<T>) -> Self {
        let free = |i: &usize| model.node_inv_mass[*i] > T::ZERO;
        let n = s.node_count();
        let mass: f64 = (0..n).filter(free).map(|i| model.node_mass[i]).sum();
        let min_mass = (0..n).filter(free).map(|i| model.node_mass[i]).fold(f64::INFINITY, f64::min);
        let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
        let mut v0 = 0.0f64;
        for i in 0..n {
            let (p, v) = (s.pos.get(i), s.vel.get(i));
            for c in 0..3 {
                lo[c] = lo[c].min(p[c]);
                hi[c] = hi[c].max(p[c]);
            }
            v0 = v0.max((v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt());
        }
        let size = (0..3).map(|c| (hi[c] - lo[c]).max(0.0).powi(2)).sum::<f64>().sqrt();
        let g = model.gravity.iter().map(|c| c.to_f64().powi(2)).sum::<f64>().sqrt();
        let e0 = crate::energy::kinetic(model, s) + crate::energy::elastic(model, s);
        Self { e0, mass, min_mass, g, size: if size.is_finite() { size } else { 0.0 }, v0 }
    }

    /// The largest allowed squared speed at time `t`, (m/s)².
    fn speed_limit_sq(&self, t: f64) -> f64 {
        if !(self.min_mass > 0.0 && self.min_mass.is_finite()) {
            return f64::INFINITY;
        }
        let fall = self.size + self.v0 * t + 0.5 * self.g * t * t;
        let energy = self.e0 + self.mass * self.g * fall + 0.5 * self.mass;
        RUNAWAY_FACTOR * RUNAWAY_FACTOR * 2.0 * energy / self.min_mass
    }

    /// Whether the nodes `active` of the state have run away (any speed past
    /// the ceiling, or NaN); other nodes are pinned or asleep.
    pub(super) fn runaway<T: Real>(&self, s: &State<T>, active: &ActiveSet) -> bool {
        let limit = self.speed_limit_sq(s.time);
        let (x, y, z) = (&s.vel.x, &s.vel.y, &s.vel.z);
        let mut worst = 0.0f64;
        for i in active.nodes().iter().flat_map(|r| r.clone()) {
            let v2 = (x[i] * x[i] + y[i] * y[i] + z[i] * z[i]).to_f64();
            if v2.is_nan() {
                return true;
            }
            if v2 > worst {
                worst = v2;
                if worst > limit {
                    return true;
                }
            }
        }
        false
    }
}
