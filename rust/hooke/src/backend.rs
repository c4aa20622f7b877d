//! The interface integrators are written against, and the block hand-off.
//!
//! A backend evaluates accelerations and hands each finished block of nodes
//! to the integrator's update while that block is still in cache. It never
//! knows which integrator calls it; an integrator never knows which backend
//! runs it.

use std::marker::PhantomData;
use std::ops::Range;
use std::time::Duration;

use crate::{Model, Real, Vec3s};

/// A contiguous range of nodes handed to an update.
///
/// Only backends create blocks, and the blocks of one `eval` or `pass` call
/// never overlap; that is what makes [`Block::split`] sound.
#[derive(Debug)]
pub struct Block {
    range: Range<usize>,
}

impl Block {
    /// Only backends make blocks, each node once per call.
    pub(crate) fn new(range: Range<usize>) -> Self {
        Self { range }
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

/// An element-wise pass over blocks, with no force evaluation.
pub type Pass<'a> = dyn Fn(&mut Block) + Sync + 'a;

/// Time spent in each phase since the last `take`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PhaseTimes {
    /// Spring forces and accelerations.
    pub force: Duration,
    /// Integrator updates (the blocks handed back, and element-wise passes).
    pub integrate: Duration,
    /// Force evaluations.
    pub evals: u64,
}

impl PhaseTimes {
    pub fn add(&mut self, other: PhaseTimes) {
        self.force += other.force;
        self.integrate += other.integrate;
        self.evals += other.evals;
    }
}

/// A way of running force evaluations and element-wise passes.
pub trait Backend<T: Real>: Send {
    /// The backend's name as the CLI spells it.
    fn name(&self) -> &'static str;

    /// Worker threads used (1 for serial).
    fn threads(&self) -> usize;

    /// Evaluates accelerations at `(x, v)` and calls `update` once per node block.
    ///
    /// Every node is in exactly one block; pinned nodes get zero acceleration.
    fn eval(&mut self, model: &Model<T>, x: &Vec3s<T>, v: &Vec3s<T>, update: &Update<T>);

    /// Calls `f` once per block of `0..n`.
    fn pass(&mut self, n: usize, f: &Pass);

    /// Phase times accumulated since the last call, and resets them.
    fn take_times(&mut self) -> PhaseTimes;
}
