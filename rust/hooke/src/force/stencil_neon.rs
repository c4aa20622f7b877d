//! The cloth stencil as one hand-written NEON pass per row (f32, aarch64).
//!
//! Per chunk of 4 columns it loads the nodes each family needs straight from
//! the state, evaluates all six spring families, takes the left neighbours' springs by
//! shifting registers (`ext`) instead of writing and rereading the across-row
//! buffers, and writes accelerations. It does the portable kernel's operations
//! in the portable kernel's order, without FMA, so its results are the same
//! bits. Chunks that reach past a row's end (or rows missing at the bottom)
//! load zeros there and clear those lanes. Every row of a band, including the
//! two it recomputes above itself, goes through the same function, so serial
//! and threaded runs stay bit-identical.
//!
//! It runs only at a forced `SimdLevel::Neon`: the compiled portable kernel is
//! already vectorised 4-wide with NEON, executes about as many instructions per
//! node, and ran faster under emulation, so nothing shows this pass faster on a
//! phone. It is kept to measure there.

#![cfg(target_arch = "aarch64")]

use std::any::TypeId;
use std::arch::aarch64::*;
use std::ops::Range;

use super::Terms;
use super::stencil::{Band, RowIndex, RowScratch, Source};
use crate::backend::Tally;
use crate::model::{GridSprings, SpringParams};
use crate::{Model, Real, Vec3s};

/// Columns per register.
const LANES: usize = 4;

/// Whether this path applies: f32 state and the NEON level (a test can force the portable one).
pub(crate) fn applies<T: Real>() -> bool {
    TypeId::of::<T>() == TypeId::of::<f32>() && crate::SimdLevel::current() == crate::SimdLevel::Neon
}

/// One spring family's constants, broadcast.
#[derive(Clone, Copy)]
struct Spring {
    k: float32x4_t,
    rest: float32x4_t,
    c: float32x4_t,
}

impl Spring {
    #[target_feature(enable = "neon")]
    fn new(p: &SpringParams<f32>) -> Self {
        Spring { k: vdupq_n_f32(p.k), rest: vdupq_n_f32(p.rest), c: vdupq_n_f32(p.c) }
    }
}

/// Positions and velocities of 4 nodes.
#[derive(Clone, Copy)]
struct Nodes {
    x: [float32x4_t; 3],
    v: [float32x4_t; 3],
}

/// Force on end `a` of 4 springs `a -> b`, as `spring_force` computes it: the
/// same operations in the same order, so the same bits (without `DAMP`, no
/// dashpot term and no velocities read).
#[inline]
#[target_feature(enable = "neon")]
fn spring<const DAMP: bool>(a: &Nodes, b: &Nodes, s: Spring) -> [float32x4_t; 3] {
    let d = [vsubq_f32(b.x[0], a.x[0]), vsubq_f32(b.x[1], a.x[1]), vsubq_f32(b.x[2], a.x[2])];
    let l2 = vaddq_f32(vaddq_f32(vmulq_f32(d[0], d[0]), vmulq_f32(d[1], d[1])), vmulq_f32(d[2], d[2]));
    let l = vsqrtq_f32(l2);
    let zero = vdupq_n_f32(0.0);
    // A zero-length spring has no direction: inv = 0 gives no force rather than NaN.
    let inv = vbslq_f32(vcgtq_f32(l, zero), vdivq_f32(vdupq_n_f32(1.0), l), zero);
    let stretch = vmulq_f32(s.k, vsubq_f32(l, s.rest));
    let t = if DAMP {
        let dv = [vsubq_f32(b.v[0], a.v[0]), vsubq_f32(b.v[1], a.v[1]), vsubq_f32(b.v[2], a.v[2])];
        let dvd = vaddq_f32(vaddq_f32(vmulq_f32(d[0], dv[0]), vmulq_f32(d[1], dv[1])), vmulq_f32(d[2], dv[2]));
        vaddq_f32(stretch, vmulq_f32(vmulq_f32(s.c, dvd), inv))
    } else {
        stretch
    };
    let coef = vmulq_f32(t, inv);
    [vmulq_f32(coef, d[0]), vmulq_f32(coef, d[1]), vmulq_f32(coef, d[2])]
}

