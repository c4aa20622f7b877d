//! The paper's multi-threaded method, kept as a benchmark baseline only.
//!
//! Springs are split into one group per thread; each thread computes its
//! springs' forces and adds them to both end nodes inside a lock, as the paper
//! did with a pthread mutex around every force write. Summation order depends
//! on scheduling, so results are not reproducible bit for bit.

use std::sync::Mutex;
use std::time::Instant;

use std::ops::Range;

use crate::active::Chunks;
use crate::backend::{Backend, Pass, PhaseTimes, SharedTally, Tally, Update};
use crate::cpu::run_pass;
use crate::exec::{Exec, Team};
use crate::force::{BLOCK_NODES, set_accel, spring_force};
use crate::model::{SpringList, Springs};
use crate::{ActiveSet, Model, Real, Vec3s, cpu::BackendError};

/// The `paper-mutex` backend.
pub struct PaperMutex<T> {
    exec: Exec,
    force: Vec<Mutex<[T; 3]>>,
    acc: Vec<Mutex<Vec3s<T>>>,
    grid_list: Option<(u64, SpringList<T>)>,
    times: PhaseTimes,
}

impl<T: Real> PaperMutex<T> {
    /// # Errors
    /// As [`crate::Cpu::threads`].
    pub fn new(threads: usize) -> Result<Self, BackendError> {
        if threads == 0 {
            return Err(BackendError::ZeroThreads(0));
        }
        let team =
            Team::new(threads, "hooke-mutex").map_err(|e| BackendError::Pool { threads, reason: e.to_string() })?;
        Ok(Self {
            exec: Exec::Team(team),
            force: Vec::new(),
            acc: Vec::new(),
            grid_list: None,
            times: PhaseTimes::default(),
        })
    }
}

impl<T: Real> Backend<T> for PaperMutex<T> {
    fn name(&self) -> &'static str {
        "paper-mutex"
    }

    fn threads(&self) -> usize {
        self.exec.workers()
    }

    fn eval(&mut self, model: &Model<T>, active: &ActiveSet, x: &Vec3s<T>, v: &Vec3s<T>, update: &Update<T>) {
        let start = Instant::now();
        let n = model.node_count();
        if self.force.len() != n {
            self.force = (0..n).map(|_| Mutex::new([T::ZERO; 3])).collect();
        }
        self.force.iter_mut().for_each(|f| *f.get_mut().unwrap_or_else(|e| e.into_inner()) = [T::ZERO; 3]);
        let list = match &model.springs {
            Springs::List(l) => l,
            Springs::Grid(g) => {
                if self.grid_list.as_ref().is_none_or(|(ver, _)| *ver != model.version) {
                    self.grid_list = Some((model.version, g.to_list()));
                }
                &self.grid_list.as_ref().expect("just set").1
            }
        };
        let groups = self.exec.workers();
        let force = &self.force;
        self.exec.run(groups, &|t| {
            let springs = list.len() * t / groups..list.len() * (t + 1) / groups;
            for s in springs {
                let (p, q) = (list.a[s] as usize, list.b[s] as usize);
                let d = [x.x[q] - x.x[p], x.y[q] - x.y[p], x.z[q] - x.z[p]];
                let dv = [v.x[q] - v.x[p], v.y[q] - v.y[p], v.z[q] - v.z[p]];
                let f = spring_force::<T, true>(d, dv, list.k[s], list.rest[s], list.c[s]);
                {
                    let mut fa = force[p].lock().unwrap_or_else(|e| e.into_inner());
                    (0..3).for_each(|c| fa[c] += f[c]);
                }
                let mut fb = force[q].lock().unwrap_or_else(|e| e.into_inner());
                (0..3).for_each(|c| fb[c] -= f[c]);
            }
        });
        let force_done = start.elapsed();
        let t = Instant::now();
        // The node update runs in parallel too, as in the paper.
        while self.acc.len() < groups {
            self.acc.push(Mutex::new(Vec3s::zeros(BLOCK_NODES)));
        }
        let (g, acc, blocks) = (model.gravity, &self.acc, Chunks::new(active.nodes(), BLOCK_NODES));
        let tally = SharedTally::default();
        self.exec.run(groups, &|t| {
            let mut a = acc[t].lock().unwrap_or_else(|e| e.into_inner());
            let mut tl = Tally::default();
            for b in (t..blocks.count()).step_by(groups) {
                let r = blocks.get(b);
                for (l, i) in r.clone().enumerate() {
                    let f = *force[i].lock().unwrap_or_else(|e| e.into_inner());
                    set_accel::<T, true>(&mut a, l, model.node_inv_mass[i], f, g);
                }
                let len = r.len();
                tl.hand_over(update, active, r, a.range(0..len));
            }
            tally.add(&tl);
        });
        // The paper's method evaluates every spring, asleep or not.
        let mut work = tally.total().work;
        work.springs_evaluated = list.len() as u64;
        self.times.add(PhaseTimes { force: force_done, integrate: t.elapsed(), evals: 1, work });
    }

    fn pass(&mut self, ranges: &[Range<usize>], f: &Pass) {
        let start = Instant::now();
        let work = run_pass(&self.exec, ranges, f, 0);
        self.times.add(PhaseTimes { force: Default::default(), integrate: start.elapsed(), evals: 0, work });
    }

    fn take_times(&mut self) -> PhaseTimes {
        std::mem::take(&mut self.times)
    }
}
