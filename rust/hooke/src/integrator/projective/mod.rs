// Long: the settings, the integrator and its local/global loop; the global solves are in the submodules.
//! Projective dynamics restricted to springs (Liu, Bargteil, O'Brien and
//! Kavan 2013): implicit steps as the minimum of a quadratic-plus-projection
//! objective, found by local/global iterations on a constant matrix.
//!
//! A step of either scheme is
//!
//! `x₁ = argmin ½ ‖x − y‖²_M + β² Σ_s ½ k_s ‖(x_b − x_a) − d_s‖² + (β/2) (x − x̂)ᵀ C (x − x̂)`
//!
//! over `x` and the spring directions `|d_s| = L_s`, then `v₁ = (x₁ − x̂)/β`:
//! - backward Euler: `β = h`, `x̂ = x₀`, `v̂ = v₀`;
//! - BDF2: `β = 2h/3`, `x̂ = (4x₀ − x₋₁)/3`, `v̂ = (4v₀ − v₋₁)/3`;
//! - TR-BDF2, two such minimisations with `β = (1 − 1/√2) h`: the trapezoid
//!   to `t + γh` (`x̂ = x₀ + β v₀`, `v̂ = v₀ + β a₀`, so half the force acts
//!   at `x₀`), then BDF2 over `x₀, x_γ, x₁` (`x̂ = c₁ x_γ − c₀ x₀`, likewise
//!   `v̂`); one step, no history;
//!
//! with the inertial target `y = x̂ + β v̂ + β² g`. The local step sets each
//! `d_s` to the spring's current direction at rest length; the global step
//! solves `A x = M y + β C x̂ + β² J d` with `A = M + β C + β² K` (see
//! [`operator`]), which does not depend on `x`: its factor or spectral radius
//! is built once per (model, dt) and reused. Each iteration lowers the
//! objective when the global step is solved exactly (block coordinate
//! descent), and the iterates converge to the implicit step.
//!
//! Dashpots enter as `C`, the dashpot-weighted graph Laplacian acting on
//! velocities (`f = −C v`): the same coefficients as the model's axial
//! dashpots, but isotropic, so the matrix stays constant. It damps every
//! relative motion of a spring's ends (transverse too, slightly more than the
//! axial form) and never rigid translation, so free fall is not slowed.
//!
//! Pinned nodes never move: they keep identity rows in the direct factor and
//! are held at their positions in every iterate. BDF2 needs the previous
//! step; after a restart (the first step, a reset, a poke, a scene or dt
//! change) the history is extrapolated back from the state and one force
//! evaluation, `x₋₁ = x₀ − h v₀ + ½h² a₀`, `v₋₁ = v₀ − h a₀` (accurate to
//! second order, which BDF2 needs: a history that ignored `a₀` would leave
//! a velocity error of order `h` that never decays, and the scheme would be
//! first order). A node the floor moved restarts from uniform motion,
//! `x₋₁ = x₁ − h v₁`, `v₋₁ = v₁` (the reflected velocity would otherwise
//! pull the history's stale one along). Floor contact and drag are the
//! shared finishing step, after the solve.

mod anderson;
mod chebyshev;
mod direct;
mod multigrid;
mod operator;
mod sums;

use super::{Finish, Integrator, IntegratorKind, SolverStats, TestEquation, advance, fit};
use crate::backend::{Backend, Block, Out};
use crate::{ActiveSet, Model, Real, State, Vec3s};

pub use chebyshev::PLAIN_ITERATIONS;
pub use direct::FactorError;

use anderson::Anderson;
use chebyshev::Chebyshev;
use direct::Direct;
use multigrid::Multigrid;
use operator::Operator;
use sums::BlockSums;

/// The time discretisation.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Scheme {
    /// First order; damps a mode of frequency ω by about `1/√(1 + ω²h²)` a step.
    BackwardEuler,
    /// Second-order backward differentiation: far less numerical damping
    /// (about `(ωh)⁴/4` of the energy a step at small `ωh`).
    Bdf2,
    /// Implicit midpoint: second order and symplectic, no numerical damping;
    /// a backward-Euler half step to the midpoint `z`, then `x₁ = 2z − x₀`.
    Midpoint,
    /// TR-BDF2 (Bank et al. 1985): a trapezoidal stage to `t + γh`, then
    /// BDF2 over `x₀, x_γ, x₁`; with `γ = 2 − √2` both stages have the same
    /// `β`, so they share one matrix. Two solves a step, no history, and a
    /// local error about a fifth of BDF2's at the same step.
    TrBdf2,
}

