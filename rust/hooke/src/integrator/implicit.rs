// Long: one integrator, its block preconditioner and its conjugate-gradient loop.
//! Linearised implicit Euler (Baraff–Witkin), matrix-free conjugate gradients.

use std::sync::Mutex;

use super::{Finish, Integrator, IntegratorKind, TestEquation, advance, comp, fit};
use crate::backend::{Backend, Block, Out};
use crate::model::{SpringList, Springs};
use crate::{ActiveSet, Model, Real, State, Vec3s};

/// Implicit Euler linearised once per step (Baraff & Witkin 1998):
///
/// `(M − h D − h² K) Δv = h (f₀ + h K v₀)`, `v₁ = v₀ + Δv`, `x₁ = x₀ + h v₁`,
///
/// with `K = ∂f/∂x` and `D = ∂f/∂v` of the springs at `(x₀, v₀)`. First order,
/// and stable at any `dt` on the linear test equation (it damps the stiff
/// modes instead of blowing up), which makes it the integrator for large steps.
///
/// - `K` per spring is `−(k uuᵀ + k max(0, 1 − L/l)(I − uuᵀ))`: the transverse
///   (geometric) term is clamped at zero under compression, and the dashpot's
///   dependence on `x` is dropped, as Baraff–Witkin do. Both keep the system
///   matrix `A = M − hD − h²K` symmetric positive definite, so conjugate
///   gradients apply. `D = −Σ c uuᵀ`.
/// - Matrix-free: `A` is applied as a per-node gather over the spring list's
///   incidence (each node writes only itself), run as element-wise passes of
///   the backend, so it runs in every backend and threaded results are
///   bit-identical to serial ones. The force `f₀` is one backend evaluation.
/// - Pinned nodes are constrained: their `Δv` is zero and they drop out of `A`.
/// - CG preconditioned by the inverse 3x3 diagonal blocks of `A` (block
///   Jacobi: a spring's stiffness is along its direction, which plain Jacobi
///   ignores), warm-started from the last step's `Δv` (scaled to the new
///   `dt`), stopping at a relative residual (`tolerance`, in the `B⁻¹` norm)
///   or after `max_iterations`. Dot products are summed per block in f64 and
///   added in block order (deterministic).
/// - The tolerance is tied to the scheme's own error: a relative residual
///   `ε` leaves an error of about `ε h |Δv|` in a step's positions, against
///   the `h² |a| / 2` backward Euler commits anyway, so `ε = 1e-3` (f32)
///   keeps the solve three orders below the scheme; f64, the precision of
///   studies, solves to 1e-6.
/// - No allocation after the first step: all scratch lives here.
pub struct ImplicitEuler<T> {
    /// Relative CG residual to stop at. Default 1e-6 in f64, 1e-3 in f32.
    pub tolerance: f64,
    /// Most CG iterations per step. Default 1000.
    pub max_iterations: usize,
    /// A grid model's springs as a list, keyed by model version.
    grid_list: Option<(u64, SpringList<T>)>,
    /// Unit direction a → b of each spring at `x₀` (springs x 3).
    spring_u: Vec3s<T>,
    /// Per spring at `x₀`: `(h² k, h c, h² k max(0, 1 − L/l))` (springs x 3).
    spring_coef: Vec3s<T>,
    a0: Vec3s<T>,
    dv: Vec3s<T>,
    r: Vec3s<T>,
    z: Vec3s<T>,
    p: Vec3s<T>,
    q: Vec3s<T>,
    /// The inverse diagonal blocks `B⁻¹` of `A`: diagonal entries (xx, yy, zz)
    /// and off-diagonal ones (yz, xz, xy).
    inv_diag: Vec3s<T>,
    inv_off: Vec3s<T>,
    /// Per-block partial sums `(block start, s₁, s₂)` of the current reduction.
    partial: Mutex<Vec<(usize, f64, f64)>>,
    /// Model version and dt the warm start `dv` belongs to.
    warm: Option<(u64, f64)>,
    /// CG iterations of the last step.
    last_iterations: usize,
    /// Operator applications (matrix-vector products) since creation.
    matvecs: u64,
}

impl<T: Real> Default for ImplicitEuler<T> {
    fn default() -> Self {
        Self {
            tolerance: if T::NAME == "f64" { 1e-6 } else { 1e-3 },
            max_iterations: 1000,
            grid_list: None,
            spring_u: Vec3s::default(),
            spring_coef: Vec3s::default(),
            a0: Vec3s::default(),
            dv: Vec3s::default(),
            r: Vec3s::default(),
            z: Vec3s::default(),
            p: Vec3s::default(),
            q: Vec3s::default(),
            inv_diag: Vec3s::default(),
            inv_off: Vec3s::default(),
            partial: Mutex::new(Vec::new()),
            warm: None,
            last_iterations: 0,
            matvecs: 0,
        }
    }
}

