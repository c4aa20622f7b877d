//! Each integrator of the core as a short list of device operations.
//!
//! The device cannot run the integrators' Rust update closures, so each
//! integrator's step is written here once more as [`Op`]s: an evaluation
//! `a(x, v) -> out`, and an element-wise [`Op::Update`] of up to five lines
//! that ends, on the last update of a step, in the shared finishing step.
//! Projective dynamics with the `chebyshev` solve has ops of its own
//! ([`Op::Predict`], [`Op::Iterate`], [`Op::Weigh`], [`Op::Conclude`]).
//! Each list mirrors its file in `rust/hooke/src/integrator/` line for line,
//! with the same f32 coefficients, so the two can be read side by side.
//!
//! The state stays in [`Field::X`] and [`Field::V`]: final updates are
//! element-wise and in place (a node reads only itself), while every
//! evaluation reads fields that no pass of the same dispatch writes.

use hooke::IntegratorKind;
use hooke::integrator::projective::{ProjectiveSettings, Scheme};

use crate::error::{GpuError, Result};

/// A per-node 3-vector field in device memory.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Field {
    /// Positions of the state, m.
    X,
    /// Velocities of the state, m/s.
    V,
    /// Accelerations of the last evaluation, m/s².
    A,
    /// Velocity Verlet's carried acceleration `a(x, v)` of the state, m/s².
    A0,
    /// Stage positions and velocities.
    X1,
    V1,
    X2,
    V2,
    /// RK4's new position and velocity, summed as the stages go.
    SumX,
    SumV,
    /// Projective dynamics: `x̂` and the inertial target `y` of the step.
    XHat,
    Target,
    /// Projective dynamics: the iterates, used in rotation (`x_k` in `Iterate(k % 3)`).
    Iterate(u8),
    /// BDF2's history `x₋₁`, `v₋₁`.
    HistoryX,
    HistoryV,
}

/// The right-hand side of a [`Line`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Term {
    /// `out = y`.
    Copy,
    /// `out = y + s x`.
    Scaled { s: f32, x: Field },
    /// `out = y + s (x + w z)`.
    ScaledSum { s: f32, x: Field, w: f32, z: Field },
}

/// One element-wise line of an update: `out = y + term`, per node and component.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Line {
    pub out: Field,
    pub y: Field,
    pub term: Term,
}

/// Where a projective step's `x̂` and `v̂` come from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Start {
    /// `x̂ = x₀`, `v̂ = v₀` (backward Euler, midpoint).
    State,
    /// BDF2 from its history: `x̂ = 4/3 x₀ − 1/3 x₋₁`, `v̂ = 4/3 v₀ − 1/3 v₋₁`.
    History,
    /// BDF2 restart from `a₀` in [`Field::A`]: `x̂ = x₀ + (h/3)(v₀ − ½h a₀)`, `v̂ = v₀ + (h/3) a₀`.
    Restart,
}

/// A projective step's constants, from its `dt` and scheme (f32, as the core rounds them).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Coefficients {
    /// `h`, s.
    pub dt: f32,
    /// `β`, `β²`, `1/β`.
    pub beta: f32,
    pub beta2: f32,
    pub inv_beta: f32,
    /// `ρ²` of the Jacobi iteration.
    pub rho2: f32,
}

impl Coefficients {
    /// As `Projective::step`: `β = (β/h) h` in f64, each constant rounded once.
    pub fn new(scheme: Scheme, dt: f32, radius: f64) -> Self {
        let beta = scheme.beta_over_h() * dt as f64;
        Self {
            dt,
            beta: beta as f32,
            beta2: (beta * beta) as f32,
            inv_beta: (1.0 / beta) as f32,
            rho2: (radius * radius) as f32,
        }
    }
}

