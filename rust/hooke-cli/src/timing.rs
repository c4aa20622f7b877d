//! Timing a run of steps on any backend, through the one stepping interface
//! (`hooke::Stepper`): the rows `bench` and `paper` report.

use std::time::{Duration, Instant};

use hooke::{Real, SolverStats, Stepper};
use indicatif::ProgressBar;

use crate::error::CliError;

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

/// Times `steps` steps (or fewer once `budget` is spent, but at least
/// `min_steps`) in samples of [`Stepper::steps_per_sample`] steps, each
/// waited for, then checks for blow-up. The force/update split is what the
/// stepper measures (NaN on a device, which runs whole batches).
///
/// # Errors
/// `Unstable` at the end; a device's failure.
pub fn time_run<T: Real>(
    s: &mut dyn Stepper<T>,
    steps: u64,
    min_steps: u64,
    budget: Option<Duration>,
    pb: &ProgressBar,
) -> Result<Timing, CliError> {
    // Warm caches, scratch buffers, the thread team or the device's pipelines,
    // and the first step's extra work (Verlet's acceleration, BDF2's restart).
    s.advance(1)?;
    s.finish()?;
    s.take_times();
    let batch = s.steps_per_sample(steps).max(1);
    let (mut total, mut force, mut integrate) = (Vec::new(), Vec::new(), Vec::new());
    let (mut evals, mut work, mut measured) = (0, hooke::Work::default(), true);
    let (mut done, start) = (0, Instant::now());
    let ms = |d: Duration, k: u64| d.as_secs_f64() * 1e3 / k as f64;
    while done < steps {
        let k = batch.min(steps - done);
        let t = Instant::now();
        s.advance(k)?;
        s.finish()?;
        total.push(ms(t.elapsed(), k));
        match s.take_times() {
            Some(p) => {
                force.push(ms(p.force, k));
                integrate.push(ms(p.integrate, k));
                evals += p.evals;
                work.add(p.work);
            }
            None => measured = false,
        }
        done += k;
        pb.inc(k);
        if done >= min_steps && budget.is_some_and(|b| start.elapsed() > b) {
            break;
        }
    }
    s.check()?;
    let min_ms = total.iter().copied().fold(f64::INFINITY, f64::min);
    let split = |v: &mut Vec<f64>| if measured { median(v) } else { f64::NAN };
    Ok(Timing {
        median_ms: median(&mut total),
        min_ms,
        force_ms: split(&mut force),
        integrate_ms: split(&mut integrate),
        evals_per_step: if measured { evals as f64 / done.max(1) as f64 } else { s.evals_per_step() },
        steps: done,
        work: measured.then(|| work.per_step(done)),
        sleeping_bodies: s.sleeping_bodies(),
        solver: s.solver_stats(),
    })
}
