// Long: the test-equation bounds, and the bisection on scenes whose results are reported against them.
//! Stability: the bound of the test equation at `ω_max`, and the largest
//! stable dt measured by bisection on a scene.
//!
//! **The bound.** Each integrator applied to the damped oscillator
//! `x'' + 2ζωx' + ω²x = 0` is a linear map of `(ωx, v)`: a 2x2 step matrix
//! that depends only on `y = ω dt` and `ζ` (3x3 for velocity Verlet, which
//! carries its last acceleration into the next step). The step is stable when the
//! matrix's spectral radius is at most 1; the bound is the largest `dt` up to
//! which that holds at `ω = ω_max`, found numerically (a log scan from
//! `y = 0.01`, then bisection). Undamped, this reproduces symplectic Euler's
//! `2/ω`, RK4's `2√2/ω` and midpoint's "never" (`|R(iy)|² = 1 + y⁴/4`).
//!
//! **The measurement.** The scene is run with gravity off (so its rest state
//! is an equilibrium and the linearisation behind the bound applies) from the
//! rest state plus a small displacement along the top mode (amplitude 1e-4 of
//! the mean rest length by default: nonlinear terms stay near 1e-4 of the
//! linear ones, and the energy is resolved to about 1e-12 in f64, far below
//! undamped midpoint's growth of `y⁴/4` per step at the smallest `y = 0.02`
//! tried). A run of `horizon_steps` counts as unstable when
//! - the state stops being finite (NaN counts as a blow-up), or
//! - the energy grows past `growth_limit` times its start, or
//! - the energy grows at every step of the second half of the horizon: the
//!   signature of a spectral radius above 1 however slow (undamped midpoint),
//!   which bounded oscillation (symplectic Euler) and decay (RK4) never show,
//!   or
//! - the energy has an exponential trend larger than the oscillation riding
//!   on it (growth that is not monotone: damped modes near the limit).
//!
//! The horizon is in steps, not seconds, because growth is per step: with the
//! default 1000 steps and a limit of 1e6 in energy, a per-step amplitude
//! factor of 1.007 is caught, which for symplectic Euler is `dt` within
//! 1e-5 of `2/ω_max` (past `ω dt = 4`, see [`horizon`]). dts are tried on a ladder (factors of 2 from 1% to 100x
//! the undamped explicit limit `2/ω_max`), then bisected in log space between
//! the last stable and the first unstable one.

use std::time::Instant;

use super::measure::{SpringsF64, kinetic, without_damping, without_gravity};
use super::spectrum::{PowerIteration, Spectrum, spectrum};
use crate::backend::Backend;
use crate::integrator::{IntegratorKind, TestEquation};
use crate::{ActiveSet, Real, Scene, State};

/// The stability bound of an integrator at one frequency.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Bound {
    /// Stable for every dt up to this one, seconds.
    Finite(f64),
    /// Unstable at every dt tried (undamped explicit midpoint).
    Never,
    /// Stable at every dt tried (implicit Euler).
    Always,
}

impl Bound {
    /// The dt in seconds for a finite bound.
    pub fn dt(self) -> Option<f64> {
        match self {
            Bound::Finite(dt) => Some(dt),
            _ => None,
        }
    }

    /// "finite", "never" or "always".
    pub fn name(self) -> &'static str {
        match self {
            Bound::Finite(_) => "finite",
            Bound::Never => "never",
            Bound::Always => "always",
        }
    }
}

/// The step matrix of `kind` on `x'' + 2ζωx' + ω²x = 0` at `y = ω dt`, acting
/// on the scaled state `(ωx, v)`.
///
/// These are the integrators' update formulas on one scalar degree of
/// freedom (tests check them against the integrators themselves).
pub fn step_matrix(kind: IntegratorKind, y: f64, zeta: f64) -> [[f64; 2]; 2] {
    // With time scaled by ω (h = y): X' = v, v' = −X − 2ζ v.
    step_matrix_rates(kind, y, 1.0, 2.0 * zeta)
}

