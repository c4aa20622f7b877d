//! The interface integrators are written against, and the block hand-off.
//!
//! A backend evaluates accelerations and hands each finished block of nodes
//! to the integrator's update while that block is still in cache. It never
//! knows which integrator calls it; an integrator never knows which backend
//! runs it.

use std::marker::PhantomData;
use std::ops::Range;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Duration;

use crate::{ActiveSet, Model, Real, Vec3s};

/// A contiguous range of nodes handed to an update.
///
/// Only backends create blocks, and the blocks of one `eval` or `pass` call
/// never overlap; that is what makes [`Block::split`] sound.
#[derive(Debug)]
pub struct Block {
    range: Range<usize>,
    work: Work,
}

impl Block {
    /// Only backends make blocks, each node once per call.
    pub(crate) fn new(range: Range<usize>) -> Self {
        Self { range, work: Work::default() }
    }

    /// Records node-collider tests the update made on this block (the
    /// backend adds them to its [`Work`] once the update returns).
    pub fn add_contact_tests(&mut self, tests: u64) {
        self.work.collision_tests += tests;
    }

    /// Node-collider tests recorded so far.
    pub fn contact_tests(&self) -> u64 {
        self.work.collision_tests
    }

    /// Records work an element-wise pass did on this block: spring terms it
    /// evaluated and nodes it integrated (passes that stand in for a force
    /// evaluation, as in projective dynamics, count their own work).
    pub fn add_work(&mut self, springs_evaluated: u64, nodes_integrated: u64) {
        self.work.springs_evaluated += springs_evaluated;
        self.work.nodes_integrated += nodes_integrated;
    }

    /// Work recorded on this block.
    pub fn work(&self) -> Work {
        self.work
    }

    /// The nodes of this block.
    pub fn range(&self) -> Range<usize> {
        self.range.clone()
    }

    pub fn len(&self) -> usize {
        self.range.len()
    }

    pub fn is_empty(&self) -> bool {
        self.range.is_empty()
    }

    /// This block's slices of `N` distinct output fields.
    ///
    /// # Panics
    /// If two of `outs` are the same field, or the block is out of range
    /// (both are programming errors, not data errors).
    pub fn split<'b, T, const N: usize>(&'b mut self, outs: [&'b Out<'_, T>; N]) -> [[&'b mut [T]; 3]; N] {
        for i in 0..N {
            assert!(self.range.end <= outs[i].len, "block outside output field");
            for j in 0..i {
                assert!(outs[i].len == 0 || !std::ptr::eq(outs[i].ptr[0], outs[j].ptr[0]), "output field given twice");
            }
        }
        let r = self.range.clone();
        outs.map(|o| {
            // SAFETY: fields are distinct (checked above), blocks of one call are
            // disjoint (backend invariant), and the `&mut self` borrow keeps this
            // block from being split twice at once.
            o.ptr.map(|p| unsafe { std::slice::from_raw_parts_mut(p.add(r.start), r.len()) })
        })
    }
}

/// An output field that blocks write to in parallel, each its own node range.
pub struct Out<'a, T> {
    ptr: [*mut T; 3],
    len: usize,
    _field: PhantomData<&'a mut Vec3s<T>>,
}

// SAFETY: access goes through `Block::split`, which hands out disjoint ranges.
unsafe impl<T: Send> Send for Out<'_, T> {}
unsafe impl<T: Send> Sync for Out<'_, T> {}

impl<'a, T> Out<'a, T> {
    pub fn new(field: &'a mut Vec3s<T>) -> Self {
        let len = field.x.len();
        assert!(field.y.len() == len && field.z.len() == len);
        Self { ptr: [field.x.as_mut_ptr(), field.y.as_mut_ptr(), field.z.as_mut_ptr()], len, _field: PhantomData }
    }
}

/// What an integrator does with the accelerations of one finished block.
/// The slices are indexed from the block's first node.
pub type Update<'a, T> = dyn Fn(&mut Block, [&[T]; 3]) + Sync + 'a;

