//! The model on the device: inverse masses and spring topology, uploaded once,
//! and the field layout of the per-node state.

use bytemuck::{Pod, Zeroable};
use hooke::model::GridSprings;
use hooke::{Layout, Model, Springs};

use crate::context::Gpu;
use crate::error::{GpuError, Result};
use crate::kernels::{EvalParams, Pass};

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
}

impl FieldLayout {
    pub fn new(nodes: usize, fields: usize, springs_scratch: Option<usize>) -> Self {
        let stride = stride_for(nodes);
        let spring_stride = springs_scratch.map_or(0, |s| (s as u64).max(1).next_multiple_of(64));
        Self { stride, fields: fields as u64, spring_base: 3 * stride * fields as u64, spring_stride }
    }

    /// First element of field `f`.
    pub fn field(&self, f: usize) -> u64 {
        3 * self.stride * f as u64
    }

    /// Bytes of the whole fields buffer.
    pub fn bytes(&self) -> u64 {
        4 * (self.spring_base + 3 * self.spring_stride)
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
    bytes: u64,
}

/// Bytes of a model's static data on the device in `layout` (what [`DeviceModel::upload`] allocates).
pub(crate) fn model_bytes(model: &Model<f32>, layout: ForceLayout) -> u64 {
    let n = model.node_count() as u64;
    let s = model.spring_count() as u64;
    let pad = |b: u64| b.max(16).next_multiple_of(4);
    let inv_mass = pad(4 * n);
    inv_mass
        + match layout {
            ForceLayout::Stencil => 0,
            ForceLayout::Gather => pad(4 * (n + 1)) + pad(16 * 2 * s),
            ForceLayout::Pairs => pad(20 * s) + pad(4 * (n + 1)) + pad(4 * 2 * s),
        }
}

impl DeviceModel {
    /// Uploads a model's masses and springs in `layout`.
    ///
    /// # Errors
    /// `Layout` for the stencil on a list, `TooLarge`/`OutOfMemory` from the allocations.
    pub fn upload(gpu: &Gpu, model: &Model<f32>, layout: ForceLayout) -> Result<Self> {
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
                let list = springs.as_list();
                let mut entries = Vec::with_capacity(list.incidence.len());
                for (&e, &other) in list.incidence.iter().zip(&list.incidence_other) {
                    let s = (e & !hooke::model::INCIDENCE_B) as usize;
                    entries.push(GatherEntry { other, rest: list.rest[s], k: list.k[s], c: list.c[s] });
                }
                Topology::Gather {
                    first: gpu.storage_init("node_first", bytemuck::cast_slice(&list.offsets))?,
                    entries: gpu.storage_init("incidence_entries", bytemuck::cast_slice(&entries))?,
                }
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
        Ok(Self {
            nodes,
            layout,
            springs: model.spring_count(),
            version: model.version,
            terms: hooke::force::Terms::of(model),
            gravity: [g[0], g[1], g[2], 0.0],
            inv_mass,
            topo,
            bytes: model_bytes(model, layout),
        })
    }

    /// Bytes of static data on the device.
    pub fn bytes(&self) -> u64 {
        self.bytes
    }

    /// Springs that need a per-spring scratch in the fields buffer (pairs only).
    pub fn scratch_springs(layout: ForceLayout, model: &Model<f32>) -> Option<usize> {
        (layout == ForceLayout::Pairs).then(|| model.spring_count())
    }

    /// The read-only buffers a force pass binds after its parameters, in binding order.
    pub fn inputs(&self, pass: Pass) -> Vec<&wgpu::Buffer> {
        match (&self.topo, pass) {
            (Topology::Stencil { .. }, Pass::ForceStencil) => vec![&self.inv_mass],
            (Topology::Gather { first, entries }, Pass::ForceGather) => vec![&self.inv_mass, first, entries],
            (Topology::Pairs { springs, .. }, Pass::SpringPairs) => vec![springs],
            (Topology::Pairs { first, incidence, .. }, Pass::GatherPairs) => vec![&self.inv_mass, first, incidence],
            _ => Vec::new(),
        }
    }

    /// The passes an evaluation runs in this layout.
    pub fn passes(&self) -> &'static [Pass] {
        match self.topo {
            Topology::Stencil { .. } => &[Pass::ForceStencil],
            Topology::Gather { .. } => &[Pass::ForceGather],
            Topology::Pairs { .. } => &[Pass::SpringPairs, Pass::GatherPairs],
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

fn stencil(g: &GridSprings<f32>) -> Topology {
    let fam = |p: &hooke::model::SpringParams<f32>| [p.k, p.rest, p.c, 0.0];
    Topology::Stencil { w: g.w as u32, h: g.h as u32, families: [fam(&g.structural), fam(&g.shear), fam(&g.bending)] }
}
