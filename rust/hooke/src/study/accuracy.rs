//! Work-precision: every integrator on a ladder of dt, in f64 and f32,
//! against a converged float64 reference.
//!
//! Each run starts from the scene's initial state and covers exactly `t_end`
//! (each dt is rounded down to `t_end / N`). At `t_end` it is compared with
//! the reference: RK4 in f64 at a step below the finest one tried, halved
//! until its own error estimate (Richardson: the difference between the
//! reference at `h` and `2h`, divided by `2⁴ − 1`) is below the tolerance, so
//! the reference is shown converged rather than assumed. Errors:
//! - RMS and largest node-position error, m;
//! - energy error `(E − E_ref) / E_scale`, with `E_scale` the reference's
//!   kinetic plus elastic energy at `t_end` (the energy in motion: the total
//!   of a cloth dropped from `y = 0` starts at 0 J);
//! - the largest strain `|l/L − 1|` over the springs (beside the reference's).
//!
//! Work is wall time (serial, or the given threads) and force evaluations
//! (for implicit Euler, its backend evaluation plus its conjugate-gradient
//! matrix-vector products, each a pass over the springs like an evaluation).
//! The observed order is the least-squares slope of `log(rms error)` against
//! `log(dt)` over the (at most five) finest f64 points above the error floor
//! (30x the reference's error estimate, and 1e-12 of the scene's size) and
//! below 1% of the scene's size: the asymptotic range. f32 curves get no
//! order: where they stop falling is the point of running them.

use std::time::Instant;

use super::spectrum::{PowerIteration, spectrum};
use super::{SpringsF64, kinetic};
use crate::backend::Backend;
use crate::cpu::{BackendError, Cpu};
use crate::integrator::{ImplicitEuler, Integrator, IntegratorKind};
use crate::{ActiveSet, Real, Scene, State};

/// Settings of a work-precision study.
#[derive(Clone, Debug, PartialEq)]
pub struct AccuracyConfig {
    /// Simulated time every run covers, s. Default 0.05.
    pub t_end: f64,
    /// Time steps to try, s (rounded to `t_end / N`). Empty (the default):
    /// `levels` steps halving from half the undamped explicit limit `1/ω_max`.
    pub dts: Vec<f64>,
    /// Number of dt levels when `dts` is empty. Default 7.
    pub levels: u32,
    /// Extra coarse levels for implicit Euler (x4, x16, ... the coarsest
    /// explicit one), where explicit integrators are unstable. Default 2.
    pub implicit_extra_levels: u32,
    /// Integrators to run. Default all.
    pub integrators: Vec<IntegratorKind>,
    /// Run in f32 as well as f64. Default true.
    pub f32: bool,
    /// The reference starts at the finest dt divided by this. Default 2.
    pub reference_divisor: u32,
    /// Target for the reference's error estimate (RMS), m. Default 1e-11.
    pub reference_tolerance: f64,
    /// Most halvings of the reference step. Default 3.
    pub reference_refinements: u32,
    /// Worker threads (1: the serial backend). Default 1.
    pub threads: usize,
}

impl Default for AccuracyConfig {
    fn default() -> Self {
        Self {
            t_end: 0.05,
            dts: Vec::new(),
            levels: 7,
            implicit_extra_levels: 2,
            integrators: IntegratorKind::ALL.to_vec(),
            f32: true,
            reference_divisor: 2,
            reference_tolerance: 1e-11,
            reference_refinements: 3,
            threads: 1,
        }
    }
}

/// One run: an integrator at one dt in one precision.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Point {
    /// Time step, s.
    pub dt: f64,
    pub steps: u64,
    /// Wall time of the steps, ms.
    pub wall_ms: f64,
    /// Backend force evaluations plus conjugate-gradient products (implicit).
    pub force_evals: u64,
    /// Conjugate-gradient matrix-vector products (implicit only; included in `force_evals`).
    pub cg_products: u64,
    /// RMS node-position error at `t_end`, m (NaN when unstable).
    pub rms_error: f64,
    /// Largest node-position error at `t_end`, m.
    pub max_error: f64,
    /// `(E − E_ref) / E_scale` at `t_end`.
    pub energy_error: f64,
    /// Largest `|l/L − 1|` at `t_end`.
    pub max_strain: f64,
    /// The run stayed finite.
    pub stable: bool,
    /// On the Pareto front of error against wall time (all curves together).
    pub pareto_wall: bool,
    /// On the Pareto front of error against force evaluations.
    pub pareto_evals: bool,
}

