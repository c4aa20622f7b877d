//! What does not change while stepping: masses, springs, colliders, gravity, drag.

use std::ops::Range;

use crate::Real;

/// Everything that stays fixed while the simulation steps.
///
/// Built once by a scene builder (see [`crate::scene`]), which validates every
/// field; nothing downstream re-checks. Mutations (parameter changes from an
/// app) go through methods that keep the model consistent and bump `version`.
#[derive(Clone, Debug)]
pub struct Model<T> {
    /// Inverse node masses in kg⁻¹, one per node; 0 marks a pinned node.
    pub node_inv_mass: Vec<T>,
    /// Node masses in kg, one per node (pinned nodes keep their mass for energy reports).
    pub node_mass: Vec<f64>,
    /// The springs: a stencil for a regular grid, or an explicit list.
    pub springs: Springs<T>,
    /// Floor plane `y = height`, if the scene has one.
    pub floor: Option<Floor<T>>,
    /// The nodes that can touch a collider, sorted: each tet body's surface
    /// (interior nodes cannot reach the floor before the surface does). `None`:
    /// every node (a cloth is all surface).
    pub surface_nodes: Option<Vec<u32>>,
    /// Gravity in m/s², applied to every free node.
    pub gravity: [T; 3],
    /// Linear air drag in 1/s: velocities decay as `v *= exp(-drag * dt)`. Default 0.
    pub drag: T,
    /// Bodies as contiguous node ranges (a cloth or one tet body each).
    pub bodies: Vec<Body>,
    /// Changes whenever the model changes, so backends can keep derived data.
    pub version: u64,
}

/// One body: a contiguous range of nodes and of the springs between them
/// (for a grid, every spring of the grid).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Body {
    pub name: String,
    pub nodes: Range<usize>,
    pub springs: Range<usize>,
}

/// The floor collider: a horizontal plane.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Floor<T> {
    /// Height of the plane in metres.
    pub height: T,
    /// Normal restitution in [0, 1]: the fraction of normal speed kept after a bounce.
    pub restitution: T,
    /// Coulomb friction coefficient ≥ 0, applied to the contact impulse.
    pub friction: T,
}

/// Stiffness, damping and rest length shared by one family of grid springs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SpringParams<T> {
    /// Stiffness in N/m.
    pub k: T,
    /// Rest length in metres.
    pub rest: T,
    /// Dashpot coefficient in N·s/m.
    pub c: T,
}

/// The springs of a model.
#[derive(Clone, Debug)]
pub enum Springs<T> {
    /// A regular `w x h` grid (node `j*w + i`) with structural, shear and bending springs.
    Grid(GridSprings<T>),
    /// An explicit spring list (tet edges, user meshes).
    List(SpringList<T>),
}

/// The cloth stencil: six spring families, no index arrays.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GridSprings<T> {
    pub w: usize,
    pub h: usize,
    /// (i,j)-(i+1,j) and (i,j)-(i,j+1).
    pub structural: SpringParams<T>,
    /// (i,j)-(i+1,j+1) and (i+1,j)-(i,j+1).
    pub shear: SpringParams<T>,
    /// (i,j)-(i+2,j) and (i,j)-(i,j+2).
    pub bending: SpringParams<T>,
}

/// An explicit spring list with its node incidence (CSR), stored as arrays.
#[derive(Clone, Debug, Default)]
pub struct SpringList<T> {
    /// First node of each spring; forces are `+f` on `a`, `-f` on `b`.
    pub a: Vec<u32>,
    /// Second node of each spring.
    pub b: Vec<u32>,
    /// Rest length in metres, one per spring.
    pub rest: Vec<T>,
    /// Stiffness in N/m, one per spring.
    pub k: Vec<T>,
    /// Dashpot coefficient in N·s/m, one per spring.
    pub c: Vec<T>,
    /// Incidence offsets: the springs of node `i` are `incidence[offsets[i]..offsets[i+1]]`.
    pub offsets: Vec<u32>,
    /// Incident spring of each incidence entry, with bit 31 set where the node is the `b` end.
    pub incidence: Vec<u32>,
    /// The spring's other end, per incidence entry.
    pub incidence_other: Vec<u32>,
    /// +1 where the node is the spring's `a` end, -1 where it is `b` (branch-free gathers).
    pub incidence_sign: Vec<T>,
}