/// One device operation of a step.
#[derive(Clone, Debug, PartialEq)]
pub enum Op {
    /// Accelerations at `(x, v)` into `out`; pinned nodes get zero.
    Eval { x: Field, v: Field, out: Field },
    /// The lines in order at each node, then (if `finish`) drag and floor
    /// contact on the state `(X, V)`.
    Update { lines: Vec<Line>, finish: bool },
    /// Projective step 1: `x̂` into [`Field::XHat`], `y` into [`Field::Target`]
    /// and `iterates[0]` at free nodes; pinned nodes keep `x₀` in `x̂` and in
    /// every iterate.
    Predict { start: Start, iterates: [Field; 3], k: Coefficients },
    /// One local/global iteration: `x_{k+1}` into `next` from `x` (`x_k`) and
    /// `prev` (`x_{k−1}`) with the weight the control holds (`first`: 1, the
    /// control is not set yet); `norm`: sum step·r for a [`Op::Weigh`] after it.
    Iterate { x: Field, prev: Field, next: Field, first: bool, norm: bool, k: Coefficients },
    /// The residual norm of the iteration before, the restart test and the
    /// next iteration's weight, on the device (`first`: after the step's first iteration).
    Weigh { first: bool, k: Coefficients },
    /// `x₁`, `v₁` from the last iterate `z` into `(X, V)`, the shared finish,
    /// and (if `history`) BDF2's history for the next step.
    Conclude { z: Field, midpoint: bool, history: bool, k: Coefficients },
}

/// `out = y`.
fn copy(out: Field, y: Field) -> Line {
    Line { out, y, term: Term::Copy }
}

/// `out = y + s x`.
fn axpy(out: Field, y: Field, s: f32, x: Field) -> Line {
    Line { out, y, term: Term::Scaled { s, x } }
}

/// `out = y + s (x + w z)`.
fn axpy_sum(out: Field, y: Field, s: f32, x: Field, w: f32, z: Field) -> Line {
    Line { out, y, term: Term::ScaledSum { s, x, w, z } }
}

fn eval(x: Field, v: Field, out: Field) -> Op {
    Op::Eval { x, v, out }
}

fn update(lines: Vec<Line>, finish: bool) -> Op {
    Op::Update { lines, finish }
}