/// The step matrix of `kind` at step `h` on `x'' = −w2 x − mu x'`, acting on `(x, v)`.
pub fn step_matrix_rates(kind: IntegratorKind, h: f64, w2: f64, mu: f64) -> [[f64; 2]; 2] {
    let eq = TestEquation { h, w2, mu };
    let step = |x: f64, v: f64| kind.linear_step(&eq, x, v);
    let (c0, c1) = (step(1.0, 0.0), step(0.0, 1.0));
    [[c0.0, c1.0], [c0.1, c1.1]]
}

/// Squared spectral radius of a 2x2 matrix: the per-step energy factor of its
/// dominant mode.
pub fn radius_squared(m: [[f64; 2]; 2]) -> f64 {
    let tr = m[0][0] + m[1][1];
    let det = m[0][0] * m[1][1] - m[0][1] * m[1][0];
    let disc = 0.25 * tr * tr - det;
    if disc < 0.0 {
        det.abs()
    } else {
        let r = 0.5 * tr.abs() + disc.sqrt();
        r * r
    }
}

/// Velocity Verlet's step on `x'' = −w2 x − mu x'` as it runs step after
/// step: on `(x, v, a)`, because the acceleration it carries to the next step
/// was evaluated at the predicted velocity `v* = v + h a`, not at the new one.
/// Undamped this changes nothing; damped, it lowers the limit (a fresh-state
/// 2x2 analysis overestimates it by up to 25% on our tet scenes).
pub fn verlet_carried_matrix(h: f64, w2: f64, mu: f64) -> [[f64; 3]; 3] {
    let step = |x: f64, v: f64, a: f64| -> [f64; 3] {
        let x1 = x + h * v + 0.5 * h * h * a;
        let a1 = -w2 * x1 - mu * (v + h * a);
        [x1, v + 0.5 * h * (a + a1), a1]
    };
    let cols = [step(1.0, 0.0, 0.0), step(0.0, 1.0, 0.0), step(0.0, 0.0, 1.0)];
    let mut m = [[0.0; 3]; 3];
    for (j, c) in cols.iter().enumerate() {
        for i in 0..3 {
            m[i][j] = c[i];
        }
    }
    m
}

/// Squared spectral radius of a 3x3 matrix: the roots of its characteristic
/// cubic by Durand–Kerner iteration (in complex arithmetic).
pub fn radius_squared3(m: [[f64; 3]; 3]) -> f64 {
    let tr = m[0][0] + m[1][1] + m[2][2];
    let minors = m[0][0] * m[1][1] - m[0][1] * m[1][0] + m[0][0] * m[2][2] - m[0][2] * m[2][0] + m[1][1] * m[2][2]
        - m[1][2] * m[2][1];
    let det = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
        + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
    // λ³ − tr λ² + minors λ − det.
    type C = (f64, f64);
    let mul = |a: C, b: C| (a.0 * b.0 - a.1 * b.1, a.0 * b.1 + a.1 * b.0);
    let sub = |a: C, b: C| (a.0 - b.0, a.1 - b.1);
    let div = |a: C, b: C| {
        let d = b.0 * b.0 + b.1 * b.1;
        ((a.0 * b.0 + a.1 * b.1) / d, (a.1 * b.0 - a.0 * b.1) / d)
    };
    let p = |z: C| {
        let z2 = mul(z, z);
        let z3 = mul(z2, z);
        (z3.0 - tr * z2.0 + minors * z.0 - det, z3.1 - tr * z2.1 + minors * z.1)
    };
    let scale = 1.0 + tr.abs().max(minors.abs().sqrt()).max(det.abs().cbrt());
    let mut r: [C; 3] = [(0.4 * scale, 0.9 * scale), (0.4 * scale, 0.9 * scale), (0.4 * scale, 0.9 * scale)];
    r[1] = mul(r[0], r[0]);
    r[2] = mul(r[1], r[0]);
    r[1] = (r[1].0 / scale, r[1].1 / scale);
    r[2] = (r[2].0 / (scale * scale), r[2].1 / (scale * scale));
    for _ in 0..500 {
        let mut delta = 0.0f64;
        for i in 0..3 {
            let mut den = (1.0, 0.0);
            for j in 0..3 {
                if i != j {
                    den = mul(den, sub(r[i], r[j]));
                }
            }
            let step = div(p(r[i]), den);
            if step.0.is_finite() && step.1.is_finite() {
                r[i] = sub(r[i], step);
                delta = delta.max(step.0.abs() + step.1.abs());
            }
        }
        if delta < 1e-17 * scale {
            break;
        }
    }
    r.iter().map(|z| z.0 * z.0 + z.1 * z.1).fold(0.0, f64::max)
}

