//! Sleeping: bodies that have stayed still long enough are left out of every
//! step until something wakes them.

use super::Simulation;
use crate::Real;
use crate::active::ActiveSet;

/// When a body falls asleep: its RMS node speed (mass-weighted, so a few
/// nodes jittering on the floor do not keep it awake) below `speed` (or, in a
/// scene with a floor, below the contact jitter `2 |g| dt` if that is more)
/// for `hold` seconds.
/// A sleeping body is left out of every step (no springs, no updates, no
/// floor tests) until a parameter change, a poke or a reset wakes it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SleepPolicy {
    /// RMS speed below which a body counts as still, m/s.
    pub speed: f64,
    /// How long a body must stay still before it sleeps, s.
    pub hold: f64,
}

impl Default for SleepPolicy {
    /// 1 cm/s held for 0.5 s: a resting soft body's remaining vibration is
    /// below it within seconds (README, "Skips") and under a millimetre in amplitude.
    fn default() -> Self {
        Self { speed: 0.01, hold: 0.5 }
    }
}

/// A body's rest bookkeeping.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(super) struct Rest {
    /// Seconds all its nodes have been slower than the policy's speed.
    still: f64,
    asleep: bool,
}

impl<T: Real> Simulation<T> {
    /// Puts bodies that have been still long enough to sleep (one pass over
    /// the awake bodies' velocities, once per frame's worth of steps).
    pub(super) fn update_sleep(&mut self) {
        let Some(policy) = self.sleep else { return };
        let elapsed = self.unchecked_steps as f64 * self.dt();
        self.unchecked_steps = 0;
        let model = &self.scene.model;
        // Resting on the floor costs each contact node up to about g·dt of
        // speed per step (gravity, then the projection's bounce): a body at
        // rest is never slower than that, so the threshold is at least 2 g dt.
        let g = model.gravity.iter().map(|c| c.to_f64().powi(2)).sum::<f64>().sqrt();
        let jitter = if model.floor.is_some() { 2.0 * g * self.dt() } else { 0.0 };
        let speed = policy.speed.max(jitter);
        let limit = speed * speed;
        let s = &mut self.states[self.cur];
        let mut changed = false;
        for (body, rest) in model.bodies.iter().zip(&mut self.rest) {
            if rest.asleep {
                continue;
            }
            let (mut mv2, mut mass) = (0.0, 0.0);
            for i in body.nodes.clone() {
                if model.node_inv_mass[i] > T::ZERO {
                    let v = s.vel.get_t(i);
                    mv2 += model.node_mass[i] * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).to_f64();
                    mass += model.node_mass[i];
                }
            }
            // NaN never counts as still.
            let still = mv2 < limit * mass;
            rest.still = if still { rest.still + elapsed } else { 0.0 };
            if rest.still >= policy.hold {
                rest.asleep = true;
                changed = true;
                for c in s.vel.components_mut() {
                    c[body.nodes.clone()].fill(T::ZERO);
                }
                log::debug!("{} sleeps at t = {:.3} s", body.name, s.time);
            }
        }
        if changed {
            self.active_changed();
        }
    }

    /// After bodies fell asleep or woke: the new active set, and the other
    /// buffer to be brought in line before the next step.
    fn active_changed(&mut self) {
        let rest = &self.rest;
        self.active = ActiveSet::new(&self.scene.model, |b| !rest[b].asleep);
        self.synced = false;
        self.states[self.cur].accel_valid = false;
    }

    /// Wakes every body and rebuilds the active set (after a reset, a new
    /// model, or a state stepped elsewhere).
    pub(super) fn wake_all(&mut self) {
        self.rest = vec![Rest::default(); self.scene.model.bodies.len()];
        self.unchecked_steps = 0;
        self.active_changed();
    }

    /// Wakes the bodies holding any of `nodes` (sorted).
    pub(super) fn wake_nodes(&mut self, nodes: impl Iterator<Item = usize>) {
        let bodies = &self.scene.model.bodies;
        let mut changed = false;
        for i in nodes {
            let b = bodies.partition_point(|body| body.nodes.end <= i);
            if let Some(rest) = self.rest.get_mut(b)
                && bodies[b].nodes.contains(&i)
            {
                changed |= rest.asleep;
                *rest = Rest::default();
            }
        }
        if changed {
            self.active_changed();
        }
    }

    /// Turns sleeping on (with a policy) or off; off wakes every body.
    pub fn set_sleep(&mut self, policy: Option<SleepPolicy>) {
        self.sleep = policy;
        if policy.is_none() {
            self.wake_all();
        }
    }

    pub fn sleep_policy(&self) -> Option<SleepPolicy> {
        self.sleep
    }

    /// Bodies asleep now.
    pub fn sleeping_bodies(&self) -> usize {
        self.rest.iter().filter(|r| r.asleep).count()
    }
}
