//! Choosing the lattice spacing (and shift) that gives a requested node count.
//!
//! The node count of a stuffed mesh is a step function of the spacing, so the search
//! evaluates it at chosen spacings and keeps the best. Everything is deterministic: the
//! same request always tries the same lattices in the same order.
//!
//! * Smooth bodies (sphere, torus) use lattices mirror-symmetric about the coordinate
//!   planes: a few fixed-point steps `h <- h * (n / target)^(1/3)` land near the
//!   target, then a scan of spacings around it picks the closest count, taking the
//!   middle of the range of spacings that give it. If that is more than 2 % off, the
//!   lattice shifted by half a spacing along an axis is searched the same way.
//! * The box is faceted along the lattice axes, so its node count depends only on
//!   which lattice planes warping pulls onto its six faces (see [`box_node_count`]).
//!   The search enumerates those layouts, shifts the lattice so that each layout is
//!   centred on the box, and adds a scan of spacings within each promising layout,
//!   because strongly squashed boundary layers add a few nodes along the box's edges.

use crate::Shape;
use crate::shape::BOX_HALF_SIDE;
use crate::stuffing::Stuffing;

/// A lattice to try: spacing, shift (in spacings) and the node count it gives.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Candidate {
    pub(crate) spacing: f64,
    pub(crate) offset: [f64; 3],
    pub(crate) nodes: usize,
    /// Lower is preferred among candidates with the same count error.
    preference: f64,
}

/// Largest relative warp of a box face in the box layouts, in spacings (below the
/// axis-edge warp limit of 0.25 with room for rounding).
const MAX_SQUASH: f64 = 0.24;
/// Relative count error below which the smooth search skips the second lattice.
const SMOOTH_GOOD_ENOUGH: f64 = 0.02;
/// Relative count error below which the box search skips scanning spacings.
const BOX_GOOD_ENOUGH: f64 = 0.005;
/// Targets above this get only the cheap part of the search.
const LARGE_TARGET: usize = 200_000;

/// Candidate lattices for about `target` nodes, best first.
pub(crate) fn candidates(shape: Shape, target: usize) -> Vec<Candidate> {
    let mut found = match shape {
        Shape::Box => box_candidates(target),
        Shape::Sphere | Shape::Torus => smooth_candidates(shape, target),
    };
    found.sort_by(|a, b| {
        a.nodes.abs_diff(target).cmp(&b.nodes.abs_diff(target)).then(a.preference.total_cmp(&b.preference))
    });
    found.dedup_by(|a, b| a.nodes == b.nodes && a.offset == b.offset);
    found
}

/// Relative difference between `nodes` and `target`.
pub(crate) fn relative_error(nodes: usize, target: usize) -> f64 {
    nodes.abs_diff(target) as f64 / target.max(1) as f64
}

/// Node count of the stuffing at spacing `h` and shift `offset`, if the lattice is usable.
fn count(shape: Shape, h: f64, offset: [f64; 3]) -> Option<usize> {
    Stuffing::new(shape, h, offset).ok().map(|s| s.node_count())
}

/// A first guess of the spacing: a BCC lattice has two vertices per cube of side `h`,
/// and stuffing adds about 1.3 nodes per `h^2` of surface.
fn estimate_spacing(shape: Shape, target: usize) -> f64 {
    let (v, a, n) = (shape.volume(), shape.area(), target as f64);
    let mut h = (2.0 * v / n).cbrt();
    // Newton steps on 2 v / h^3 + 1.3 a / h^2 = n, which is decreasing and convex in h.
    for _ in 0..20 {
        let f = 2.0 * v / h.powi(3) + 1.3 * a / h.powi(2) - n;
        let df = -6.0 * v / h.powi(4) - 2.6 * a / h.powi(3);
        h -= f / df;
    }
    h
}

