//! The cloth stencil: six spring families of a regular grid, evaluated row by row.
//!
//! Row `j` computes its horizontal springs and the springs going down to rows
//! `j+1` and `j+2`; the down springs of the two rows above are kept in rolling
//! buffers, so each spring is evaluated once (a thread's band recomputes the
//! two rows above it). Buffers are zero-padded so the per-node sum has no
//! branches and vectorises; its order is fixed, so any band split gives the
//! same bits.

use std::cell::RefCell;
use std::ops::Range;
use std::sync::{Mutex, MutexGuard};

use super::{BLOCK_NODES, Terms, accel, specialised, spring_forces_into};
use crate::backend::{Block, Chain, ChainRows, MAX_CARRIED, Out, SharedTally, Tally, Update, UpdateInPlace};
use crate::exec::Exec;
use crate::model::GridSprings;
use crate::simd::multiversion;
use crate::{ActiveSet, Model, Real, Vec3s};

/// Bands per worker thread: a few, so a slow core does not hold the others up
/// (each band recomputes two rows above it, 2·bands/h extra work).
const BANDS_PER_WORKER: usize = 1;

/// Rolling per-row spring buffers of one band.
#[derive(Default)]
pub(crate) struct RowScratch<T> {
    /// (i)-(i+1) at `[i+1]`, zero at 0 and w.
    pub(super) h: Vec3s<T>,
    /// (i)-(i+2) at `[i+2]`, zero at 0, 1, w, w+1.
    pub(super) bh: Vec3s<T>,
    /// (i,j)-(i,j+1) at `[i]`, by row parity.
    pub(super) v: [Vec3s<T>; 2],
    /// (i,j)-(i+1,j+1) at `[i+1]`, by row parity.
    pub(super) d: [Vec3s<T>; 2],
    /// (i+1,j)-(i,j+1) at `[i+1]`, by row parity.
    pub(super) a: [Vec3s<T>; 2],
    /// (i,j)-(i,j+2) at `[i]`, by row mod 3.
    pub(super) bv: [Vec3s<T>; 3],
    /// Accelerations of the block being filled.
    pub(super) acc: Vec3s<T>,
    w: usize,
    /// Which kernel's buffer conventions the buffers hold (they differ in padding).
    kernel: u8,
}

impl<T: Real> RowScratch<T> {
    fn fit(&mut self, w: usize, block_rows: usize, kernel: u8) {
        if self.w == w && self.acc.len() == w * block_rows && self.kernel == kernel {
            return;
        }
        self.w = w;
        self.kernel = kernel;
        self.h = Vec3s::zeros(w + 1);
        self.bh = Vec3s::zeros(w + 2);
        self.v = [Vec3s::zeros(w), Vec3s::zeros(w)];
        self.d = [Vec3s::zeros(w + 1), Vec3s::zeros(w + 1)];
        self.a = [Vec3s::zeros(w + 1), Vec3s::zeros(w + 1)];
        self.bv = [Vec3s::zeros(w), Vec3s::zeros(w), Vec3s::zeros(w)];
        self.acc = Vec3s::zeros(w * block_rows);
    }
}

/// The stencil evaluator: per-band scratch, reused across steps.
#[derive(Default)]
pub(crate) struct Stencil<T> {
    scratch: Vec<Mutex<RowScratch<T>>>,
    held: Vec<Mutex<Held<T>>>,
    chain: ChainScratch<T>,
}

/// Rows a band hands over only after every band has finished (in place): the
/// two at each inner band edge, which the neighbouring band still reads.
#[derive(Default)]
pub(crate) struct Held<T> {
    /// The rows, at most two at the band's top then two at its bottom.
    rows: [Range<usize>; 2],
    /// Their accelerations, `2 w` slots per edge.
    acc: Vec3s<T>,
}

impl<T: Real> Held<T> {
    fn fit(&mut self, w: usize, band: Range<usize>, first: bool, last: bool) {
        if self.acc.len() != 4 * w {
            self.acc = Vec3s::zeros(4 * w);
        }
        let top = if first { band.start..band.start } else { band.start..(band.start + 2).min(band.end) };
        let bottom = if last { band.end..band.end } else { band.end.saturating_sub(2).max(top.end)..band.end };
        self.rows = [top, bottom];
    }
}

