//! The model on the device: inverse masses and spring topology, uploaded once,
//! and the field layout of the per-node state.

use bytemuck::{Pod, Zeroable};
use hooke::model::GridSprings;
use hooke::{Layout, Model, Springs};

use crate::context::Gpu;
use crate::error::{GpuError, Result};
use crate::kernels::{EvalParams, Pass, WORKGROUP};

/// How spring forces are laid out on the device.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ForceLayout {
    /// Regular grids: one thread per node gathers its 12 stencil springs; no index arrays.
    Stencil,
    /// Spring lists: one thread per node walks its incidence (CSR), each spring evaluated from both ends.
    Gather,
    /// Spring lists: one thread per spring into a per-spring scratch, then a per-node CSR gather.
    Pairs,
}

impl ForceLayout {
    pub const ALL: [ForceLayout; 3] = [ForceLayout::Stencil, ForceLayout::Gather, ForceLayout::Pairs];

    pub fn name(self) -> &'static str {
        match self {
            ForceLayout::Stencil => "stencil",
            ForceLayout::Gather => "gather",
            ForceLayout::Pairs => "pairs",
        }
    }

    /// The default for a model: the stencil for grids (no topology in memory:
    /// a 700x500 cloth's list and incidence would take 76 MB), the one-pass
    /// gather for lists (no per-spring scratch, one dispatch).
    pub fn best_for(model: &Model<f32>) -> Self {
        match model.springs {
            Springs::Grid(_) => ForceLayout::Stencil,
            Springs::List(_) => ForceLayout::Gather,
        }
    }

    /// The device layout for a core [`Layout`] (`colored` has none: the gather needs no colouring).
    pub fn from_core(layout: Layout) -> Option<Self> {
        match layout {
            Layout::Stencil => Some(ForceLayout::Stencil),
            Layout::Gather => Some(ForceLayout::Gather),
            Layout::Pairs => Some(ForceLayout::Pairs),
            Layout::Colored => None,
        }
    }

    /// `layout` if it runs `model`, else the model's default.
    ///
    /// # Errors
    /// `Layout` when the stencil is asked of a spring list.
    pub fn resolve(layout: Option<Self>, model: &Model<f32>) -> Result<Self> {
        match (layout, &model.springs) {
            (Some(ForceLayout::Stencil), Springs::List(_)) => {
                Err(GpuError::Layout("the stencil layout needs a regular grid; this model has a spring list".into()))
            }
            (Some(l), _) => Ok(l),
            (None, _) => Ok(Self::best_for(model)),
        }
    }
}

/// Elements per component of a field: the node count rounded up to 64 (256 bytes),
/// so every component starts on a 256-byte boundary (bindable and copyable alone).
pub(crate) fn stride_for(n: usize) -> u64 {
    (n as u64).max(1).next_multiple_of(64)
}

/// One incidence entry of the gather layout (`Entry` in `force_gather.wgsl`).
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
struct GatherEntry {
    other: u32,
    rest: f32,
    k: f32,
    c: f32,
}

/// One spring of the pairs layout (`Spring` in `spring_pairs.wgsl`).
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
struct PairSpring {
    a: u32,
    b: u32,
    rest: f32,
    k: f32,
    c: f32,
}

/// Elements of the Chebyshev control block (ω, iterations since the restart, smallest norm, unused).
pub(crate) const CONTROL: u64 = 4;

/// Where the fields live in the fields buffer (element offsets, f32 each).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct FieldLayout {
    /// Elements between the components of a node field.
    pub stride: u64,
    /// Node fields (3 components each).
    pub fields: u64,
    /// First element of the per-spring force scratch (pairs only) and its component stride.
    pub spring_base: u64,
    pub spring_stride: u64,
    /// First element of the scalars (the projective iterations' control block,
    /// then one norm partial per workgroup of nodes), and how many (padded to 64).
    pub scalar_base: u64,
    pub scalars: u64,
}