/// The per-step energy factor of `kind`'s dominant mode at step `h` on
/// `x'' = −w2 x − mu x'`, as it runs step after step.
fn radius_squared_running(kind: IntegratorKind, h: f64, w2: f64, mu: f64) -> f64 {
    match kind {
        IntegratorKind::Verlet if mu != 0.0 => radius_squared3(verlet_carried_matrix(h, w2, mu)),
        _ => radius_squared(step_matrix_rates(kind, h, w2, mu)),
    }
}

/// Per-step energy factor minus one of `kind`'s dominant mode at `y = ω dt`:
/// `y⁴/4` for undamped midpoint.
pub fn growth_per_step(kind: IntegratorKind, y: f64, zeta: f64) -> f64 {
    radius_squared_running(kind, y, 1.0, 2.0 * zeta) - 1.0
}

/// Relative slack on the spectral radius for round-off (symplectic Euler's
/// radius is exactly 1 below its limit).
const RADIUS_SLACK: f64 = 1e-12;
/// Smallest and largest `y = ω dt` the bound scan looks at.
const Y_MIN: f64 = 1e-2;
const Y_MAX: f64 = 1e4;

/// The largest dt for which `kind` is stable on the test equation at `w`
/// (rad/s) with damping ratio `zeta`.
pub fn bound(kind: IntegratorKind, w: f64, zeta: f64) -> Bound {
    bound_rates(kind, w * w, 2.0 * zeta * w)
}

/// The largest dt for which `kind` is stable on `x'' = −w2 x − mu x'`.
///
/// A log scan of `h` in units of the mode's fastest rate `max(√w2, mu)` from
/// 0.01 to 1e4, then bisection at the first unstable step. `Never` when the
/// smallest step is unstable, `Always` when none is.
pub fn bound_rates(kind: IntegratorKind, w2: f64, mu: f64) -> Bound {
    let rate = w2.max(0.0).sqrt().max(mu);
    if !(rate > 0.0 && rate.is_finite()) {
        return Bound::Always;
    }
    let stable = |y: f64| radius_squared_running(kind, y / rate, w2, mu) <= 1.0 + RADIUS_SLACK;
    if !stable(Y_MIN) {
        return Bound::Never;
    }
    let ratio = 10f64.powf(1.0 / 40.0);
    let mut lo = Y_MIN;
    loop {
        let hi = lo * ratio;
        if hi > Y_MAX {
            return Bound::Always;
        }
        if !stable(hi) {
            let (mut a, mut b) = (lo, hi);
            for _ in 0..60 {
                let m = 0.5 * (a + b);
                if stable(m) { a = m } else { b = m }
            }
            return Bound::Finite(a / rate);
        }
        lo = hi;
    }
}

/// A safer bound of `kind` on a model: the smallest of the test-equation
/// bounds at the stiffest mode `(ω_max, 2ζω_max)`, at the most damped mode
/// `(ω_d, μ_max)` (`μ_max` the largest eigenvalue of `M⁻¹D`) and at the
/// corner `(ω_max, μ_max)`: stiffness and damping need not share modes, and
/// for symplectic Euler that corner is the worst pairing. With light damping
/// (the benchmark cloth) this is within a few percent of the bound at `ω_max`.
pub fn bound_for(kind: IntegratorKind, spec: &Spectrum) -> Bound {
    let w = spec.w_max;
    let mut worst = bound(kind, w, spec.zeta);
    if spec.damping_rate > 0.0 {
        for (w2, mu) in [(spec.damping_w * spec.damping_w, spec.damping_rate), (w * w, spec.damping_rate)] {
            worst = match (worst, bound_rates(kind, w2, mu)) {
                (Bound::Never, _) | (_, Bound::Never) => Bound::Never,
                (Bound::Finite(a), Bound::Finite(b)) => Bound::Finite(a.min(b)),
                (Bound::Always, b) | (b, Bound::Always) => b,
            };
        }
    }
    worst
}

