//! Sums over blocks that give the same bits however the blocks were run:
//! each block's partial sums are kept with its first node and added in node
//! order, not in the order threads finished.

use std::sync::Mutex;

/// Per-block partial sums of `K` quantities, reduced in block order.
#[derive(Debug, Default)]
pub(crate) struct BlockSums<const K: usize> {
    parts: Mutex<Vec<(usize, [f64; K])>>,
}

impl<const K: usize> BlockSums<K> {
    /// Records the sums of the block starting at node `start`.
    pub fn push(&self, start: usize, sums: [f64; K]) {
        self.parts.lock().unwrap_or_else(|e| e.into_inner()).push((start, sums));
    }

    /// The totals, added in block order; clears the partials.
    pub fn take(&self) -> [f64; K] {
        let mut p = self.parts.lock().unwrap_or_else(|e| e.into_inner());
        p.sort_unstable_by_key(|e| e.0);
        let mut total = [0.0; K];
        for (_, s) in p.iter() {
            for (t, v) in total.iter_mut().zip(s) {
                *t += v;
            }
        }
        p.clear();
        total
    }
}