/// TR-BDF2's `γ = 2 − √2` and its second stage's weights of `x_γ` and `x₀`.
const TR_BDF2_GAMMA: f64 = 2.0 - std::f64::consts::SQRT_2;
const TR_BDF2_C1: f64 = 1.0 / (TR_BDF2_GAMMA * (2.0 - TR_BDF2_GAMMA));
const TR_BDF2_C0: f64 = (1.0 - TR_BDF2_GAMMA) * (1.0 - TR_BDF2_GAMMA) / (TR_BDF2_GAMMA * (2.0 - TR_BDF2_GAMMA));

impl Scheme {
    pub const ALL: [Scheme; 4] = [Scheme::BackwardEuler, Scheme::Bdf2, Scheme::Midpoint, Scheme::TrBdf2];

    pub fn name(self) -> &'static str {
        match self {
            Scheme::BackwardEuler => "backward-euler",
            Scheme::Bdf2 => "bdf2",
            Scheme::Midpoint => "midpoint",
            Scheme::TrBdf2 => "tr-bdf2",
        }
    }

    pub fn parse(s: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|k| k.name() == s)
    }

    /// Order of accuracy in dt.
    pub fn order(self) -> u32 {
        match self {
            Scheme::BackwardEuler => 1,
            Scheme::Bdf2 | Scheme::Midpoint | Scheme::TrBdf2 => 2,
        }
    }

    /// `β / h`: the weight of the implicit force in the step.
    pub fn beta_over_h(self) -> f64 {
        match self {
            Scheme::BackwardEuler => 1.0,
            Scheme::Bdf2 => 2.0 / 3.0,
            Scheme::Midpoint => 0.5,
            Scheme::TrBdf2 => TR_BDF2_GAMMA / 2.0,
        }
    }
}

/// How the global system is solved.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum GlobalSolve {
    /// A sparse Cholesky factor per body (faer), reused every iteration.
    Direct,
    /// Jacobi sweeps with Chebyshev acceleration: no factor, the GPU's method.
    Chebyshev,
    /// One geometric V-cycle per iteration (regular grids: the cloth).
    Multigrid,
}

impl GlobalSolve {
    pub const ALL: [GlobalSolve; 3] = [GlobalSolve::Direct, GlobalSolve::Chebyshev, GlobalSolve::Multigrid];

    pub fn name(self) -> &'static str {
        match self {
            GlobalSolve::Direct => "direct",
            GlobalSolve::Chebyshev => "chebyshev",
            GlobalSolve::Multigrid => "multigrid",
        }
    }

    /// Whether this solve can run on `model` (multigrid needs a regular grid).
    pub fn supports<T: Real>(self, model: &Model<T>) -> bool {
        self != GlobalSolve::Multigrid || matches!(model.springs, crate::model::Springs::Grid(_))
    }

    pub fn parse(s: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|k| k.name() == s)
    }
}

/// Everything that chooses a projective integrator.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct ProjectiveSettings {
    pub scheme: Scheme,
    pub solve: GlobalSolve,
    /// Local/global iterations per step, at least 1.
    pub iterations: u32,
    /// Anderson acceleration of the iterations (direct solve only; the
    /// Chebyshev solve is accelerated by its own weights).
    pub anderson: bool,
}

impl ProjectiveSettings {
    /// TR-BDF2 with a direct solve, 10 Anderson-accelerated iterations a stage
    /// (the one-second study's most accurate scheme for its cost).
    pub const DEFAULT: ProjectiveSettings =
        ProjectiveSettings { scheme: Scheme::TrBdf2, solve: GlobalSolve::Direct, iterations: 10, anderson: true };
}