/// The search for smooth bodies described in the module documentation.
fn smooth_candidates(shape: Shape, target: usize) -> Vec<Candidate> {
    /// Relative half-width of the scanned window of spacings (about 12 % in nodes).
    const WINDOW: f64 = 0.04;
    /// Spacings scanned in the window.
    const SAMPLES: usize = 33;
    let mut found: Vec<Candidate> = Vec::new();
    // Shifts by half a spacing along some axes keep the lattice mirror-symmetric about
    // the coordinate planes. (Shifting along all three gives the same BCC lattice back,
    // and for the sphere the three single-axis shifts are rotations of each other.)
    let offsets: &[[f64; 3]] = match shape {
        Shape::Sphere => &[[0.0; 3], [0.5, 0.0, 0.0]],
        _ => &[[0.0; 3], [0.5, 0.0, 0.0], [0.0, 0.5, 0.0]],
    };
    for (which, &offset) in offsets.iter().enumerate() {
        if found.iter().any(|c| relative_error(c.nodes, target) <= SMOOTH_GOOD_ENOUGH) {
            break;
        }
        let mut h = estimate_spacing(shape, target);
        let mut last = None;
        for _ in 0..if target > LARGE_TARGET { 6 } else { 3 } {
            let Some(n) = count(shape, h, offset) else {
                break;
            };
            last = Some((h, n));
            let ratio = (n.max(1) as f64 / target as f64).cbrt();
            if (ratio - 1.0).abs() < 2e-4 {
                break;
            }
            h *= ratio;
        }
        if target > LARGE_TARGET {
            // Counts this large change smoothly with the spacing; no scan needed.
            if let Some((h, n)) = last {
                found.push(Candidate { spacing: h, offset, nodes: n, preference: which as f64 });
            }
            continue;
        }
        let scan: Vec<(f64, usize)> = (0..SAMPLES)
            .filter_map(|s| {
                let t = s as f64 / (SAMPLES - 1) as f64;
                let hs = h * (1.0 - WINDOW + 2.0 * WINDOW * t);
                Some((hs, count(shape, hs, offset)?))
            })
            .collect();
        found.extend(plateau_middles(&scan, offset, which as f64));
    }
    found
}

/// One candidate per run of equal counts in a scan over increasing spacings, at the
/// run's middle.
///
/// Longer runs are preferred: their middles lie further from the thresholds where the
/// count changes, which is where stuffing makes its worst tets. `base` is added to the
/// preference.
fn plateau_middles(scan: &[(f64, usize)], offset: [f64; 3], base: f64) -> Vec<Candidate> {
    let mut out = Vec::new();
    let mut start = 0;
    while start < scan.len() {
        let mut end = start + 1;
        while end < scan.len() && scan[end].1 == scan[start].1 {
            end += 1;
        }
        let (h, nodes) = scan[(start + end - 1) / 2];
        out.push(Candidate { spacing: h, offset, nodes, preference: base + 1.0 / (end - start) as f64 });
        start = end;
    }
    out
}

/// Layout of the lattice planes along one axis of the box.
///
/// From one face to the other there are `planes + 1` planes, half a spacing apart and
/// alternating between corner and centre planes; the two outermost ones are warped onto
/// the faces.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub(crate) struct AxisLayout {
    pub(crate) planes: usize,
    pub(crate) corner_first: bool,
}

impl AxisLayout {
    fn corner_last(self) -> bool {
        self.corner_first == (self.planes & 1 == 0)
    }

    /// Numbers of (corner planes, centre planes, inner corner planes, inner centre planes).
    fn plane_counts(self) -> (usize, usize, usize, usize) {
        let total = self.planes + 1;
        let corners = if self.corner_first { total.div_ceil(2) } else { total / 2 };
        let centres = total - corners;
        let ends = |corner: bool| usize::from(self.corner_first == corner) + usize::from(self.corner_last() == corner);
        (corners, centres, corners.saturating_sub(ends(true)), centres.saturating_sub(ends(false)))
    }

    /// Lattice shift (in spacings) that puts the first plane at `-planes * h / 4`, so that
    /// the layout is centred on the box.
    fn offset(self) -> f64 {
        let first = -(self.planes as f64) / 4.0 - if self.corner_first { 0.0 } else { 0.5 };
        first - first.floor()
    }

    /// How far (in spacings) warping moves this axis's end planes at spacing `h`.
    fn squash(self, h: f64) -> f64 {
        (self.planes as f64 / 4.0 - BOX_HALF_SIDE / h).abs()
    }
}

/// Node count of the stuffed box for a layout, without stuffing.
///
/// Corner vertices are the crossings of corner planes on all three axes and centres the
/// crossings of centre planes. Each face additionally gets one cut point on every
/// lattice line through it of the kind not warped onto it, except lines lying in a
/// plane that was itself warped onto a neighbouring face.
pub(crate) fn box_node_count(layout: [AxisLayout; 3]) -> usize {
    let c = layout.map(AxisLayout::plane_counts);
    let mut nodes = c[0].0 * c[1].0 * c[2].0 + c[0].1 * c[1].1 * c[2].1;
    for (a, axis) in layout.iter().enumerate() {
        let (b, d) = ((a + 1) % 3, (a + 2) % 3);
        for corner_face in [axis.corner_first, axis.corner_last()] {
            nodes += if corner_face { c[b].3 * c[d].3 } else { c[b].2 * c[d].2 };
        }
    }
    nodes
}

