//! The compute passes: one WGSL file per pass (in `shaders/`), its parameter
//! block as a `Pod` struct, and the launcher that tiles a dispatch in 2-D.
//!
//! Kernels are pure per-element functions; launchers (here) know only how many
//! threads a pass needs; orchestration (which pass reads which field) lives in
//! [`crate::program`].

use std::sync::{Arc, Mutex};

use bytemuck::{Pod, Zeroable};
use hooke::force::Terms;

/// Threads per workgroup of every pass (`@workgroup_size(64)` in each shader).
pub(crate) const WORKGROUP: u32 = 64;

/// Bytes per parameter slot in the uniform buffer (the default
/// `min_uniform_buffer_offset_alignment`, so every slot can be bound with a
/// dynamic offset).
pub(crate) const SLOT: u64 = 256;

/// The shaders, one file per pass.
pub(crate) mod source {
    // Shared pieces first: the spring force and node loads, the acceleration write.
    pub const FORCE_STENCIL: &str = concat!(
        include_str!("../../../shaders/spring.wgsl"),
        include_str!("../../../shaders/accel.wgsl"),
        include_str!("../../../shaders/force_stencil.wgsl")
    );
    pub const FORCE_GATHER: &str = concat!(
        include_str!("../../../shaders/spring.wgsl"),
        include_str!("../../../shaders/accel.wgsl"),
        include_str!("../../../shaders/force_gather.wgsl")
    );
    pub const SPRING_PAIRS: &str =
        concat!(include_str!("../../../shaders/spring.wgsl"), include_str!("../../../shaders/spring_pairs.wgsl"));
    pub const GATHER_PAIRS: &str =
        concat!(include_str!("../../../shaders/accel.wgsl"), include_str!("../../../shaders/gather_pairs.wgsl"));
    pub const UPDATE: &str =
        concat!(include_str!("../../../shaders/finish.wgsl"), include_str!("../../../shaders/update.wgsl"));
    // Projective dynamics: the shared parameters, loads and spring terms first.
    pub const PROJECTIVE_PREDICT: &str = concat!(
        include_str!("../../../shaders/projective.wgsl"),
        include_str!("../../../shaders/projective_predict.wgsl")
    );
    pub const PROJECTIVE_STENCIL: &str = concat!(
        include_str!("../../../shaders/projective.wgsl"),
        include_str!("../../../shaders/projective_stencil.wgsl")
    );
    pub const PROJECTIVE_LIST: &str = concat!(
        include_str!("../../../shaders/projective.wgsl"),
        include_str!("../../../shaders/projective_list.wgsl")
    );
    pub const PROJECTIVE_NORM: &str = concat!(
        include_str!("../../../shaders/projective.wgsl"),
        include_str!("../../../shaders/projective_norm.wgsl")
    );
    pub const PROJECTIVE_FINISH: &str = concat!(
        include_str!("../../../shaders/finish.wgsl"),
        include_str!("../../../shaders/projective.wgsl"),
        include_str!("../../../shaders/projective_finish.wgsl")
    );
}

/// Parameters of the force passes (`Params` in `force_*.wgsl`, `*_pairs.wgsl`).
///
/// Field arguments are first elements of structure-of-arrays fields in the
/// fields buffer: component `c` of node `i` is at `f + c * stride + i`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable)]
pub(crate) struct EvalParams {
    /// Threads: nodes, or springs for `spring_pairs`.
    pub n: u32,
    /// Elements between the components of a node field.
    pub stride: u32,
    /// Positions field.
    pub x: u32,
    /// Velocities field.
    pub v: u32,
    /// Accelerations field (written).
    pub out: u32,
    /// Grid width and height (stencil only).
    pub w: u32,
    pub h: u32,
    /// Per-spring force scratch and its component stride (pairs only).
    pub force: u32,
    pub force_stride: u32,
    pub _pad: [u32; 3],
    /// Gravity, m/s² (xyz, w unused).
    pub gravity: [f32; 4],
    /// Stencil spring families (k N/m, rest m, c N·s/m, unused): structural, shear, bending.
    pub families: [[f32; 4]; 3],
}