impl FieldLayout {
    /// `iterative`: room for the projective iterations' control and norm partials.
    pub fn new(nodes: usize, fields: usize, springs_scratch: Option<usize>, iterative: bool) -> Self {
        let stride = stride_for(nodes);
        let spring_stride = springs_scratch.map_or(0, |s| (s as u64).max(1).next_multiple_of(64));
        let spring_base = 3 * stride * fields as u64;
        let scalars = if iterative { (CONTROL + Self::groups(nodes) as u64).next_multiple_of(64) } else { 0 };
        Self {
            stride,
            fields: fields as u64,
            spring_base,
            spring_stride,
            scalar_base: spring_base + 3 * spring_stride,
            scalars,
        }
    }

    /// Workgroups of a pass over `nodes` nodes: the norm partials an iteration writes.
    pub fn groups(nodes: usize) -> u32 {
        (nodes as u64).div_ceil(WORKGROUP as u64) as u32
    }

    /// First element of the Chebyshev control block.
    pub fn control(&self) -> u64 {
        self.scalar_base
    }

    /// First element of the norm partials.
    pub fn partials(&self) -> u64 {
        self.scalar_base + CONTROL
    }

    /// First element of field `f`.
    pub fn field(&self, f: usize) -> u64 {
        3 * self.stride * f as u64
    }

    /// Bytes of the whole fields buffer.
    pub fn bytes(&self) -> u64 {
        4 * (self.scalar_base + self.scalars)
    }

    /// Byte range of node field `f` (all three components, padding included).
    pub fn field_bytes(&self, f: usize) -> (u64, u64) {
        (4 * self.field(f), 4 * 3 * self.stride)
    }
}

/// The spring topology on the device.
enum Topology {
    Stencil { w: u32, h: u32, families: [[f32; 4]; 3] },
    Gather { first: wgpu::Buffer, entries: wgpu::Buffer },
    Pairs { springs: wgpu::Buffer, first: wgpu::Buffer, incidence: wgpu::Buffer, count: u32 },
}

/// What the projective iterations read besides the fields: the masses, and the
/// springs as the core's operator walks them (a grid's stencil families, or a
/// list's per-node incidence, whatever the force layout). Nothing here depends
/// on dt: the weights `βc + β²k` are formed in the passes.
struct ProjectiveData {
    /// `m_i` (kg) at free nodes, 0 at pinned ones (which the passes leave alone).
    mass: wgpu::Buffer,
    springs: ProjectiveSprings,
}

enum ProjectiveSprings {
    Grid {
        w: u32,
        h: u32,
        families: [[f32; 4]; 3],
    },
    /// The gather layout's CSR (shared with it when that is the force layout).
    List {
        first: wgpu::Buffer,
        entries: wgpu::Buffer,
    },
}

/// A model's static data on the device, uploaded once.
pub(crate) struct DeviceModel {
    pub nodes: u32,
    pub layout: ForceLayout,
    pub springs: usize,
    /// The model version this upload belongs to.
    pub version: u64,
    /// The force terms the model has (each force pass is compiled for them).
    pub terms: hooke::force::Terms,
    gravity: [f32; 4],
    inv_mass: wgpu::Buffer,
    topo: Topology,
    projective: Option<ProjectiveData>,
    bytes: u64,
}

/// Bytes of a model's static data on the device in `layout` (what
/// [`DeviceModel::upload`] allocates), with the projective iterations' data if `projective`.
pub(crate) fn model_bytes(model: &Model<f32>, layout: ForceLayout, projective: bool) -> u64 {
    let n = model.node_count() as u64;
    let s = model.spring_count() as u64;
    let pad = |b: u64| b.max(16).next_multiple_of(4);
    let inv_mass = pad(4 * n);
    let gather = pad(4 * (n + 1)) + pad(16 * 2 * s);
    let forces = match layout {
        ForceLayout::Stencil => 0,
        ForceLayout::Gather => gather,
        ForceLayout::Pairs => pad(20 * s) + pad(4 * (n + 1)) + pad(4 * 2 * s),
    };
    // Masses, and a list's incidence entries unless the gather layout has them already.
    let iterations = match (&model.springs, layout) {
        _ if !projective => 0,
        (Springs::Grid(_), _) | (Springs::List(_), ForceLayout::Gather) => pad(4 * n),
        (Springs::List(_), _) => pad(4 * n) + gather,
    };
    inv_mass + forces + iterations
}