impl Default for ProjectiveSettings {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// The spectral radius `ρ` of the Jacobi iteration of the global matrix of
/// `model` at step `dt` under `scheme`, as the `chebyshev` solve estimates
/// it (for device implementations of the same solve).
pub fn chebyshev_radius<T: Real>(model: &Model<T>, dt: f64, scheme: Scheme) -> f64 {
    let op = Operator::new(model, scheme.beta_over_h() * dt);
    Chebyshev::new(model, &op).rho
}

/// The solver data built per operator.
enum Solver<T> {
    None,
    Direct(Box<Direct<T>>),
    Chebyshev(Chebyshev),
    Multigrid(Box<Multigrid<T>>),
}

/// The BDF2 history: the state one step before the input, and which state it belongs to.
#[derive(Default)]
struct History<T> {
    x: Vec3s<T>,
    v: Vec3s<T>,
    /// (step, time bits, model version, dt bits) of the state this history precedes.
    next: Option<(u64, u64, u64, u64)>,
}

/// Projective dynamics; see the module documentation.
pub struct Projective<T> {
    settings: ProjectiveSettings,
    op: Option<Operator<T>>,
    solver: Solver<T>,
    history: History<T>,
    xhat: Vec3s<T>,
    /// The inertial target `y`.
    y: Vec3s<T>,
    /// `β C x̂`, the dashpots' part of the right-hand side (damped models only).
    dc: Vec3s<T>,
    /// Gather output, then residuals (direct).
    g: Vec3s<T>,
    /// Spring lists: each spring's term at the current iterate (springs x 3).
    spring_t: Vec3s<T>,
    /// Iterates `x_{k−1}, x_k, x_{k+1}`, rotated.
    iter: [Vec3s<T>; 3],
    /// Accelerations at the input state (BDF2 restarts only).
    a0: Vec3s<T>,
    awake: Vec<usize>,
    anderson: Anderson<T>,
    /// The residual norm of each Chebyshev iteration.
    norm: BlockSums<1>,
    stats: SolverStats,
    /// Per iteration of the last step, the objective (only when tracing, for tests).
    trace: Option<Vec<f64>>,
}

impl<T: Real> Projective<T> {
    pub fn new(settings: ProjectiveSettings) -> Self {
        Self {
            settings: ProjectiveSettings { iterations: settings.iterations.max(1), ..settings },
            op: None,
            solver: Solver::None,
            history: History::default(),
            xhat: Vec3s::default(),
            dc: Vec3s::default(),
            g: Vec3s::default(),
            spring_t: Vec3s::default(),
            iter: Default::default(),
            a0: Vec3s::default(),
            awake: Vec::new(),
            anderson: Anderson::default(),
            norm: BlockSums::default(),
            stats: SolverStats::default(),
            trace: None,
            y: Vec3s::default(),
        }
    }

    pub fn settings(&self) -> ProjectiveSettings {
        self.settings
    }

    /// Records the objective after every iteration of every following step
    /// (a serial f64 pass each: for tests, not for timing).
    pub fn trace_objective(&mut self, on: bool) {
        self.trace = on.then(Vec::new);
    }

    /// The objective before the first iteration and after each one, last step
    /// (TR-BDF2: its second stage).
    pub fn objective_trace(&self) -> &[f64] {
        self.trace.as_deref().unwrap_or(&[])
    }

    /// Builds the operator and the solver's data for `model` at `beta` when
    /// they are not built for it yet. A failed factorisation falls back to
    /// the Chebyshev solve (logged).
    fn prepare(&mut self, model: &Model<T>, beta: f64) {
        let key = (model.version, beta.to_bits());
        if self.op.as_ref().is_none_or(|op| op.key != key) {
            self.op = Some(Operator::new(model, beta));
        }
        let op = self.op.as_ref().expect("just built");
        let current = match &self.solver {
            Solver::Direct(d) => Some(d.key),
            Solver::Chebyshev(c) => Some(c.key),
            Solver::Multigrid(m) => Some(m.key),
            Solver::None => None,
        };
        if current == Some(key) {
            return;
        }
        self.solver = Solver::None;
        let grid = match &model.springs {
            crate::model::Springs::Grid(g) => Some((g.w, g.h)),
            crate::model::Springs::List(_) => None,
        };
        let built = match (self.settings.solve, grid) {
            (GlobalSolve::Chebyshev, _) => Ok(Solver::Chebyshev(Chebyshev::new(model, op))),
            (GlobalSolve::Multigrid, Some((w, h))) => Multigrid::new(model, op, w, h).map(|m| {
                self.stats.factor_ms = m.factor_ms;
                self.stats.factor_mb = m.bytes as f64 / 1e6;
                Solver::Multigrid(Box::new(m))
            }),
            (solve, _) => {
                if solve == GlobalSolve::Multigrid {
                    log::warn!("projective: multigrid needs a regular grid; using the direct solve");
                }
                Direct::new(model, op).map(|d| {
                    self.stats.factor_ms = d.factor_ms;
                    self.stats.factor_mb = d.bytes as f64 / 1e6;
                    Solver::Direct(Box::new(d))
                })
            }
        };
        self.solver = match built {
            Ok(s) => {
                if !matches!(s, Solver::Chebyshev(_)) {
                    self.stats.factorizations += 1;
                }
                s
            }
            Err(e) => {
                log::error!("projective: {e}; using the chebyshev solve instead");
                Solver::Chebyshev(Chebyshev::new(model, op))
            }
        };
    }