/// `f` with the lanes outside `m` set to +0, the padding the portable buffers hold
/// (clearing after the products keeps the sign of zero the same as there).
#[inline]
#[target_feature(enable = "neon")]
fn keep(f: [float32x4_t; 3], m: uint32x4_t) -> [float32x4_t; 3] {
    f.map(|c| vreinterpretq_f32_u32(vandq_u32(vreinterpretq_u32_f32(c), m)))
}

/// Lanes `l` with `i + l < limit`, as a mask.
#[inline]
#[target_feature(enable = "neon")]
fn lanes_below(i: usize, limit: usize) -> uint32x4_t {
    let room = limit.saturating_sub(i).min(LANES) as u32;
    const IDX: [u32; LANES] = [0, 1, 2, 3];
    // SAFETY: IDX holds 4 u32.
    vcltq_u32(unsafe { vld1q_u32(IDX.as_ptr()) }, vdupq_n_u32(room))
}

/// 4 values from `p`; without `FULL` only the first `n` are read and the rest are zero.
///
/// # Safety
/// The values read must lie inside one allocation.
#[inline]
#[target_feature(enable = "neon")]
unsafe fn ld<const FULL: bool>(p: *const f32, n: usize) -> float32x4_t {
    let mut buf = [0.0f32; LANES];
    let p = if FULL {
        p
    } else {
        // SAFETY: the caller's `n` values are readable.
        unsafe { std::ptr::copy_nonoverlapping(p, buf.as_mut_ptr(), n) };
        buf.as_ptr()
    };
    // SAFETY: 4 readable values (the caller's, or buf).
    unsafe { vld1q_f32(p) }
}

/// Writes 4 lanes of `f` to `p` (without `FULL`, the first `n`).
///
/// # Safety
/// The slots written must lie inside one allocation that nothing else reads or writes meanwhile.
#[inline]
#[target_feature(enable = "neon")]
unsafe fn st<const FULL: bool>(p: *mut f32, n: usize, f: float32x4_t) {
    if FULL {
        // SAFETY: 4 writable slots (the caller's).
        unsafe { vst1q_f32(p, f) }
    } else {
        let mut buf = [0.0f32; LANES];
        // SAFETY: buf holds 4 f32; the caller's `n` slots are writable.
        unsafe {
            vst1q_f32(buf.as_mut_ptr(), f);
            std::ptr::copy_nonoverlapping(buf.as_ptr(), p, n);
        }
    }
}

