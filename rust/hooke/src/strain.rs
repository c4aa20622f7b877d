//! The largest strain `|l/L − 1|` of a state's springs: how far the worst
//! spring is from its rest length. Implicit integrators stay finite at any
//! step, so a state can be wrong without blowing up; a spring stretched to
//! twice its length (or collapsed) is how that shows.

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

fn grid<T: Real>(g: &GridSprings<T>, pos: &Vec3s<T>) -> f64 {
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
        worst = worst.max(hi.sqrt() / rest - 1.0).max(1.0 - lo.sqrt() / rest);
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
        nan += l2 - l2;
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
        pos.y[0] = f64::NAN;
        assert!(max_strain(&scene.model, &pos).is_nan());
    }
}