impl<T: Real> ImplicitEuler<T> {
    /// CG iterations taken by the last step.
    pub fn last_iterations(&self) -> usize {
        self.last_iterations
    }

    /// Matrix-vector products (each about one spring pass) since creation.
    pub fn matvecs(&self) -> u64 {
        self.matvecs
    }
}

/// The spring index of an incidence entry (bit 31 may flag the spring's `b` end).
const SPRING_MASK: u32 = !(1 << 31);

/// `Σ_s [q δ + (p − q)(u·δ) u]` with `δ = f_i − f_other` over the springs of node `i`:
/// row `i` of the assembled spring block operator with axial `p` and transverse `q`.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn gather<T: Real>(
    list: &SpringList<T>,
    u: &Vec3s<T>,
    coef: &Vec3s<T>,
    with_damping: bool,
    f: &Vec3s<T>,
    i: usize,
    out: &mut [T; 3],
) {
    let (lo, hi) = (list.offsets[i] as usize, list.offsets[i + 1] as usize);
    let fi = [f.x[i], f.y[i], f.z[i]];
    let mut acc = [T::ZERO; 3];
    for e in lo..hi {
        let (s, other) = ((list.incidence[e] & SPRING_MASK) as usize, list.incidence_other[e] as usize);
        let us = [u.x[s], u.y[s], u.z[s]];
        let p = if with_damping { coef.x[s] + coef.y[s] } else { coef.x[s] };
        let q = coef.z[s];
        let d = [fi[0] - f.x[other], fi[1] - f.y[other], fi[2] - f.z[other]];
        let ud = us[0] * d[0] + us[1] * d[1] + us[2] * d[2];
        let pq = p - q;
        for c in 0..3 {
            acc[c] += q * d[c] + pq * ud * us[c];
        }
    }
    *out = acc;
}

/// The inverse of `A`'s 3x3 diagonal block at node `i` of mass `m`,
/// `m I + Σ_s [q I + (p − q) u uᵀ]` (positive definite: `p ≥ q ≥ 0`), as
/// (xx, yy, zz) and (yz, xz, xy); inverted in f64 by cofactors.
#[inline(always)]
fn inverse_block<T: Real>(list: &SpringList<T>, u: &Vec3s<T>, coef: &Vec3s<T>, i: usize, m: T) -> ([T; 3], [T; 3]) {
    let (lo, hi) = (list.offsets[i] as usize, list.offsets[i + 1] as usize);
    let m = m.to_f64();
    let (mut d, mut o) = ([m; 3], [0.0f64; 3]);
    for &s in &list.incidence[lo..hi] {
        let s = (s & SPRING_MASK) as usize;
        let us = [u.x[s].to_f64(), u.y[s].to_f64(), u.z[s].to_f64()];
        let (p, q) = ((coef.x[s] + coef.y[s]).to_f64(), coef.z[s].to_f64());
        let pq = p - q;
        for c in 0..3 {
            d[c] += q + pq * us[c] * us[c];
        }
        o[0] += pq * us[1] * us[2];
        o[1] += pq * us[0] * us[2];
        o[2] += pq * us[0] * us[1];
    }
    // Cofactors of [[d0, o2, o1], [o2, d1, o0], [o1, o0, d2]].
    let c = [d[1] * d[2] - o[0] * o[0], d[0] * d[2] - o[1] * o[1], d[0] * d[1] - o[2] * o[2]];
    let e = [o[1] * o[2] - d[0] * o[0], o[0] * o[2] - d[1] * o[1], o[0] * o[1] - d[2] * o[2]];
    let det = d[0] * c[0] + o[2] * e[2] + o[1] * e[1];
    let inv = 1.0 / det;
    let t = |v: f64| T::from_f64(v * inv);
    ([t(c[0]), t(c[1]), t(c[2])], [t(e[0]), t(e[1]), t(e[2])])
}

/// `z = B⁻¹ r` for one node's block.
#[inline(always)]
fn precondition<T: Real>(d: [T; 3], o: [T; 3], r: [T; 3]) -> [T; 3] {
    [
        d[0] * r[0] + o[2] * r[1] + o[1] * r[2],
        o[2] * r[0] + d[1] * r[1] + o[0] * r[2],
        o[1] * r[0] + o[0] * r[1] + d[2] * r[2],
    ]
}

