//! Spring-list layouts: `Pairs` (each spring once, then a CSR gather),
//! `Gather` (each node evaluates its springs itself, each spring twice) and
//! `Colored` (springs grouped by an edge colouring, so within a colour no two
//! share a node and threads add into node forces without locks).

use std::sync::Mutex;

use super::{BLOCK_NODES, Terms, set_accel, specialised, spring_force};
use crate::active::Chunks;
use crate::backend::{Block, Out, SharedTally, Tally, Update};
use crate::exec::Exec;
use crate::model::{INCIDENCE_B, SpringList};
use crate::{ActiveSet, Model, Real, Vec3s};

/// Springs per task in the per-spring pass.
const SPRING_CHUNK: usize = 16384;

/// How a spring list is evaluated.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum ListMode {
    Pairs,
    Gather,
    Colored,
}

/// Springs grouped by colour: no two springs of a colour share a node.
#[derive(Default)]
struct Coloring {
    version: u64,
    /// Spring indices, colour by colour.
    order: Vec<u32>,
    /// `order[offsets[c]..offsets[c+1]]` are the springs of colour `c`.
    offsets: Vec<usize>,
}

impl Coloring {
    /// Greedy edge colouring in spring order (deterministic).
    fn new<T: Real>(version: u64, nodes: usize, list: &SpringList<T>) -> Self {
        let mut used: Vec<Vec<u64>> = vec![Vec::new(); nodes];
        let mut colour = vec![0usize; list.len()];
        let free = |u: &[u64], c: usize| u.get(c / 64).is_none_or(|w| w & (1 << (c % 64)) == 0);
        for (s, (&a, &b)) in list.a.iter().zip(&list.b).enumerate() {
            let (a, b) = (a as usize, b as usize);
            let c = (0..).find(|&c| free(&used[a], c) && free(&used[b], c)).unwrap_or(0);
            for n in [a, b] {
                if used[n].len() <= c / 64 {
                    used[n].resize(c / 64 + 1, 0);
                }
                used[n][c / 64] |= 1 << (c % 64);
            }
            colour[s] = c;
        }
        let colours = colour.iter().max().map_or(0, |c| c + 1);
        let mut offsets = vec![0usize; colours + 1];
        for &c in &colour {
            offsets[c + 1] += 1;
        }
        for c in 0..colours {
            offsets[c + 1] += offsets[c];
        }
        let mut fill = offsets.clone();
        let mut order = vec![0u32; list.len()];
        for (s, &c) in colour.iter().enumerate() {
            order[fill[c]] = s as u32;
            fill[c] += 1;
        }
        Self { version, order, offsets }
    }
}

/// Node forces that the springs of one colour add into from several threads.
struct SharedForce<T> {
    ptr: [*mut T; 3],
    len: usize,
}

// SAFETY: only `add` writes, and callers never pass the same node from two threads at once.
unsafe impl<T: Send> Sync for SharedForce<T> {}

impl<T: Real> SharedForce<T> {
    /// # Safety
    /// No other thread may touch node `i` during the call.
    unsafe fn add(&self, i: usize, f: [T; 3], sign: T) {
        assert!(i < self.len);
        for (p, fc) in self.ptr.iter().zip(f) {
            // SAFETY: in range (checked) and exclusive by the caller's contract.
            unsafe { *p.add(i) += sign * fc };
        }
    }
}

/// Scratch of the list layouts, reused across steps.
#[derive(Default)]
pub(crate) struct ListEval<T> {
    /// Force on end `a` of each spring (Pairs only).
    spring_force: Vec3s<T>,
    /// Acceleration scratch, one block per task.
    acc: Vec<Mutex<Vec3s<T>>>,
    /// Net spring force per node (Colored only).
    node_force: Vec3s<T>,
    coloring: Coloring,
}

impl<T: Real> ListEval<T> {
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn eval(
        &mut self,
        exec: &Exec,
        mode: ListMode,
        model: &Model<T>,
        list: &SpringList<T>,
        active: &ActiveSet,
        x: &Vec3s<T>,
        v: &Vec3s<T>,
        update: &Update<T>,
        tally: &SharedTally,
        min_parallel: usize,
    ) {
        let terms = Terms::of(model);
        specialised!(terms, eval_list::<T>(self, exec, mode, model, list, active, x, v, update, tally, min_parallel))
    }
}