/// Bit 31 of an incidence entry: the node is the spring's `b` end (force enters negated).
pub const INCIDENCE_B: u32 = 1 << 31;

impl<T: Real> SpringList<T> {
    /// Builds the list and its incidence from per-spring arrays (validated by the caller).
    pub fn new(nodes: usize, a: Vec<u32>, b: Vec<u32>, rest: Vec<T>, k: Vec<T>, c: Vec<T>) -> Self {
        let mut counts = vec![0u32; nodes + 1];
        for (&p, &q) in a.iter().zip(&b) {
            counts[p as usize + 1] += 1;
            counts[q as usize + 1] += 1;
        }
        for i in 0..nodes {
            counts[i + 1] += counts[i];
        }
        let offsets = counts;
        let mut fill = offsets.clone();
        let mut incidence = vec![0u32; 2 * a.len()];
        let mut incidence_other = vec![0u32; 2 * a.len()];
        let mut incidence_sign = vec![T::ONE; 2 * a.len()];
        // Springs enter each node's list in spring order, so the gather order is fixed.
        for (s, (&p, &q)) in a.iter().zip(&b).enumerate() {
            let e = fill[p as usize] as usize;
            (incidence[e], incidence_other[e]) = (s as u32, q);
            fill[p as usize] += 1;
            let e = fill[q as usize] as usize;
            (incidence[e], incidence_other[e], incidence_sign[e]) = (s as u32 | INCIDENCE_B, p, -T::ONE);
            fill[q as usize] += 1;
        }
        Self { a, b, rest, k, c, offsets, incidence, incidence_other, incidence_sign }
    }

    pub fn len(&self) -> usize {
        self.a.len()
    }

    pub fn is_empty(&self) -> bool {
        self.a.is_empty()
    }
}

impl<T: Real> GridSprings<T> {
    /// Number of unique springs.
    pub fn count(&self) -> usize {
        let (w, h) = (self.w, self.h);
        let structural = (w - 1) * h + w * (h - 1);
        let shear = 2 * (w - 1) * (h - 1);
        let bending = w.saturating_sub(2) * h + w * h.saturating_sub(2);
        structural + shear + bending
    }

    /// Calls `f(a, b, params)` for every spring, in the list order of [`GridSprings::to_list`].
    pub fn for_each(&self, mut f: impl FnMut(usize, usize, &SpringParams<T>)) {
        let (w, h) = (self.w, self.h);
        let id = |i: usize, j: usize| j * w + i;
        for j in 0..h {
            for i in 0..w {
                if i + 1 < w {
                    f(id(i, j), id(i + 1, j), &self.structural);
                }
                if j + 1 < h {
                    f(id(i, j), id(i, j + 1), &self.structural);
                }
                if i + 1 < w && j + 1 < h {
                    f(id(i, j), id(i + 1, j + 1), &self.shear);
                    f(id(i + 1, j), id(i, j + 1), &self.shear);
                }
                if i + 2 < w {
                    f(id(i, j), id(i + 2, j), &self.bending);
                }
                if j + 2 < h {
                    f(id(i, j), id(i, j + 2), &self.bending);
                }
            }
        }
    }

    /// The same springs as an explicit list (for the list layouts and the GPU).
    pub fn to_list(&self) -> SpringList<T> {
        let n = self.count();
        let (mut a, mut b) = (Vec::with_capacity(n), Vec::with_capacity(n));
        let (mut rest, mut k, mut c) = (Vec::with_capacity(n), Vec::with_capacity(n), Vec::with_capacity(n));
        self.for_each(|p, q, s| {
            a.push(p as u32);
            b.push(q as u32);
            rest.push(s.rest);
            k.push(s.k);
            c.push(s.c);
        });
        SpringList::new(self.w * self.h, a, b, rest, k, c)
    }
}

