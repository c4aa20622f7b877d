//! The cloth stencil as one hand-written NEON pass per row (f32, aarch64).
//!
//! Per chunk of 4 columns it loads each node's row once per family it needs,
//! evaluates all six spring families, takes the left neighbours' springs by
//! shifting registers (`ext`) instead of writing and rereading the across-row
//! buffers, and writes accelerations. It does the portable kernel's operations
//! in the portable kernel's order, without FMA, so its results are the same
//! bits. Chunks that reach past a row's end (or rows missing at the bottom)
//! load zeros there and clear those lanes. Every row of a band, including the
//! two it recomputes above itself, goes through the same function, so serial
//! and threaded runs stay bit-identical.

#![cfg(target_arch = "aarch64")]

use std::any::TypeId;
use std::arch::aarch64::*;

use super::Terms;
use super::stencil::{Band, RowScratch};
use crate::backend::Tally;
use crate::model::SpringParams;
use crate::{Real, Vec3s};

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

/// 4 values of `s` from `at`; with `FULL` all 4 must lie inside `s`, otherwise
/// only the first `min(4, s.len() - at)` are read and the rest are zero.
#[inline]
#[target_feature(enable = "neon")]
fn ld<const FULL: bool>(s: &[f32], at: usize) -> float32x4_t {
    if FULL {
        assert!(at + LANES <= s.len());
        // SAFETY: the 4 values are inside `s` (checked above).
        unsafe { vld1q_f32(s.as_ptr().add(at)) }
    } else {
        let mut buf = [0.0f32; LANES];
        let at = at.min(s.len());
        let n = (s.len() - at).min(LANES);
        buf[..n].copy_from_slice(&s[at..at + n]);
        // SAFETY: buf holds 4 f32.
        unsafe { vld1q_f32(buf.as_ptr()) }
    }
}

/// Writes the first `n` lanes of `f` to `s[at..]` (all 4 with `FULL`).
#[inline]
#[target_feature(enable = "neon")]
fn st<const FULL: bool>(s: &mut [f32], at: usize, n: usize, f: float32x4_t) {
    if FULL {
        assert!(at + LANES <= s.len());
        // SAFETY: the 4 slots are inside `s` (checked above).
        unsafe { vst1q_f32(s.as_mut_ptr().add(at), f) }
    } else {
        let mut buf = [0.0f32; LANES];
        // SAFETY: buf holds 4 f32.
        unsafe { vst1q_f32(buf.as_mut_ptr(), f) };
        s[at..at + n].copy_from_slice(&buf[..n]);
    }
}

/// Per-band slices and constants.
struct Grid<'a> {
    w: usize,
    h: usize,
    x: [&'a [f32]; 3],
    v: [&'a [f32]; 3],
    inv_m: &'a [f32],
    g: [f32; 3],
    st: Spring,
    sh: Spring,
    bd: Spring,
}

impl<'a> Grid<'a> {
    /// Row `j`'s positions and velocities (empty below the grid).
    fn row(&self, j: usize) -> Row<'a> {
        let r = if j < self.h { j * self.w..(j + 1) * self.w } else { 0..0 };
        Row { x: self.x.map(|c| &c[r.clone()]), v: self.v.map(|c| &c[r.clone()]) }
    }
}

/// One row's positions and velocities.
#[derive(Clone, Copy)]
struct Row<'a> {
    x: [&'a [f32]; 3],
    v: [&'a [f32]; 3],
}

impl Row<'_> {
    /// 4 nodes from column `i` (velocities only with `DAMP`); without `FULL`,
    /// columns past the row's end read as zero.
    #[inline]
    #[target_feature(enable = "neon")]
    fn load<const DAMP: bool, const FULL: bool>(&self, i: usize) -> Nodes {
        let x = self.x.map(|c| ld::<FULL>(c, i));
        let v = if DAMP { self.v.map(|c| ld::<FULL>(c, i)) } else { [vdupq_n_f32(0.0); 3] };
        Nodes { x, v }
    }
}

#[inline]
#[target_feature(enable = "neon")]
fn load3<const FULL: bool>(buf: &Vec3s<f32>, i: usize) -> [float32x4_t; 3] {
    [ld::<FULL>(&buf.x, i), ld::<FULL>(&buf.y, i), ld::<FULL>(&buf.z, i)]
}