/// Where each row of a field starts: the whole grid (row `j` at `j w`), or a
/// ring of rows (row `j` at slot `j % ring`).
#[derive(Clone, Copy)]
pub(super) struct RowIndex {
    w: usize,
    /// Rows in the ring; 0 for the whole grid.
    ring: usize,
}

impl RowIndex {
    /// Where row `j` starts.
    #[inline(always)]
    pub(super) fn base(self, j: usize) -> usize {
        if self.ring == 0 { j * self.w } else { j % self.ring * self.w }
    }
}

/// A stage's positions and velocities as the kernels read them.
pub(super) struct Source<'a, T> {
    pub x: &'a Vec3s<T>,
    pub v: &'a Vec3s<T>,
    pub rows: RowIndex,
}

// Not derived: a derive would ask `T: Copy` of the referenced fields.
impl<T> Clone for Source<'_, T> {
    fn clone(&self) -> Self {
        *self
    }
}

impl<T> Copy for Source<'_, T> {}

impl<'a, T> Source<'a, T> {
    pub(super) fn grid(x: &'a Vec3s<T>, v: &'a Vec3s<T>, w: usize) -> Self {
        Source { x, v, rows: RowIndex { w, ring: 0 } }
    }

    fn in_ring(x: &'a Vec3s<T>, v: &'a Vec3s<T>, w: usize, ring: usize) -> Self {
        Source { x, v, rows: RowIndex { w, ring } }
    }

    /// Where row `j` starts in `x` and `v`.
    #[inline(always)]
    pub(super) fn base(&self, j: usize) -> usize {
        self.rows.base(j)
    }
}