/// The ops of one step of `kind` with step `dt` (seconds, as the core's f32 `dt`).
///
/// `carried`: what the previous device step carried belongs to the state:
/// velocity Verlet's acceleration, BDF2's history (false on the first step,
/// after the state was set from outside and, for BDF2, after a dt change).
/// `radius`: the spectral radius of the Jacobi iteration for projective
/// dynamics ([`hooke::integrator::projective::chebyshev_radius`]; unused otherwise).
///
/// # Errors
/// `Unsupported` for implicit Euler (its conjugate-gradient solve needs
/// reductions the device passes do not have; it runs on `gpu-hybrid`) and
/// for projective dynamics with the `direct` or `multigrid` solve (a
/// factorisation, a grid hierarchy).
pub fn step(kind: IntegratorKind, dt: f32, carried: bool, radius: f64) -> Result<Vec<Op>> {
    use Field::*;
    // Which pairs have a device program is declared once, in `support`.
    crate::support::check(kind, crate::DeviceBackend::Gpu)?;
    let half = dt * 0.5;
    Ok(match kind {
        // euler.rs: v = v0 + dt a(x0, v0); x = x0 + dt v; finish.
        IntegratorKind::Euler => vec![eval(X, V, A), update(vec![axpy(V, V, dt, A), axpy(X, X, dt, V)], true)],
        // midpoint.rs: xm = x0 + dt/2 v0, vm = v0 + dt/2 a(x0, v0);
        // x1 = x0 + dt vm, v1 = v0 + dt a(xm, vm); finish.
        IntegratorKind::Midpoint => vec![
            eval(X, V, A),
            update(vec![axpy(X1, X, half, V), axpy(V1, V, half, A)], false),
            eval(X1, V1, A),
            update(vec![axpy(X, X, dt, V1), axpy(V, V, dt, A)], true),
        ],
        // rk4.rs: stages ping-pong between (X1, V1) and (X2, V2); the new
        // state is summed in (SumX, SumV) as the stages go, in the core's
        // order: x₀ + dt v₀ + dt²/6 (a₁ + a₂ + a₃), v₀ + dt/6 (a₁ + 2a₂ + 2a₃ + a₄).
        IntegratorKind::Rk4 => {
            let sixth = dt / 6.0;
            let third = dt / 3.0;
            let dt2_6 = dt * sixth;
            // Stages 2 and 3: the next stage's input from this one's, and the sums.
            let stage = |x: Field, v: Field, step: f32, v_in: Field| {
                update(
                    vec![
                        axpy(x, X, step, v_in),
                        axpy(v, V, step, A),
                        axpy(SumX, SumX, dt2_6, A),
                        axpy(SumV, SumV, third, A),
                    ],
                    false,
                )
            };
            vec![
                eval(X, V, A),
                update(
                    vec![
                        axpy(X1, X, half, V),
                        axpy(V1, V, half, A),
                        axpy(SumX, X, dt, V),
                        axpy(SumX, SumX, dt2_6, A),
                        axpy(SumV, V, sixth, A),
                    ],
                    false,
                ),
                eval(X1, V1, A),
                stage(X2, V2, half, V1),
                eval(X2, V2, A),
                stage(X1, V1, dt, V2),
                eval(X1, V1, A),
                update(vec![copy(X, SumX), axpy(V, SumV, sixth, A)], true),
            ]
        }
        // verlet.rs: a0 = a(x0, v0) unless carried; x1 = x0 + dt (v0 + dt/2 a0),
        // v* = v0 + dt a0; a1 = a(x1, v*); x = x1, v = v0 + dt/2 (a0 + a1),
        // carry a0 = a1; finish.
        IntegratorKind::Verlet => {
            let mut ops = Vec::with_capacity(4);
            if !carried {
                ops.push(eval(X, V, A0));
            }
            ops.push(update(vec![axpy_sum(X1, X, dt, V, half, A0), axpy(V1, V, dt, A0)], false));
            ops.push(eval(X1, V1, A));
            ops.push(update(vec![copy(X, X1), axpy_sum(V, V, half, A0, 1.0, A), copy(A0, A)], true));
            ops
        }
        IntegratorKind::Projective(p) => projective(p, dt, carried, radius),
        // `support` refuses it above; this arm only keeps the match whole.
        IntegratorKind::Implicit => {
            return Err(GpuError::Unsupported { integrator: kind, backend: "gpu", reason: "no device program" });
        }
    })
}

/// projective/mod.rs with the `chebyshev` solve: (BDF2 restart: a₀ = a(x₀, v₀));
/// x̂, y, x⁰ = y; per iteration one fused local/global pass and, before every
/// iteration but the first, the weight from the last one's residual norm;
/// then x₁, v₁, the finish and BDF2's history. The iterates rotate through
/// three fields, so x_K is in `Iterate(K % 3)`.
fn projective(p: ProjectiveSettings, dt: f32, carried: bool, radius: f64) -> Vec<Op> {
    use Field::*;
    let k = Coefficients::new(p.scheme, dt, radius);
    let n = p.iterations.max(1);
    let bdf2 = p.scheme == Scheme::Bdf2;
    let it = |j: u32| Iterate((j % 3) as u8);
    let mut ops = Vec::with_capacity(2 * n as usize + 2);
    let start = match (bdf2, carried) {
        (false, _) => Start::State,
        (true, true) => Start::History,
        (true, false) => {
            ops.push(eval(X, V, A));
            Start::Restart
        }
    };
    ops.push(Op::Predict { start, iterates: [it(0), it(1), it(2)], k });
    for j in 0..n {
        let more = j + 1 < n;
        ops.push(Op::Iterate { x: it(j), prev: it(j + 2), next: it(j + 1), first: j == 0, norm: more, k });
        if more {
            ops.push(Op::Weigh { first: j == 0, k });
        }
    }
    ops.push(Op::Conclude { z: it(n), midpoint: p.scheme == Scheme::Midpoint, history: bdf2, k });
    ops
}