#[inline]
#[target_feature(enable = "neon")]
fn store3<const FULL: bool>(buf: &mut Vec3s<f32>, i: usize, n: usize, f: [float32x4_t; 3]) {
    st::<FULL>(&mut buf.x, i, n, f[0]);
    st::<FULL>(&mut buf.y, i, n, f[1]);
    st::<FULL>(&mut buf.z, i, n, f[2]);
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

/// The rows a chunk reads: its own (`p`) and the two below (empty below the grid).
struct Rows<'a> {
    j: usize,
    p: Row<'a>,
    q: Row<'a>,
    r: Row<'a>,
}

/// Evaluates the springs of row `j` at columns `i0..i0 + 4` (see [`row`]).
/// `FULL` chunks have every column they read (up to `i0 + 5`) inside the row.
#[inline]
#[target_feature(enable = "neon")]
fn chunk<const DAMP: bool, const BEND: bool, const GRAV: bool, const FULL: bool>(
    gr: &Grid,
    rows: &Rows,
    i0: usize,
    r: &mut Rolling,
    acc: Option<(&mut Vec3s<f32>, usize)>,
    left: &mut Left,
) {
    let (w, h, j) = (gr.w, gr.h, rows.j);
    let (cur, prev, bcur, bprev) = (j % 2, (j + 1) % 2, j % 3, (j + 1) % 3);
    let (below1, below2) = (j + 1 < h, j + 2 < h);
    let zero = vdupq_n_f32(0.0);
    let p0 = rows.p.load::<DAMP, FULL>(i0);
    let p1 = rows.p.load::<DAMP, FULL>(i0 + 1);
    let mut fh = spring::<DAMP>(&p0, &p1, gr.st);
    // Missing rows below are not read; their springs are +0, as the portable kernel zeroes them.
    let (mut fv, mut fd, mut fa) = if below1 {
        let (q0, q1) = (rows.q.load::<DAMP, FULL>(i0), rows.q.load::<DAMP, FULL>(i0 + 1));
        (spring::<DAMP>(&p0, &q0, gr.st), spring::<DAMP>(&p0, &q1, gr.sh), spring::<DAMP>(&p1, &q0, gr.sh))
    } else {
        ([zero; 3], [zero; 3], [zero; 3])
    };
    let (mut fbh, mut fb) = if BEND {
        let p2 = rows.p.load::<DAMP, FULL>(i0 + 2);
        let fb = if below2 { spring::<DAMP>(&p0, &rows.r.load::<DAMP, FULL>(i0), gr.bd) } else { [zero; 3] };
        (spring::<DAMP>(&p0, &p2, gr.bd), fb)
    } else {
        ([zero; 3], [zero; 3])
    };
    if !FULL {
        // Springs to columns past the row's end do not exist.
        let (m0, m1, m2) = (lanes_below(i0, w), lanes_below(i0 + 1, w), lanes_below(i0 + 2, w));
        fh = keep(fh, m1);
        fv = keep(fv, m0);
        fd = keep(fd, m1);
        fa = keep(fa, m1);
        fbh = keep(fbh, m2);
        fb = keep(fb, m0);
    }
    let n0 = w.saturating_sub(i0).min(LANES);
    let n1 = w.saturating_sub(i0 + 1).min(LANES);
    store3::<FULL>(r.v[cur], i0, n0, fv);
    store3::<FULL>(r.d[cur], i0 + 1, n1, fd);
    store3::<FULL>(r.a[cur], i0, n0, fa);
    if BEND {
        store3::<FULL>(r.bv[bcur], i0, n0, fb);
    }
    if let Some((acc, off)) = acc {
        let vp = load3::<FULL>(r.v[prev], i0);
        let dp = load3::<FULL>(r.d[prev], i0);
        let ap = load3::<FULL>(r.a[prev], i0);
        let bp = if BEND { load3::<FULL>(r.bv[bprev], i0) } else { [zero; 3] };
        let im = ld::<FULL>(&gr.inv_m[j * w..(j + 1) * w], i0);
        let free = vcgtq_f32(im, zero);
        let mut out = [zero; 3];
        for c in 0..3 {
            // Node i's springs from the left are lane i-1 (i-2) of this chunk and the last one(s).
            let hl = vextq_f32::<3>(left.h[c], fh[c]);
            let bhl = vextq_f32::<2>(left.bh[c], fbh[c]);
            let al = vextq_f32::<3>(left.a[c], fa[c]);
            // The portable kernel's sum, term for term and in its order.
            let mut f = vsubq_f32(fh[c], hl);
            if BEND {
                f = vaddq_f32(f, vsubq_f32(fbh[c], bhl));
            }
            f = vaddq_f32(f, vsubq_f32(fv[c], vp[c]));
            f = vaddq_f32(f, vsubq_f32(fd[c], dp[c]));
            f = vaddq_f32(f, vsubq_f32(al, ap[c]));
            if BEND {
                f = vaddq_f32(f, vsubq_f32(fb[c], bp[c]));
            }
            let a = if GRAV { vaddq_f32(vmulq_f32(im, f), vdupq_n_f32(gr.g[c])) } else { vmulq_f32(im, f) };
            out[c] = vbslq_f32(free, a, zero);
        }
        store3::<FULL>(acc, off + i0, n0, out);
    }
    *left = Left { h: fh, bh: fbh, a: fa };
}

