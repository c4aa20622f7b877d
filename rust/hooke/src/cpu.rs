//! The CPU backends: `serial` (the calling thread) and `threads` (a persistent team).

use std::ops::Range;
use std::time::{Duration, Instant};

use crate::active::Chunks;
use crate::backend::{Backend, Block, Chain, Pass, PhaseTimes, SharedTally, Update, UpdateInPlace, Work};
use crate::exec::{Exec, Team};
use crate::force::list::{ListEval, ListMode};
use crate::force::stencil::Stencil;
use crate::model::{SpringList, Springs};
use crate::{ActiveSet, Model, Real, Vec3s};

/// The memory layout the force evaluation uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Layout {
    /// Row-by-row stencil for regular grids, each spring once, no index arrays.
    Stencil,
    /// Each spring once into a per-spring buffer, then a per-node gather (CSR).
    Pairs,
    /// Per-node gather evaluating each incident spring (each spring twice), no buffer.
    Gather,
    /// Spring-centric by edge colour: each spring once, adding into node forces lock-free.
    Colored,
}

impl Layout {
    pub const ALL: [Layout; 4] = [Layout::Stencil, Layout::Pairs, Layout::Gather, Layout::Colored];

    pub fn name(self) -> &'static str {
        match self {
            Layout::Stencil => "stencil",
            Layout::Pairs => "pairs",
            Layout::Gather => "gather",
            Layout::Colored => "colored",
        }
    }

    /// The measured-fastest layout for a model's springs (README, "Layouts").
    pub fn best_for<T: Real>(model: &Model<T>) -> Layout {
        match model.springs {
            Springs::Grid(_) => Layout::Stencil,
            Springs::List(_) => Layout::Pairs,
        }
    }
}

/// Errors making a backend.
#[derive(Debug, thiserror::Error, PartialEq, Eq)]
pub enum BackendError {
    #[error("--threads must be at least 1 (got {0})")]
    ZeroThreads(usize),
    #[error("could not start {threads} worker threads: {reason}")]
    Pool { threads: usize, reason: String },
    #[error("layout {layout} needs a regular grid; this model has a spring list")]
    LayoutNeedsGrid { layout: &'static str },
}

/// The serial and threaded CPU backends (one type: they share every kernel,
/// which is why their results are bit-identical).
pub struct Cpu<T> {
    exec: Exec,
    layout: Option<Layout>,
    stencil: Stencil<T>,
    list: ListEval<T>,
    /// A grid model's springs as a list, for the list layouts (keyed by model version).
    grid_list: Option<(u64, SpringList<T>)>,
    min_parallel: usize,
    /// Whether steps may update one state in place where the layout allows it.
    in_place: bool,
    /// Whether multi-stage steps may run their stages as one pass where the layout allows it.
    chains: bool,
    times: PhaseTimes,
}

impl<T: Real> Cpu<T> {
    /// One thread: the caller's.
    pub fn serial() -> Self {
        Self::with_exec(Exec::Serial)
    }

    /// A pool of `threads` workers.
    ///
    /// # Errors
    /// `ZeroThreads` for 0, `Pool` when the OS refuses the threads.
    pub fn threads(threads: usize) -> Result<Self, BackendError> {
        if threads == 0 {
            return Err(BackendError::ZeroThreads(0));
        }
        let team =
            Team::new(threads, "hooke-worker").map_err(|e| BackendError::Pool { threads, reason: e.to_string() })?;
        Ok(Self::with_exec(Exec::Team(team)))
    }

    fn with_exec(exec: Exec) -> Self {
        Self {
            exec,
            layout: None,
            stencil: Stencil::default(),
            list: ListEval::default(),
            grid_list: None,
            min_parallel: crate::force::PAR_MIN_NODES,
            in_place: true,
            chains: true,
            times: PhaseTimes::default(),
        }
    }

    /// Splits scenes across threads only from this many nodes (default
    /// [`crate::force::PAR_MIN_NODES`]); 0 always splits, as tests of the split do.
    pub fn with_min_parallel(mut self, nodes: usize) -> Self {
        self.min_parallel = nodes;
        self
    }

    /// Whether [`Backend::eval_in_place`] runs where it can (the default) or
    /// always declines, so Euler steps and RK4's stages use a second buffer
    /// (for comparisons: the bits are the same either way).
    pub fn with_in_place(mut self, on: bool) -> Self {
        self.in_place = on;
        self
    }

    /// Whether [`Backend::eval_chain`] runs where it can (the default) or
    /// always declines, so multi-stage steps run their stages one by one
    /// (for comparisons: the bits are the same either way).
    pub fn with_chains(mut self, on: bool) -> Self {
        self.chains = on;
        self
    }

    /// Forces a layout instead of the fastest one for each model (for layout benchmarks).
    pub fn with_layout(mut self, layout: Option<Layout>) -> Self {
        self.layout = layout;
        self
    }

    /// The layout used for `model`.
    ///
    /// # Errors
    /// `LayoutNeedsGrid` when the stencil is forced on a spring list.
    pub fn layout_for(&self, model: &Model<T>) -> Result<Layout, BackendError> {
        let layout = self.layout.unwrap_or_else(|| Layout::best_for(model));
        match (&model.springs, layout) {
            (Springs::List(_), Layout::Stencil) => Err(BackendError::LayoutNeedsGrid { layout: "stencil" }),
            _ => Ok(layout),
        }
    }
}

impl<T: Real> Backend<T> for Cpu<T> {
    fn name(&self) -> &'static str {
        match self.exec {
            Exec::Serial => "serial",
            Exec::Team(_) => "threads",
        }
    }