/// Node `i`'s inverse block from the stored components.
#[inline(always)]
fn block_at<T: Real>(inv_diag: &Vec3s<T>, inv_off: &Vec3s<T>, i: usize) -> ([T; 3], [T; 3]) {
    ([inv_diag.x[i], inv_diag.y[i], inv_diag.z[i]], [inv_off.x[i], inv_off.y[i], inv_off.z[i]])
}

/// Records one block's partial sums.
fn push(partial: &Mutex<Vec<(usize, f64, f64)>>, start: usize, s1: f64, s2: f64) {
    partial.lock().unwrap_or_else(|e| e.into_inner()).push((start, s1, s2));
}

impl<T: Real> ImplicitEuler<T> {
    /// Sums the per-block partials in block order and clears them.
    fn reduce(&self) -> (f64, f64) {
        let mut p = self.partial.lock().unwrap_or_else(|e| e.into_inner());
        p.sort_unstable_by_key(|e| e.0);
        let s = p.iter().fold((0.0, 0.0), |acc, e| (acc.0 + e.1, acc.1 + e.2));
        p.clear();
        s
    }
}

impl<T: Real> Integrator<T> for ImplicitEuler<T> {
    fn kind(&self) -> IntegratorKind {
        IntegratorKind::Implicit
    }

