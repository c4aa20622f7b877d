//! The cloth stencil as one hand-written AVX-512 pass per row (f32).
//!
//! Per chunk of 16 columns it loads each node once, evaluates all six spring
//! families with FMA, takes the left neighbours' springs by shifting registers
//! (`valignd`) instead of reloading, and writes accelerations; partial chunks
//! and the missing rows at the bottom are lanes masked off. Every row of a
//! band, including the two it recomputes above itself, goes through this one
//! function, so serial and threaded runs stay bit-identical.

#![cfg(target_arch = "x86_64")]

use std::any::TypeId;
use std::arch::x86_64::*;
use std::ops::Range;

use super::Terms;
use super::stencil::{Band, RowIndex, RowScratch, Source};
use crate::backend::Tally;
use crate::model::{GridSprings, SpringParams};
use crate::{Model, Real, Vec3s};

/// `s` as f32; only called when `T` is f32.
fn f32s<T: Real>(s: &[T]) -> &[f32] {
    assert!(TypeId::of::<T>() == TypeId::of::<f32>());
    // SAFETY: T is f32 (checked above).
    unsafe { std::slice::from_raw_parts(s.as_ptr().cast::<f32>(), s.len()) }
}

fn f32s_mut<T: Real>(s: &mut [T]) -> &mut [f32] {
    assert!(TypeId::of::<T>() == TypeId::of::<f32>());
    // SAFETY: T is f32 (checked above).
    unsafe { std::slice::from_raw_parts_mut(s.as_mut_ptr().cast::<f32>(), s.len()) }
}

/// Whether this path applies: f32 state and an AVX-512 CPU.
pub(crate) fn applies<T: Real>() -> bool {
    TypeId::of::<T>() == TypeId::of::<f32>() && crate::SimdLevel::current() == crate::SimdLevel::Avx512
}

/// One spring family's constants, broadcast.
#[derive(Clone, Copy)]
struct Spring {
    k: __m512,
    k_rest: __m512,
    c: __m512,
}

impl Spring {
    #[target_feature(enable = "avx512f")]
    fn new(p: &SpringParams<impl Real>) -> Self {
        let (k, rest, c) = (p.k.to_f64() as f32, p.rest.to_f64() as f32, p.c.to_f64() as f32);
        Spring { k: _mm512_set1_ps(k), k_rest: _mm512_set1_ps(k * rest), c: _mm512_set1_ps(c) }
    }
}

/// Positions and velocities of 16 nodes.
#[derive(Clone, Copy)]
struct Nodes {
    x: [__m512; 3],
    v: [__m512; 3],
}

/// Force on end `a` of 16 springs `a -> b`, zero in lanes outside `valid`
/// (without `DAMP`, no dashpot term and no velocities read).
#[inline]
#[target_feature(enable = "avx512f")]
fn spring<const DAMP: bool>(a: &Nodes, b: &Nodes, s: Spring, valid: __mmask16) -> [__m512; 3] {
    let d = [_mm512_sub_ps(b.x[0], a.x[0]), _mm512_sub_ps(b.x[1], a.x[1]), _mm512_sub_ps(b.x[2], a.x[2])];
    let l2 = _mm512_fmadd_ps(d[2], d[2], _mm512_fmadd_ps(d[1], d[1], _mm512_mul_ps(d[0], d[0])));
    let l = _mm512_sqrt_ps(l2);
    let inv = _mm512_div_ps(_mm512_set1_ps(1.0), l);
    let stretch = _mm512_fmsub_ps(s.k, l, s.k_rest);
    // (k (l - L) + c dv·d / l) / l
    let t = if DAMP {
        let dv = [_mm512_sub_ps(b.v[0], a.v[0]), _mm512_sub_ps(b.v[1], a.v[1]), _mm512_sub_ps(b.v[2], a.v[2])];
        let dvd = _mm512_fmadd_ps(d[2], dv[2], _mm512_fmadd_ps(d[1], dv[1], _mm512_mul_ps(d[0], dv[0])));
        _mm512_fmadd_ps(_mm512_mul_ps(s.c, dvd), inv, stretch)
    } else {
        stretch
    };
    // Zero-length springs (and masked lanes) give no force rather than NaN.
    let nonzero = _mm512_cmp_ps_mask::<_CMP_GT_OQ>(l2, _mm512_setzero_ps());
    let coef = _mm512_maskz_mov_ps(valid & nonzero, _mm512_mul_ps(t, inv));
    [_mm512_mul_ps(coef, d[0]), _mm512_mul_ps(coef, d[1]), _mm512_mul_ps(coef, d[2])]
}

/// Lanes `l` with `i0 + l + shift < limit`.
fn mask_below(i0: usize, shift: usize, limit: usize) -> __mmask16 {
    let room = limit.saturating_sub(i0 + shift).min(16);
    ((1u32 << room) - 1) as __mmask16
}

/// Per-band pointers and constants.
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