impl<T: Real> Springs<T> {
    /// Calls `f(a, b, k, rest, c)` for every spring, without building a list.
    pub fn for_each(&self, mut f: impl FnMut(usize, usize, T, T, T)) {
        match self {
            Springs::Grid(g) => g.for_each(|a, b, p| f(a, b, p.k, p.rest, p.c)),
            Springs::List(l) => {
                for s in 0..l.len() {
                    f(l.a[s] as usize, l.b[s] as usize, l.k[s], l.rest[s], l.c[s]);
                }
            }
        }
    }

    /// Number of unique springs.
    pub fn count(&self) -> usize {
        match self {
            Springs::Grid(g) => g.count(),
            Springs::List(l) => l.len(),
        }
    }

    /// The springs as an explicit list (borrowed when already one).
    pub fn as_list(&self) -> std::borrow::Cow<'_, SpringList<T>> {
        match self {
            Springs::Grid(g) => std::borrow::Cow::Owned(g.to_list()),
            Springs::List(l) => std::borrow::Cow::Borrowed(l),
        }
    }

    /// Largest stiffness, N/m.
    pub fn max_stiffness(&self) -> f64 {
        match self {
            Springs::Grid(g) => [g.structural.k, g.shear.k, g.bending.k].iter().map(|k| k.to_f64()).fold(0.0, f64::max),
            Springs::List(l) => l.k.iter().map(|k| k.to_f64()).fold(0.0, f64::max),
        }
    }
}

impl<T: Real> Model<T> {
    pub fn node_count(&self) -> usize {
        self.node_inv_mass.len()
    }

    pub fn spring_count(&self) -> usize {
        self.springs.count()
    }

    /// A fresh version number for a new or changed model.
    pub fn next_version() -> u64 {
        use std::sync::atomic::{AtomicU64, Ordering};
        static NEXT: AtomicU64 = AtomicU64::new(1);
        NEXT.fetch_add(1, Ordering::Relaxed)
    }

    /// Converts the scalar type (f32 model to f64 reference, and back).
    pub fn cast<U: Real>(&self) -> Model<U> {
        let c = |v: T| U::from_f64(v.to_f64());
        let cv = |v: &[T]| v.iter().map(|&x| c(x)).collect::<Vec<U>>();
        let cp = |p: &SpringParams<T>| SpringParams { k: c(p.k), rest: c(p.rest), c: c(p.c) };
        Model {
            node_inv_mass: cv(&self.node_inv_mass),
            node_mass: self.node_mass.clone(),
            springs: match &self.springs {
                Springs::Grid(g) => Springs::Grid(GridSprings {
                    w: g.w,
                    h: g.h,
                    structural: cp(&g.structural),
                    shear: cp(&g.shear),
                    bending: cp(&g.bending),
                }),
                Springs::List(l) => Springs::List(SpringList {
                    a: l.a.clone(),
                    b: l.b.clone(),
                    rest: cv(&l.rest),
                    k: cv(&l.k),
                    c: cv(&l.c),
                    offsets: l.offsets.clone(),
                    incidence: l.incidence.clone(),
                    incidence_other: l.incidence_other.clone(),
                    incidence_sign: cv(&l.incidence_sign),
                }),
            },
            floor: self.floor.map(|f| Floor {
                height: c(f.height),
                restitution: c(f.restitution),
                friction: c(f.friction),
            }),
            surface_nodes: self.surface_nodes.clone(),
            gravity: self.gravity.map(c),
            drag: c(self.drag),
            bodies: self.bodies.clone(),
            version: Self::next_version(),
        }
    }
}