/// The gather layout's incidence: each node's first entry, and the entries.
fn gather_entries(gpu: &Gpu, list: &hooke::model::SpringList<f32>) -> Result<(wgpu::Buffer, wgpu::Buffer)> {
    let mut entries = Vec::with_capacity(list.incidence.len());
    for (&e, &other) in list.incidence.iter().zip(&list.incidence_other) {
        let s = (e & !hooke::model::INCIDENCE_B) as usize;
        entries.push(GatherEntry { other, rest: list.rest[s], k: list.k[s], c: list.c[s] });
    }
    Ok((
        gpu.storage_init("node_first", bytemuck::cast_slice(&list.offsets))?,
        gpu.storage_init("incidence_entries", bytemuck::cast_slice(&entries))?,
    ))
}

impl DeviceModel {
    /// Uploads a model's masses and springs in `layout`, and what the
    /// projective iterations read if `projective`.
    ///
    /// # Errors
    /// `Layout` for the stencil on a list, `TooLarge`/`OutOfMemory` from the allocations.
    pub fn upload(gpu: &Gpu, model: &Model<f32>, layout: ForceLayout, projective: bool) -> Result<Self> {
        let nodes = u32::try_from(model.node_count()).map_err(|_| GpuError::TooLarge {
            what: "nodes",
            need: model.node_count() as u64,
            limit: u32::MAX as u64,
        })?;
        let inv_mass = gpu.storage_init("node_inv_mass", bytemuck::cast_slice(&model.node_inv_mass))?;
        let g = model.gravity;
        let topo = match (layout, &model.springs) {
            (ForceLayout::Stencil, Springs::Grid(grid)) => stencil(grid),
            (ForceLayout::Stencil, Springs::List(_)) => {
                return Err(GpuError::Layout(
                    "the stencil layout needs a regular grid; this model has a spring list".into(),
                ));
            }
            (ForceLayout::Gather, springs) => {
                let (first, entries) = gather_entries(gpu, &springs.as_list())?;
                Topology::Gather { first, entries }
            }
            (ForceLayout::Pairs, springs) => {
                let list = springs.as_list();
                let springs: Vec<PairSpring> = (0..list.len())
                    .map(|s| PairSpring { a: list.a[s], b: list.b[s], rest: list.rest[s], k: list.k[s], c: list.c[s] })
                    .collect();
                Topology::Pairs {
                    springs: gpu.storage_init("springs", bytemuck::cast_slice(&springs))?,
                    first: gpu.storage_init("node_first", bytemuck::cast_slice(&list.offsets))?,
                    incidence: gpu.storage_init("incidence", bytemuck::cast_slice(&list.incidence))?,
                    count: list.len() as u32,
                }
            }
        };
        let projective = if projective { Some(projective_data(gpu, model, &topo)?) } else { None };
        Ok(Self {
            nodes,
            layout,
            springs: model.spring_count(),
            version: model.version,
            terms: hooke::force::Terms::of(model),
            gravity: [g[0], g[1], g[2], 0.0],
            inv_mass,
            topo,
            bytes: model_bytes(model, layout, projective.is_some()),
            projective,
        })
    }

    /// Gravity, m/s² (xyz, w unused).
    pub fn gravity(&self) -> [f32; 4] {
        self.gravity
    }

    /// The pass of one projective iteration (the core's operator follows the
    /// model's springs, not the force layout); `None` without projective data.
    pub fn iteration_pass(&self) -> Option<Pass> {
        self.projective.as_ref().map(|p| match p.springs {
            ProjectiveSprings::Grid { .. } => Pass::ProjectiveStencil,
            ProjectiveSprings::List { .. } => Pass::ProjectiveList,
        })
    }

    /// Grid width, height and stencil families for the projective stencil (zeros for a list).
    pub fn projective_grid(&self) -> (u32, u32, [[f32; 4]; 3]) {
        match self.projective.as_ref().map(|p| &p.springs) {
            Some(ProjectiveSprings::Grid { w, h, families }) => (*w, *h, *families),
            _ => (0, 0, [[0.0; 4]; 3]),
        }
    }

    /// Bytes of static data on the device.
    pub fn bytes(&self) -> u64 {
        self.bytes
    }

