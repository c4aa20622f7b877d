//! What a step works on: the nodes it integrates and the springs it evaluates.
//!
//! Pinned nodes never move and sleeping bodies are at rest, so a step leaves
//! them out entirely: the active set is a short list of index ranges (the free
//! nodes of awake bodies, and those bodies' springs), not a flag tested per
//! node. It changes only when a body falls asleep or wakes, so it is built
//! then and borrowed by every step in between.

use std::ops::Range;

use crate::{Model, Real, Vec3s};

/// Sorted, disjoint node and spring ranges of the awake bodies (pinned nodes excluded).
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct ActiveSet {
    nodes: Vec<Range<usize>>,
    springs: Vec<Range<usize>>,
    /// Pinned nodes of awake bodies: never integrated, but read by their springs.
    fixed: Vec<usize>,
    node_count: usize,
    spring_count: usize,
}

impl ActiveSet {
    /// Every body awake.
    pub fn all<T: Real>(model: &Model<T>) -> Self {
        Self::new(model, |_| true)
    }

    /// The bodies `awake(b)` says are awake.
    pub fn new<T: Real>(model: &Model<T>, awake: impl Fn(usize) -> bool) -> Self {
        let mut nodes: Vec<Range<usize>> = Vec::new();
        let mut springs: Vec<Range<usize>> = Vec::new();
        let mut fixed = Vec::new();
        for (b, body) in model.bodies.iter().enumerate() {
            if !awake(b) {
                continue;
            }
            let mut run: Option<usize> = None;
            for i in body.nodes.clone() {
                match (model.node_inv_mass[i] > T::ZERO, run) {
                    (true, None) => run = Some(i),
                    (false, Some(start)) => {
                        push_merged(&mut nodes, start..i);
                        run = None;
                    }
                    _ => {}
                }
                if model.node_inv_mass[i] <= T::ZERO {
                    fixed.push(i);
                }
            }
            if let Some(start) = run {
                push_merged(&mut nodes, start..body.nodes.end);
            }
            if !body.springs.is_empty() {
                push_merged(&mut springs, body.springs.clone());
            }
        }
        let node_count = nodes.iter().map(|r| r.len()).sum();
        let spring_count = springs.iter().map(|r| r.len()).sum();
        Self { nodes, springs, fixed, node_count, spring_count }
    }

    /// Free nodes of awake bodies, as sorted disjoint ranges.
    pub fn nodes(&self) -> &[Range<usize>] {
        &self.nodes
    }

    /// Springs of awake bodies, as sorted disjoint ranges of spring indices.
    pub fn springs(&self) -> &[Range<usize>] {
        &self.springs
    }

    /// Nodes integrated per update pass.
    pub fn node_count(&self) -> usize {
        self.node_count
    }

    /// Springs of awake bodies.
    pub fn spring_count(&self) -> usize {
        self.spring_count
    }

    /// Copies the pinned nodes' values from `from` into a stage field that a
    /// later evaluation reads (updates never write pinned nodes).
    pub fn hold_fixed<T: Copy>(&self, from: &Vec3s<T>, to: &mut Vec3s<T>) {
        for &i in &self.fixed {
            to.x[i] = from.x[i];
            to.y[i] = from.y[i];
            to.z[i] = from.z[i];
        }
    }

    /// Zeroes the pinned nodes' entries of a field that gathers read at neighbours.
    pub fn zero_fixed<T: Real>(&self, f: &mut Vec3s<T>) {
        for &i in &self.fixed {
            (f.x[i], f.y[i], f.z[i]) = (T::ZERO, T::ZERO, T::ZERO);
        }
    }

    /// Whether nothing needs stepping (every body asleep or pinned).
    pub fn is_empty(&self) -> bool {
        self.node_count == 0
    }

    /// The active parts of `block`, in order.
    pub fn nodes_within(&self, block: Range<usize>) -> impl Iterator<Item = Range<usize>> + '_ {
        let first = self.nodes.partition_point(|r| r.end <= block.start);
        self.nodes[first..]
            .iter()
            .take_while(move |r| r.start < block.end)
            .map(move |r| r.start.max(block.start)..r.end.min(block.end))
            .filter(|r| !r.is_empty())
    }
}

fn push_merged(ranges: &mut Vec<Range<usize>>, r: Range<usize>) {
    match ranges.last_mut() {
        Some(last) if last.end == r.start => last.end = r.end,
        _ => ranges.push(r),
    }
}

/// `ranges` cut into pieces of at most `size`, numbered without allocating
/// (tasks pick pieces by number).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Chunks<'a> {
    ranges: &'a [Range<usize>],
    size: usize,
    count: usize,
}

impl<'a> Chunks<'a> {
    pub(crate) fn new(ranges: &'a [Range<usize>], size: usize) -> Self {
        let count = ranges.iter().map(|r| r.len().div_ceil(size)).sum();
        Self { ranges, size, count }
    }

    pub(crate) fn count(&self) -> usize {
        self.count
    }

    /// Piece `i` (`i < count`). Walks the ranges: there are few (one per awake body).
    pub(crate) fn get(&self, mut i: usize) -> Range<usize> {
        for r in self.ranges {
            let pieces = r.len().div_ceil(self.size);
            if i < pieces {
                let start = r.start + i * self.size;
                return start..(start + self.size).min(r.end);
            }
            i -= pieces;
        }
        0..0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ClothSpec;

    #[test]
    fn pinned_corners_split_the_first_row() {
        let scene = ClothSpec::new(5, 3).build::<f64>().unwrap();
        let a = ActiveSet::all(&scene.model);
        assert_eq!(a.nodes(), &[1..4, 5..15]);
        assert_eq!(a.node_count(), 13);
        assert_eq!(a.fixed, vec![0, 4]);
        assert_eq!(a.springs().to_vec(), vec![0..scene.model.spring_count()]);
        assert_eq!(a.nodes_within(3..7).collect::<Vec<_>>(), vec![3..4, 5..7]);
        assert!(ActiveSet::new(&scene.model, |_| false).is_empty());
    }

    #[test]
    fn chunks_cover_each_range() {
        let ranges = [0..5, 10..13, 20..21];
        let c = Chunks::new(&ranges, 2);
        assert_eq!(c.count(), 3 + 2 + 1);
        let all: Vec<_> = (0..c.count()).map(|i| c.get(i)).collect();
        assert_eq!(all, vec![0..2, 2..4, 4..5, 10..12, 12..13, 20..21]);
    }
}
