//! Spring-list layouts: `Pairs` (each spring once, then a CSR gather) and
//! `Gather` (each node evaluates its springs itself, each spring twice).

use std::sync::Mutex;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Instant;

use super::{BLOCK_NODES, accel, spring_force};
use crate::backend::{Block, Out, Update};
use crate::cpu::Exec;
use crate::model::{INCIDENCE_B, SpringList};
use crate::simd::multiversion;
use crate::{Model, Real, Vec3s};

/// Springs per task in the per-spring pass.
const SPRING_CHUNK: usize = 16384;

/// How a spring list is evaluated.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum ListMode {
    Pairs,
    Gather,
}

/// Scratch of the list layouts, reused across steps.
#[derive(Default)]
pub(crate) struct ListEval<T> {
    /// Force on end `a` of each spring (Pairs only).
    spring_force: Vec3s<T>,
    /// Acceleration scratch, one block per task.
    acc: Vec<Mutex<Vec3s<T>>>,
}

impl<T: Real> ListEval<T> {
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn eval(
        &mut self,
        exec: &Exec,
        mode: ListMode,
        model: &Model<T>,
        list: &SpringList<T>,
        x: &Vec3s<T>,
        v: &Vec3s<T>,
        update: &Update<T>,
        update_ns: &AtomicU64,
        min_parallel: usize,
    ) {
        let n = model.node_count();
        let serial = n < min_parallel;
        let run = |tasks: usize, f: &(dyn Fn(usize) + Sync)| {
            if serial { (0..tasks).for_each(f) } else { exec.run(tasks, f) }
        };
        if mode == ListMode::Pairs {
            self.spring_force.resize(list.len());
            let out = Out::new(&mut self.spring_force);
            let chunks = list.len().div_ceil(SPRING_CHUNK);
            run(chunks, &|t| {
                let mut block = Block::new(t * SPRING_CHUNK..((t + 1) * SPRING_CHUNK).min(list.len()));
                let first = block.range().start;
                let [f] = block.split([&out]);
                pair_forces(list, x, v, first, f);
            });
        }
        let blocks = n.div_ceil(BLOCK_NODES);
        let workers = if serial { 1 } else { exec.workers() };
        while self.acc.len() < workers.max(1) {
            self.acc.push(Mutex::new(Vec3s::zeros(BLOCK_NODES)));
        }
        let (acc, spring_force) = (&self.acc, &self.spring_force);
        // One task per worker, each taking every `workers`-th block, so scratch is per task.
        run(workers, &|t| {
            let mut a = acc[t].lock().unwrap_or_else(|e| e.into_inner());
            let mut ns = 0u64;
            for b in (t..blocks).step_by(workers) {
                let r = b * BLOCK_NODES..((b + 1) * BLOCK_NODES).min(n);
                let len = r.len();
                match mode {
                    ListMode::Pairs => gather_pairs(model, list, spring_force, r.start, len, &mut a),
                    ListMode::Gather => gather_nodes(model, list, x, v, r.start, len, &mut a),
                }
                let time = Instant::now();
                update(&mut Block::new(r), a.range(0..len));
                ns += time.elapsed().as_nanos() as u64;
            }
            update_ns.fetch_add(ns, Ordering::Relaxed);
        });
    }
}

multiversion! {
    /// Force on end `a` of springs `first..first + out.len()`.
    fn pair_forces<T: Real>(list: &SpringList<T>, x: &Vec3s<T>, v: &Vec3s<T>, first: usize, out: [&mut [T]; 3]) => pair_forces_body
}

#[inline(always)]
fn pair_forces_body<T: Real>(list: &SpringList<T>, x: &Vec3s<T>, v: &Vec3s<T>, first: usize, out: [&mut [T]; 3]) {
    let [o0, o1, o2] = out;
    let n = o0.len();
    let (o1, o2) = (&mut o1[..n], &mut o2[..n]);
    let r = first..first + n;
    let (a, b) = (&list.a[r.clone()], &list.b[r.clone()]);
    let (k, rest, c) = (&list.k[r.clone()], &list.rest[r.clone()], &list.c[r]);
    for s in 0..n {
        let (p, q) = (a[s] as usize, b[s] as usize);
        let d = [x.x[q] - x.x[p], x.y[q] - x.y[p], x.z[q] - x.z[p]];
        let dv = [v.x[q] - v.x[p], v.y[q] - v.y[p], v.z[q] - v.z[p]];
        let f = spring_force(d, dv, k[s], rest[s], c[s]);
        o0[s] = f[0];
        o1[s] = f[1];
        o2[s] = f[2];
    }
}

multiversion! {
    /// Accelerations of nodes `first..first + len` from the per-spring forces.
    fn gather_pairs<T: Real>(model: &Model<T>, list: &SpringList<T>, sf: &Vec3s<T>, first: usize, len: usize, a: &mut Vec3s<T>) => gather_pairs_body
}

#[inline(always)]
fn gather_pairs_body<T: Real>(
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
        for &e in &list.incidence[lo..hi] {
            let s = (e & !INCIDENCE_B) as usize;
            if e & INCIDENCE_B == 0 {
                f[0] += sf.x[s];
                f[1] += sf.y[s];
                f[2] += sf.z[s];
            } else {
                f[0] -= sf.x[s];
                f[1] -= sf.y[s];
                f[2] -= sf.z[s];
            }
        }
        let im = model.node_inv_mass[i];
        a.x[l] = accel(im, f[0], g[0]);
        a.y[l] = accel(im, f[1], g[1]);
        a.z[l] = accel(im, f[2], g[2]);
    }
}

multiversion! {
    /// Accelerations of nodes `first..first + len`, each spring evaluated from this end.
    fn gather_nodes<T: Real>(model: &Model<T>, list: &SpringList<T>, x: &Vec3s<T>, v: &Vec3s<T>, first: usize, len: usize, a: &mut Vec3s<T>) => gather_nodes_body
}

#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn gather_nodes_body<T: Real>(
    model: &Model<T>,
    list: &SpringList<T>,
    x: &Vec3s<T>,
    v: &Vec3s<T>,
    first: usize,
    len: usize,
    a: &mut Vec3s<T>,
) {
    let g = model.gravity;
    for l in 0..len {
        let i = first + l;
        let mut f = [T::ZERO; 3];
        let (lo, hi) = (list.offsets[i] as usize, list.offsets[i + 1] as usize);
        for &e in &list.incidence[lo..hi] {
            let s = (e & !INCIDENCE_B) as usize;
            // Seen from node i: d = x_other - x_i. For end b this is the exact
            // negation of end a's d, so the force is the exact negation too.
            let o = if e & INCIDENCE_B == 0 { list.b[s] } else { list.a[s] } as usize;
            let d = [x.x[o] - x.x[i], x.y[o] - x.y[i], x.z[o] - x.z[i]];
            let dv = [v.x[o] - v.x[i], v.y[o] - v.y[i], v.z[o] - v.z[i]];
            let fs = spring_force(d, dv, list.k[s], list.rest[s], list.c[s]);
            f[0] += fs[0];
            f[1] += fs[1];
            f[2] += fs[2];
        }
        let im = model.node_inv_mass[i];
        a.x[l] = accel(im, f[0], g[0]);
        a.y[l] = accel(im, f[1], g[1]);
        a.z[l] = accel(im, f[2], g[2]);
    }
}