/// Settings of the measured stability study.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StabilityConfig {
    /// Steps per run. Default 1000.
    pub horizon_steps: u64,
    /// Energy growth factor counted as a blow-up. Default 1e6.
    pub growth_limit: f64,
    /// Initial displacement along the top mode, relative to the mean rest length. Default 1e-4.
    pub amplitude: f64,
    /// Ladder of tried dts, relative to `2/ω_max`: from `ladder_min` in factors of 2 to `ladder_max`. Defaults 0.01 and 100.
    pub ladder_min: f64,
    pub ladder_max: f64,
    /// Log-bisection steps after the ladder brackets the limit. Default 12 (0.02% in dt).
    pub bisections: u32,
    /// Power iteration for `ω_max` and the mode.
    pub power: PowerIteration,
}

impl Default for StabilityConfig {
    fn default() -> Self {
        Self {
            horizon_steps: 1000,
            growth_limit: 1e6,
            amplitude: 1e-4,
            ladder_min: 0.01,
            ladder_max: 100.0,
            bisections: 12,
            power: PowerIteration::default(),
        }
    }
}

/// How one run ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Verdict {
    /// Finite, bounded, no steady growth.
    Stable,
    /// Energy grew at every step of the second half of the horizon, or
    /// trended up by more than it oscillated.
    Growing,
    /// Energy passed the growth limit.
    BlowUp,
    /// The state stopped being finite.
    NonFinite,
}

impl Verdict {
    pub fn is_stable(self) -> bool {
        self == Verdict::Stable
    }

    pub fn name(self) -> &'static str {
        match self {
            Verdict::Stable => "stable",
            Verdict::Growing => "growing",
            Verdict::BlowUp => "blow-up",
            Verdict::NonFinite => "non-finite",
        }
    }
}

/// One dt tried.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Trial {
    /// Time step, s.
    pub dt: f64,
    /// `ω_max dt`.
    pub y: f64,
    pub verdict: Verdict,
    /// Measured energy growth per step over the second half of the steps run
    /// (`(E_end / E_mid)^(1/(steps/2)) − 1`; NaN for a run of under 2 steps).
    pub growth_per_step: f64,
    /// The test equation's energy growth per step of the top mode at this `y`
    /// (`ρ² − 1`; `y⁴/4` for undamped midpoint).
    pub theory_growth_per_step: f64,
    /// Steps run (fewer than the horizon after a blow-up).
    pub steps: u64,
}

/// The measured stability of one integrator on one scene, damped or not.
#[derive(Clone, Debug, PartialEq)]
pub struct StabilityResult {
    pub integrator: IntegratorKind,
    /// Whether the scene's dashpots and drag were kept.
    pub damped: bool,
    /// Sharp `ω_max` (power iteration), rad/s.
    pub w_max: f64,
    /// Gershgorin bound on `ω_max`, rad/s.
    pub w_gershgorin: f64,
    /// Damping ratio of the top mode (0 undamped).
    pub zeta: f64,
    /// The bound of the test equation at `ω_max` and `zeta`.
    pub bound: Bound,
    /// The safer bound over the stiffest, the most damped and the corner
    /// pairing ([`bound_for`]; the auto step is a fraction of it).
    pub bound_safe: Bound,
    /// The largest stable dt measured, s; `None` when no dt tried was stable.
    pub dt_stable: Option<f64>,
    /// The largest dt on the ladder was stable, so `dt_stable` is a lower bound.
    pub stable_at_every_dt: bool,
    /// Every dt tried, in the order tried.
    pub trials: Vec<Trial>,
    /// Wall time of the study, s.
    pub wall_s: f64,
}