/// One kernel's rows of a chain stage: the accelerations of `rows` at `src`
/// into the stage's scratch `acc` from slot 0, the stage's earlier rows
/// having gone through the same scratch in order from row 0.
pub(super) type StageRows<T> = fn(&Model<T>, &GridSprings<T>, Terms, Source<'_, T>, Range<usize>, &mut RowScratch<T>);

/// The fastest kernel's [`StageRows`] for `T` on this CPU, and its buffer convention.
fn stage_kernel<T: Real>() -> (u8, StageRows<T>) {
    #[cfg(target_arch = "x86_64")]
    if super::stencil_avx512::applies::<T>() {
        return (2, super::stencil_avx512::stage_rows::<T>);
    }
    #[cfg(target_arch = "aarch64")]
    if super::stencil_neon::applies::<T>() {
        return (3, super::stencil_neon::stage_rows::<T>);
    }
    (1, stage_rows::<T>)
}

/// A chain's buffers: each stage's rolling buffers, the rings of the stage
/// points and the running sums, for blocks of `block` rows.
///
/// At tick `t` stage `s` takes rows `t b - 2 s .. (t + 1) b - 2 s`, having
/// stage `s - 1`'s points up to two rows past them; so a point ring holds
/// `b + 2` rows (row `j` at slot `j % (b + 2)`), and a sum, alive from stage
/// 0 to the last, `b + 2 (stages - 1)`.
#[derive(Default)]
pub(crate) struct ChainScratch<T> {
    rows: Vec<RowScratch<T>>,
    /// Stage `s + 1`'s point (positions, velocities).
    points: Vec<[Vec3s<T>; 2]>,
    carried: [Vec3s<T>; MAX_CARRIED],
}

/// Ring rows of a chain's points and of its sums, for blocks of `block` rows.
fn chain_rings(block: usize, stages: usize) -> (usize, usize) {
    (block + 2, block + 2 * (stages - 1))
}

impl<T: Real> ChainScratch<T> {
    fn fit(&mut self, w: usize, block: usize, stages: usize, carried: usize, kernel: u8) {
        let (point_rows, sum_rows) = chain_rings(block, stages);
        self.rows.resize_with(stages, RowScratch::default);
        for r in &mut self.rows {
            r.fit(w, block, kernel);
        }
        self.points.resize_with(stages - 1, Default::default);
        for p in self.points.iter_mut().flatten() {
            if p.len() != point_rows * w {
                *p = Vec3s::zeros(point_rows * w);
            }
        }
        for (k, c) in self.carried.iter_mut().enumerate() {
            let want = if k < carried { sum_rows * w } else { 0 };
            if c.len() != want {
                *c = Vec3s::zeros(want);
            }
        }
    }
}

impl<T: Real> Stencil<T> {
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn eval(
        &mut self,
        exec: &Exec,
        model: &Model<T>,
        g: &GridSprings<T>,
        active: &ActiveSet,
        x: &Vec3s<T>,
        v: &Vec3s<T>,
        update: &Update<T>,
        tally: &SharedTally,
        min_parallel: usize,
    ) {
        self.run(exec, model, g, active, x, v, update, tally, min_parallel, false);
    }

    /// The evaluation with each block's `x` and `v` rewritten in place by
    /// `update`. Row `j` reads rows `j..j+3` only, so once a block's rows are
    /// done nothing in its band reads them again; bands hold back the two rows
    /// at each inner edge (their neighbour reads them) until all have finished.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn eval_in_place(
        &mut self,
        exec: &Exec,
        model: &Model<T>,
        g: &GridSprings<T>,
        active: &ActiveSet,
        x: &mut Vec3s<T>,
        v: &mut Vec3s<T>,
        update: &UpdateInPlace<T>,
        tally: &SharedTally,
        min_parallel: usize,
    ) {
        let (xp, vp): (*mut Vec3s<T>, *mut Vec3s<T>) = (x, v);
        // SAFETY: `xo`/`vo` write a block's nodes only when it is handed over,
        // and from then on the kernels never read those nodes (see above), so
        // no node is read through `xr`/`vr` after it is written; blocks are
        // disjoint, as in `eval`. The fields' lengths stay fixed throughout.
        let (xo, vo) = unsafe { (Out::new(&mut *xp), Out::new(&mut *vp)) };
        let (xr, vr) = unsafe { (&*xp, &*vp) };
        let rewrite = |b: &mut Block, a: [&[T]; 3]| {
            // The update gets its own block over the same nodes for its outputs:
            // `xo`/`vo` are this function's, so it cannot split them twice.
            let mut own = Block::new(b.range());
            let [xs, vs] = b.split([&xo, &vo]);
            update(&mut own, xs, vs, a);
            b.add_contact_tests(own.contact_tests());
        };
        self.run(exec, model, g, active, xr, vr, &rewrite, tally, min_parallel, true);
    }

    /// Runs `chain` on the calling thread as one wavefront over the rows:
    /// at each tick every stage takes the next block of rows, stage `s` two
    /// rows behind stage `s - 1`, whose points there (and two rows further)
    /// are then made. Each stage's rows go through its kernel in order from
    /// row 0, as in a band of one evaluation, so the accelerations have the
    /// bits of the stages run one by one. Stages run in order within a tick,
    /// so the last one writes its rows over the state after stage 0 and the
    /// other stages' updates have read them (stage 0 reads two rows past its
    /// block; the last stage writes `2 (stages - 1)` rows behind it).
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn eval_chain(
        &mut self,
        model: &Model<T>,
        g: &GridSprings<T>,
        active: &ActiveSet,
        x: &mut Vec3s<T>,
        v: &mut Vec3s<T>,
        chain: &Chain<T>,
        tally: &SharedTally,
    ) {
        let (w, h, stages) = (g.w, g.h, chain.stages);
        assert!(
            stages >= 2 && chain.carried <= MAX_CARRIED,
            "a chain has 2 stages or more, at most {MAX_CARRIED} sums"
        );
        let terms = Terms::of(model);
        let (kernel, stage_rows) = stage_kernel::<T>();
        let block = (BLOCK_NODES / w).max(1);
        let (point_rows, sum_rows) = chain_rings(block, stages);
        self.chain.fit(w, block, stages, chain.carried, kernel);
        let ChainScratch { rows, points, carried } = &mut self.chain;
        let (xp, vp): (*mut Vec3s<T>, *mut Vec3s<T>) = (x, v);
        // SAFETY: the last stage writes a row through `xo`/`vo` only after
        // every read of it through `xr`/`vr` (see above); the fields' lengths
        // stay fixed throughout.
        let (xo, vo) = unsafe { (Out::new(&mut *xp), Out::new(&mut *vp)) };
        let (xr, vr) = unsafe { (&*xp, &*vp) };
        let mut t = Tally::default();
        let ticks = (h + 2 * (stages - 1)).div_ceil(block);
        for tick in 0..ticks {
            for (s, scratch) in rows.iter_mut().enumerate() {
                let rows_at = |k: usize| (k * block).saturating_sub(2 * s).min(h);
                let (lo, hi) = (rows_at(tick), rows_at(tick + 1));
                if lo == hi {
                    continue;
                }
                let (done, ahead) = points.split_at_mut(s);
                let src = match done.last() {
                    None => Source::grid(xr, vr, w),
                    Some([px, pv]) => Source::in_ring(px, pv, w, point_rows),
                };
                stage_rows(model, g, terms, src, lo..hi, scratch);
                let acc = &scratch.acc;
                let mut next = ahead.first_mut();
                let start = std::time::Instant::now();
                // Runs of rows whose ring slots do not wrap.
                let mut j0 = lo;
                while j0 < hi {
                    let j1 = hi.min(j0 + point_rows - j0 % point_rows).min(j0 + sum_rows - j0 % sum_rows);
                    let (at, sum_at) = (j0 % point_rows * w, j0 % sum_rows * w);
                    let run = j0 * w..j1 * w;
                    if let Some([nx, nv]) = next.as_deref_mut() {
                        // Nodes the updates skip (pinned) keep their state in the next point.
                        hold_outside(active, run.clone(), [xr, vr], [nx, nv], at);
                    }
                    for nodes in active.nodes_within(run.clone()) {
                        let (col, len) = (nodes.start - run.start, nodes.len());
                        let mut outer = Block::new(nodes.clone());
                        let [xs, vs] = outer.split([&xo, &vo]);
                        let here = at + col..at + col + len;
                        let next = next.as_deref_mut().map(|[nx, nv]| [sub(nx, here.clone()), sub(nv, here.clone())]);
                        let sum = sum_at + col..sum_at + col + len;
                        let carried = carried
                            .each_mut()
                            .map(|c| if c.is_empty() { [&mut [][..], &mut [], &mut []] } else { sub(c, sum.clone()) });
                        let a = (j0 - lo) * w + col;
                        let mut own = Block::new(nodes);
                        (chain.update)(
                            &mut own,
                            ChainRows {
                                stage: s,
                                x: xs,
                                v: vs,
                                at: done.last().map(|[px, pv]| [row(px, 0, here.clone()), row(pv, 0, here.clone())]),
                                next,
                                carried,
                                a: row(acc, 0, a..a + len),
                            },
                        );
                        t.work.nodes_integrated += len as u64;
                        t.work.collision_tests += own.contact_tests();
                    }
                    j0 = j1;
                }
                t.update_ns += start.elapsed().as_nanos() as u64;
            }
        }
        t.work.springs_evaluated = stages as u64 * springs_in(g, 0..h, terms.bending);
        tally.add(&t);
    }

    #[allow(clippy::too_many_arguments)]
    fn run(
        &mut self,
        exec: &Exec,
        model: &Model<T>,
        g: &GridSprings<T>,
        active: &ActiveSet,
        x: &Vec3s<T>,
        v: &Vec3s<T>,
        update: &Update<T>,
        tally: &SharedTally,
        min_parallel: usize,
        in_place: bool,
    ) {
        let bands = bands(exec, g, min_parallel);
        while self.scratch.len() < bands {
            self.scratch.push(Mutex::default());
        }
        let hold = in_place && bands > 1;
        if hold {
            while self.held.len() < bands {
                self.held.push(Mutex::default());
            }
        }
        let block_rows = (BLOCK_NODES / g.w).max(1);
        let terms = Terms::of(model);
        let (scratch, held) = (&self.scratch, &self.held);
        let band_rows_of = |band: usize| g.h * band / bands..g.h * (band + 1) / bands;
        exec.run(bands, &|band| {
            let rows = band_rows_of(band);
            let mut s = scratch[band].lock().unwrap_or_else(|e| e.into_inner());
            let held = hold.then(|| {
                let mut h = held[band].lock().unwrap_or_else(|e| e.into_inner());
                h.fit(g.w, rows.clone(), band == 0, band + 1 == bands);
                h
            });
            let b = Band { model, g, active, x, v, rows, block_rows, update, held: held.map(RefCell::new) };
            #[cfg(target_arch = "x86_64")]
            let t = if super::stencil_avx512::applies::<T>() {
                s.fit(g.w, block_rows, 2);
                super::stencil_avx512::band(&b, &mut s, terms)
            } else {
                s.fit(g.w, block_rows, 1);
                band_rows(&b, &mut s, terms)
            };
            #[cfg(target_arch = "aarch64")]
            let t = if super::stencil_neon::applies::<T>() {
                s.fit(g.w, block_rows, 3);
                super::stencil_neon::band(&b, &mut s, terms)
            } else {
                s.fit(g.w, block_rows, 1);
                band_rows(&b, &mut s, terms)
            };
            #[cfg(not(any(target_arch = "x86_64", target_arch = "aarch64")))]
            s.fit(g.w, block_rows, 1);
            #[cfg(not(any(target_arch = "x86_64", target_arch = "aarch64")))]
            let t = band_rows(&b, &mut s, terms);
            tally.add(&t);
        });
        if hold {
            // Every band has finished reading: hand over the rows held back.
            let mut t = Tally::default();
            for h in &self.held[..bands] {
                let h = h.lock().unwrap_or_else(|e| e.into_inner());
                for (e, rows) in h.rows.iter().enumerate() {
                    let off = 2 * g.w * e;
                    let len = rows.len() * g.w;
                    let acc = h.acc.components().map(|c| &c[off..off + len]);
                    t.hand_over(update, active, rows.start * g.w..rows.end * g.w, acc);
                }
            }
            tally.add(&t);
        }
    }
}

