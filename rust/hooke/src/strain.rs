//! The largest strain `|l/L − 1|` of a state's springs: how far the worst
//! spring is from its rest length. Implicit integrators stay finite at any
//! step, so a state can be wrong without blowing up; a spring stretched far
//! beyond anything the scene's load can do is how that shows.
//!
//! What counts as too far depends on the scene: the benchmark cloth keeps
//! `k` fixed while its spacing shrinks, so near its pins the 200x200 cloth
//! stretches to three times its rest length in the converged motion (the
//! f64 RK4 reference at 1e-4 s: strain 0.96 at 0.2 s, 2.1 at 0.5 s, 0.19 at
//! 1 s), the 50x50 one only by 10%. A fixed bound such as 50% would call
//! the right answer unstable there, so [`StrainLimit`] bounds each spring by
//! what twice the whole scene's weight could stretch it.

use crate::model::{GridSprings, SpringParams, Springs};
use crate::simd::multiversion;
use crate::{Model, Real, Vec3s};

/// The largest `|l/L − 1|` over the springs of `model` at `pos`, in f64
/// (NaN if a length is NaN). Grids run family by family over rows of nodes
/// (vectorised); lists spring by spring.
pub fn max_strain<T: Real>(model: &Model<T>, pos: &Vec3s<T>) -> f64 {
    match &model.springs {
        Springs::Grid(g) => grid(g, pos),
        Springs::List(l) => {
            let mut worst = 0.0f64;
            for s in 0..l.len() {
                let (a, b) = (l.a[s] as usize, l.b[s] as usize);
                let d = [pos.x[b] - pos.x[a], pos.y[b] - pos.y[a], pos.z[b] - pos.z[a]];
                let len = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).to_f64().sqrt();
                let e = (len / l.rest[s].to_f64() - 1.0).abs();
                if e.is_nan() {
                    return f64::NAN;
                }
                worst = worst.max(e);
            }
            worst
        }
    }
}

/// Per-spring strain bounds: `max(1, 2 W / (k L))`, with `W` the weight of
/// every free node, so no spring may stretch past double its length or past
/// what twice the scene's weight hanging from it would do.
#[derive(Clone, Debug, PartialEq)]
pub struct StrainLimit {
    weight: f64,
}

impl StrainLimit {
    pub fn new<T: Real>(model: &Model<T>) -> Self {
        let g = model.gravity.iter().map(|c| c.to_f64().powi(2)).sum::<f64>().sqrt();
        let mass: f64 =
            (0..model.node_count()).filter(|&i| model.node_inv_mass[i] > T::ZERO).map(|i| model.node_mass[i]).sum();
        Self { weight: mass * g }
    }

    /// The bound of a spring of stiffness `k` and rest length `rest`.
    pub fn of(&self, k: f64, rest: f64) -> f64 {
        let load = if k > 0.0 && rest > 0.0 { 2.0 * self.weight / (k * rest) } else { 0.0 };
        load.max(1.0)
    }

    /// The largest `strain / bound` over the springs at `pos` (NaN if a length is NaN).
    pub fn worst_ratio<T: Real>(&self, model: &Model<T>, pos: &Vec3s<T>) -> f64 {
        match &model.springs {
            Springs::Grid(g) => grid_by_family(g, pos, |p| self.of(p.k.to_f64(), p.rest.to_f64())),
            Springs::List(l) => {
                let mut worst = 0.0f64;
                for s in 0..l.len() {
                    let (a, b) = (l.a[s] as usize, l.b[s] as usize);
                    let d = [pos.x[b] - pos.x[a], pos.y[b] - pos.y[a], pos.z[b] - pos.z[a]];
                    let len = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).to_f64().sqrt();
                    let rest = l.rest[s].to_f64();
                    let e = (len / rest - 1.0).abs() / self.of(l.k[s].to_f64(), rest);
                    if e.is_nan() {
                        return f64::NAN;
                    }
                    worst = worst.max(e);
                }
                worst
            }
        }
    }
}

fn grid<T: Real>(g: &GridSprings<T>, pos: &Vec3s<T>) -> f64 {
    grid_by_family(g, pos, |_| 1.0)
}