/// What an integrator does in place with one finished block: rewrites its
/// positions and velocities (the two mutable fields, indexed from the block's
/// first node; no other node may be touched) from its accelerations. The
/// block splits the integrator's own outputs, as in [`Update`].
pub type UpdateInPlace<'a, T> = dyn Fn(&mut Block, [&mut [T]; 3], [&mut [T]; 3], [&[T]; 3]) + Sync + 'a;

/// Most running sums a [`Chain`] may carry per node.
pub const MAX_CARRIED: usize = 2;

/// A step of several evaluations, each at a point the one before it made
/// (the stages of a Runge-Kutta step), which a backend may run as one pass
/// over the nodes: it evaluates stage `s` on a node's neighbourhood as soon
/// as stage `s - 1` has made the points there, so the stage points and the
/// running sums live for a few rows instead of streaming whole fields
/// through memory once a stage.
pub struct Chain<'a, T> {
    /// Evaluations, at least 2.
    pub stages: usize,
    /// Node fields kept from stage 0's update to the last one's (running
    /// sums), at most [`MAX_CARRIED`].
    pub carried: usize,
    /// Stage `rows.stage`'s update of one block of nodes.
    pub update: &'a (dyn Fn(&mut Block, ChainRows<'_, T>) + Sync + 'a),
}

