// Long: the study's configuration, report types, runs and fits are one pipeline, read top to bottom.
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
//! - the centre-of-mass (mass-weighted) position error, m: the gross motion,
//!   which the RMS error mixes with wrinkle detail;
//!
//! Work is wall time (serial, or the given threads), the real-time factor
//! (simulated seconds per wall second), and force evaluations (for implicit
//! Euler, its backend evaluation plus its conjugate-gradient matrix-vector
//! products; for projective dynamics, its local/global iterations: each is a
//! pass over the springs like an evaluation).
//!
//! Two ladders: halving from `1/ω_max` (the default; orders of convergence),
//! or frame steps (`frame_ladder`: 1/30 s halved down to the explicit limit
//! for the integrators stable at any step, and each explicit integrator at its
//! auto step), the one-second study of what runs in real time.
//! The observed order is the least-squares slope of `log(rms error)` against
//! `log(dt)` over the (at most five) finest f64 points above the error floor
//! (30x the reference's error estimate, and 1e-12 of the scene's size) and
//! below 1% of the scene's size: the asymptotic range. f32 curves get no
//! order: where they stop falling is the point of running them.

use std::time::Instant;

use super::measure::{SpringsF64, kinetic};
use super::spectrum::{PowerIteration, spectrum};
use crate::backend::Backend;
use crate::cpu::{BackendError, Cpu};
use crate::integrator::IntegratorKind;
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
    /// Run in f64 too (the f64 curves carry the observed orders). Default true.
    pub f64: bool,
    /// Frame steps instead of the halving ladder (see the module doc). Default false.
    pub frame_ladder: bool,
    /// The reference's first step, s (refined from there). Default: the finest dt / `reference_divisor`.
    pub reference_dt: Option<f64>,
    /// A run that takes longer than this, s, stops and counts as skipped. Default none.
    pub max_run_seconds: Option<f64>,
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
            f64: true,
            frame_ladder: false,
            reference_dt: None,
            max_run_seconds: None,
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
    /// Mass-weighted centre-of-mass position error at `t_end`, m.
    pub com_error: f64,
    /// Total energy at `t_end`, J.
    pub energy: f64,
    /// Simulated seconds per wall second.
    pub realtime_factor: f64,
    /// Outer and inner solver iterations per step (implicit, projective; 0 otherwise).
    pub iterations: f64,
    pub linear_iterations: f64,
    /// The run stayed finite.
    pub stable: bool,
    /// The run was stopped at the time budget (no errors then).
    pub skipped: bool,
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
    /// The methods the study names: today's default and the two choices the apps offer.
    pub methods: Methods,
}

/// One named run: an integrator (with its settings) at one dt, in one precision.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Method {
    pub integrator: IntegratorKind,
    pub precision: &'static str,
    pub point: Point,
}

/// What a study names for its scene.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Methods {
    /// Today's default: semi-implicit Euler at its auto step (f32 if run, else f64).
    pub baseline: Option<Method>,
    /// The fastest stable run whose RMS error is at most [`ACCURATE_RATIO`] times the baseline's.
    pub accurate: Option<Method>,
    /// The most accurate stable run at or above 1x real time.
    pub realtime: Option<Method>,
}

/// "As accurate as the default": at most this many times its RMS error.
pub const ACCURATE_RATIO: f64 = 1.5;

impl Methods {
    /// Picks the three from the curves (the baseline is the coarsest euler point, its auto step).
    pub fn pick(curves: &[Curve]) -> Methods {
        let runs = || {
            curves.iter().flat_map(|c| {
                c.points.iter().map(move |p| Method { integrator: c.integrator, precision: c.precision, point: *p })
            })
        };
        let euler = |prec: &str| {
            curves
                .iter()
                .find(|c| c.integrator == IntegratorKind::Euler && c.precision == prec)
                .and_then(|c| c.points.iter().find(|p| p.stable))
                .map(|p| Method {
                    integrator: IntegratorKind::Euler,
                    precision: if prec == "f32" { "f32" } else { "f64" },
                    point: *p,
                })
        };
        let baseline = euler("f32").or_else(|| euler("f64"));
        let accurate = baseline.and_then(|b| {
            runs()
                .filter(|m| m.point.stable && m.point.rms_error <= ACCURATE_RATIO * b.point.rms_error)
                .filter(|m| m.precision == b.precision)
                .max_by(|a, b| a.point.realtime_factor.total_cmp(&b.point.realtime_factor))
        });
        let realtime = runs()
            .filter(|m| m.point.stable && m.point.realtime_factor >= 1.0)
            .filter(|m| baseline.is_none_or(|b| m.precision == b.precision))
            .min_by(|a, b| a.point.rms_error.total_cmp(&b.point.rms_error));
        Methods { baseline, accurate, realtime }
    }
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
    /// Steps taken (fewer than asked when the budget stopped it).
    steps: u64,
    evals: u64,
    /// Solver passes that count as evaluations (CG products; local/global iterations).
    passes: u64,
    iterations: u64,
    linear: u64,
    finite: bool,
}