/// Bands a grid is split into: one below `min_parallel` nodes, else a few per worker.
pub(crate) fn bands<T>(exec: &Exec, g: &GridSprings<T>, min_parallel: usize) -> usize {
    if g.w * g.h < min_parallel { 1 } else { (exec.workers() * BANDS_PER_WORKER).min(g.h) }
}

/// One band's work: what it reads, which rows, and whom it hands finished blocks to.
pub(super) struct Band<'a, T> {
    pub model: &'a Model<T>,
    pub g: &'a GridSprings<T>,
    pub x: &'a Vec3s<T>,
    pub v: &'a Vec3s<T>,
    pub active: &'a ActiveSet,
    pub rows: Range<usize>,
    /// Rows per block handed to `update`.
    pub block_rows: usize,
    pub update: &'a Update<'a, T>,
    /// In place on several bands: where the rows at the inner edges wait.
    pub held: Option<RefCell<MutexGuard<'a, Held<T>>>>,
}

impl<T: Real> Band<'_, T> {
    /// After row `j`: whether the block that started at `block_start` is full.
    pub(super) fn block_done(&self, block_start: usize, j: usize) -> bool {
        j + 1 - block_start == self.block_rows || j + 1 == self.rows.end
    }

    /// Hands the active nodes of rows `block_start..=j` (their accelerations
    /// first in `acc`) to the update, keeping back the rows `held` names.
    pub(super) fn hand_off(&self, block_start: usize, j: usize, acc: [&[T]; 3], tally: &mut Tally) {
        let w = self.g.w;
        let block = block_start..j + 1;
        let Some(held) = &self.held else {
            tally.hand_over(self.update, self.active, block.start * w..block.end * w, acc);
            return;
        };
        let mut held = held.borrow_mut();
        let Held { rows: edges, acc: kept } = &mut **held;
        let mut now = block.clone();
        for (e, rows) in edges.iter().enumerate() {
            let keep = rows.start.max(block.start)..rows.end.min(block.end);
            if keep.is_empty() {
                continue;
            }
            let (from, to) = ((keep.start - block.start) * w, 2 * w * e + (keep.start - rows.start) * w);
            for (dst, src) in kept.components_mut().into_iter().zip(acc) {
                dst[to..to + keep.len() * w].copy_from_slice(&src[from..from + keep.len() * w]);
            }
            // Held rows sit at the band's ends, so what is left stays one range.
            if keep.start == now.start {
                now.start = keep.end.min(now.end);
            } else {
                now.end = keep.start;
            }
        }
        if !now.is_empty() {
            let off = (now.start - block.start) * w;
            let acc = acc.map(|c| &c[off..]);
            tally.hand_over(self.update, self.active, now.start * w..now.end * w, acc);
        }
    }

    /// Springs a band evaluates, counting the rows above it that it recomputes.
    pub(super) fn springs_evaluated(&self, bending: bool) -> u64 {
        springs_in(self.g, self.rows.clone(), bending)
    }
}