    /// Springs that need a per-spring scratch in the fields buffer (pairs only).
    pub fn scratch_springs(layout: ForceLayout, model: &Model<f32>) -> Option<usize> {
        (layout == ForceLayout::Pairs).then(|| model.spring_count())
    }

    /// The read-only buffers a pass binds after its parameters, in binding order.
    pub fn inputs(&self, pass: Pass) -> Vec<&wgpu::Buffer> {
        let proj = self.projective.as_ref();
        match (&self.topo, pass) {
            (Topology::Stencil { .. }, Pass::ForceStencil) => vec![&self.inv_mass],
            (Topology::Gather { first, entries }, Pass::ForceGather) => vec![&self.inv_mass, first, entries],
            (Topology::Pairs { springs, .. }, Pass::SpringPairs) => vec![springs],
            (Topology::Pairs { first, incidence, .. }, Pass::GatherPairs) => vec![&self.inv_mass, first, incidence],
            (_, Pass::ProjectivePredict | Pass::ProjectiveStencil | Pass::ProjectiveFinish) => {
                proj.map(|p| vec![&p.mass]).unwrap_or_default()
            }
            (_, Pass::ProjectiveList) => match proj {
                Some(ProjectiveData { mass, springs: ProjectiveSprings::List { first, entries } }) => {
                    vec![mass, first, entries]
                }
                _ => Vec::new(),
            },
            _ => Vec::new(),
        }
    }

    /// The dispatches of one evaluation `a(x, v) -> out`: pass, parameters, threads.
    pub fn eval(&self, fields: &FieldLayout, x: u64, v: u64, out: u64) -> Vec<(Pass, EvalParams, u32)> {
        let base = EvalParams {
            n: self.nodes,
            stride: fields.stride as u32,
            x: x as u32,
            v: v as u32,
            out: out as u32,
            gravity: self.gravity,
            ..Default::default()
        };
        match &self.topo {
            Topology::Stencil { w, h, families } => {
                vec![(Pass::ForceStencil, EvalParams { w: *w, h: *h, families: *families, ..base }, self.nodes)]
            }
            Topology::Gather { .. } => vec![(Pass::ForceGather, base, self.nodes)],
            Topology::Pairs { count, .. } => {
                let scratch =
                    EvalParams { force: fields.spring_base as u32, force_stride: fields.spring_stride as u32, ..base };
                vec![
                    (Pass::SpringPairs, EvalParams { n: *count, ..scratch }, *count),
                    (Pass::GatherPairs, scratch, self.nodes),
                ]
            }
        }
    }
}

/// The projective iterations' masses and springs; a list reuses the gather layout's buffers.
fn projective_data(gpu: &Gpu, model: &Model<f32>, topo: &Topology) -> Result<ProjectiveData> {
    // As the core's operator: m_i at free nodes; 0 marks a pinned node here.
    let mass: Vec<f32> = (0..model.node_count())
        .map(|i| if model.node_inv_mass[i] > 0.0 { model.node_mass[i] as f32 } else { 0.0 })
        .collect();
    let mass = gpu.storage_init("node_mass", bytemuck::cast_slice(&mass))?;
    let springs = match (&model.springs, topo) {
        (Springs::Grid(g), _) => ProjectiveSprings::Grid { w: g.w as u32, h: g.h as u32, families: families(g) },
        (Springs::List(_), Topology::Gather { first, entries }) => {
            ProjectiveSprings::List { first: first.clone(), entries: entries.clone() }
        }
        (Springs::List(list), _) => {
            let (first, entries) = gather_entries(gpu, list)?;
            ProjectiveSprings::List { first, entries }
        }
    };
    Ok(ProjectiveData { mass, springs })
}

/// A grid's spring families (k N/m, rest m, c N·s/m, unused): structural, shear, bending.
fn families(g: &GridSprings<f32>) -> [[f32; 4]; 3] {
    let fam = |p: &hooke::model::SpringParams<f32>| [p.k, p.rest, p.c, 0.0];
    [fam(&g.structural), fam(&g.shear), fam(&g.bending)]
}

fn stencil(g: &GridSprings<f32>) -> Topology {
    Topology::Stencil { w: g.w as u32, h: g.h as u32, families: families(g) }
}