fn backend<T: Real>(threads: usize) -> Result<Box<dyn Backend<T>>, BackendError> {
    Ok(if threads <= 1 { Box::new(Cpu::serial()) } else { Box::new(Cpu::threads(threads)?) })
}

/// Steps `scene` from its initial state `steps` times at `dt` (fewer if
/// `budget` seconds run out).
fn run<T: Real>(
    scene: &Scene<T>,
    kind: IntegratorKind,
    threads: usize,
    dt: f64,
    steps: u64,
    budget: Option<f64>,
) -> Result<Run<T>, BackendError> {
    let mut backend = backend::<T>(threads)?;
    let mut integ = kind.make::<T>();
    // Both states hold the pinned nodes, which steps do not write.
    let (mut a, mut b) = (scene.initial.clone(), scene.initial.clone());
    let active = ActiveSet::all(&scene.model);
    let h = T::from_f64(dt);
    backend.take_times();
    let start = Instant::now();
    let mut finite = true;
    let (mut iterations, mut linear, mut done) = (0u64, 0u64, 0u64);
    let passes_per_iteration = u64::from(kind.is_projective());
    let mut passes = 0u64;
    for s in 0..steps {
        integ.step(&scene.model, &active, &mut *backend, &a, &mut b, h);
        std::mem::swap(&mut a, &mut b);
        done += 1;
        if let Some(st) = integ.solver_stats() {
            iterations += st.iterations;
            linear += st.linear_iterations;
            passes += if kind.is_projective() { st.iterations * passes_per_iteration } else { st.linear_iterations };
        }
        // Cheap blow-up check; an unstable run stops early.
        if s % 64 == 63 && !a.is_finite() {
            finite = false;
            break;
        }
        // (A zero budget stops after one step: the run is only listed.)
        if (s % 16 == 15 || budget == Some(0.0)) && budget.is_some_and(|b| start.elapsed().as_secs_f64() > b) {
            break;
        }
    }
    let wall_s = start.elapsed().as_secs_f64();
    finite &= a.is_finite();
    let evals = backend.take_times().evals;
    Ok(Run { state: a, wall_s, steps: done, evals, passes, iterations, linear, finite })
}