/// Springs evaluated for `rows`, counting the down springs of the two rows
/// above them that a band recomputes.
fn springs_in<T>(g: &GridSprings<T>, rows: Range<usize>, bending: bool) -> u64 {
    let (w, h) = (g.w, g.h);
    let down = |j: usize| if j + 1 < h { w + 2 * (w - 1) } else { 0 };
    let down_bend = |j: usize| if bending && j + 2 < h { w } else { 0 };
    let across = (w - 1) + if bending { w.saturating_sub(2) } else { 0 };
    let r0 = rows.start;
    let mut n = 0;
    if r0 >= 1 {
        n += down(r0 - 1) + down_bend(r0 - 1);
    }
    if r0 >= 2 {
        n += down_bend(r0 - 2);
    }
    for j in rows {
        n += across + down(j) + down_bend(j);
    }
    n as u64
}

/// Copies the nodes of `row` outside `active` from `from` into `to` from slot `at`.
fn hold_outside<T: Real>(
    active: &ActiveSet,
    row: Range<usize>,
    from: [&Vec3s<T>; 2],
    to: [&mut Vec3s<T>; 2],
    at: usize,
) {
    let mut next = row.start;
    let gaps = active.nodes_within(row.clone()).map(|r| (r.start, r.end)).chain([(row.end, row.end)]);
    let [tx, tv] = to;
    for (start, end) in gaps {
        for (src, dst) in [(from[0], &mut *tx), (from[1], &mut *tv)] {
            for (d, s) in dst.components_mut().into_iter().zip(src.components()) {
                d[at + next - row.start..at + start - row.start].copy_from_slice(&s[next..start]);
            }
        }
        next = end;
    }
}