/// Every field a list of ops touches, `X` and `V` first, then in order of first use.
pub fn fields(ops: &[Op]) -> Vec<Field> {
    let mut out = vec![Field::X, Field::V];
    let mut add = |f: Field| {
        if !out.contains(&f) {
            out.push(f);
        }
    };
    for op in ops {
        match op {
            Op::Eval { x, v, out } => [*x, *v, *out].into_iter().for_each(&mut add),
            Op::Update { lines, .. } => {
                for l in lines {
                    add(l.out);
                    add(l.y);
                    match l.term {
                        Term::Copy => {}
                        Term::Scaled { x, .. } => add(x),
                        Term::ScaledSum { x, z, .. } => {
                            add(x);
                            add(z);
                        }
                    }
                }
            }
            Op::Predict { start, iterates, .. } => {
                match start {
                    Start::State => {}
                    Start::History => [Field::HistoryX, Field::HistoryV].into_iter().for_each(&mut add),
                    Start::Restart => add(Field::A),
                }
                [Field::XHat, Field::Target].into_iter().chain(*iterates).for_each(&mut add);
            }
            Op::Iterate { x, prev, next, .. } => {
                [*x, *prev, *next, Field::XHat, Field::Target].into_iter().for_each(&mut add)
            }
            Op::Weigh { .. } => {}
            Op::Conclude { z, history, .. } => {
                add(*z);
                add(Field::XHat);
                if *history {
                    add(Field::HistoryX);
                    add(Field::HistoryV);
                }
            }
        }
    }
    out
}

/// Force evaluations in a list of ops (projective iterations make none: a
/// BDF2 restart makes one).
pub fn evals(ops: &[Op]) -> usize {
    ops.iter().filter(|o| matches!(o, Op::Eval { .. })).count()
}

/// Whether a list of ops runs projective iterations (they need the control and norm scalars).
pub fn iterative(ops: &[Op]) -> bool {
    ops.iter().any(|o| matches!(o, Op::Iterate { .. }))
}

#[cfg(test)]
mod tests {
    use hooke::integrator::projective::GlobalSolve;

    use super::*;

    /// The chebyshev projective kinds: every scheme, a few iteration counts.
    fn chebyshev_kinds() -> impl Iterator<Item = IntegratorKind> {
        Scheme::ALL.into_iter().filter(|&s| s != Scheme::TrBdf2).flat_map(|scheme| {
            [1, 2, 3, 7].into_iter().map(move |iterations| {
                IntegratorKind::Projective(ProjectiveSettings {
                    scheme,
                    solve: GlobalSolve::Chebyshev,
                    iterations,
                    anderson: false,
                })
            })
        })
    }

    /// Every integrator with a device program (implicit Euler and the
    /// factorising projective solves have none).
    fn device_kinds() -> impl Iterator<Item = IntegratorKind> {
        IntegratorKind::ALL
            .into_iter()
            .filter(|&k| k != IntegratorKind::Implicit && !k.is_projective())
            .chain(chebyshev_kinds())
    }

    #[test]
    fn evaluations_per_step_match_the_core() {
        for kind in device_kinds() {
            let ops = step(kind, 1e-3, true, 0.5).unwrap();
            // The core counts a projective iteration as a spring pass; none evaluates forces.
            let want = if kind.is_projective() { 0 } else { kind.evals_per_step() };
            assert_eq!(evals(&ops) as u32, want, "{kind:?}");
            assert!(
                matches!(ops.last(), Some(Op::Update { finish: true, .. } | Op::Conclude { .. })),
                "{kind:?} ends in the finish"
            );
            let finishes =
                ops.iter().filter(|o| matches!(o, Op::Update { finish: true, .. } | Op::Conclude { .. })).count();
            assert_eq!(finishes, 1);
        }
        assert_eq!(evals(&step(IntegratorKind::Verlet, 1e-3, false, 0.0).unwrap()), 2);
        let bdf2 = IntegratorKind::Projective(ProjectiveSettings {
            scheme: Scheme::Bdf2,
            solve: GlobalSolve::Chebyshev,
            ..ProjectiveSettings::DEFAULT
        });
        assert_eq!(evals(&step(bdf2, 1e-3, false, 0.5).unwrap()), 1, "a BDF2 restart evaluates a₀");
        assert!(matches!(step(IntegratorKind::Implicit, 1e-3, false, 0.0), Err(GpuError::Unsupported { .. })));
    }