/// One integrator in one precision over the dt ladder.
#[derive(Clone, Debug, PartialEq)]
pub struct Curve {
    pub integrator: IntegratorKind,
    /// "f64" or "f32".
    pub precision: &'static str,
    /// Coarsest dt first.
    pub points: Vec<Point>,
    /// Observed order of convergence, fitted in f64 only (None for f32, or
    /// fewer than two points in the asymptotic range).
    pub order: Option<f64>,
    /// The smallest RMS error reached, m: in f32, where round-off stops the
    /// error from falling.
    pub min_error: f64,
    /// The dts the order was fitted over.
    pub fit_dts: Vec<f64>,
}

/// The float64 reference and the evidence that it has converged.
#[derive(Clone, Debug, PartialEq)]
pub struct Reference {
    /// Its step, s (RK4, f64).
    pub dt: f64,
    pub steps: u64,
    /// RMS difference from the run at twice the step, m.
    pub rms_vs_double_step: f64,
    /// Estimated RMS error of the reference, m (`rms_vs_double_step / 15`).
    pub error_estimate: f64,
    /// Kinetic + elastic energy at `t_end`, J (the scale of energy errors).
    pub energy_scale: f64,
    /// Total energy at `t_end`, J.
    pub energy: f64,
    /// Largest strain at `t_end`.
    pub max_strain: f64,
    pub wall_s: f64,
}

/// The cheapest run that met an error tolerance.
#[derive(Clone, Debug, PartialEq)]
pub struct Recommendation {
    /// RMS position tolerance, m.
    pub tolerance: f64,
    /// The cheapest run (by wall time) within it, if any: (integrator, precision, point).
    pub choice: Option<(IntegratorKind, &'static str, Point)>,
    /// One line for people.
    pub line: String,
}

/// A finished work-precision study.
#[derive(Clone, Debug, PartialEq)]
pub struct AccuracyReport {
    pub t_end: f64,
    pub nodes: usize,
    pub springs: usize,
    /// Sharp `ω_max` of the scene at rest, rad/s.
    pub w_max: f64,
    pub reference: Reference,
    pub curves: Vec<Curve>,
    pub recommendations: Vec<Recommendation>,
}

impl AccuracyReport {
    /// The f64 curve of an integrator.
    pub fn curve(&self, kind: IntegratorKind, precision: &str) -> Option<&Curve> {
        self.curves.iter().find(|c| c.integrator == kind && c.precision == precision)
    }