/// Columns `cols` of the row starting at `base`.
fn row<T>(f: &Vec3s<T>, base: usize, cols: Range<usize>) -> [&[T]; 3] {
    let r = base + cols.start..base + cols.end;
    [&f.x[r.clone()], &f.y[r.clone()], &f.z[r]]
}

fn sub<T>(f: &mut Vec3s<T>, r: Range<usize>) -> [&mut [T]; 3] {
    [&mut f.x[r.clone()], &mut f.y[r.clone()], &mut f.z[r]]
}

fn comp<T>(f: &Vec3s<T>, c: usize) -> &[T] {
    match c {
        0 => &f.x,
        1 => &f.y,
        _ => &f.z,
    }
}

fn zero<T: Real>(f: &mut Vec3s<T>) {
    for c in f.components_mut() {
        c.fill(T::ZERO);
    }
}

multiversion! {
    /// Runs one band of rows, counting into `t`.
    fn band_rows_into<T: Real, const DAMP: bool, const BEND: bool, const GRAV: bool>(
        b: &Band<T>,
        s: &mut RowScratch<T>,
        t: &mut Tally,
    ) => band_body
}

/// Runs one band of rows with the kernel for `terms`.
fn band_rows<T: Real>(b: &Band<T>, s: &mut RowScratch<T>, terms: Terms) -> Tally {
    let mut t = Tally::default();
    specialised!(terms, band_rows_into::<T>(b, s, &mut t));
    t.work.springs_evaluated = b.springs_evaluated(terms.bending);
    t
}

