//! Each integrator of the core as a short list of device operations.
//!
//! The device cannot run the integrators' Rust update closures, so each
//! integrator's step is written here once more as [`Op`]s: an evaluation
//! `a(x, v) -> out`, and an element-wise [`Op::Update`] of up to four lines
//! that ends, on the last update of a step, in the shared finishing step.
//! Each list mirrors its file in `rust/hooke/src/integrator/` line for line,
//! with the same f32 coefficients, so the two can be read side by side.
//!
//! The state stays in [`Field::X`] and [`Field::V`]: final updates are
//! element-wise and in place (a node reads only itself), while every
//! evaluation reads fields that no pass of the same dispatch writes.

use hooke::IntegratorKind;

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
    /// RK4's running sums `Σ wᵢ vᵢ` and `Σ wᵢ aᵢ`.
    SumV,
    SumA,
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

/// One device operation of a step.
#[derive(Clone, Debug, PartialEq)]
pub enum Op {
    /// Accelerations at `(x, v)` into `out`; pinned nodes get zero.
    Eval { x: Field, v: Field, out: Field },
    /// The lines in order at each node, then (if `finish`) drag and floor
    /// contact on the state `(X, V)`.
    Update { lines: Vec<Line>, finish: bool },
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
/// `accel_valid`: velocity Verlet's carried acceleration belongs to the state
/// (false on the first step and after the state was set from outside).
///
/// # Errors
/// `Unsupported` for implicit Euler (its conjugate-gradient solve needs
/// reductions the device passes do not have; it runs on `gpu-hybrid`).
pub fn step(kind: IntegratorKind, dt: f32, accel_valid: bool) -> Result<Vec<Op>> {
    use Field::*;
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
        // rk4.rs: stages ping-pong between (X1, V1) and (X2, V2); the sums
        // start at k1 and add 2 k2, 2 k3; the new state adds k4 with dt/6.
        IntegratorKind::Rk4 => {
            let two = 2.0;
            let sixth = dt / 6.0;
            vec![
                eval(X, V, A),
                update(vec![axpy(X1, X, half, V), axpy(V1, V, half, A), copy(SumV, V), copy(SumA, A)], false),
                eval(X1, V1, A),
                update(
                    vec![
                        axpy(X2, X, half, V1),
                        axpy(V2, V, half, A),
                        axpy(SumV, SumV, two, V1),
                        axpy(SumA, SumA, two, A),
                    ],
                    false,
                ),
                eval(X2, V2, A),
                update(
                    vec![axpy(X1, X, dt, V2), axpy(V1, V, dt, A), axpy(SumV, SumV, two, V2), axpy(SumA, SumA, two, A)],
                    false,
                ),
                eval(X1, V1, A),
                update(vec![axpy_sum(X, X, sixth, SumV, 1.0, V1), axpy_sum(V, V, sixth, SumA, 1.0, A)], true),
            ]
        }
        // verlet.rs: a0 = a(x0, v0) unless carried; x1 = x0 + dt (v0 + dt/2 a0),
        // v* = v0 + dt a0; a1 = a(x1, v*); x = x1, v = v0 + dt/2 (a0 + a1),
        // carry a0 = a1; finish.
        IntegratorKind::Verlet => {
            let mut ops = Vec::with_capacity(4);
            if !accel_valid {
                ops.push(eval(X, V, A0));
            }
            ops.push(update(vec![axpy_sum(X1, X, dt, V, half, A0), axpy(V1, V, dt, A0)], false));
            ops.push(eval(X1, V1, A));
            ops.push(update(vec![copy(X, X1), axpy_sum(V, V, half, A0, 1.0, A), copy(A0, A)], true));
            ops
        }
        IntegratorKind::Implicit | IntegratorKind::Projective(_) => {
            return Err(GpuError::Unsupported { integrator: kind, backend: "gpu" });
        }
    })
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
        }
    }
    out
}

/// Evaluations in a list of ops.
pub fn evals(ops: &[Op]) -> usize {
    ops.iter().filter(|o| matches!(o, Op::Eval { .. })).count()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every integrator with a device program (implicit Euler has none).
    fn device_kinds() -> impl Iterator<Item = IntegratorKind> {
        IntegratorKind::ALL.into_iter().filter(|&k| k != IntegratorKind::Implicit && !k.is_projective())
    }

    #[test]
    fn evaluations_per_step_match_the_core() {
        for kind in device_kinds() {
            let ops = step(kind, 1e-3, true).unwrap();
            assert_eq!(evals(&ops) as u32, kind.evals_per_step(), "{kind:?}");
            assert!(matches!(ops.last(), Some(Op::Update { finish: true, .. })), "{kind:?} ends in the finish");
            let finishes = ops.iter().filter(|o| matches!(o, Op::Update { finish: true, .. })).count();
            assert_eq!(finishes, 1);
        }
        assert_eq!(evals(&step(IntegratorKind::Verlet, 1e-3, false).unwrap()), 2);
        assert!(matches!(step(IntegratorKind::Implicit, 1e-3, false), Err(GpuError::Unsupported { .. })));
    }

    #[test]
    fn no_evaluation_writes_what_it_reads_and_updates_fit_one_pass() {
        for kind in device_kinds() {
            for valid in [false, true] {
                for op in step(kind, 1e-3, valid).unwrap() {
                    match op {
                        Op::Eval { x, v, out } => assert!(out != x && out != v),
                        Op::Update { lines, .. } => assert!(lines.len() <= crate::kernels::MAX_LINES),
                    }
                }
            }
        }
    }

    #[test]
    fn rk4_uses_nine_fields() {
        let ops = step(IntegratorKind::Rk4, 1e-3, true).unwrap();
        assert_eq!(fields(&ops).len(), 9);
        assert_eq!(fields(&step(IntegratorKind::Euler, 1e-3, true).unwrap()).len(), 3);
    }
}