impl Grid<'_> {
    /// 16 nodes of the row at `base` from column `i`, masked (masked lanes
    /// read nothing; velocities only with `DAMP`).
    #[inline]
    #[target_feature(enable = "avx512f")]
    fn load<const DAMP: bool>(&self, base: usize, i: usize, m: __mmask16) -> Nodes {
        let at = base + i;
        let ld = |s: &[f32]| {
            // SAFETY: lanes outside `m` are not accessed; `m` keeps the rest inside the row.
            unsafe { _mm512_maskz_loadu_ps(m, s.as_ptr().wrapping_add(at)) }
        };
        let x = [ld(self.x[0]), ld(self.x[1]), ld(self.x[2])];
        let v = if DAMP { [ld(self.v[0]), ld(self.v[1]), ld(self.v[2])] } else { [_mm512_setzero_ps(); 3] };
        Nodes { x, v }
    }
}

#[inline]
#[target_feature(enable = "avx512f")]
fn load3(buf: &Vec3s<f32>, i: usize, m: __mmask16) -> [__m512; 3] {
    // SAFETY: masked lanes are not accessed; callers keep the rest inside the buffer.
    let ld = |s: &[f32]| unsafe { _mm512_maskz_loadu_ps(m, s.as_ptr().wrapping_add(i)) };
    [ld(&buf.x), ld(&buf.y), ld(&buf.z)]
}

#[inline]
#[target_feature(enable = "avx512f")]
fn store3(buf: &mut Vec3s<f32>, i: usize, m: __mmask16, f: [__m512; 3]) {
    // SAFETY: masked lanes are not accessed; callers keep the rest inside the buffer.
    unsafe {
        _mm512_mask_storeu_ps(buf.x.as_mut_ptr().wrapping_add(i), m, f[0]);
        _mm512_mask_storeu_ps(buf.y.as_mut_ptr().wrapping_add(i), m, f[1]);
        _mm512_mask_storeu_ps(buf.z.as_mut_ptr().wrapping_add(i), m, f[2]);
    }
}