    /// The objective at `x` for the current step's target, J·s² (f64, serial).
    fn objective(&self, model: &Model<T>, x: &Vec3s<T>) -> f64 {
        let Some(op) = &self.op else { return f64::NAN };
        let mut inertia = 0.0;
        for i in 0..x.len() {
            if model.node_inv_mass[i] > T::ZERO {
                let (p, q) = (x.get(i), self.y.get(i));
                inertia += 0.5 * model.node_mass[i] * (0..3).map(|c| (p[c] - q[c]).powi(2)).sum::<f64>();
            }
        }
        let mut damping = 0.0;
        model.springs.for_each(|a, b, _, _, c| {
            let (xa, xb, ha, hb) = (x.get(a), x.get(b), self.xhat.get(a), self.xhat.get(b));
            let d2: f64 = (0..3).map(|k| ((xa[k] - ha[k]) - (xb[k] - hb[k])).powi(2)).sum();
            damping += 0.5 * op.beta * c.to_f64() * d2;
        });
        inertia + op.spring_energy(model, x) + damping
    }

    /// Runs the local/global iterations from `iter[1]` towards the minimum of
    /// the objective of the current `x̂` and `y`, leaving the last iterate in
    /// `iter[1]`; returns the linear iterations made.
    fn iterate(&mut self, model: &Model<T>, active: &ActiveSet, backend: &mut dyn Backend<T>) -> u64 {
        let n = self.xhat.len();
        let tracing = self.trace.is_some();
        let op = self.op.as_ref().expect("prepared");
        // 1b. β C x̂ (needs x̂ complete at neighbours).
        if op.damped {
            fit(&mut [&mut self.dc], n);
            let (xh, dco) = (&self.xhat, Out::new(&mut self.dc));
            backend.pass(active.nodes(), &|blk: &mut Block| {
                let r = blk.range();
                let [d] = blk.split([&dco]);
                let terms = op.gather_damping(r.clone(), xh, d);
                blk.add_work(terms, 0);
            });
        }
        let dc = op.damped.then_some(&self.dc);
        if let Some(t) = &mut self.trace {
            t.clear();
        }
        if tracing {
            let o = self.objective(model, &self.iter[1]);
            self.trace.as_mut().expect("tracing").push(o);
        }

        // 2. Local/global iterations: iter[1] is x_k, iter[0] x_{k−1}, iter[2] receives x_{k+1}.
        let iterations = self.settings.iterations;
        let mut omega = 1.0;
        // Chebyshev: iterations since the last (re)start, and the last residual norm.
        let (mut since, mut last_norm) = (0u32, f64::INFINITY);
        let mut linear = 0u64;
        // One iteration has nothing to accelerate: Anderson's first step is the
        // plain one, so skipping it saves its passes and buffers, same bits.
        let anderson =
            self.settings.anderson && iterations > 1 && matches!(self.solver, Solver::Direct(_) | Solver::Multigrid(_));
        if anderson {
            self.anderson.start(n);
        }
        for _ in 0..iterations {
            let op = self.op.as_ref().expect("prepared");
            match &mut self.solver {
                Solver::Direct(_) | Solver::Multigrid(_) => {
                    // r(x_k), then Δ ≈ A⁻¹ r (per body, or a V-cycle), x_{k+1} = x_k + Δ.
                    active.zero_fixed(&mut self.g);
                    spring_pass(op, backend, active, &self.iter[1], &self.xhat, &mut self.spring_t);
                    {
                        let (x, xh, y, ro) = (&self.iter[1], &self.xhat, &self.y, Out::new(&mut self.g));
                        let st = (op.list_springs() > 0).then_some(&self.spring_t);
                        backend.pass(active.nodes(), &|blk: &mut Block| {
                            let r = blk.range();
                            let [rr] = blk.split([&ro]);
                            let terms = residual(op, r, x, xh, y, dc, st, rr);
                            blk.add_work(terms, 0);
                        });
                    }
                    let (res, awake) = (&self.g, &self.awake);
                    match &mut self.solver {
                        Solver::Direct(d) => backend.tasks(awake.len(), &|t| d.solve(awake[t], res)),
                        Solver::Multigrid(m) => {
                            m.cycle(op, backend, active, res);
                            linear += 1;
                        }
                        _ => {}
                    }
                    let solver = &self.solver;
                    let write = |nodes: std::ops::Range<usize>, x: [&[T]; 3], g: [&mut [T]; 3], f: [&mut [T]; 3]| {
                        match solver {
                            Solver::Direct(d) => d.write_step(nodes, x, g, f),
                            Solver::Multigrid(m) => m.write_step(nodes, x, g, f),
                            _ => {}
                        }
                    };
                    let [_, x, next] = &mut self.iter;
                    if anderson {
                        let aa = &mut self.anderson;
                        {
                            let (go, fo) = (Out::new(&mut aa.g), Out::new(&mut aa.f));
                            let x = &*x;
                            backend.pass(active.nodes(), &|blk: &mut Block| {
                                let r = blk.range();
                                let [g, f] = blk.split([&go, &fo]);
                                write(r.clone(), x.range(r), g, f);
                            });
                        }
                        aa.step(backend, active, next);
                    } else {
                        let (x, xo, fo) = (&*x, Out::new(next), Out::new(&mut self.g));
                        backend.pass(active.nodes(), &|blk: &mut Block| {
                            let r = blk.range();
                            let [o, f] = blk.split([&xo, &fo]);
                            write(r.clone(), x.range(r), o, f);
                        });
                    }
                }
                Solver::Chebyshev(ch) => {
                    omega = ch.omega(since, omega);
                    since += 1;
                    // ω = 1 is a plain sweep (and x_{k−1} may not exist yet).
                    let plain = omega == 1.0;
                    let w = T::from_f64(omega);
                    spring_pass(op, backend, active, &self.iter[1], &self.xhat, &mut self.spring_t);
                    let st = (op.list_springs() > 0).then_some(&self.spring_t);
                    let [xp, x, next] = &mut self.iter;
                    let (x, xp, xh, y, xo) = (&*x, &*xp, &self.xhat, &self.y, Out::new(next));
                    let norm = &self.norm;
                    backend.pass(active.nodes(), &|blk: &mut Block| {
                        let r = blk.range();
                        let [o] = blk.split([&xo]);
                        let [ox, oy, oz] = o;
                        let terms = residual(op, r.clone(), x, xh, y, dc, st, [&mut *ox, &mut *oy, &mut *oz]);
                        let mut sum = 0.0f64;
                        for (c, oc) in [ox, oy, oz].into_iter().enumerate() {
                            let (xc, pc) = (&super::comp(x, c)[r.clone()], &super::comp(xp, c)[r.clone()]);
                            let dg = &op.diag[r.clone()];
                            for j in 0..oc.len() {
                                // One Jacobi sweep, x + D⁻¹ r, then the Chebyshev weight.
                                let step = oc[j] / dg[j];
                                sum += (step * oc[j]).to_f64();
                                let jacobi = xc[j] + step;
                                oc[j] = if plain { jacobi } else { w * (jacobi - pc[j]) + pc[j] };
                            }
                        }
                        norm.push(r.start, [sum]);
                        blk.add_work(terms, 0);
                    });
                    // A growing residual means the weights overshoot the
                    // nonlinear iteration: start the acceleration again.
                    let [now] = self.norm.take();
                    if now > last_norm {
                        since = 0;
                        last_norm = now;
                    }
                    last_norm = last_norm.min(now);
                    linear += 1;
                }
                Solver::None => unreachable!("prepare builds a solver"),
            }
            self.iter.rotate_left(1);
            if tracing {
                let o = self.objective(model, &self.iter[1]);
                self.trace.as_mut().expect("tracing").push(o);
            }
        }

        linear
    }
}

/// Spring lists: each active spring's term at `x` into `out` (see [`Operator::spring_pass`]).
fn spring_pass<T: Real>(
    op: &Operator<T>,
    backend: &mut dyn Backend<T>,
    active: &ActiveSet,
    x: &Vec3s<T>,
    xhat: &Vec3s<T>,
    out: &mut Vec3s<T>,
) {
    if op.list_springs() == 0 {
        return;
    }
    fit(&mut [out], op.list_springs());
    let to = Out::new(out);
    backend.pass(active.springs(), &|blk: &mut Block| {
        let r = blk.range();
        let [t] = blk.split([&to]);
        let n = op.spring_pass(r, x, xhat, t);
        blk.add_work(n, 0);
    });
}

/// The global residual `r = M (y − x) + β C x̂ + Σ_j [(w − β²kL/|e|) e + dashpot correction]`
/// at the nodes of `block` into `out` (the right-hand side minus `A x`);
/// returns the spring terms evaluated.
#[allow(clippy::too_many_arguments)]
fn residual<T: Real>(
    op: &Operator<T>,
    block: std::ops::Range<usize>,
    x: &Vec3s<T>,
    xhat: &Vec3s<T>,
    y: &Vec3s<T>,
    dc: Option<&Vec3s<T>>,
    springs: Option<&Vec3s<T>>,
    out: [&mut [T]; 3],
) -> u64 {
    let [ox, oy, oz] = out;
    let terms = op.gather_projected(block.clone(), x, xhat, springs, [&mut *ox, &mut *oy, &mut *oz]);
    let m = &op.mass[block.clone()];
    for (c, oc) in [ox, oy, oz].into_iter().enumerate() {
        let (xc, yc) = (&super::comp(x, c)[block.clone()], &super::comp(y, c)[block.clone()]);
        for j in 0..oc.len() {
            oc[j] += m[j] * (yc[j] - xc[j]);
        }
        if let Some(dc) = dc {
            let dcc = &super::comp(dc, c)[block.clone()];
            for j in 0..oc.len() {
                oc[j] += dcc[j];
            }
        }
    }
    terms
}

impl<T: Real> Integrator<T> for Projective<T> {
    fn kind(&self) -> IntegratorKind {
        IntegratorKind::Projective(self.settings)
    }