    fn threads(&self) -> usize {
        self.exec.workers()
    }

    fn eval(&mut self, model: &Model<T>, active: &ActiveSet, x: &Vec3s<T>, v: &Vec3s<T>, update: &Update<T>) {
        // A forced stencil on a list model is refused when the backend is chosen; fall back here.
        let layout = self.layout_for(model).unwrap_or(Layout::Pairs);
        self.timed(active, 1, |cpu, tally| match (&model.springs, layout) {
            (Springs::Grid(g), Layout::Stencil) => {
                cpu.stencil.eval(&cpu.exec, model, g, active, x, v, update, tally, cpu.min_parallel)
            }
            (springs, layout) => {
                let mode = match layout {
                    Layout::Gather => ListMode::Gather,
                    Layout::Colored => ListMode::Colored,
                    _ => ListMode::Pairs,
                };
                let list = match springs {
                    Springs::List(l) => l,
                    Springs::Grid(g) => {
                        if cpu.grid_list.as_ref().is_none_or(|(ver, _)| *ver != model.version) {
                            cpu.grid_list = Some((model.version, g.to_list()));
                        }
                        &cpu.grid_list.as_ref().expect("just set").1
                    }
                };
                cpu.list.eval(&cpu.exec, mode, model, list, active, x, v, update, tally, cpu.min_parallel)
            }
        });
    }

    /// The stencil reads no row after handing it over (each spring is
    /// evaluated by its upper row); the spring lists gather from anywhere, so
    /// they decline.
    fn eval_in_place(
        &mut self,
        model: &Model<T>,
        active: &ActiveSet,
        x: &mut Vec3s<T>,
        v: &mut Vec3s<T>,
        update: &UpdateInPlace<T>,
    ) -> bool {
        let Springs::Grid(g) = &model.springs else { return false };
        if !self.in_place || self.layout_for(model) != Ok(Layout::Stencil) {
            return false;
        }
        self.timed(active, 1, |cpu, tally| {
            cpu.stencil.eval_in_place(&cpu.exec, model, g, active, x, v, update, tally, cpu.min_parallel)
        });
        true
    }

    /// The stencil runs a chain on one thread, where a scene is not split
    /// into bands: bands would each need the rows of their neighbours' stages.
    /// Elsewhere (threads on large grids, spring lists) the stages run one by one.
    fn eval_chain(
        &mut self,
        model: &Model<T>,
        active: &ActiveSet,
        x: &mut Vec3s<T>,
        v: &mut Vec3s<T>,
        chain: &Chain<T>,
    ) -> bool {
        let Springs::Grid(g) = &model.springs else { return false };
        let split = crate::force::stencil::bands(&self.exec, g, self.min_parallel) > 1;
        if !self.chains || split || self.layout_for(model) != Ok(Layout::Stencil) {
            return false;
        }
        self.timed(active, chain.stages as u64, |cpu, tally| {
            cpu.stencil.eval_chain(model, g, active, x, v, chain, tally)
        });
        true
    }

    fn pass(&mut self, ranges: &[Range<usize>], f: &Pass) {
        let start = Instant::now();
        let work = run_pass(&self.exec, ranges, f, self.min_parallel);
        self.times.add(PhaseTimes { force: Duration::ZERO, integrate: start.elapsed(), evals: 0, work });
    }

    fn tasks(&mut self, count: usize, f: &(dyn Fn(usize) + Sync)) {
        let start = Instant::now();
        self.exec.run(count, f);
        self.times.add(PhaseTimes { integrate: start.elapsed(), ..PhaseTimes::default() });
    }

    fn take_times(&mut self) -> PhaseTimes {
        std::mem::take(&mut self.times)
    }
}

impl<T: Real> Cpu<T> {
    /// Runs one force evaluation, timing it and splitting the time between
    /// forces and the updates the evaluation handed blocks to.
    fn timed(&mut self, active: &ActiveSet, evals: u64, eval: impl FnOnce(&mut Self, &SharedTally)) {
        if active.is_empty() {
            // Everything asleep or pinned: no force is needed.
            self.times.evals += evals;
            return;
        }
        let start = Instant::now();
        let tally = SharedTally::default();
        eval(self, &tally);
        let total = start.elapsed();
        let t = tally.total();
        // Updates ran on every worker at once; count their wall share.
        let integrate = Duration::from_nanos(t.update_ns / self.exec.workers() as u64).min(total);
        self.times.add(PhaseTimes { force: total - integrate, integrate, evals, work: t.work });
    }
}

/// Nodes per block of an element-wise pass.
const PASS_BLOCK: usize = 8192;

/// Calls `f` on blocks covering `ranges`, in parallel where worth it;
/// returns the work the blocks recorded.
pub(crate) fn run_pass(exec: &Exec, ranges: &[Range<usize>], f: &Pass, min_parallel: usize) -> Work {
    let chunks = Chunks::new(ranges, PASS_BLOCK);
    let tally = SharedTally::default();
    let go = |b: usize| {
        let mut block = Block::new(chunks.get(b));
        f(&mut block);
        let work = block.work();
        if work != Work::default() {
            tally.add(&crate::backend::Tally { update_ns: 0, work });
        }
    };
    let n: usize = ranges.iter().map(|r| r.len()).sum();
    if n < min_parallel {
        (0..chunks.count()).for_each(go)
    } else {
        exec.run(chunks.count(), &go)
    }
    tally.total().work
}