/// Rolling buffers (f32 view of the band's scratch): V at `[i]`, D at `[i+1]`,
/// A at `[i]`, BV at `[i]`, by row parity (BV by row mod 3).
struct Rolling<'a> {
    v: [&'a mut Vec3s<f32>; 2],
    d: [&'a mut Vec3s<f32>; 2],
    a: [&'a mut Vec3s<f32>; 2],
    bv: [&'a mut Vec3s<f32>; 3],
}

/// Evaluates every spring of row `j`, stores its down springs for the rows
/// below, and when `acc` is given writes row `j`'s accelerations into it.
#[target_feature(enable = "avx512f")]
fn row<const DAMP: bool, const BEND: bool, const GRAV: bool>(
    gr: &Grid,
    j: usize,
    r: &mut Rolling,
    mut acc: Option<(&mut Vec3s<f32>, usize)>,
) {
    let (w, h) = (gr.w, gr.h);
    let (cur, prev, bcur, bprev) = (j % 2, (j + 1) % 2, j % 3, (j + 1) % 3);
    let below1 = j + 1 < h;
    let below2 = j + 2 < h;
    let zero = _mm512_setzero_ps();
    let (b0, b1, b2) = (gr.rows.base(j), gr.rows.base(j + 1), gr.rows.base(j + 2));
    let (mut h_prev, mut bh_prev, mut a_prev) = ([zero; 3], [zero; 3], [zero; 3]);
    let mut i0 = 0;
    while i0 < w {
        let m0 = mask_below(i0, 0, w);
        let m1 = mask_below(i0, 1, w);
        let m2 = mask_below(i0, 2, w);
        let p0 = gr.load::<DAMP>(b0, i0, m0);
        let p1 = gr.load::<DAMP>(b0, i0 + 1, m1);
        let (mb0, mb1) = if below1 { (m0, m1) } else { (0, 0) };
        let q0 = gr.load::<DAMP>(b1, i0, mb0);
        let q1 = gr.load::<DAMP>(b1, i0 + 1, mb1);
        let fh = spring::<DAMP>(&p0, &p1, gr.st, m1);
        let fv = spring::<DAMP>(&p0, &q0, gr.st, mb0);
        let fd = spring::<DAMP>(&p0, &q1, gr.sh, mb1);
        let fa = spring::<DAMP>(&p1, &q0, gr.sh, mb1);
        let (fbh, fb) = if BEND {
            let p2 = gr.load::<DAMP>(b0, i0 + 2, m2);
            let mbb = if below2 { m0 } else { 0 };
            let r0 = gr.load::<DAMP>(b2, i0, mbb);
            (spring::<DAMP>(&p0, &p2, gr.bd, m2), spring::<DAMP>(&p0, &r0, gr.bd, mbb))
        } else {
            ([zero; 3], [zero; 3])
        };
        store3(r.v[cur], i0, m0, fv);
        store3(r.d[cur], i0 + 1, m1, fd);
        store3(r.a[cur], i0, m0, fa);
        if BEND {
            store3(r.bv[bcur], i0, m0, fb);
        }
        if let Some((acc, off)) = acc.as_mut() {
            let vp = load3(r.v[prev], i0, m0);
            let dp = load3(r.d[prev], i0, m0);
            let ap = load3(r.a[prev], i0, m0);
            let bp = if BEND { load3(r.bv[bprev], i0, m0) } else { [zero; 3] };
            // SAFETY: m0 keeps lanes inside the row.
            let im = unsafe { _mm512_maskz_loadu_ps(m0, gr.inv_m.as_ptr().wrapping_add(j * w + i0)) };
            let free = _mm512_cmp_ps_mask::<_CMP_GT_OQ>(im, zero);
            let mut out = [zero; 3];
            for c in 0..3 {
                let hs = _mm512_alignr_epi32::<15>(_mm512_castps_si512(fh[c]), _mm512_castps_si512(h_prev[c]));
                let bhs = _mm512_alignr_epi32::<14>(_mm512_castps_si512(fbh[c]), _mm512_castps_si512(bh_prev[c]));
                let as_ = _mm512_alignr_epi32::<15>(_mm512_castps_si512(fa[c]), _mm512_castps_si512(a_prev[c]));
                let mut f = _mm512_sub_ps(fh[c], _mm512_castsi512_ps(hs));
                if BEND {
                    f = _mm512_add_ps(f, _mm512_sub_ps(fbh[c], _mm512_castsi512_ps(bhs)));
                }
                f = _mm512_add_ps(f, _mm512_sub_ps(fv[c], vp[c]));
                f = _mm512_add_ps(f, _mm512_sub_ps(fd[c], dp[c]));
                f = _mm512_add_ps(f, _mm512_sub_ps(_mm512_castsi512_ps(as_), ap[c]));
                if BEND {
                    f = _mm512_add_ps(f, _mm512_sub_ps(fb[c], bp[c]));
                }
                out[c] = if GRAV {
                    _mm512_maskz_fmadd_ps(free, im, f, _mm512_set1_ps(gr.g[c]))
                } else {
                    _mm512_maskz_mul_ps(free, im, f)
                };
            }
            store3(acc, *off + i0, m0, out);
        }
        (h_prev, bh_prev, a_prev) = (fh, fbh, fa);
        i0 += 16;
    }
}

/// Runs one band of rows with the kernel for `terms`.
///
/// # Panics
/// If `T` is not f32 or the CPU lacks AVX-512F (callers check [`applies`]).
pub(crate) fn band<T: Real>(b: &Band<T>, s: &mut RowScratch<T>, terms: Terms) -> Tally {
    assert!(applies::<T>() && is_x86_feature_detected!("avx512f"));
    let mut t = Tally::default();
    // SAFETY: AVX-512F is present (checked above).
    unsafe { super::specialised!(terms, band_avx512::<T>(b, s, &mut t)) };
    t.work.springs_evaluated = b.springs_evaluated(terms.bending);
    t
}

#[target_feature(enable = "avx512f")]
fn band_avx512<T: Real, const DAMP: bool, const BEND: bool, const GRAV: bool>(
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
        row::<DAMP, BEND, GRAV>(&gr, j, &mut r, None);
    }
    clear_above(&mut r, r0);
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
/// If `T` is not f32 or the CPU lacks AVX-512F (callers check [`applies`]).
pub(crate) fn stage_rows<T: Real>(
    model: &Model<T>,
    g: &GridSprings<T>,
    terms: Terms,
    src: Source<T>,
    rows: Range<usize>,
    s: &mut RowScratch<T>,
) {
    assert!(applies::<T>() && is_x86_feature_detected!("avx512f"));
    // SAFETY: AVX-512F is present (checked above).
    unsafe { super::specialised!(terms, stage_rows_avx512::<T>(model, g, src, rows, s)) };
}

#[target_feature(enable = "avx512f")]
fn stage_rows_avx512<T: Real, const DAMP: bool, const BEND: bool, const GRAV: bool>(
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
        row::<DAMP, BEND, GRAV>(&gr, j, &mut r, Some((&mut *acc, (j - rows.start) * w)));
    }
}

impl<'a> Grid<'a> {
    #[target_feature(enable = "avx512f")]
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
            st: Spring::new(&g.structural),
            sh: Spring::new(&g.shear),
            bd: Spring::new(&g.bending),
        }
    }
}

fn zero(b: &mut Vec3s<f32>) {
    for c in [&mut b.x, &mut b.y, &mut b.z] {
        c.fill(0.0);
    }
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
    let _ = f32s_mut::<T>;
    // SAFETY: T is f32 (checked above), so the two types are the same.
    unsafe { &mut *(f as *mut Vec3s<T>).cast::<Vec3s<f32>>() }
}