/// One line of the update pass (`Line` in `update.wgsl`).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable)]
pub(crate) struct LineParams {
    pub out: u32,
    pub y: u32,
    pub x: u32,
    pub z: u32,
    pub s: f32,
    pub w: f32,
    /// 0: `out = y`; 1: `out = y + s x`; 2: `out = y + s (x + w z)`.
    pub terms: u32,
    pub _pad: u32,
}

/// Lines per update pass.
pub(crate) const MAX_LINES: usize = 5;

/// Parameters of the update pass (`Params` in `update.wgsl`).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable)]
pub(crate) struct UpdateParams {
    pub n: u32,
    pub stride: u32,
    pub lines: u32,
    pub finish: u32,
    pub finish_x: u32,
    pub finish_v: u32,
    pub has_floor: u32,
    pub has_drag: u32,
    /// Floor height (m), restitution, friction, drag factor `exp(-drag dt)`.
    pub floor: [f32; 4],
    pub line: [LineParams; MAX_LINES],
}

/// Parameters of the projective dynamics passes (`Params` in `projective.wgsl`).
///
/// Field arguments are first elements of fields, as in [`EvalParams`]; each
/// pass reads the ones its file names. Everything that depends on dt is here.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable)]
pub(crate) struct ProjectiveParams {
    pub n: u32,
    pub stride: u32,
    /// The state `x₀`, `v₀` (the finish writes `x₁`, `v₁` there).
    pub x: u32,
    pub v: u32,
    pub xhat: u32,
    /// The inertial target `y`.
    pub y: u32,
    /// `x_k`, `x_{k−1}`, `x_{k+1}` (predict: the three iterates; finish: the last iterate first).
    pub iterate: u32,
    pub previous: u32,
    pub next: u32,
    /// `a₀ = a(x₀, v₀)` (BDF2 restarts).
    pub accel: u32,
    /// BDF2's `x₋₁`, `v₋₁`.
    pub history_x: u32,
    pub history_v: u32,
    /// First element of the Chebyshev control (ω, iterations since the restart, smallest norm).
    pub control: u32,
    /// First element of the per-workgroup norm partials, and how many there are.
    pub partials: u32,
    pub groups: u32,
    /// Predict: 0 `x̂ = x₀`, 1 BDF2 from its history, 2 BDF2 restart.
    pub start: u32,
    /// Iterate, norm: the step's first iteration.
    pub first: u32,
    /// Iterate: sum step·r for the next weight.
    pub sum_norm: u32,
    /// Finish: implicit midpoint; write the BDF2 history.
    pub midpoint: u32,
    pub history: u32,
    /// Grid width and height (stencil only).
    pub w: u32,
    pub h: u32,
    pub has_floor: u32,
    pub has_drag: u32,
    /// h, β, β², 1/β (s, s, s², 1/s).
    pub dt: f32,
    pub beta: f32,
    pub beta2: f32,
    pub inv_beta: f32,
    /// ρ² of the Jacobi iteration.
    pub rho2: f32,
    pub _pad: [f32; 3],
    /// Gravity, m/s² (xyz, w unused).
    pub gravity: [f32; 4],
    /// Floor height (m), restitution, friction, drag factor `exp(-drag dt)`.
    pub floor: [f32; 4],
    /// Stencil spring families (k N/m, rest m, c N·s/m, unused): structural, shear, bending.
    pub families: [[f32; 4]; 3],
}

const _: () = assert!(
    size_of::<EvalParams>() as u64 <= SLOT
        && size_of::<UpdateParams>() as u64 <= SLOT
        && size_of::<ProjectiveParams>() as u64 <= SLOT
);

/// Which pass a dispatch runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Pass {
    ForceStencil,
    ForceGather,
    SpringPairs,
    GatherPairs,
    Update,
    /// Projective dynamics: x̂, y and the first iterate.
    ProjectivePredict,
    /// One local/global iteration on a grid, on a spring list.
    ProjectiveStencil,
    ProjectiveList,
    /// The residual norm and the next Chebyshev weight.
    ProjectiveNorm,
    /// x₁, v₁, the finishing step and the BDF2 history.
    ProjectiveFinish,
}

