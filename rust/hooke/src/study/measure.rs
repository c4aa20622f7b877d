//! What the studies measure and vary: energies and strains in f64, and the
//! model without gravity or damping. Apart from the study runners so the
//! stability bounds (which the time-step rule uses) need nothing that runs a
//! simulation.

use crate::model::Springs;
use crate::{Model, Real, State, Vec3s};

/// The model with gravity off (a new version).
pub fn without_gravity<T: Real>(model: &Model<T>) -> Model<T> {
    let mut m = model.clone();
    m.gravity = [T::ZERO; 3];
    m.version = Model::<T>::next_version();
    m
}

/// The model with every dashpot and the air drag off (a new version).
pub fn without_damping<T: Real>(model: &Model<T>) -> Model<T> {
    let mut m = model.clone();
    match &mut m.springs {
        Springs::Grid(g) => {
            g.structural.c = T::ZERO;
            g.shear.c = T::ZERO;
            g.bending.c = T::ZERO;
        }
        Springs::List(l) => l.c.iter_mut().for_each(|c| *c = T::ZERO),
    }
    m.drag = T::ZERO;
    m.version = Model::<T>::next_version();
    m
}

/// Kinetic energy of the free nodes, J.
pub(crate) fn kinetic<T: Real>(model: &Model<T>, s: &State<T>) -> f64 {
    (0..s.node_count())
        .filter(|&i| model.node_inv_mass[i] > T::ZERO)
        .map(|i| {
            let v = s.vel.get(i);
            0.5 * model.node_mass[i] * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2])
        })
        .sum()
}

/// A model's springs as f64 arrays, for energies and strains measured many times.
pub(crate) struct SpringsF64 {
    a: Vec<u32>,
    b: Vec<u32>,
    rest: Vec<f64>,
    k: Vec<f64>,
}

impl SpringsF64 {
    pub(crate) fn new<T: Real>(model: &Model<T>) -> Self {
        let l = model.springs.as_list();
        Self {
            a: l.a.clone(),
            b: l.b.clone(),
            rest: l.rest.iter().map(|r| r.to_f64()).collect(),
            k: l.k.iter().map(|k| k.to_f64()).collect(),
        }
    }

    fn length<T: Real>(&self, pos: &Vec3s<T>, s: usize) -> f64 {
        let (p, q) = (pos.get(self.a[s] as usize), pos.get(self.b[s] as usize));
        ((q[0] - p[0]).powi(2) + (q[1] - p[1]).powi(2) + (q[2] - p[2]).powi(2)).sqrt()
    }

    /// Elastic energy, J.
    pub(crate) fn elastic<T: Real>(&self, pos: &Vec3s<T>) -> f64 {
        (0..self.a.len())
            .map(|s| {
                let e = self.length(pos, s) - self.rest[s];
                0.5 * self.k[s] * e * e
            })
            .sum()
    }

    /// Largest `|l/L − 1|` over the springs (NaN if any length is NaN).
    pub(crate) fn max_strain<T: Real>(&self, pos: &Vec3s<T>) -> f64 {
        let mut m = 0.0f64;
        for s in 0..self.a.len() {
            let e = (self.length(pos, s) / self.rest[s] - 1.0).abs();
            if e.is_nan() {
                return f64::NAN;
            }
            m = m.max(e);
        }
        m
    }

    /// Mean rest length, m.
    pub(crate) fn mean_rest(&self) -> f64 {
        if self.rest.is_empty() { 1.0 } else { self.rest.iter().sum::<f64>() / self.rest.len() as f64 }
    }
}