/// Window of inverse spacings `4 a / h` (`a` the box's half side, so that a layout with
/// `m` planes fits exactly at `m`) for which every axis of `layout` warps as planned,
/// and the inverse spacing that squashes least.
fn inverse_spacing_window(layout: [AxisLayout; 3]) -> (f64, f64, f64) {
    let lo_planes = layout.iter().map(|l| l.planes).min().unwrap_or(0) as f64;
    let hi_planes = layout.iter().map(|l| l.planes).max().unwrap_or(0) as f64;
    // `squash <= MAX_SQUASH` on every axis: |planes - 4 a / h| <= 4 MAX_SQUASH.
    let reach = 4.0 * MAX_SQUASH;
    let (lo, hi) = (hi_planes - reach, lo_planes + reach);
    (lo, hi, 0.5 * (lo_planes + hi_planes))
}

/// The box search described in the module documentation.
fn box_candidates(target: usize) -> Vec<Candidate> {
    let four_a = 4.0 * BOX_HALF_SIDE;
    let make = |layout: [AxisLayout; 3], inverse: f64, nodes: usize| {
        let h = four_a / inverse;
        let squash = layout.iter().map(|l| l.squash(h)).fold(0.0, f64::max);
        Candidate {
            spacing: h,
            offset: layout.map(AxisLayout::offset),
            nodes,
            // Less squash, better tets.
            preference: squash,
        }
    };
    let mut found = Vec::new();
    let mut layouts = Vec::new();
    for base in 2usize.. {
        let options: Vec<AxisLayout> = [base, base + 1]
            .into_iter()
            .flat_map(|planes| [true, false].map(|corner_first| AxisLayout { planes, corner_first }))
            .collect();
        let smallest = box_node_count([options[1]; 3]).min(box_node_count([options[0]; 3]));
        if smallest as f64 > 1.3 * target as f64 {
            break;
        }
        // Axis order does not change the count, so only sorted triples are tried.
        for (i, &x) in options.iter().enumerate() {
            for (j, &y) in options.iter().enumerate().skip(i) {
                for &z in options.iter().skip(j) {
                    let layout = [x, y, z];
                    // All-(base + 1) layouts come with the next base.
                    if layout.iter().all(|l| l.planes == base + 1) {
                        continue;
                    }
                    let nodes = box_node_count(layout);
                    let (_, _, best) = inverse_spacing_window(layout);
                    found.push(make(layout, best, nodes));
                    layouts.push((layout, nodes));
                }
            }
        }
    }
    let good = found.iter().any(|c| relative_error(c.nodes, target) <= BOX_GOOD_ENOUGH);
    if !good && target <= LARGE_TARGET {
        // Strong squashing adds a few nodes along the box's edges, so layouts up to 5 %
        // short of the target are scanned across their window.
        const SAMPLES: usize = 9;
        for (layout, nodes) in layouts {
            let r = nodes as f64 / target as f64;
            if !(0.95..=1.0).contains(&r) {
                continue;
            }
            let (lo, hi, _) = inverse_spacing_window(layout);
            let offset = layout.map(AxisLayout::offset);
            // Increasing spacing means decreasing inverse spacing.
            let scan: Vec<(f64, usize)> = (0..SAMPLES)
                .rev()
                .filter_map(|s| {
                    let h = four_a / (lo + (hi - lo) * (s as f64 + 0.5) / SAMPLES as f64);
                    Some((h, count(Shape::Box, h, offset)?))
                })
                .collect();
            // Scanned counts are not predicted exactly, so they rank after the layouts.
            found.extend(plateau_middles(&scan, offset, 1.0));
        }
    }
    found
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn box_formula_matches_stuffing() {
        // Every layout, centred at its least-squashed spacing, for a range of sizes.
        let mut checked = 0;
        for base in 3..14 {
            for mask in 0..64u32 {
                let layout = [0, 1, 2].map(|a| AxisLayout {
                    planes: base + ((mask >> (2 * a)) & 1) as usize,
                    corner_first: (mask >> (2 * a + 1)) & 1 == 1,
                });
                let (_, _, inverse) = inverse_spacing_window(layout);
                let h = 4.0 * BOX_HALF_SIDE / inverse;
                let offset = layout.map(AxisLayout::offset);
                let actual = count(Shape::Box, h, offset).expect("usable lattice");
                assert_eq!(actual, box_node_count(layout), "layout {layout:?}");
                checked += 1;
            }
        }
        assert_eq!(checked, 11 * 64);
    }

    #[test]
    fn aligned_cube_counts() {
        // n cells per side: (n+1)^3 corners, n^3 centres and n^2 face-centre cut points
        // on each face.
        for n in 2..8usize {
            let layout = [AxisLayout { planes: 2 * n, corner_first: true }; 3];
            assert_eq!(box_node_count(layout), (n + 1).pow(3) + n.pow(3) + 6 * n * n);
        }
    }

    #[test]
    fn spacing_estimate_is_close() {
        for shape in Shape::ALL {
            let h = estimate_spacing(shape, 3000);
            let n = count(shape, h, [0.0; 3]).expect("usable lattice");
            assert!(relative_error(n, 3000) < 0.2, "{shape:?}: {n}");
        }
    }
}
