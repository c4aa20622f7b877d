//! Energy of a state (for reports and drift tests), in f64.

use crate::{Model, Real, State};

/// Kinetic energy, J (pinned nodes do not move and count zero).
pub fn kinetic<T: Real>(model: &Model<T>, s: &State<T>) -> f64 {
    (0..s.node_count())
        .map(|i| {
            let v = s.vel.get(i);
            0.5 * model.node_mass[i] * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2])
        })
        .sum()
}

/// Gravitational potential energy relative to the origin, J.
pub fn gravitational<T: Real>(model: &Model<T>, s: &State<T>) -> f64 {
    let g = model.gravity.map(|c| c.to_f64());
    (0..s.node_count())
        .filter(|&i| model.node_inv_mass[i] > T::ZERO)
        .map(|i| {
            let x = s.pos.get(i);
            -model.node_mass[i] * (g[0] * x[0] + g[1] * x[1] + g[2] * x[2])
        })
        .sum()
}

/// Elastic energy of the springs, J.
pub fn elastic<T: Real>(model: &Model<T>, s: &State<T>) -> f64 {
    let mut sum = 0.0;
    model.springs.for_each(|a, b, k, rest, _| {
        let (p, q) = (s.pos.get(a), s.pos.get(b));
        let l = ((q[0] - p[0]).powi(2) + (q[1] - p[1]).powi(2) + (q[2] - p[2]).powi(2)).sqrt();
        sum += 0.5 * k.to_f64() * (l - rest.to_f64()).powi(2);
    });
    sum
}

/// Kinetic + gravitational + elastic energy, J.
pub fn total<T: Real>(model: &Model<T>, s: &State<T>) -> f64 {
    kinetic(model, s) + gravitational(model, s) + elastic(model, s)
}