/// Steps in a run at `y = ω_max dt`: `horizon_steps`, but past `y = 4` (beyond
/// every explicit integrator's limit, where only implicit Euler survives and
/// each of its steps costs more conjugate-gradient iterations) no more
/// simulated time than `horizon_steps` steps at `y = 4`, and at least 50 steps.
pub fn horizon(horizon_steps: u64, y: f64) -> u64 {
    let n = horizon_steps.max(8);
    if y > 4.0 { ((n as f64 * 4.0 / y) as u64).clamp(50.min(n), n) } else { n }
}

/// Whether a run's energy has an exponential trend that its oscillation
/// cannot explain: the least-squares slope of `ln E` over the run, times the
/// run's length, exceeds three times the range of what is left after removing
/// that trend. (A bounded signal of range `A` over `N` steps has a slope of
/// at most `1.5 A / N`, so bounded oscillation never passes; steady growth
/// does once it outgrows the oscillation riding on it.)
fn secular_growth(log_e: &[f64]) -> bool {
    let n = log_e.len();
    if n < 8 {
        return false;
    }
    let mean_x = (n as f64 - 1.0) / 2.0;
    let mean_y = log_e.iter().sum::<f64>() / n as f64;
    let (mut sxy, mut sxx) = (0.0, 0.0);
    for (i, &l) in log_e.iter().enumerate() {
        let dx = i as f64 - mean_x;
        sxy += dx * (l - mean_y);
        sxx += dx * dx;
    }
    let slope = sxy / sxx;
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for (i, &l) in log_e.iter().enumerate() {
        let r = l - slope * i as f64;
        lo = lo.min(r);
        hi = hi.max(r);
    }
    slope > 0.0 && slope * n as f64 > 3.0 * (hi - lo)
}

/// A scene prepared for stability runs: no gravity, damped or not, at rest
/// plus a small displacement along its top mode.
pub struct Prepared<T: Real> {
    pub scene: Scene<T>,
    pub spectrum: Spectrum,
    pub damped: bool,
    springs: SpringsF64,
}

impl<T: Real> Prepared<T> {
    /// # Panics
    /// Never on a built scene (its arrays agree in length).
    pub fn new(scene: &Scene<T>, damped: bool, config: &StabilityConfig) -> Self {
        let mut model = without_gravity(&scene.model);
        if !damped {
            model = without_damping(&model);
        }
        let spec = spectrum(&model, &scene.initial.pos, config.power);
        let springs = SpringsF64::new(&model);
        let scale = config.amplitude * springs.mean_rest();
        let mut initial = State::at_rest(scene.initial.pos.clone());
        for (i, m) in spec.mode.iter().enumerate() {
            let p = initial.pos.get(i);
            initial.pos.set(i, [p[0] + scale * m[0], p[1] + scale * m[1], p[2] + scale * m[2]]);
        }
        let spectrum = if damped { spec } else { Spectrum { zeta: 0.0, damping_rate: 0.0, damping_w: 0.0, ..spec } };
        Self { scene: Scene { model, initial, dt: scene.dt, triangles: Vec::new() }, spectrum, damped, springs }
    }

    /// Energy (kinetic + elastic; gravity is off), J.
    fn energy(&self, s: &State<T>) -> f64 {
        kinetic(&self.scene.model, s) + self.springs.elastic(&s.pos)
    }