/// Down springs of row `j` into the slots for `j` (zero where the rows below do not exist).
#[inline(always)]
fn down_springs<T: Real, const DAMP: bool, const BEND: bool>(
    g: &GridSprings<T>,
    src: Source<T>,
    s: &mut RowScratch<T>,
    j: usize,
    bend_only: bool,
) {
    let (w, h) = (g.w, g.h);
    let (p2, p3) = (j % 2, j % 3);
    let (x, v) = (src.x, src.v);
    let (b0, b1, b2) = (src.base(j), src.base(j + 1), src.base(j + 2));
    if !bend_only {
        if j + 1 < h {
            let all = 0..w;
            spring_forces_into::<T, DAMP>(
                row(x, b0, all.clone()),
                row(x, b1, all.clone()),
                row(v, b0, all.clone()),
                row(v, b1, all.clone()),
                g.structural,
                sub(&mut s.v[p2], 0..w),
            );
            spring_forces_into::<T, DAMP>(
                row(x, b0, 0..w - 1),
                row(x, b1, 1..w),
                row(v, b0, 0..w - 1),
                row(v, b1, 1..w),
                g.shear,
                sub(&mut s.d[p2], 1..w),
            );
            spring_forces_into::<T, DAMP>(
                row(x, b0, 1..w),
                row(x, b1, 0..w - 1),
                row(v, b0, 1..w),
                row(v, b1, 0..w - 1),
                g.shear,
                sub(&mut s.a[p2], 1..w),
            );
        } else {
            zero(&mut s.v[p2]);
            zero(&mut s.d[p2]);
            zero(&mut s.a[p2]);
        }
    }
    if !BEND {
        // No bending springs: their buffers stay zero (and are not summed).
    } else if j + 2 < h {
        let all = 0..w;
        spring_forces_into::<T, DAMP>(
            row(x, b0, all.clone()),
            row(x, b2, all.clone()),
            row(v, b0, all.clone()),
            row(v, b2, all),
            g.bending,
            sub(&mut s.bv[p3], 0..w),
        );
    } else {
        zero(&mut s.bv[p3]);
    }
}

#[inline(always)]
fn band_body<T: Real, const DAMP: bool, const BEND: bool, const GRAV: bool>(
    b: &Band<T>,
    s: &mut RowScratch<T>,
    t: &mut Tally,
) {
    let (model, g, rows) = (b.model, b.g, b.rows.clone());
    let src = Source::grid(b.x, b.v, g.w);
    let r0 = rows.start;
    prime::<T, DAMP, BEND>(g, src, s, r0);
    let mut block_start = r0;
    for j in rows.clone() {
        row_body::<T, DAMP, BEND, GRAV>(model, g, src, s, j, (j - block_start) * g.w);
        if b.block_done(block_start, j) {
            b.hand_off(block_start, j, s.acc.components(), t);
            block_start = j + 1;
        }
    }
}

/// Primes the rolling buffers with the two rows above row `r0` (zero above the grid).
#[inline(always)]
fn prime<T: Real, const DAMP: bool, const BEND: bool>(
    g: &GridSprings<T>,
    src: Source<T>,
    s: &mut RowScratch<T>,
    r0: usize,
) {
    if r0 >= 1 {
        down_springs::<T, DAMP, BEND>(g, src, s, r0 - 1, false);
    } else {
        zero(&mut s.v[1]);
        zero(&mut s.d[1]);
        zero(&mut s.a[1]);
        zero(&mut s.bv[2]);
    }
    if r0 >= 2 {
        down_springs::<T, DAMP, BEND>(g, src, s, r0 - 2, true);
    } else {
        zero(&mut s.bv[(r0 + 1) % 3]);
    }
}

multiversion! {
    /// Rows of a chain stage: their accelerations into `s.acc` from slot 0,
    /// the stage's earlier rows having gone through `s` in order from row 0.
    fn stage_rows_into<T: Real, const DAMP: bool, const BEND: bool, const GRAV: bool>(
        model: &Model<T>,
        g: &GridSprings<T>,
        src: Source<T>,
        s: &mut RowScratch<T>,
        rows: Range<usize>,
    ) => stage_rows_body
}