/// The largest strain over a grid's families, each divided by `scale(family)`.
fn grid_by_family<T: Real>(g: &GridSprings<T>, pos: &Vec3s<T>, scale: impl Fn(&SpringParams<T>) -> f64) -> f64 {
    let (w, h) = (g.w, g.h);
    // (di, dj, family) of the springs going right and down from each node.
    let families: [(usize, usize, isize, &SpringParams<T>); 6] = [
        (1, 0, 0, &g.structural),
        (0, 1, 0, &g.structural),
        (1, 1, 0, &g.shear),
        (1, 1, 1, &g.shear),
        (2, 0, 0, &g.bending),
        (0, 2, 0, &g.bending),
    ];
    let bending = g.bending.k != T::ZERO || g.bending.c != T::ZERO;
    let mut worst = 0.0f64;
    for (di, dj, anti, p) in families {
        if std::ptr::eq(p, &g.bending) && !bending {
            continue;
        }
        if di >= w.max(1) && di > 0 || dj >= h.max(1) && dj > 0 {
            continue;
        }
        let (mut lo, mut hi) = (f64::INFINITY, 0.0f64);
        for j in 0..h - dj {
            let len = w - di;
            // The anti-diagonal shear spring joins (i+1, j) to (i, j+1).
            let (a, b) = if anti == 1 { (j * w + 1, (j + 1) * w) } else { (j * w, (j + dj) * w + di) };
            let pa = [&pos.x[a..a + len], &pos.y[a..a + len], &pos.z[a..a + len]];
            let pb = [&pos.x[b..b + len], &pos.y[b..b + len], &pos.z[b..b + len]];
            let (l, hgh) = length2_range(pa, pb);
            if !(l.is_finite() && hgh.is_finite()) {
                return f64::NAN;
            }
            lo = lo.min(l.to_f64());
            hi = hi.max(hgh.to_f64());
        }
        let rest = p.rest.to_f64();
        if !(lo.is_finite() && hi.is_finite()) {
            return f64::NAN;
        }
        let sc = scale(p);
        worst = worst.max((hi.sqrt() / rest - 1.0) / sc).max((1.0 - lo.sqrt() / rest) / sc);
    }
    worst
}

multiversion! {
    /// Smallest and largest squared length of a run of node pairs (NaN-propagating).
    fn length2_range<T: Real>(a: [&[T]; 3], b: [&[T]; 3]) -> (T, T) => length2_range_body
}

#[inline(always)]
fn length2_range_body<T: Real>(a: [&[T]; 3], b: [&[T]; 3]) -> (T, T) {
    const LANES: usize = 8;
    let n = a[0].len();
    let (ax, ay, az) = (&a[0][..n], &a[1][..n], &a[2][..n]);
    let (bx, by, bz) = (&b[0][..n], &b[1][..n], &b[2][..n]);
    let big = T::from_f64(f64::MAX);
    let (mut lo, mut hi) = ([big; LANES], [T::ZERO; LANES]);
    let mut nan = T::ZERO;
    for k in 0..n {
        let (dx, dy, dz) = (bx[k] - ax[k], by[k] - ay[k], bz[k] - az[k]);
        let l2 = dx * dx + dy * dy + dz * dz;
        let lane = k % LANES;
        // Selects keep the lanes branch-free; a NaN is carried apart.
        lo[lane] = if l2 < lo[lane] { l2 } else { lo[lane] };
        hi[lane] = if l2 > hi[lane] { l2 } else { hi[lane] };
        // `l2 · 0` is 0 for finite lengths and NaN for NaN or infinite ones.
        nan += l2 * T::ZERO;
    }
    let l = lo.iter().copied().fold(big, |m, v| if v < m { v } else { m });
    let h = hi.iter().copied().fold(T::ZERO, |m, v| if v > m { v } else { m });
    (l + nan, h + nan)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ClothSpec;

    #[test]
    fn grid_and_list_agree_and_find_the_stretched_spring() {
        let scene = ClothSpec::new(7, 5).build::<f64>().unwrap();
        let mut pos = scene.initial.pos.clone();
        assert!(max_strain(&scene.model, &pos) < 1e-12, "at rest");
        // Pull node (3, 2) 0.5 spacing along x: its right structural spring shortens by half.
        let i = 2 * 7 + 3;
        pos.x[i] += 0.5 / 6.0;
        let grid = max_strain(&scene.model, &pos);
        let mut list = scene.model.clone();
        list.springs = Springs::List(scene.model.springs.as_list().into_owned());
        let listed = max_strain(&list, &pos);
        assert!((grid - listed).abs() < 1e-12, "{grid} vs {listed}");
        assert!((grid - 0.5).abs() < 1e-12, "strain {grid}");
        // The 6x4 cloth's limit: 2 · 0.1 kg/m² · 1 m · 0.667 m · 9.81 / (50 N/m · 1/6 m) = 0.157, so 1.
        let limit = StrainLimit::new(&scene.model);
        assert!((limit.of(50.0, 1.0 / 6.0) - 1.0).abs() < 1e-12);
        assert!((limit.worst_ratio(&scene.model, &pos) - 0.5).abs() < 1e-12);
        assert!((limit.worst_ratio(&list, &pos) - 0.5).abs() < 1e-12);
        // A finer cloth under the same load: 2 W / (k L) = 2 · 0.0667 · 9.81 / (50 / 99) = 2.59.
        let fine = ClothSpec::new(100, 67).build::<f64>().unwrap();
        let l = StrainLimit::new(&fine.model);
        let free = (0..fine.model.node_count()).filter(|&i| fine.model.node_inv_mass[i] > 0.0);
        let w = free.map(|i| fine.model.node_mass[i]).sum::<f64>() * 9.81;
        assert!((l.of(50.0, 1.0 / 99.0) - 2.0 * w * 99.0 / 50.0).abs() < 1e-9);
        pos.y[0] = f64::NAN;
        assert!(max_strain(&scene.model, &pos).is_nan());
    }
}
