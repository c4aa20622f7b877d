//! What timing a run of steps gives, on any backend: the rows `bench` and
//! `paper` report. Shared by the CPU timing loop (`bench`) and the device one
//! (`gpu`), so neither uses the other.

use hooke::SolverStats;

/// Timings of a run of steps.
#[derive(Clone, Copy, Debug)]
pub struct Timing {
    pub median_ms: f64,
    pub min_ms: f64,
    pub force_ms: f64,
    pub integrate_ms: f64,
    pub evals_per_step: f64,
    pub steps: u64,
    /// Work per step (mean, rounded), where counted.
    pub work: Option<hooke::Work>,
    pub sleeping_bodies: Option<usize>,
    /// What the implicit integrators' solvers did (None for explicit ones and for `gpu`).
    pub solver: Option<SolverStats>,
}

/// What a run was, beside its timing: the parts of a benchmark record that differ by backend.
pub struct Run {
    pub nodes: usize,
    pub springs: usize,
    pub threads: usize,
    pub layout: String,
    pub precision: &'static str,
    pub dt: f64,
    pub adapter: Option<String>,
    pub bodies: usize,
}

/// The median (NaN for none), sorting `v`.
pub fn median(v: &mut [f64]) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    let m = v.len() / 2;
    if v.len() % 2 == 1 { v[m] } else { 0.5 * (v[m - 1] + v[m]) }
}