/// Mass-weighted centre-of-mass distance between two states, m.
fn com_error<T: Real>(model: &crate::Model<T>, s: &State<T>, r: &State<f64>) -> f64 {
    let (mut d, mut m) = ([0.0f64; 3], 0.0f64);
    for i in 0..r.node_count() {
        let (p, q) = (s.pos.get(i), r.pos.get(i));
        let w = model.node_mass[i];
        for c in 0..3 {
            d[c] += w * (p[c] - q[c]);
        }
        m += w;
    }
    (d.iter().map(|v| v * v).sum::<f64>()).sqrt() / m.max(f64::MIN_POSITIVE)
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

/// The frame ladder: 1/30 s halved while at least `floor` (the explicit limit).
pub fn frame_ladder(t_end: f64, floor: f64) -> Vec<f64> {
    let mut dts = Vec::new();
    let mut dt = 1.0 / 30.0;
    while dt >= floor && dts.len() < 16 {
        dts.push(t_end / steps_for(t_end, dt) as f64);
        dt /= 2.0;
    }
    if dts.is_empty() {
        dts.push(t_end / steps_for(t_end, floor) as f64);
    }
    dts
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
    let spec = spectrum(&scene.model, &scene.initial.pos, PowerIteration::default());
    let auto = |k: IntegratorKind| t_end / steps_for(t_end, crate::timestep::auto_dt(k, &spec)) as f64;
    let ladder = if config.frame_ladder {
        frame_ladder(t_end, crate::timestep::auto_dt(IntegratorKind::Euler, &spec))
    } else if config.dts.is_empty() {
        default_ladder(scene, t_end, config.levels)
    } else {
        let mut d: Vec<f64> = config.dts.iter().map(|&dt| t_end / steps_for(t_end, dt) as f64).collect();
        d.sort_by(|a, b| b.total_cmp(a));
        d.dedup();
        d
    };
    let mut finest = ladder.iter().copied().fold(f64::INFINITY, f64::min);
    if config.frame_ladder {
        finest = config.integrators.iter().filter(|k| !k.is_implicit()).map(|&k| auto(k)).fold(finest, f64::min);
    }
    let springs = SpringsF64::new(&scene.model);
    let size = scene_size(&scene.initial);
    let w_max = spec.w_max;

    // The reference, refined until converged.
    progress("reference (rk4, f64)");
    let start = Instant::now();
    let mut dt_ref = config.reference_dt.unwrap_or(finest / config.reference_divisor.max(1) as f64);
    let mut coarse =
        run(scene, IntegratorKind::Rk4, config.threads, 2.0 * dt_ref, steps_for(t_end, 2.0 * dt_ref), None)?;
    let (mut fine, mut diff);
    let mut refinements = 0;
    loop {
        fine = run(scene, IntegratorKind::Rk4, config.threads, dt_ref, steps_for(t_end, dt_ref), None)?;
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
    let precisions = precisions(config);
    let budget = config.max_run_seconds;
    for &kind in &config.integrators {
        let dts = dts_for(kind, config, &ladder, &auto);
        for &precision in &precisions {
            let mut points = Vec::new();
            for &dt in &dts {
                progress(&format!("{} {precision} dt {dt:.3e}", kind.label()));
                let steps = steps_for(t_end, dt);
                // Finer steps than one that ran out of time take longer still:
                // one step each, listed as skipped (steps > 1 at any finer dt).
                let budget = if points.last().is_some_and(|p: &Point| p.skipped) { Some(0.0) } else { budget };
                let point = if precision == "f64" {
                    measure(scene, r, &springs, &reference, kind, config.threads, dt, steps, budget)?
                } else {
                    measure(&scene32, r, &springs, &reference, kind, config.threads, dt, steps, budget)?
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
    let methods = Methods::pick(&curves);
    Ok(AccuracyReport {
        t_end,
        nodes: scene.model.node_count(),
        springs: scene.model.spring_count(),
        w_max,
        reference,
        curves,
        recommendations,
        methods,
    })
}

/// The precisions a config runs, f64 first.
fn precisions(config: &AccuracyConfig) -> Vec<&'static str> {
    let mut p = Vec::new();
    if config.f64 || !config.f32 {
        p.push("f64");
    }
    if config.f32 {
        p.push("f32");
    }
    p
}

/// The steps `kind` runs at, coarsest first.
fn dts_for(
    kind: IntegratorKind,
    config: &AccuracyConfig,
    ladder: &[f64],
    auto: &dyn Fn(IntegratorKind) -> f64,
) -> Vec<f64> {
    let t_end = config.t_end;
    let mut dts = if config.frame_ladder && !kind.is_implicit() { vec![auto(kind)] } else { ladder.to_vec() };
    if kind == IntegratorKind::Implicit && !config.frame_ladder {
        let top = ladder.iter().copied().fold(0.0, f64::max);
        for k in 1..=config.implicit_extra_levels {
            let dt = top * 4f64.powi(k as i32);
            if dt <= t_end {
                dts.push(t_end / steps_for(t_end, dt) as f64);
            }
        }
    }
    dts.sort_by(|a, b| b.total_cmp(a));
    dts.dedup();
    dts
}

/// Runs planned by [`study`] (for progress bars), the reference counted as one.
pub fn planned_runs(config: &AccuracyConfig) -> u64 {
    let levels = if config.frame_ladder {
        // 1/30 s halved down to about 1e-4 s at most.
        9
    } else if config.dts.is_empty() {
        config.levels.max(1) as u64
    } else {
        config.dts.len() as u64
    };
    let prec = precisions(config).len() as u64;
    let per: u64 = config
        .integrators
        .iter()
        .map(|k| {
            if config.frame_ladder && !k.is_implicit() {
                1
            } else {
                levels
                    + if *k == IntegratorKind::Implicit && !config.frame_ladder {
                        config.implicit_extra_levels as u64
                    } else {
                        0
                    }
            }
        })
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
    budget: Option<f64>,
) -> Result<Point, BackendError> {
    let out = run(scene, kind, threads, dt, steps, budget)?;
    let skipped = out.steps < steps && out.finite;
    let judged = out.finite && !skipped;
    let (rms, max) = if judged { errors(&out.state, reference) } else { (f64::NAN, f64::NAN) };
    let energy = if judged { crate::energy::total(&scene.model, &out.state) } else { f64::NAN };
    let per = |v: u64| v as f64 / out.steps.max(1) as f64;
    Ok(Point {
        dt,
        steps,
        wall_ms: out.wall_s * 1e3,
        force_evals: out.evals + out.passes,
        cg_products: if kind == IntegratorKind::Implicit { out.linear } else { 0 },
        rms_error: rms,
        max_error: max,
        energy_error: (energy - rf.energy) / rf.energy_scale,
        max_strain: if judged { springs.max_strain(&out.state.pos) } else { f64::NAN },
        com_error: if judged { com_error(&scene.model, &out.state, reference) } else { f64::NAN },
        energy,
        realtime_factor: dt * out.steps as f64 / out.wall_s.max(1e-12),
        iterations: per(out.iterations),
        linear_iterations: per(out.linear),
        // The same test as `Simulation::check` makes of projective states.
        stable: judged
            && rms.is_finite()
            && crate::strain::StrainLimit::new(&scene.model).worst_ratio(&scene.model, &out.state.pos) <= 1.0,
        skipped,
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