/// Evaluates every spring of row `j`, stores its down springs for the rows
/// below, and when `acc` is given writes row `j`'s accelerations into it.
#[target_feature(enable = "neon")]
fn row<const DAMP: bool, const BEND: bool, const GRAV: bool>(
    gr: &Grid,
    j: usize,
    r: &mut Rolling,
    mut acc: Option<(&mut Vec3s<f32>, usize)>,
) {
    let rows = Rows { j, p: gr.row(j), q: gr.row(j + 1), r: gr.row(j + 2) };
    let zero = vdupq_n_f32(0.0);
    let mut left = Left { h: [zero; 3], bh: [zero; 3], a: [zero; 3] };
    let mut i0 = 0;
    // Chunks whose loads (up to column i0 + 2 + 3) stay inside the row need no clearing.
    while i0 + LANES + 2 <= gr.w {
        let acc = acc.as_mut().map(|(a, off)| (&mut **a, *off));
        chunk::<DAMP, BEND, GRAV, true>(gr, &rows, i0, r, acc, &mut left);
        i0 += LANES;
    }
    while i0 < gr.w {
        let acc = acc.as_mut().map(|(a, off)| (&mut **a, *off));
        chunk::<DAMP, BEND, GRAV, false>(gr, &rows, i0, r, acc, &mut left);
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
    let (model, g, x, v, rows) = (b.model, b.g, b.x, b.v, b.rows.clone());
    let gr = Grid {
        w: g.w,
        h: g.h,
        x: [f32s(&x.x), f32s(&x.y), f32s(&x.z)],
        v: [f32s(&v.x), f32s(&v.y), f32s(&v.z)],
        inv_m: f32s(&model.node_inv_mass),
        g: model.gravity.map(|c| c.to_f64() as f32),
        st: Spring::new(&params(&g.structural)),
        sh: Spring::new(&params(&g.shear)),
        bd: Spring::new(&params(&g.bending)),
    };
    let w = g.w;
    let (bufs, acc) = s.f32_views();
    let mut r = bufs;
    let r0 = rows.start;
    // The two rows above the band, through the same function so the springs match bit for bit.
    for j in r0.saturating_sub(2)..r0 {
        row::<DAMP, BEND, GRAV>(&gr, j, &mut r, None);
    }
    if r0 == 0 {
        for b in [&mut *r.v[1], &mut *r.d[1], &mut *r.a[1]] {
            zero(b);
        }
        zero(r.bv[1]);
        zero(r.bv[2]);
    } else if r0 == 1 {
        zero(r.bv[2]);
    }
    let mut block_start = r0;
    for j in rows.clone() {
        row::<DAMP, BEND, GRAV>(&gr, j, &mut r, Some((&mut *acc, (j - block_start) * w)));
        if b.block_done(block_start, j) {
            // The update takes T slices: T is f32 here, so view them back.
            b.hand_off(block_start, j, [&acc.x, &acc.y, &acc.z].map(|c| back::<T>(c)), t);
            block_start = j + 1;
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