    #[test]
    fn factorising_projective_solves_are_unsupported_naming_the_pair() {
        for solve in [GlobalSolve::Direct, GlobalSolve::Multigrid] {
            let kind = IntegratorKind::Projective(ProjectiveSettings {
                solve,
                scheme: Scheme::Bdf2,
                ..ProjectiveSettings::DEFAULT
            });
            let err = step(kind, 1e-3, true, 0.5).unwrap_err();
            assert!(matches!(err, GpuError::Unsupported { integrator, backend: "gpu", .. } if integrator == kind));
        }
    }

    #[test]
    fn no_evaluation_writes_what_it_reads_and_updates_fit_one_pass() {
        for kind in device_kinds() {
            for carried in [false, true] {
                for op in step(kind, 1e-3, carried, 0.5).unwrap() {
                    match op {
                        Op::Eval { x, v, out } => assert!(out != x && out != v),
                        Op::Update { lines, .. } => assert!(lines.len() <= crate::kernels::MAX_LINES),
                        Op::Iterate { x, prev, next, .. } => assert!(x != prev && x != next && prev != next),
                        _ => {}
                    }
                }
            }
        }
    }

    #[test]
    fn projective_iterations_chain_and_weigh_between_them() {
        for kind in chebyshev_kinds() {
            let IntegratorKind::Projective(p) = kind else { continue };
            for carried in [false, true] {
                let ops = step(kind, 1e-3, carried, 0.5).unwrap();
                let restart = p.scheme == Scheme::Bdf2 && !carried;
                assert_eq!(matches!(ops[0], Op::Eval { .. }), restart, "{kind:?}: a₀ only on a BDF2 restart");
                // Each iteration reads the one before it; the last one's output is concluded.
                let mut x = Field::Iterate(0);
                let mut iterations = 0;
                for w in ops.windows(2) {
                    if let Op::Iterate { x: from, next, first, norm, .. } = w[0] {
                        assert_eq!(from, x);
                        assert_eq!(first, iterations == 0);
                        // Every iteration but the last is weighed; the weigh follows it at once.
                        assert_eq!(norm, matches!(w[1], Op::Weigh { .. }), "{kind:?}");
                        assert_eq!(norm, iterations + 1 < p.iterations);
                        x = next;
                        iterations += 1;
                    }
                }
                assert_eq!(iterations, p.iterations);
                assert!(matches!(ops.last(), Some(&Op::Conclude { z, .. }) if z == x));
                assert_eq!(ops.iter().filter(|o| matches!(o, Op::Weigh { .. })).count() as u32, p.iterations - 1);
            }
        }
    }

    #[test]
    fn projective_coefficients_are_the_cores() {
        let dt = 1.0f32 / 60.0;
        for (scheme, ratio) in [(Scheme::BackwardEuler, 1.0), (Scheme::Bdf2, 2.0 / 3.0), (Scheme::Midpoint, 0.5)] {
            let k = Coefficients::new(scheme, dt, 0.9);
            let beta = ratio * dt as f64;
            assert_eq!(k.beta, beta as f32);
            assert_eq!(k.beta2, (beta * beta) as f32);
            assert_eq!(k.inv_beta, (1.0 / beta) as f32);
            assert_eq!(k.rho2, 0.81f64 as f32);
        }
    }

    #[test]
    fn rk4_uses_nine_fields() {
        let ops = step(IntegratorKind::Rk4, 1e-3, true, 0.0).unwrap();
        assert_eq!(fields(&ops).len(), 9);
        assert_eq!(fields(&step(IntegratorKind::Euler, 1e-3, true, 0.0).unwrap()).len(), 3);
    }
}