/// Per-band slices and constants.
struct Grid<'a> {
    w: usize,
    h: usize,
    /// Where each row starts in `x` and `v`.
    rows: RowIndex,
    x: [&'a [f32]; 3],
    v: [&'a [f32]; 3],
    inv_m: &'a [f32],
    g: [f32; 3],
    st: Spring,
    sh: Spring,
    bd: Spring,
}

/// Rolling buffers (f32 view of the band's scratch), by row parity (BV by row
/// mod 3): V (i,j)-(i,j+1) at `[i]`, D (i,j)-(i+1,j+1) at `[i+1]`,
/// A (i+1,j)-(i,j+1) at `[i]`, BV (i,j)-(i,j+2) at `[i]`.
struct Rolling<'a> {
    v: [&'a mut Vec3s<f32>; 2],
    d: [&'a mut Vec3s<f32>; 2],
    a: [&'a mut Vec3s<f32>; 2],
    bv: [&'a mut Vec3s<f32>; 3],
}

/// The across-row springs of the chunk to the left, for the shifts.
#[derive(Clone, Copy)]
struct Left {
    h: [float32x4_t; 3],
    bh: [float32x4_t; 3],
    a: [float32x4_t; 3],
}

/// Row `j`'s streams as pointers at column 0, made once per row after checking
/// the lengths, so the chunks load and store without bounds checks: node rows
/// j, j+1, j+2 (x then v components; null where the row does not exist), the
/// rolling buffers written (row j) and read (rows above), the block's
/// accelerations at row j's offset and the inverse masses (null without `acc`).
struct Streams {
    p: [*const f32; 6],
    q: [*const f32; 6],
    r: [*const f32; 6],
    v: [*mut f32; 3],
    d: [*mut f32; 3],
    a: [*mut f32; 3],
    bv: [*mut f32; 3],
    vp: [*const f32; 3],
    dp: [*const f32; 3],
    ap: [*const f32; 3],
    bp: [*const f32; 3],
    acc: [*mut f32; 3],
    inv_m: *const f32,
}

impl Streams {
    /// Checks that every stream holds what a row reads and writes: node rows of `w`, V and
    /// BV of `w`, D and A of `w + 1`, accelerations of `w` from `off`.
    fn new(gr: &Grid, j: usize, r: &mut Rolling, acc: Option<(&mut Vec3s<f32>, usize)>) -> Self {
        let (w, h) = (gr.w, gr.h);
        let (cur, prev, bcur, bprev) = (j % 2, (j + 1) % 2, j % 3, (j + 1) % 3);
        let node_row = |k: usize| -> [*const f32; 6] {
            if k >= h {
                return [std::ptr::null(); 6];
            }
            let all = [gr.x[0], gr.x[1], gr.x[2], gr.v[0], gr.v[1], gr.v[2]];
            let base = gr.rows.base(k);
            all.map(|c| c[base..base + w].as_ptr())
        };
        let wr = |b: &mut Vec3s<f32>, len: usize| -> [*mut f32; 3] {
            [&mut b.x, &mut b.y, &mut b.z].map(|c| c[..len].as_mut_ptr())
        };
        let rd = |b: &Vec3s<f32>, len: usize| -> [*const f32; 3] { [&b.x, &b.y, &b.z].map(|c| c[..len].as_ptr()) };
        let (acc, inv_m) = match acc {
            Some((a, off)) => (wr_at(a, off, w), gr.inv_m[j * w..(j + 1) * w].as_ptr()),
            None => ([std::ptr::null_mut(); 3], std::ptr::null()),
        };
        Streams {
            p: node_row(j),
            q: node_row(j + 1),
            r: node_row(j + 2),
            v: wr(r.v[cur], w),
            d: wr(r.d[cur], w + 1),
            a: wr(r.a[cur], w + 1),
            bv: wr(r.bv[bcur], w),
            vp: rd(r.v[prev], w),
            dp: rd(r.d[prev], w + 1),
            ap: rd(r.a[prev], w + 1),
            bp: rd(r.bv[bprev], w),
            acc,
            inv_m,
        }
    }
}

/// Pointers to `len` slots of each component of `b` from `off` (checked).
fn wr_at(b: &mut Vec3s<f32>, off: usize, len: usize) -> [*mut f32; 3] {
    [&mut b.x, &mut b.y, &mut b.z].map(|c| c[off..off + len].as_mut_ptr())
}

/// Evaluates the springs of row `j` at columns `i0..i0 + 4` (see [`row`]) in the
/// order the portable kernel sums them, each consumed as soon as it is made (fewer
/// registers live). `FULL` chunks have every column they touch (up to `i0 + 5`)
/// inside the row; the others read zeros past its end and clear those lanes.
///
/// # Safety
/// `s` comes from [`Streams::new`] for row `j`, `i0 < w`, and with `FULL`, `i0 + 6 <= w`.
#[inline]
#[target_feature(enable = "neon")]
unsafe fn chunk<const DAMP: bool, const BEND: bool, const GRAV: bool, const ACC: bool, const FULL: bool>(
    gr: &Grid,
    s: &Streams,
    j: usize,
    i0: usize,
    left: &mut Left,
) {
    let (w, h) = (gr.w, gr.h);
    let (below1, below2) = (j + 1 < h, j + 2 < h);
    let zero = vdupq_n_f32(0.0);
    // Columns of the row from i (all 4 in FULL chunks).
    let n = |i: usize| if FULL { LANES } else { w.saturating_sub(i).min(LANES) };
    let (n0, n1, n2) = (n(i0), n(i0 + 1), n(i0 + 2));
    // SAFETY (every load and store below): a row's streams hold `w` (D and A `w + 1`)
    // values from column 0 (Streams::new), and at most `n(i)` are touched from column i.
    let nodes = |row: &[*const f32; 6], i: usize, n: usize| unsafe {
        let x = [0, 1, 2].map(|c| ld::<FULL>(row[c].wrapping_add(i), n));
        let v = if DAMP { [3, 4, 5].map(|c| ld::<FULL>(row[c].wrapping_add(i), n)) } else { [zero; 3] };
        Nodes { x, v }
    };
    let load3 = |b: &[*const f32; 3], i: usize, n: usize| unsafe { b.map(|c| ld::<FULL>(c.wrapping_add(i), n)) };
    let store3 = |b: &[*mut f32; 3], i: usize, n: usize, f: [float32x4_t; 3]| unsafe {
        for c in 0..3 {
            st::<FULL>(b[c].wrapping_add(i), n, f[c]);
        }
    };
    // Springs to columns past the row's end do not exist (their lanes read zeros).
    let clear = |f: [float32x4_t; 3], lanes_from: usize| if FULL { f } else { keep(f, lanes_below(lanes_from, w)) };
    let p0 = nodes(&s.p, i0, n0);
    let mut f = [zero; 3];
    if ACC {
        let fh = clear(spring::<DAMP>(&p0, &nodes(&s.p, i0 + 1, n1), gr.st), i0 + 1);
        for c in 0..3 {
            // Node i's springs from the left are lane i-1 of this chunk and the last of the one before.
            f[c] = vsubq_f32(fh[c], vextq_f32::<3>(left.h[c], fh[c]));
        }
        left.h = fh;
        if BEND {
            let fbh = clear(spring::<DAMP>(&p0, &nodes(&s.p, i0 + 2, n2), gr.bd), i0 + 2);
            for c in 0..3 {
                f[c] = vaddq_f32(f[c], vsubq_f32(fbh[c], vextq_f32::<2>(left.bh[c], fbh[c])));
            }
            left.bh = fbh;
        }
    }
    // Missing rows below are not read; their springs are +0, as the portable kernel zeroes them.
    let fv = if below1 { clear(spring::<DAMP>(&p0, &nodes(&s.q, i0, n0), gr.st), i0) } else { [zero; 3] };
    store3(&s.v, i0, n0, fv);
    if ACC {
        let vp = load3(&s.vp, i0, n0);
        for c in 0..3 {
            f[c] = vaddq_f32(f[c], vsubq_f32(fv[c], vp[c]));
        }
    }
    let fd = if below1 { clear(spring::<DAMP>(&p0, &nodes(&s.q, i0 + 1, n1), gr.sh), i0 + 1) } else { [zero; 3] };
    store3(&s.d, i0 + 1, n1, fd);
    if ACC {
        let dp = load3(&s.dp, i0, n0);
        for c in 0..3 {
            f[c] = vaddq_f32(f[c], vsubq_f32(fd[c], dp[c]));
        }
    }
    let fa = if below1 {
        let (p1, q0) = (nodes(&s.p, i0 + 1, n1), nodes(&s.q, i0, n0));
        clear(spring::<DAMP>(&p1, &q0, gr.sh), i0 + 1)
    } else {
        [zero; 3]
    };
    store3(&s.a, i0, n0, fa);
    if ACC {
        let ap = load3(&s.ap, i0, n0);
        for c in 0..3 {
            f[c] = vaddq_f32(f[c], vsubq_f32(vextq_f32::<3>(left.a[c], fa[c]), ap[c]));
        }
        left.a = fa;
    }
    if BEND {
        let fb = if below2 { clear(spring::<DAMP>(&p0, &nodes(&s.r, i0, n0), gr.bd), i0) } else { [zero; 3] };
        store3(&s.bv, i0, n0, fb);
        if ACC {
            let bp = load3(&s.bp, i0, n0);
            for c in 0..3 {
                f[c] = vaddq_f32(f[c], vsubq_f32(fb[c], bp[c]));
            }
        }
    }
    if ACC {
        // SAFETY: as above.
        let im = unsafe { ld::<FULL>(s.inv_m.wrapping_add(i0), n0) };
        let free = vcgtq_f32(im, zero);
        let mut out = [zero; 3];
        for c in 0..3 {
            let a = if GRAV { vaddq_f32(vmulq_f32(im, f[c]), vdupq_n_f32(gr.g[c])) } else { vmulq_f32(im, f[c]) };
            out[c] = vbslq_f32(free, a, zero);
        }
        store3(&s.acc, i0, n0, out);
    }
}

/// Evaluates every spring of row `j`, stores its down springs for the rows
/// below, and with `ACC` writes row `j`'s accelerations into `acc` from `off`.
#[target_feature(enable = "neon")]
fn row<const DAMP: bool, const BEND: bool, const GRAV: bool, const ACC: bool>(
    gr: &Grid,
    j: usize,
    r: &mut Rolling,
    acc: Option<(&mut Vec3s<f32>, usize)>,
) {
    let s = Streams::new(gr, j, r, if ACC { acc } else { None });
    let zero = vdupq_n_f32(0.0);
    let mut left = Left { h: [zero; 3], bh: [zero; 3], a: [zero; 3] };
    let mut i0 = 0;
    // Chunks whose loads (up to column i0 + 2 + 3) stay inside the row need no clearing.
    while i0 + LANES + 2 <= gr.w {
        // SAFETY: `s` is row j's and i0 + 6 <= w.
        unsafe { chunk::<DAMP, BEND, GRAV, ACC, true>(gr, &s, j, i0, &mut left) };
        i0 += LANES;
    }
    while i0 < gr.w {
        // SAFETY: `s` is row j's and i0 < w.
        unsafe { chunk::<DAMP, BEND, GRAV, ACC, false>(gr, &s, j, i0, &mut left) };
        i0 += LANES;
    }
}

/// Runs one band of rows with the kernel for `terms`.
///
/// # Panics
/// If `T` is not f32 or the CPU lacks NEON (callers check [`applies`]).
pub(crate) fn band<T: Real>(b: &Band<T>, s: &mut RowScratch<T>, terms: Terms) -> Tally {
    assert!(applies::<T>() && std::arch::is_aarch64_feature_detected!("neon"));
    let mut t = Tally::default();
    // SAFETY: NEON is present (checked above).
    unsafe { super::specialised!(terms, band_neon::<T>(b, s, &mut t)) };
    t.work.springs_evaluated = b.springs_evaluated(terms.bending);
    t
}

#[target_feature(enable = "neon")]
fn band_neon<T: Real, const DAMP: bool, const BEND: bool, const GRAV: bool>(
    b: &Band<T>,
    s: &mut RowScratch<T>,
    t: &mut Tally,
) {
    let (model, g, rows) = (b.model, b.g, b.rows.clone());
    let gr = Grid::new(model, g, Source::grid(b.x, b.v, g.w));
    let w = g.w;
    let (bufs, acc) = s.f32_views();
    let mut r = bufs;
    let r0 = rows.start;
    // The two rows above the band, through the same function so the springs match bit for bit.
    for j in r0.saturating_sub(2)..r0 {
        row::<DAMP, BEND, GRAV, false>(&gr, j, &mut r, None);
    }
    clear_above(&mut r, r0);
    let mut block_start = r0;
    for j in rows.clone() {
        row::<DAMP, BEND, GRAV, true>(&gr, j, &mut r, Some((&mut *acc, (j - block_start) * w)));
        if b.block_done(block_start, j) {
            // The update takes T slices: T is f32 here, so view them back.
            b.hand_off(block_start, j, [&acc.x, &acc.y, &acc.z].map(|c| back::<T>(c)), t);
            block_start = j + 1;
        }
    }
}

/// Zeroes the rolling buffers of the rows above the grid, for a band from row `r0`.
fn clear_above(r: &mut Rolling, r0: usize) {
    if r0 == 0 {
        for b in [&mut *r.v[1], &mut *r.d[1], &mut *r.a[1]] {
            zero(b);
        }
        zero(r.bv[1]);
        zero(r.bv[2]);
    } else if r0 == 1 {
        zero(r.bv[2]);
    }
}

/// The kernel's [`super::stencil::StageRows`].
///
/// # Panics
/// If `T` is not f32 or the CPU lacks NEON (callers check [`applies`]).
pub(crate) fn stage_rows<T: Real>(
    model: &Model<T>,
    g: &GridSprings<T>,
    terms: Terms,
    src: Source<T>,
    rows: Range<usize>,
    s: &mut RowScratch<T>,
) {
    assert!(applies::<T>() && std::arch::is_aarch64_feature_detected!("neon"));
    // SAFETY: NEON is present (checked above).
    unsafe { super::specialised!(terms, stage_rows_neon::<T>(model, g, src, rows, s)) };
}

#[target_feature(enable = "neon")]
fn stage_rows_neon<T: Real, const DAMP: bool, const BEND: bool, const GRAV: bool>(
    model: &Model<T>,
    g: &GridSprings<T>,
    src: Source<T>,
    rows: Range<usize>,
    s: &mut RowScratch<T>,
) {
    let gr = Grid::new(model, g, src);
    let (mut r, acc) = s.f32_views();
    let w = g.w;
    for j in rows.clone() {
        if j == 0 {
            clear_above(&mut r, 0);
        }
        row::<DAMP, BEND, GRAV, true>(&gr, j, &mut r, Some((&mut *acc, (j - rows.start) * w)));
    }
}

impl<'a> Grid<'a> {
    #[target_feature(enable = "neon")]
    fn new<T: Real>(model: &'a Model<T>, g: &GridSprings<T>, src: Source<'a, T>) -> Self {
        let (x, v) = (src.x, src.v);
        Grid {
            w: g.w,
            h: g.h,
            rows: src.rows,
            x: [f32s(&x.x), f32s(&x.y), f32s(&x.z)],
            v: [f32s(&v.x), f32s(&v.y), f32s(&v.z)],
            inv_m: f32s(&model.node_inv_mass),
            g: model.gravity.map(|c| c.to_f64() as f32),
            st: Spring::new(&params(&g.structural)),
            sh: Spring::new(&params(&g.shear)),
            bd: Spring::new(&params(&g.bending)),
        }
    }
}

fn zero(b: &mut Vec3s<f32>) {
    for c in [&mut b.x, &mut b.y, &mut b.z] {
        c.fill(0.0);
    }
}

/// A family's constants as f32; only called when `T` is f32, so they are exact.
fn params<T: Real>(p: &SpringParams<T>) -> SpringParams<f32> {
    SpringParams { k: p.k.to_f64() as f32, rest: p.rest.to_f64() as f32, c: p.c.to_f64() as f32 }
}

/// `s` as f32; only called when `T` is f32.
fn f32s<T: Real>(s: &[T]) -> &[f32] {
    assert!(TypeId::of::<T>() == TypeId::of::<f32>());
    // SAFETY: T is f32 (checked above).
    unsafe { std::slice::from_raw_parts(s.as_ptr().cast::<f32>(), s.len()) }
}

/// `s` as `&[T]`; only called when `T` is f32.
fn back<T: Real>(s: &[f32]) -> &[T] {
    assert!(TypeId::of::<T>() == TypeId::of::<f32>());
    // SAFETY: T is f32 (checked above).
    unsafe { std::slice::from_raw_parts(s.as_ptr().cast::<T>(), s.len()) }
}

impl<T: Real> RowScratch<T> {
    /// The rolling buffers and the acceleration block as f32.
    fn f32_views(&mut self) -> (Rolling<'_>, &mut Vec3s<f32>) {
        let RowScratch { v, d, a, bv, acc, .. } = self;
        let [v0, v1] = v;
        let [d0, d1] = d;
        let [a0, a1] = a;
        let [b0, b1, b2] = bv;
        (
            Rolling {
                v: [cast(v0), cast(v1)],
                d: [cast(d0), cast(d1)],
                a: [cast(a0), cast(a1)],
                bv: [cast(b0), cast(b1), cast(b2)],
            },
            cast(acc),
        )
    }
}

/// A field of `T` viewed as f32; only called when `T` is f32.
fn cast<T: Real>(f: &mut Vec3s<T>) -> &mut Vec3s<f32> {
    assert!(TypeId::of::<T>() == TypeId::of::<f32>());
    // SAFETY: T is f32 (checked above), so the two types are the same.
    unsafe { &mut *(f as *mut Vec3s<T>).cast::<Vec3s<f32>>() }
}