/// [`ListEval::eval`] with the dashpot and gravity terms fixed (lists have no bending family).
#[allow(clippy::too_many_arguments)]
fn eval_list<T: Real, const DAMP: bool, const BEND: bool, const GRAV: bool>(
    ev: &mut ListEval<T>,
    exec: &Exec,
    mode: ListMode,
    model: &Model<T>,
    list: &SpringList<T>,
    active: &ActiveSet,
    x: &Vec3s<T>,
    v: &Vec3s<T>,
    update: &Update<T>,
    tally: &SharedTally,
    min_parallel: usize,
) {
    let n = model.node_count();
    let serial = active.node_count() < min_parallel;
    let run = |tasks: usize, f: &(dyn Fn(usize) + Sync)| {
        if serial { (0..tasks).for_each(f) } else { exec.run(tasks, f) }
    };
    if mode == ListMode::Pairs {
        // Only the awake bodies' springs: a sleeping body's are never read.
        ev.spring_force.resize(list.len());
        let out = Out::new(&mut ev.spring_force);
        let chunks = Chunks::new(active.springs(), SPRING_CHUNK);
        run(chunks.count(), &|t| {
            let mut block = Block::new(chunks.get(t));
            let first = block.range().start;
            let [f] = block.split([&out]);
            pair_forces::<T, DAMP>(list, x, v, first, f);
        });
        tally.add_springs(active.spring_count() as u64);
    }
    if mode == ListMode::Colored {
        if ev.coloring.version != model.version || ev.coloring.order.len() != list.len() {
            ev.coloring = Coloring::new(model.version, n, list);
        }
        ev.node_force.resize(n);
        for c in ev.node_force.components_mut() {
            c.fill(T::ZERO);
        }
        let f = &mut ev.node_force;
        let shared = SharedForce { ptr: [f.x.as_mut_ptr(), f.y.as_mut_ptr(), f.z.as_mut_ptr()], len: n };
        let col = &ev.coloring;
        // Colours mix bodies, so this benchmark layout evaluates every spring.
        for c in 0..col.offsets.len() - 1 {
            let springs = &col.order[col.offsets[c]..col.offsets[c + 1]];
            run(springs.len().div_ceil(SPRING_CHUNK), &|t| {
                for &s in &springs[t * SPRING_CHUNK..((t + 1) * SPRING_CHUNK).min(springs.len())] {
                    let s = s as usize;
                    let (p, q) = (list.a[s] as usize, list.b[s] as usize);
                    let d = [x.x[q] - x.x[p], x.y[q] - x.y[p], x.z[q] - x.z[p]];
                    let dv = if DAMP { [v.x[q] - v.x[p], v.y[q] - v.y[p], v.z[q] - v.z[p]] } else { [T::ZERO; 3] };
                    let fs = spring_force::<T, DAMP>(d, dv, list.k[s], list.rest[s], list.c[s]);
                    // SAFETY: within a colour no node is the end of two springs.
                    unsafe {
                        shared.add(p, fs, T::ONE);
                        shared.add(q, fs, -T::ONE);
                    }
                }
            });
        }
        tally.add_springs(list.len() as u64);
    }
    let blocks = Chunks::new(active.nodes(), BLOCK_NODES);
    let workers = if serial { 1 } else { exec.workers() };
    while ev.acc.len() < workers.max(1) {
        ev.acc.push(Mutex::new(Vec3s::zeros(BLOCK_NODES)));
    }
    let (acc, spring_force, node_force) = (&ev.acc, &ev.spring_force, &ev.node_force);
    // One task per worker, each taking every `workers`-th block, so scratch is per task.
    run(workers, &|t| {
        let mut a = acc[t].lock().unwrap_or_else(|e| e.into_inner());
        let mut tl = Tally::default();
        for b in (t..blocks.count()).step_by(workers) {
            let r = blocks.get(b);
            let len = r.len();
            match mode {
                ListMode::Pairs => gather_pairs::<T, GRAV>(model, list, spring_force, r.start, len, &mut a),
                ListMode::Gather => {
                    let evaluated = gather_nodes::<T, DAMP, GRAV>(model, list, x, v, r.start, len, &mut a);
                    tl.work.springs_evaluated += evaluated;
                }
                ListMode::Colored => {
                    let g = model.gravity;
                    for (l, i) in r.clone().enumerate() {
                        set_accel::<T, GRAV>(&mut a, l, model.node_inv_mass[i], node_force.get_t(i), g);
                    }
                }
            }
            tl.hand_over(update, active, r, a.range(0..len));
        }
        tally.add(&tl);
    });
}