    fn solver_stats(&self) -> Option<super::SolverStats> {
        // One linearisation (a Newton step) a step, solved by CG.
        Some(super::SolverStats { iterations: 1, linear_iterations: self.last_iterations as u64, ..Default::default() })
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
        if let Springs::Grid(g) = &model.springs
            && self.grid_list.as_ref().is_none_or(|(ver, _)| *ver != model.version)
        {
            self.grid_list = Some((model.version, g.to_list()));
        }
        let warm = match self.warm {
            Some((ver, h_old)) if ver == model.version && self.dv.len() == n && h_old > 0.0 => {
                Some(dt.to_f64() / h_old)
            }
            _ => None,
        };
        fit(
            &mut [
                &mut self.a0,
                &mut self.dv,
                &mut self.r,
                &mut self.z,
                &mut self.p,
                &mut self.q,
                &mut self.inv_diag,
                &mut self.inv_off,
            ],
            n,
        );
        let list: &SpringList<T> = match &model.springs {
            Springs::List(l) => l,
            Springs::Grid(_) => &self.grid_list.as_ref().expect("just set").1,
        };
        let ns = list.len();
        fit(&mut [&mut self.spring_u, &mut self.spring_coef], ns);
        let (x0, v0) = (&s_in.pos, &s_in.vel);
        let h = dt;
        let h2 = dt * dt;

        // 1. Spring directions and coefficients at x₀.
        {
            let (uo, co) = (Out::new(&mut self.spring_u), Out::new(&mut self.spring_coef));
            backend.pass(active.springs(), &|b: &mut Block| {
                let r = b.range();
                let [u, cf] = b.split([&uo, &co]);
                for (j, s) in r.enumerate() {
                    let (pa, pb) = (list.a[s] as usize, list.b[s] as usize);
                    let d = [x0.x[pb] - x0.x[pa], x0.y[pb] - x0.y[pa], x0.z[pb] - x0.z[pa]];
                    let l = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
                    let k = list.k[s];
                    if l > T::ZERO && l.is_finite() {
                        let inv = T::ONE / l;
                        let geo = T::ONE - list.rest[s] * inv;
                        let geo = if geo > T::ZERO { geo } else { T::ZERO };
                        for c in 0..3 {
                            u[c][j] = d[c] * inv;
                        }
                        cf[0][j] = h2 * k;
                        cf[1][j] = h * list.c[s];
                        cf[2][j] = h2 * k * geo;
                    } else {
                        // No direction (coincident or non-finite ends): this spring adds nothing.
                        for c in 0..3 {
                            u[c][j] = if l.is_finite() { T::ZERO } else { l };
                            cf[c][j] = T::ZERO;
                        }
                    }
                }
            });
        }

        // 2. Accelerations at (x₀, v₀): one backend evaluation.
        {
            let ao = Out::new(&mut self.a0);
            backend.eval(model, active, x0, v0, &|b, a| {
                let [o] = b.split([&ao]);
                for c in 0..3 {
                    o[c].copy_from_slice(a[c]);
                }
            });
        }

        // Passes cover active (free) nodes only; the gathers read Δv and p at
        // pinned neighbours too, where both must be zero.
        active.zero_fixed(&mut self.dv);
        active.zero_fixed(&mut self.p);

        // 3. Right-hand side b = h M a₀ − h² K̂ v₀ (K̂ = −K, positive
        //    semi-definite), the inverse diagonal blocks B⁻¹ of A, Δv rescaled
        //    (warm) or zeroed, and r = b, z = B⁻¹ r, p = z. Partials: r·z and b·B⁻¹b.
        let inv_mass = &model.node_inv_mass;
        {
            let (u, coef, a0) = (&self.spring_u, &self.spring_coef, &self.a0);
            let (dvo, ro, zo, po, ido, ioo) = (
                Out::new(&mut self.dv),
                Out::new(&mut self.r),
                Out::new(&mut self.z),
                Out::new(&mut self.p),
                Out::new(&mut self.inv_diag),
                Out::new(&mut self.inv_off),
            );
            let partial = &self.partial;
            let warm_scale = T::from_f64(warm.unwrap_or(0.0));
            backend.pass(active.nodes(), &|b: &mut Block| {
                let r = b.range();
                let start = r.start;
                let [dv, rr, zz, pp, id, io] = b.split([&dvo, &ro, &zo, &po, &ido, &ioo]);
                let (mut rz, mut bb) = (0.0f64, 0.0f64);
                for (j, i) in r.enumerate() {
                    let m = T::ONE / inv_mass[i];
                    let mut kv = [T::ZERO; 3];
                    gather(list, u, coef, false, v0, i, &mut kv);
                    let (d, o) = inverse_block(list, u, coef, i, m);
                    let mut bv = [T::ZERO; 3];
                    for c in 0..3 {
                        // A failed step (or a reset after one) must not poison the warm start.
                        let w = warm_scale * dv[c][j];
                        dv[c][j] = if warm.is_some() && w.is_finite() { w } else { T::ZERO };
                        bv[c] = h * m * comp(a0, c)[i] - kv[c];
                        rr[c][j] = bv[c];
                        id[c][j] = d[c];
                        io[c][j] = o[c];
                    }
                    let z = precondition(d, o, bv);
                    for c in 0..3 {
                        zz[c][j] = z[c];
                        pp[c][j] = z[c];
                        // b·B⁻¹b is r·z at the start.
                        let t = bv[c].to_f64() * z[c].to_f64();
                        bb += t;
                        rz += t;
                    }
                }
                push(partial, start, rz, bb);
            });
        }
        let (mut rz, bnorm) = self.reduce();
        let tol2 = self.tolerance * self.tolerance * bnorm;
        let mut iterations = 0;

        // 3b. Warm start: r = b − A Δv, z = B⁻¹ r, p = z (Δv is complete now).
        if warm.is_some() {
            self.matvecs += 1;
            let (u, coef, dv, id, io) = (&self.spring_u, &self.spring_coef, &self.dv, &self.inv_diag, &self.inv_off);
            let (ro, zo, po) = (Out::new(&mut self.r), Out::new(&mut self.z), Out::new(&mut self.p));
            let partial = &self.partial;
            backend.pass(active.nodes(), &|b: &mut Block| {
                let r = b.range();
                let start = r.start;
                let [rr, zz, pp] = b.split([&ro, &zo, &po]);
                let mut s = 0.0f64;
                for (j, i) in r.enumerate() {
                    let m = T::ONE / inv_mass[i];
                    let mut ad = [T::ZERO; 3];
                    gather(list, u, coef, true, dv, i, &mut ad);
                    let mut res = [T::ZERO; 3];
                    for c in 0..3 {
                        res[c] = rr[c][j] - (m * comp(dv, c)[i] + ad[c]);
                        rr[c][j] = res[c];
                    }
                    let (d, o) = block_at(id, io, i);
                    let z = precondition(d, o, res);
                    for c in 0..3 {
                        zz[c][j] = z[c];
                        pp[c][j] = z[c];
                        s += res[c].to_f64() * z[c].to_f64();
                    }
                }
                push(partial, start, s, 0.0);
            });
            rz = self.reduce().0;
        }

        // 4. Preconditioned conjugate gradients on A Δv = b.
        while rz.is_finite() && rz > tol2 && iterations < self.max_iterations {
            iterations += 1;
            self.matvecs += 1;
            // q = A p, partial p·q.
            {
                let (u, coef, p) = (&self.spring_u, &self.spring_coef, &self.p);
                let qo = Out::new(&mut self.q);
                let partial = &self.partial;
                backend.pass(active.nodes(), &|b: &mut Block| {
                    let r = b.range();
                    let start = r.start;
                    let [qq] = b.split([&qo]);
                    let mut s = 0.0f64;
                    for (j, i) in r.enumerate() {
                        let m = T::ONE / inv_mass[i];
                        let mut ap = [T::ZERO; 3];
                        gather(list, u, coef, true, p, i, &mut ap);
                        for c in 0..3 {
                            let pc = comp(p, c)[i];
                            let v = m * pc + ap[c];
                            qq[c][j] = v;
                            s += pc.to_f64() * v.to_f64();
                        }
                    }
                    push(partial, start, s, 0.0);
                });
            }
            let pq = self.reduce().0;
            if !(pq > 0.0 && pq.is_finite()) {
                break;
            }
            let alpha = T::from_f64(rz / pq);
            // Δv += α p, r −= α q, z = B⁻¹ r; partial r·z.
            {
                let (p, q, id, io) = (&self.p, &self.q, &self.inv_diag, &self.inv_off);
                let (dvo, ro, zo) = (Out::new(&mut self.dv), Out::new(&mut self.r), Out::new(&mut self.z));
                let partial = &self.partial;
                backend.pass(active.nodes(), &|b: &mut Block| {
                    let r = b.range();
                    let start = r.start;
                    let [dv, rr, zz] = b.split([&dvo, &ro, &zo]);
                    let mut s = 0.0f64;
                    for c in 0..3 {
                        let (p, q) = (&comp(p, c)[r.clone()], &comp(q, c)[r.clone()]);
                        let (dv, rr) = (&mut *dv[c], &mut *rr[c]);
                        for j in 0..r.len() {
                            dv[j] += alpha * p[j];
                            rr[j] -= alpha * q[j];
                        }
                    }
                    for (j, i) in r.enumerate() {
                        let (d, o) = block_at(id, io, i);
                        let res = [rr[0][j], rr[1][j], rr[2][j]];
                        let z = precondition(d, o, res);
                        for c in 0..3 {
                            zz[c][j] = z[c];
                            s += res[c].to_f64() * z[c].to_f64();
                        }
                    }
                    push(partial, start, s, 0.0);
                });
            }
            let rz_new = self.reduce().0;
            if !rz_new.is_finite() || rz_new <= tol2 {
                break;
            }
            let beta = T::from_f64(rz_new / rz);
            rz = rz_new;
            // p = z + β p.
            {
                let z = &self.z;
                let po = Out::new(&mut self.p);
                backend.pass(active.nodes(), &|b: &mut Block| {
                    let r = b.range();
                    let [pp] = b.split([&po]);
                    for c in 0..3 {
                        let z = &comp(z, c)[r.clone()];
                        let pp = &mut *pp[c];
                        for j in 0..r.len() {
                            pp[j] = z[j] + beta * pp[j];
                        }
                    }
                });
            }
        }
        self.last_iterations = iterations;
        self.warm = Some((model.version, dt.to_f64()));

        // 5. v₁ = v₀ + Δv, x₁ = x₀ + h v₁, then drag and floor contact.
        let fin = Finish::new(model, dt);
        {
            let dv = &self.dv;
            let (xo, vo) = (Out::new(&mut s_out.pos), Out::new(&mut s_out.vel));
            backend.pass(active.nodes(), &|b: &mut Block| {
                let r = b.range();
                let [x1, v1] = b.split([&xo, &vo]);
                for c in 0..3 {
                    let (x0, v0, dv) = (&comp(x0, c)[r.clone()], &comp(v0, c)[r.clone()], &comp(dv, c)[r.clone()]);
                    let (x1, v1) = (&mut *x1[c], &mut *v1[c]);
                    for j in 0..r.len() {
                        v1[j] = v0[j] + dv[j];
                        x1[j] = x0[j] + h * v1[j];
                    }
                }
                let tests = fin.apply(r, x1, v1);
                b.add_contact_tests(tests);
            });
        }
        advance(s_in, s_out, dt);
    }
}

/// One step on the linear test equation (the stability analysis reads it):
/// `(1 + h mu + h² w2) Δv = h (a₀ − h w2 v)`, exact backward Euler on a linear system.
pub(crate) fn linear_step(eq: &TestEquation, x: f64, v: f64) -> (f64, f64) {
    let (h, w2, mu) = (eq.h, eq.w2, eq.mu);
    let dv = h * (eq.acc(x, v) - h * w2 * v) / (1.0 + h * mu + h * h * w2);
    let v1 = v + dv;
    (x + h * v1, v1)
}