    /// Observed order of an integrator in f64.
    pub fn order(&self, kind: IntegratorKind) -> Option<f64> {
        self.curve(kind, "f64").and_then(|c| c.order)
    }
}

/// The result of stepping one run.
struct Run<T> {
    state: State<T>,
    wall_s: f64,
    evals: u64,
    cg: u64,
    finite: bool,
}

fn backend<T: Real>(threads: usize) -> Result<Box<dyn Backend<T>>, BackendError> {
    Ok(if threads <= 1 { Box::new(Cpu::serial()) } else { Box::new(Cpu::threads(threads)?) })
}

/// Steps `scene` from its initial state `steps` times at `dt`.
fn run<T: Real>(
    scene: &Scene<T>,
    kind: IntegratorKind,
    threads: usize,
    dt: f64,
    steps: u64,
) -> Result<Run<T>, BackendError> {
    let mut backend = backend::<T>(threads)?;
    let mut implicit = ImplicitEuler::<T>::default();
    let mut boxed = kind.make::<T>();
    let integ: &mut dyn Integrator<T> = if kind == IntegratorKind::Implicit { &mut implicit } else { &mut *boxed };
    // Both states hold the pinned nodes, which steps do not write.
    let (mut a, mut b) = (scene.initial.clone(), scene.initial.clone());
    let active = ActiveSet::all(&scene.model);
    let h = T::from_f64(dt);
    backend.take_times();
    let start = Instant::now();
    let mut finite = true;
    for s in 0..steps {
        integ.step(&scene.model, &active, &mut *backend, &a, &mut b, h);
        std::mem::swap(&mut a, &mut b);
        // Cheap blow-up check; an unstable run stops early.
        if s % 64 == 63 && !a.is_finite() {
            finite = false;
            break;
        }
    }
    let wall_s = start.elapsed().as_secs_f64();
    finite &= a.is_finite();
    let evals = backend.take_times().evals;
    Ok(Run { state: a, wall_s, evals, cg: implicit.matvecs(), finite })
}

/// Position errors against the reference: (RMS, max), m.
fn errors<T: Real>(s: &State<T>, r: &State<f64>) -> (f64, f64) {
    let n = r.node_count();
    let (mut sum, mut max) = (0.0f64, 0.0f64);
    for i in 0..n {
        let (p, q) = (s.pos.get(i), r.pos.get(i));
        let d2 = (p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2);
        sum += d2;
        max = if d2.is_nan() { f64::NAN } else { max.max(d2.sqrt()) };
    }
    ((sum / n.max(1) as f64).sqrt(), max)
}

/// Whole steps covering `t_end` at no more than `dt`.
fn steps_for(t_end: f64, dt: f64) -> u64 {
    (t_end / dt * (1.0 - 1e-12)).ceil().max(1.0) as u64
}

/// The default dt ladder: from `1/ω_max` (half the undamped explicit limit), halving.
pub fn default_ladder<T: Real>(scene: &Scene<T>, t_end: f64, levels: u32) -> Vec<f64> {
    let w = spectrum(&scene.model, &scene.initial.pos, PowerIteration::default()).w_max;
    let top = if w > 0.0 { (1.0 / w).min(t_end) } else { scene.dt };
    let n0 = steps_for(t_end, top);
    (0..levels.max(1)).map(|k| t_end / (n0 << k) as f64).collect()
}

/// Least-squares slope of `log y` against `log x`.
pub fn slope(points: &[(f64, f64)]) -> f64 {
    let n = points.len() as f64;
    let (sx, sy) = points.iter().fold((0.0, 0.0), |a, p| (a.0 + p.0.ln(), a.1 + p.1.ln()));
    let (mx, my) = (sx / n, sy / n);
    let (mut sxy, mut sxx) = (0.0, 0.0);
    for p in points {
        let (dx, dy) = (p.0.ln() - mx, p.1.ln() - my);
        sxy += dx * dy;
        sxx += dx * dx;
    }
    sxy / sxx
}

/// Fits the observed order over the asymptotic range: at most the five finest
/// stable points with `floor < error < ceiling`.
fn fit_order(points: &[Point], floor: f64, ceiling: f64) -> (Option<f64>, Vec<f64>) {
    let mut ok: Vec<(f64, f64)> = points
        .iter()
        .filter(|p| p.stable && p.rms_error.is_finite() && p.rms_error > floor && p.rms_error < ceiling)
        .map(|p| (p.dt, p.rms_error))
        .collect();
    ok.sort_by(|a, b| a.0.total_cmp(&b.0));
    ok.truncate(5);
    if ok.len() < 2 {
        return (None, ok.iter().map(|p| p.0).collect());
    }
    (Some(slope(&ok)), ok.iter().map(|p| p.0).collect())
}

/// Errors below this fraction of the scene's size are f64 round-off, not used for orders.
const F64_FLOOR: f64 = 1e-12;

/// Runs the study on `scene` (its f64 form; f32 runs use its cast).
///
/// `progress` is called before each run with a label and the run's number of
/// the total (see [`planned_runs`]).
///
/// # Errors
/// `BackendError` when the thread pool cannot start.
pub fn study(
    scene: &Scene<f64>,
    config: &AccuracyConfig,
    progress: &mut dyn FnMut(&str),
) -> Result<AccuracyReport, BackendError> {
    let t_end = config.t_end;
    let ladder = if config.dts.is_empty() {
        default_ladder(scene, t_end, config.levels)
    } else {
        let mut d: Vec<f64> = config.dts.iter().map(|&dt| t_end / steps_for(t_end, dt) as f64).collect();
        d.sort_by(|a, b| b.total_cmp(a));
        d.dedup();
        d
    };
    let finest = ladder.iter().copied().fold(f64::INFINITY, f64::min);
    let springs = SpringsF64::new(&scene.model);
    let size = scene_size(&scene.initial);
    let w_max = spectrum(&scene.model, &scene.initial.pos, PowerIteration::default()).w_max;

    // The reference, refined until converged.
    progress("reference (rk4, f64)");
    let start = Instant::now();
    let mut dt_ref = finest / config.reference_divisor.max(1) as f64;
    let mut coarse = run(scene, IntegratorKind::Rk4, config.threads, 2.0 * dt_ref, steps_for(t_end, 2.0 * dt_ref))?;
    let (mut fine, mut diff);
    let mut refinements = 0;
    loop {
        fine = run(scene, IntegratorKind::Rk4, config.threads, dt_ref, steps_for(t_end, dt_ref))?;
        diff = errors(&fine.state, &coarse.state).0;
        if diff / 15.0 <= config.reference_tolerance || refinements >= config.reference_refinements || !fine.finite {
            break;
        }
        refinements += 1;
        dt_ref /= 2.0;
        coarse = fine;
    }
    let r = &fine.state;
    let energy_ref = crate::energy::total(&scene.model, r);
    let energy_scale = {
        let e = kinetic(&scene.model, r) + springs.elastic(&r.pos);
        if e > 0.0 { e } else { energy_ref.abs().max(f64::MIN_POSITIVE) }
    };
    let reference = Reference {
        dt: dt_ref,
        steps: steps_for(t_end, dt_ref),
        rms_vs_double_step: diff,
        error_estimate: diff / 15.0,
        energy_scale,
        energy: energy_ref,
        max_strain: springs.max_strain(&r.pos),
        wall_s: start.elapsed().as_secs_f64(),
    };

    let scene32 = scene.cast::<f32>();
    let mut curves = Vec::new();
    let precisions: &[&'static str] = if config.f32 { &["f64", "f32"] } else { &["f64"] };
    for &kind in &config.integrators {
        let mut dts = ladder.clone();
        if kind == IntegratorKind::Implicit {
            let top = ladder.iter().copied().fold(0.0, f64::max);
            for k in 1..=config.implicit_extra_levels {
                let dt = top * 4f64.powi(k as i32);
                if dt <= t_end {
                    dts.push(t_end / steps_for(t_end, dt) as f64);
                }
            }
            dts.sort_by(|a, b| b.total_cmp(a));
        }
        for &precision in precisions {
            let mut points = Vec::new();
            for &dt in &dts {
                progress(&format!("{} {precision} dt {dt:.3e}", kind.name()));
                let steps = steps_for(t_end, dt);
                let point = if precision == "f64" {
                    measure(scene, r, &springs, &reference, kind, config.threads, dt, steps)?
                } else {
                    measure(&scene32, r, &springs, &reference, kind, config.threads, dt, steps)?
                };
                points.push(point);
            }
            let floor = (30.0 * reference.error_estimate).max(F64_FLOOR * size);
            let (order, fit_dts) =
                if precision == "f64" { fit_order(&points, floor, 1e-2 * size) } else { (None, Vec::new()) };
            let min_error = points.iter().filter(|p| p.stable).map(|p| p.rms_error).fold(f64::INFINITY, f64::min);
            curves.push(Curve { integrator: kind, precision, points, order, min_error, fit_dts });
        }
    }
    mark_pareto(&mut curves);
    let recommendations = recommend(&curves, t_end);
    Ok(AccuracyReport {
        t_end,
        nodes: scene.model.node_count(),
        springs: scene.model.spring_count(),
        w_max,
        reference,
        curves,
        recommendations,
    })
}

/// Runs planned by [`study`] (for progress bars), the reference counted as one.
pub fn planned_runs(config: &AccuracyConfig) -> u64 {
    let levels = if config.dts.is_empty() { config.levels.max(1) as u64 } else { config.dts.len() as u64 };
    let prec = if config.f32 { 2 } else { 1 };
    let per: u64 = config
        .integrators
        .iter()
        .map(|k| levels + if *k == IntegratorKind::Implicit { config.implicit_extra_levels as u64 } else { 0 })
        .sum();
    1 + per * prec
}

#[allow(clippy::too_many_arguments)]
fn measure<T: Real>(
    scene: &Scene<T>,
    reference: &State<f64>,
    springs: &SpringsF64,
    rf: &Reference,
    kind: IntegratorKind,
    threads: usize,
    dt: f64,
    steps: u64,
) -> Result<Point, BackendError> {
    let out = run(scene, kind, threads, dt, steps)?;
    let (rms, max) = if out.finite { errors(&out.state, reference) } else { (f64::NAN, f64::NAN) };
    let energy = if out.finite { crate::energy::total(&scene.model, &out.state) } else { f64::NAN };
    Ok(Point {
        dt,
        steps,
        wall_ms: out.wall_s * 1e3,
        force_evals: out.evals + out.cg,
        cg_products: out.cg,
        rms_error: rms,
        max_error: max,
        energy_error: (energy - rf.energy) / rf.energy_scale,
        max_strain: if out.finite { springs.max_strain(&out.state.pos) } else { f64::NAN },
        stable: out.finite && rms.is_finite(),
        pareto_wall: false,
        pareto_evals: false,
    })
}

/// Diagonal of the bounding box of a state's positions, m (1 if degenerate).
fn scene_size<T: Real>(s: &State<T>) -> f64 {
    let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
    for i in 0..s.node_count() {
        let p = s.pos.get(i);
        for c in 0..3 {
            lo[c] = lo[c].min(p[c]);
            hi[c] = hi[c].max(p[c]);
        }
    }
    let d = (0..3).map(|c| (hi[c] - lo[c]).max(0.0).powi(2)).sum::<f64>().sqrt();
    if d > 0.0 && d.is_finite() { d } else { 1.0 }
}

/// Marks the points no other point beats on both error and cost.
fn mark_pareto(curves: &mut [Curve]) {
    let all: Vec<(f64, f64, f64)> = curves
        .iter()
        .flat_map(|c| c.points.iter())
        .filter(|p| p.stable)
        .map(|p| (p.rms_error, p.wall_ms, p.force_evals as f64))
        .collect();
    let dominated = |err: f64, cost: f64, pick: fn(&(f64, f64, f64)) -> f64| {
        all.iter().any(|q| q.0 <= err && pick(q) <= cost && (q.0 < err || pick(q) < cost))
    };
    for c in curves.iter_mut() {
        for p in c.points.iter_mut().filter(|p| p.stable) {
            p.pareto_wall = !dominated(p.rms_error, p.wall_ms, |q| q.1);
            p.pareto_evals = !dominated(p.rms_error, p.force_evals as f64, |q| q.2);
        }
    }
}

/// Tolerances the recommendations are given for (RMS position error, m).
pub const TOLERANCES: [f64; 7] = [1e-2, 1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8];

fn recommend(curves: &[Curve], t_end: f64) -> Vec<Recommendation> {
    TOLERANCES
        .iter()
        .map(|&tol| {
            let best = curves
                .iter()
                .flat_map(|c| c.points.iter().map(move |p| (c.integrator, c.precision, *p)))
                .filter(|(_, _, p)| p.stable && p.rms_error <= tol)
                .min_by(|a, b| a.2.wall_ms.total_cmp(&b.2.wall_ms));
            let line = match &best {
                Some((k, prec, p)) => format!(
                    "RMS error <= {tol:.0e} m: {} in {prec} at dt = {:.3e} s ({:.3} ms wall per {:.3} s simulated, {} force evaluations; error {:.2e} m)",
                    k.name(),
                    p.dt,
                    p.wall_ms,
                    t_end,
                    p.force_evals,
                    p.rms_error
                ),
                None => format!("RMS error <= {tol:.0e} m: no run reached it over the dts tried"),
            };
            Recommendation { tolerance: tol, choice: best, line }
        })
        .collect()
}