/// Force on end `a` of springs `first..first + out.len()`.
fn pair_forces<T: Real, const DAMP: bool>(
    list: &SpringList<T>,
    x: &Vec3s<T>,
    v: &Vec3s<T>,
    first: usize,
    out: [&mut [T]; 3],
) {
    let [o0, o1, o2] = out;
    let n = o0.len();
    let (o1, o2) = (&mut o1[..n], &mut o2[..n]);
    let r = first..first + n;
    let (a, b) = (&list.a[r.clone()], &list.b[r.clone()]);
    let (k, rest, c) = (&list.k[r.clone()], &list.rest[r.clone()], &list.c[r]);
    for s in 0..n {
        let (p, q) = (a[s] as usize, b[s] as usize);
        let d = [x.x[q] - x.x[p], x.y[q] - x.y[p], x.z[q] - x.z[p]];
        let dv = if DAMP { [v.x[q] - v.x[p], v.y[q] - v.y[p], v.z[q] - v.z[p]] } else { [T::ZERO; 3] };
        let f = spring_force::<T, DAMP>(d, dv, k[s], rest[s], c[s]);
        o0[s] = f[0];
        o1[s] = f[1];
        o2[s] = f[2];
    }
}

/// Accelerations of nodes `first..first + len` from the per-spring forces.
fn gather_pairs<T: Real, const GRAV: bool>(
    model: &Model<T>,
    list: &SpringList<T>,
    sf: &Vec3s<T>,
    first: usize,
    len: usize,
    a: &mut Vec3s<T>,
) {
    let g = model.gravity;
    for l in 0..len {
        let i = first + l;
        let mut f = [T::ZERO; 3];
        let (lo, hi) = (list.offsets[i] as usize, list.offsets[i + 1] as usize);
        for (&s, &sign) in list.incidence[lo..hi].iter().zip(&list.incidence_sign[lo..hi]) {
            let s = (s & !INCIDENCE_B) as usize;
            // ±1 times a force is exact, so this matches subtracting at end b.
            f[0] += sign * sf.x[s];
            f[1] += sign * sf.y[s];
            f[2] += sign * sf.z[s];
        }
        set_accel::<T, GRAV>(a, l, model.node_inv_mass[i], f, g);
    }
}

/// Accelerations of nodes `first..first + len`, each spring evaluated from this
/// end; returns the spring evaluations.
#[allow(clippy::too_many_arguments)]
fn gather_nodes<T: Real, const DAMP: bool, const GRAV: bool>(
    model: &Model<T>,
    list: &SpringList<T>,
    x: &Vec3s<T>,
    v: &Vec3s<T>,
    first: usize,
    len: usize,
    a: &mut Vec3s<T>,
) -> u64 {
    let g = model.gravity;
    for l in 0..len {
        let i = first + l;
        let mut f = [T::ZERO; 3];
        let (lo, hi) = (list.offsets[i] as usize, list.offsets[i + 1] as usize);
        for (&s, &o) in list.incidence[lo..hi].iter().zip(&list.incidence_other[lo..hi]) {
            let (s, o) = ((s & !INCIDENCE_B) as usize, o as usize);
            // Seen from node i: d = x_other - x_i. For end b this is the exact
            // negation of end a's d, so the force is the exact negation too.
            let d = [x.x[o] - x.x[i], x.y[o] - x.y[i], x.z[o] - x.z[i]];
            let dv = if DAMP { [v.x[o] - v.x[i], v.y[o] - v.y[i], v.z[o] - v.z[i]] } else { [T::ZERO; 3] };
            let fs = spring_force::<T, DAMP>(d, dv, list.k[s], list.rest[s], list.c[s]);
            f[0] += fs[0];
            f[1] += fs[1];
            f[2] += fs[2];
        }
        set_accel::<T, GRAV>(a, l, model.node_inv_mass[i], f, g);
    }
    (list.offsets[first + len] - list.offsets[first]) as u64
}