impl Pass {
    pub fn label(self) -> &'static str {
        match self {
            Pass::ForceStencil => "force_stencil",
            Pass::ForceGather => "force_gather",
            Pass::SpringPairs => "spring_pairs",
            Pass::GatherPairs => "gather_pairs",
            Pass::Update => "update",
            Pass::ProjectivePredict => "projective_predict",
            Pass::ProjectiveStencil => "projective_stencil",
            Pass::ProjectiveList => "projective_list",
            Pass::ProjectiveNorm => "projective_norm",
            Pass::ProjectiveFinish => "projective_finish",
        }
    }

    /// Whether the pass is compiled per set of force terms.
    fn specialised(self) -> bool {
        !matches!(self, Pass::Update | Pass::ProjectivePredict | Pass::ProjectiveNorm | Pass::ProjectiveFinish)
    }

    fn source(self) -> &'static str {
        match self {
            Pass::ForceStencil => source::FORCE_STENCIL,
            Pass::ForceGather => source::FORCE_GATHER,
            Pass::SpringPairs => source::SPRING_PAIRS,
            Pass::GatherPairs => source::GATHER_PAIRS,
            Pass::Update => source::UPDATE,
            Pass::ProjectivePredict => source::PROJECTIVE_PREDICT,
            Pass::ProjectiveStencil => source::PROJECTIVE_STENCIL,
            Pass::ProjectiveList => source::PROJECTIVE_LIST,
            Pass::ProjectiveNorm => source::PROJECTIVE_NORM,
            Pass::ProjectiveFinish => source::PROJECTIVE_FINISH,
        }
    }

    /// Read-only storage bindings between the parameters and the fields.
    pub fn read_only_bindings(self) -> u32 {
        match self {
            Pass::ForceStencil => 1, // node_inv_mass
            Pass::ForceGather => 3,  // node_inv_mass, node_first, entries
            Pass::SpringPairs => 1,  // springs
            Pass::GatherPairs => 3,  // node_inv_mass, node_first, incidence
            Pass::Update | Pass::ProjectiveNorm => 0,
            Pass::ProjectivePredict | Pass::ProjectiveStencil | Pass::ProjectiveFinish => 1, // node_mass
            Pass::ProjectiveList => 3, // node_mass, node_first, entries
        }
    }

    fn params_size(self) -> u64 {
        match self {
            Pass::Update => size_of::<UpdateParams>() as u64,
            Pass::ProjectivePredict
            | Pass::ProjectiveStencil
            | Pass::ProjectiveList
            | Pass::ProjectiveNorm
            | Pass::ProjectiveFinish => size_of::<ProjectiveParams>() as u64,
            _ => size_of::<EvalParams>() as u64,
        }
    }
}

/// A compiled pass: its pipeline and bind group layout
/// (binding 0: parameters with a dynamic offset; then the read-only inputs; last: the fields).
#[derive(Debug)]
pub(crate) struct Kernel {
    pub pipeline: wgpu::ComputePipeline,
    pub layout: wgpu::BindGroupLayout,
}

/// Every pass, compiled once per device and per set of force terms it is
/// specialised for (the WGSL `override` constants DAMPED, BENDING, GRAVITY),
/// on first use.
#[derive(Debug, Default)]
pub(crate) struct Kernels {
    compiled: Mutex<Vec<(Variant, Arc<Kernel>)>>,
}

/// A pass and the force terms it is compiled for.
type Variant = (Pass, Terms);

/// The terms every pass is compiled with when the model does not say (all present).
pub(crate) const ALL_TERMS: Terms = Terms { damping: true, bending: true, gravity: true };

impl Kernels {
    pub fn new() -> Self {
        Self::default()
    }