#[inline(always)]
fn stage_rows_body<T: Real, const DAMP: bool, const BEND: bool, const GRAV: bool>(
    model: &Model<T>,
    g: &GridSprings<T>,
    src: Source<T>,
    s: &mut RowScratch<T>,
    rows: Range<usize>,
) {
    for j in rows.clone() {
        if j == 0 {
            prime::<T, DAMP, BEND>(g, src, s, 0);
        }
        row_body::<T, DAMP, BEND, GRAV>(model, g, src, s, j, (j - rows.start) * g.w);
    }
}

/// The portable kernel's [`StageRows`].
fn stage_rows<T: Real>(
    model: &Model<T>,
    g: &GridSprings<T>,
    terms: Terms,
    src: Source<T>,
    rows: Range<usize>,
    s: &mut RowScratch<T>,
) {
    specialised!(terms, stage_rows_into::<T>(model, g, src, s, rows));
}

/// Row `j`'s springs, and its accelerations into `s.acc` from `off`.
#[inline(always)]
fn row_body<T: Real, const DAMP: bool, const BEND: bool, const GRAV: bool>(
    model: &Model<T>,
    g: &GridSprings<T>,
    src: Source<T>,
    s: &mut RowScratch<T>,
    j: usize,
    off: usize,
) {
    let w = g.w;
    let (x, v, b0) = (src.x, src.v, src.base(j));
    spring_forces_into::<T, DAMP>(
        row(x, b0, 0..w - 1),
        row(x, b0, 1..w),
        row(v, b0, 0..w - 1),
        row(v, b0, 1..w),
        g.structural,
        sub(&mut s.h, 1..w),
    );
    if BEND && w > 2 {
        spring_forces_into::<T, DAMP>(
            row(x, b0, 0..w - 2),
            row(x, b0, 2..w),
            row(v, b0, 0..w - 2),
            row(v, b0, 2..w),
            g.bending,
            sub(&mut s.bh, 2..w),
        );
    }
    down_springs::<T, DAMP, BEND>(g, src, s, j, false);
    let (cur, prev) = (j % 2, (j + 1) % 2);
    let (bcur, bprev) = (j % 3, (j + 1) % 3);
    let inv_m = &model.node_inv_mass[j * w..(j + 1) * w];
    for c in 0..3 {
        let (hh, bh) = (comp(&s.h, c), comp(&s.bh, c));
        let (vc, vp) = (comp(&s.v[cur], c), comp(&s.v[prev], c));
        let (dc, dp) = (comp(&s.d[cur], c), comp(&s.d[prev], c));
        let (ac, ap) = (comp(&s.a[cur], c), comp(&s.a[prev], c));
        let (bc, bp) = (comp(&s.bv[bcur], c), comp(&s.bv[bprev], c));
        let gc = model.gravity[c];
        let out = match c {
            0 => &mut s.acc.x,
            1 => &mut s.acc.y,
            _ => &mut s.acc.z,
        };
        let out = &mut out[off..off + w];
        let (hh, bh, vc, vp) = (&hh[..w + 1], &bh[..w + 2], &vc[..w], &vp[..w]);
        let (dc, dp, ac, ap) = (&dc[..w + 1], &dp[..w + 1], &ac[..w + 1], &ap[..w + 1]);
        let (bc, bp, inv_m) = (&bc[..w], &bp[..w], &inv_m[..w]);
        for i in 0..w {
            let f = if BEND {
                (hh[i + 1] - hh[i])
                    + (bh[i + 2] - bh[i])
                    + (vc[i] - vp[i])
                    + (dc[i + 1] - dp[i])
                    + (ac[i] - ap[i + 1])
                    + (bc[i] - bp[i])
            } else {
                (hh[i + 1] - hh[i]) + (vc[i] - vp[i]) + (dc[i + 1] - dp[i]) + (ac[i] - ap[i + 1])
            };
            out[i] = accel::<T, GRAV>(inv_m[i], f, gc);
        }
    }
}