/// One block's fields in a stage's update of a [`Chain`], indexed from the
/// block's first node.
pub struct ChainRows<'r, T> {
    pub stage: usize,
    /// The step's input positions and velocities; the last stage writes the
    /// step's result over them (earlier stages only read them).
    pub x: [&'r mut [T]; 3],
    pub v: [&'r mut [T]; 3],
    /// The point this stage evaluated at; `None` at stage 0, whose point is `(x, v)`.
    pub at: Option<[[&'r [T]; 3]; 2]>,
    /// Where the next stage evaluates, for this stage to write; `None` at the last stage.
    pub next: Option<[[&'r mut [T]; 3]; 2]>,
    /// The running sums, the first `Chain::carried` of them (the rest empty);
    /// stage 0 writes them before anything reads them.
    pub carried: [[&'r mut [T]; 3]; MAX_CARRIED],
    /// This stage's accelerations.
    pub a: [&'r [T]; 3],
}

/// An element-wise pass over blocks, with no force evaluation.
pub type Pass<'a> = dyn Fn(&mut Block) + Sync + 'a;

/// Work done, counted where it is done, so what a scene skips shows as numbers.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Work {
    /// Spring force evaluations (a layout that evaluates a spring from both ends counts it twice).
    pub springs_evaluated: u64,
    /// Nodes handed to integrator updates by force evaluations.
    pub nodes_integrated: u64,
    /// Node-collider tests made by the updates.
    pub collision_tests: u64,
}

impl Work {
    pub fn add(&mut self, other: Work) {
        self.springs_evaluated += other.springs_evaluated;
        self.nodes_integrated += other.nodes_integrated;
        self.collision_tests += other.collision_tests;
    }

    /// The mean per step over `steps` steps, rounded (zero for no steps).
    pub fn per_step(self, steps: u64) -> Work {
        let mean = |v: u64| if steps == 0 { 0 } else { (v as f64 / steps as f64).round() as u64 };
        Work {
            springs_evaluated: mean(self.springs_evaluated),
            nodes_integrated: mean(self.nodes_integrated),
            collision_tests: mean(self.collision_tests),
        }
    }
}

/// Time spent in each phase, and the work done, since the last `take`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PhaseTimes {
    /// Spring forces and accelerations.
    pub force: Duration,
    /// Integrator updates (the blocks handed back, and element-wise passes).
    pub integrate: Duration,
    /// Force evaluations.
    pub evals: u64,
    pub work: Work,
}

impl PhaseTimes {
    pub fn add(&mut self, other: PhaseTimes) {
        self.force += other.force;
        self.integrate += other.integrate;
        self.evals += other.evals;
        self.work.add(other.work);
    }
}

/// Work and update time counted by one task, added to a [`SharedTally`] once at its end.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Tally {
    pub update_ns: u64,
    pub work: Work,
}

impl Tally {
    /// Hands the active nodes of `range` to `update`, `acc` holding their
    /// accelerations from `range.start` on, and counts what was done.
    pub(crate) fn hand_over<T>(&mut self, update: &Update<T>, active: &ActiveSet, range: Range<usize>, acc: [&[T]; 3]) {
        let t = std::time::Instant::now();
        for sub in active.nodes_within(range.clone()) {
            let off = sub.start - range.start;
            let len = sub.len();
            let mut block = Block::new(sub);
            update(&mut block, acc.map(|c| &c[off..off + len]));
            self.work.nodes_integrated += len as u64;
            self.work.collision_tests += block.contact_tests();
        }
        self.update_ns += t.elapsed().as_nanos() as u64;
    }
}

/// Tallies of the tasks of one call, added from any thread.
#[derive(Debug, Default)]
pub(crate) struct SharedTally {
    update_ns: AtomicU64,
    springs: AtomicU64,
    nodes: AtomicU64,
    contacts: AtomicU64,
}

impl SharedTally {
    pub(crate) fn add(&self, t: &Tally) {
        self.update_ns.fetch_add(t.update_ns, Ordering::Relaxed);
        self.springs.fetch_add(t.work.springs_evaluated, Ordering::Relaxed);
        self.nodes.fetch_add(t.work.nodes_integrated, Ordering::Relaxed);
        self.contacts.fetch_add(t.work.collision_tests, Ordering::Relaxed);
    }

    pub(crate) fn add_springs(&self, springs: u64) {
        self.springs.fetch_add(springs, Ordering::Relaxed);
    }

    pub(crate) fn total(&self) -> Tally {
        Tally {
            update_ns: self.update_ns.load(Ordering::Relaxed),
            work: Work {
                springs_evaluated: self.springs.load(Ordering::Relaxed),
                nodes_integrated: self.nodes.load(Ordering::Relaxed),
                collision_tests: self.contacts.load(Ordering::Relaxed),
            },
        }
    }
}

/// A way of running force evaluations and element-wise passes.
pub trait Backend<T: Real>: Send {
    /// The backend's name as the CLI spells it.
    fn name(&self) -> &'static str;

    /// Worker threads used (1 for serial).
    fn threads(&self) -> usize;

    /// Evaluates accelerations at `(x, v)` for the nodes of `active` and calls
    /// `update` once per block of them; each active node is in exactly one
    /// block, other nodes in none (their state stays as it is).
    fn eval(&mut self, model: &Model<T>, active: &ActiveSet, x: &Vec3s<T>, v: &Vec3s<T>, update: &Update<T>);

    /// As [`Backend::eval`] at `(x, v)`, but `update` rewrites each block's
    /// `x` and `v` in place: the backend hands a block over only once no
    /// evaluation still reads its old values, so a step needs one state, not
    /// two. Returns false, having done nothing, where the backend cannot keep
    /// that promise for `model` (then use `eval` with a second state).
    fn eval_in_place(
        &mut self,
        _model: &Model<T>,
        _active: &ActiveSet,
        _x: &mut Vec3s<T>,
        _v: &mut Vec3s<T>,
        _update: &UpdateInPlace<T>,
    ) -> bool {
        false
    }

    /// Runs the stages of `chain` from `(x, v)` as one pass, the last
    /// stage's update writing the result over `(x, v)`. Nodes outside
    /// `active` keep their values in every stage's point. The bits are those
    /// of evaluating the stages one after the other with the same updates.
    /// Returns false, having done nothing, where the backend cannot (then run
    /// the stages one by one).
    fn eval_chain(
        &mut self,
        _model: &Model<T>,
        _active: &ActiveSet,
        _x: &mut Vec3s<T>,
        _v: &mut Vec3s<T>,
        _chain: &Chain<T>,
    ) -> bool {
        false
    }

    /// Calls `f` once per block of `ranges` (sorted, disjoint: node or spring indices).
    fn pass(&mut self, ranges: &[Range<usize>], f: &Pass);

    /// Runs `f(0..count)`: independent tasks (a sparse solve per body, say),
    /// concurrently where the backend has threads. Each task must give the
    /// same bits whichever thread runs it.
    fn tasks(&mut self, count: usize, f: &(dyn Fn(usize) + Sync)) {
        (0..count).for_each(f)
    }

    /// Phase times accumulated since the last call, and resets them.
    fn take_times(&mut self) -> PhaseTimes;
}