    /// `pass` specialised for `terms` (compiled now if it is the first use;
    /// errors are caught by the caller's error scope).
    pub fn get(&self, device: &wgpu::Device, pass: Pass, terms: Terms) -> Arc<Kernel> {
        // Passes without force terms share one build.
        let terms = if pass.specialised() { terms } else { ALL_TERMS };
        let mut compiled = self.compiled.lock().unwrap_or_else(|e| e.into_inner());
        if let Some((_, k)) = compiled.iter().find(|(key, _)| *key == (pass, terms)) {
            return k.clone();
        }
        let k = Arc::new(compile(device, pass, terms));
        compiled.push(((pass, terms), k.clone()));
        k
    }
}

fn compile(device: &wgpu::Device, pass: Pass, terms: Terms) -> Kernel {
    let label = pass.label();
    let source = pass.source();
    // Only the constants the pass declares (naming another is an error).
    let flag = |on: bool| if on { 1.0 } else { 0.0 };
    let constants: Vec<(&str, f64)> =
        [("DAMPED", flag(terms.damping)), ("BENDING", flag(terms.bending)), ("GRAVITY", flag(terms.gravity))]
            .into_iter()
            .filter(|(name, _)| source.contains(&format!("override {name}:")))
            .collect();
    let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some(label),
        source: wgpu::ShaderSource::Wgsl(source.into()),
    });
    let storage = storage_entry;
    let mut entries = vec![wgpu::BindGroupLayoutEntry {
        binding: 0,
        visibility: wgpu::ShaderStages::COMPUTE,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Uniform,
            has_dynamic_offset: true,
            min_binding_size: wgpu::BufferSize::new(pass.params_size()),
        },
        count: None,
    }];
    let ro = pass.read_only_bindings();
    entries.extend((1..=ro).map(|b| storage(b, true)));
    entries.push(storage(ro + 1, false));
    let layout =
        device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor { label: Some(label), entries: &entries });
    let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some(label),
        bind_group_layouts: &[Some(&layout)],
        immediate_size: 0,
    });
    let pipeline = device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
        label: Some(label),
        layout: Some(&pipeline_layout),
        module: &module,
        entry_point: Some("main"),
        compilation_options: wgpu::PipelineCompilationOptions { constants: &constants, ..Default::default() },
        cache: None,
    });
    Kernel { pipeline, layout }
}

/// Workgroups `(x, y)` covering `threads` with at most `max_per_dim` per dimension.
///
/// Shaders index `(group.y * groups.x + group.x) * 64 + lane` and skip past
/// the end, so a count past `max_per_dim` tiles into rows of `max_per_dim`.
pub(crate) fn tile(threads: u32, max_per_dim: u32) -> (u32, u32) {
    let groups = threads.div_ceil(WORKGROUP);
    let max = max_per_dim.max(1);
    if groups <= max { (groups, 1) } else { (max, groups.div_ceil(max)) }
}

/// A compute pass's storage-buffer binding.
pub(crate) fn storage_entry(binding: u32, read_only: bool) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::COMPUTE,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Storage { read_only },
            has_dynamic_offset: false,
            min_binding_size: None,
        },
        count: None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tiling_covers_every_thread_within_the_limit() {
        for (threads, max) in [(0, 65535), (1, 65535), (64, 65535), (65, 65535), (2_094_002, 65535), (350_000, 7)] {
            let (x, y) = tile(threads, max);
            assert!(x <= max && y <= 65535);
            assert!(x as u64 * y as u64 * WORKGROUP as u64 >= threads as u64);
            if threads > 0 {
                assert!((x as u64 * (y as u64 - 1)) * (WORKGROUP as u64) < threads as u64, "no empty row");
            }
        }
        // 64 * 65535 * 2 threads need a second row.
        assert_eq!(tile(64 * 65535 * 2, 65535), (65535, 2));
    }

    #[test]
    fn params_match_the_wgsl_layouts() {
        assert_eq!(size_of::<EvalParams>(), 112);
        assert_eq!(size_of::<LineParams>(), 32);
        assert_eq!(size_of::<UpdateParams>(), 48 + MAX_LINES * 32);
        assert_eq!(MAX_LINES, 5, "update.wgsl declares array<Line, 5>");
        assert_eq!(size_of::<ProjectiveParams>(), 24 * 4 + 8 * 4 + 5 * 16);
    }
}