    /// Runs `kind` at `dt` over the horizon and judges it.
    pub fn trial(
        &self,
        kind: IntegratorKind,
        backend: &mut dyn Backend<T>,
        dt: f64,
        config: &StabilityConfig,
    ) -> Trial {
        let model = &self.scene.model;
        let mut integ = kind.make::<T>();
        let mut a = self.scene.initial.clone();
        // Both states hold the pinned nodes, which steps do not write.
        let mut b = a.clone();
        let active = ActiveSet::all(model);
        let e0 = self.energy(&a);
        let n = horizon(config.horizon_steps, dt * self.spectrum.w_max);
        let half = n / 2;
        let y = dt * self.spectrum.w_max;
        let theory = growth_per_step(kind, y, self.spectrum.zeta);
        let h = T::from_f64(dt);
        let mut verdict = Verdict::Stable;
        let mut steps = 0;
        let mut log_e = Vec::with_capacity(n as usize);
        let mut monotone = true;
        for step in 1..=n {
            integ.step(model, &active, backend, &a, &mut b, h);
            std::mem::swap(&mut a, &mut b);
            steps = step;
            let e = self.energy(&a);
            if !(e.is_finite() && a.is_finite()) {
                verdict = Verdict::NonFinite;
                break;
            }
            if e > config.growth_limit * e0 {
                verdict = Verdict::BlowUp;
                break;
            }
            if step > half + 1 && e <= log_e.last().map_or(f64::NEG_INFINITY, |l: &f64| l.exp()) {
                monotone = false;
            }
            log_e.push(e.ln());
        }
        // Over the second half of the steps run (a blow-up stops early).
        let k = log_e.len();
        let growth =
            if k >= 2 { ((log_e[k - 1] - log_e[k / 2 - 1]) / (k - k / 2) as f64).exp() - 1.0 } else { f64::NAN };
        if verdict == Verdict::Stable && (monotone && growth > 0.0 || secular_growth(&log_e)) {
            verdict = Verdict::Growing;
        }
        Trial { dt, y, verdict, growth_per_step: growth, theory_growth_per_step: theory, steps }
    }

    /// Measures the largest stable dt of `kind` (ladder, then log bisection).
    pub fn measure(
        &self,
        kind: IntegratorKind,
        backend: &mut dyn Backend<T>,
        config: &StabilityConfig,
    ) -> StabilityResult {
        self.measure_with(kind, backend, config, &mut |_| {})
    }

    /// As [`Prepared::measure`], calling `progress` after every trial.
    pub fn measure_with(
        &self,
        kind: IntegratorKind,
        backend: &mut dyn Backend<T>,
        config: &StabilityConfig,
        progress: &mut dyn FnMut(&Trial),
    ) -> StabilityResult {
        let start = Instant::now();
        let w = self.spectrum.w_max;
        let unit = if w > 0.0 { 2.0 / w } else { self.scene.dt };
        let mut trials = Vec::new();
        let mut run = |dt: f64, trials: &mut Vec<Trial>| {
            let t = self.trial(kind, backend, dt, config);
            progress(&t);
            trials.push(t);
            t.verdict.is_stable()
        };
        // Up the ladder until a stable dt is followed by an unstable one. While
        // none is stable, keep climbing: "no stable dt" means none on the ladder.
        let mut last_stable: Option<f64> = None;
        let mut first_unstable: Option<f64> = None;
        let mut f = config.ladder_min;
        while f <= config.ladder_max * (1.0 + 1e-9) {
            let dt = f * unit;
            if run(dt, &mut trials) {
                last_stable = Some(dt);
            } else if last_stable.is_some() {
                first_unstable = Some(dt);
                break;
            }
            f *= 2.0;
        }
        if let (Some(mut lo), Some(mut hi)) = (last_stable, first_unstable) {
            for _ in 0..config.bisections {
                let mid = (lo * hi).sqrt();
                if run(mid, &mut trials) { lo = mid } else { hi = mid }
            }
            last_stable = Some(lo);
        }
        StabilityResult {
            integrator: kind,
            damped: self.damped,
            w_max: w,
            w_gershgorin: self.spectrum.w_gershgorin,
            zeta: self.spectrum.zeta,
            bound: bound(kind, w, self.spectrum.zeta),
            bound_safe: bound_for(kind, &self.spectrum),
            dt_stable: last_stable,
            stable_at_every_dt: trials.iter().all(|t| t.verdict.is_stable()),
            trials,
            wall_s: start.elapsed().as_secs_f64(),
        }
    }
}