    fn solver_stats(&self) -> Option<SolverStats> {
        Some(self.stats)
    }

    fn step(
        &mut self,
        model: &Model<T>,
        active: &ActiveSet,
        backend: &mut dyn Backend<T>,
        s_in: &State<T>,
        s_out: &mut State<T>,
        dt: T,
    ) {
        let n = s_in.node_count();
        s_out.match_shape(s_in);
        let h = dt.to_f64();
        let scheme = self.settings.scheme;
        let beta = scheme.beta_over_h() * h;
        self.prepare(model, beta);
        let key = (s_in.step, s_in.time.to_bits(), model.version, h.to_bits());
        let bdf2 = scheme == Scheme::Bdf2;
        let history = bdf2 && s_in.accel_valid && self.history.next == Some(key) && self.history.x.len() == n;
        fit(&mut [&mut self.xhat, &mut self.y, &mut self.g, &mut self.history.x, &mut self.history.v], n);
        for it in &mut self.iter {
            fit(&mut [it], n);
            active.hold_fixed(&s_in.pos, it);
        }
        active.hold_fixed(&s_in.pos, &mut self.xhat);
        self.awake.clear();
        for (b, body) in model.bodies.iter().enumerate() {
            if active.nodes_within(body.nodes.clone()).next().is_some() {
                self.awake.push(b);
            }
        }
        let (bt, b2) = (T::from_f64(beta), T::from_f64(beta * beta));
        let ht = dt;
        let g = model.gravity;
        let tr_bdf2 = scheme == Scheme::TrBdf2;

        // 0. A BDF2 restart extrapolates its history with the accelerations
        //    at x₀; TR-BDF2's trapezoidal stage needs them every step.
        if (bdf2 && !history) || tr_bdf2 {
            fit(&mut [&mut self.a0], n);
            let ao = Out::new(&mut self.a0);
            backend.eval(model, active, &s_in.pos, &s_in.vel, &|b, a| {
                let [o] = b.split([&ao]);
                for c in 0..3 {
                    o[c].copy_from_slice(a[c]);
                }
            });
        }
        let a0 = &self.a0;

        // 1. x̂, the target y and the first iterate x⁰ = y.
        {
            let (hx, hv) = (&self.history.x, &self.history.v);
            let (xo, bo, io) = (Out::new(&mut self.xhat), Out::new(&mut self.y), Out::new(&mut self.iter[1]));
            let (third, four_thirds, half) = (T::from_f64(1.0 / 3.0), T::from_f64(4.0 / 3.0), T::from_f64(0.5));
            backend.pass(active.nodes(), &|blk: &mut Block| {
                let r = blk.range();
                let [xh, b, x0] = blk.split([&xo, &bo, &io]);
                let (x, v) = (s_in.pos.range(r.clone()), s_in.vel.range(r.clone()));
                for c in 0..3 {
                    for k in 0..r.len() {
                        let i = r.start + k;
                        let (xc, vc) = (x[c][k], v[c][k]);
                        let (xhat, vhat) = if tr_bdf2 {
                            // The trapezoid: half the force at x₀, half at x_γ.
                            (xc + bt * vc, vc + bt * super::comp(a0, c)[i])
                        } else if !bdf2 {
                            (xc, vc)
                        } else if history {
                            let (xp, vp) = (super::comp(hx, c)[i], super::comp(hv, c)[i]);
                            (four_thirds * xc - third * xp, four_thirds * vc - third * vp)
                        } else {
                            // x₋₁ = x₀ − h v₀ + ½h² a₀, v₋₁ = v₀ − h a₀.
                            let ac = super::comp(a0, c)[i];
                            (xc + third * ht * (vc - half * ht * ac), vc + third * ht * ac)
                        };
                        let y = xhat + bt * vhat + b2 * g[c];
                        xh[c][k] = xhat;
                        // The trapezoid starts from y less its explicit half of
                        // the forces, β² a₀: with stiff springs that half makes
                        // y a poor first guess.
                        x0[c][k] = if tr_bdf2 { xhat + bt * (vc + bt * g[c]) } else { y };
                        b[c][k] = y;
                    }
                }
            });
        }
        let mut linear = self.iterate(model, active, backend);
        let mut iterations = self.settings.iterations as u64;

        // 1c. TR-BDF2's second stage: BDF2 over x₀, x_γ and x₁, with the same β.
        //     The floor acts on x_γ too, so resting nodes do not sink for a whole step.
        if tr_bdf2 {
            let (c1, c0) = (T::from_f64(TR_BDF2_C1), T::from_f64(TR_BDF2_C0));
            let inv_beta = T::from_f64(1.0 / beta);
            let contact = Finish::contact_only(model);
            let (go, xo, bo, io) =
                (Out::new(&mut self.iter[1]), Out::new(&mut self.xhat), Out::new(&mut self.y), Out::new(&mut self.g));
            backend.pass(active.nodes(), &|blk: &mut Block| {
                let r = blk.range();
                let [mut xg, mut xh, b, x1] = blk.split([&go, &xo, &bo, &io]);
                // v_γ = (x_γ − x̂)/β into x̂'s place, then contact on (x_γ, v_γ).
                for c in 0..3 {
                    for k in 0..r.len() {
                        xh[c][k] = (xg[c][k] - xh[c][k]) * inv_beta;
                    }
                }
                let tests = {
                    let [gx, gy, gz] = &mut xg;
                    let [vx, vy, vz] = &mut xh;
                    contact.apply(r.clone(), [&mut **gx, &mut **gy, &mut **gz], [&mut **vx, &mut **vy, &mut **vz])
                };
                let (x, v) = (s_in.pos.range(r.clone()), s_in.vel.range(r.clone()));
                for c in 0..3 {
                    for k in 0..r.len() {
                        let (xhat, vhat) = (c1 * xg[c][k] - c0 * x[c][k], c1 * xh[c][k] - c0 * v[c][k]);
                        let y = xhat + bt * vhat + b2 * g[c];
                        xh[c][k] = xhat;
                        b[c][k] = y;
                        x1[c][k] = y;
                    }
                }
                blk.add_contact_tests(tests);
            });
            std::mem::swap(&mut self.g, &mut self.iter[1]);
            active.hold_fixed(&s_in.pos, &mut self.iter[1]);
            linear += self.iterate(model, active, backend);
            iterations *= 2;
        }

        // 3. v₁ = (x₁ − x̂)/β, the shared finish, and the next step's history.
        let fin = Finish::new(model, dt);
        let inv_beta = T::from_f64(1.0 / beta);
        let floor = model.floor.map(|f| f.height);
        let midpoint = scheme == Scheme::Midpoint;
        let two = T::from_f64(2.0);
        {
            let (x1, xh) = (&self.iter[1], &self.xhat);
            let (xo, vo) = (Out::new(&mut s_out.pos), Out::new(&mut s_out.vel));
            let (hxo, hvo) = (Out::new(&mut self.history.x), Out::new(&mut self.history.v));
            backend.pass(active.nodes(), &|blk: &mut Block| {
                let r = blk.range();
                let [xs, vs, hx, hv] = blk.split([&xo, &vo, &hxo, &hvo]);
                for c in 0..3 {
                    let (x1c, xhc) = (&super::comp(x1, c)[r.clone()], &super::comp(xh, c)[r.clone()]);
                    if midpoint {
                        // x₁ = 2z − x₀, v₁ = 2 (z − x₀)/h − v₀.
                        let v0c = &super::comp(&s_in.vel, c)[r.clone()];
                        for k in 0..r.len() {
                            xs[c][k] = two * x1c[k] - xhc[k];
                            vs[c][k] = two * ((x1c[k] - xhc[k]) * inv_beta) - v0c[k];
                        }
                    } else {
                        for k in 0..r.len() {
                            xs[c][k] = x1c[k];
                            vs[c][k] = (x1c[k] - xhc[k]) * inv_beta;
                        }
                    }
                }
                let [sx, sy, sz] = xs;
                let [svx, svy, svz] = vs;
                let tests = fin.apply(r.clone(), [&mut *sx, &mut *sy, &mut *sz], [&mut *svx, &mut *svy, &mut *svz]);
                if bdf2 {
                    let (x0, v0) = (s_in.pos.range(r.clone()), s_in.vel.range(r.clone()));
                    let [hxx, hxy, hxz] = hx;
                    let [hvx, hvy, hvz] = hv;
                    for k in 0..r.len() {
                        // A node the floor moved restarts from uniform motion.
                        let moved = floor.is_some() && sy[k] != x1.y[r.start + k];
                        if moved {
                            (hxx[k], hxy[k], hxz[k]) = (sx[k] - ht * svx[k], sy[k] - ht * svy[k], sz[k] - ht * svz[k]);
                            (hvx[k], hvy[k], hvz[k]) = (svx[k], svy[k], svz[k]);
                        } else {
                            (hxx[k], hxy[k], hxz[k]) = (x0[0][k], x0[1][k], x0[2][k]);
                            (hvx[k], hvy[k], hvz[k]) = (v0[0][k], v0[1][k], v0[2][k]);
                        }
                    }
                }
                blk.add_contact_tests(tests);
                blk.add_work(0, r.len() as u64);
            });
        }
        advance(s_in, s_out, dt);
        if bdf2 {
            s_out.accel_valid = true;
            self.history.next = Some((s_out.step, s_out.time.to_bits(), model.version, h.to_bits()));
        }
        self.stats.iterations = iterations;
        self.stats.linear_iterations = linear;
    }
}

/// One converged step on the linear test equation (the stability analysis
/// reads it): `x₁ = x̂ + β v₁`, `v₁ = v̂ − β (w2 x₁ + mu v₁)`, from a fresh
/// state (BDF2's history extrapolated with `a₀`, as the integrator does).
pub(crate) fn linear_step(p: ProjectiveSettings, eq: &TestEquation, x: f64, v: f64) -> (f64, f64) {
    let (h, w2, mu) = (eq.h, eq.w2, eq.mu);
    let beta = p.scheme.beta_over_h() * h;
    let solve = |xh: f64, vh: f64| {
        let v1 = (vh - beta * w2 * xh) / (1.0 + beta * mu + beta * beta * w2);
        (xh + beta * v1, v1)
    };
    let a0 = eq.acc(x, v);
    match p.scheme {
        Scheme::BackwardEuler => solve(x, v),
        Scheme::Bdf2 => solve(x + h * (v - 0.5 * h * a0) / 3.0, v + h * a0 / 3.0),
        Scheme::Midpoint => {
            let (z, vz) = solve(x, v);
            (2.0 * z - x, 2.0 * vz - v)
        }
        Scheme::TrBdf2 => {
            let (xg, vg) = solve(x + beta * v, v + beta * a0);
            solve(TR_BDF2_C1 * xg - TR_BDF2_C0 * x, TR_BDF2_C1 * vg - TR_BDF2_C0 * v)
        }
    }
}
