//! Turning a list of device ops into dispatches, and recording them.
//!
//! Every dispatch has its parameters in its own 256-byte slot of one uniform
//! buffer (bound with a dynamic offset), written once when the plan is made,
//! so recording a step is only `set_pipeline`, `set_bind_group`, `dispatch`.

use hooke::model::Floor;

use crate::context::Gpu;
use crate::error::{GpuError, Result};
use crate::kernels::{LineParams, MAX_LINES, Pass, ProjectiveParams, SLOT, UpdateParams, WORKGROUP, tile};
use crate::model::{DeviceModel, FieldLayout};
use crate::program::{Coefficients, Field, Op, Start, Term};

/// One recorded dispatch.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Dispatch {
    pub pass: Pass,
    /// Parameter slot (index into the uniform buffer).
    pub slot: u32,
    pub threads: u32,
}

/// The finishing step's constants for one `dt` (from [`hooke::integrator::Finish`]'s rules).
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct FinishParams {
    has_floor: bool,
    has_drag: bool,
    /// height, restitution, friction, drag factor.
    floor: [f32; 4],
}

impl FinishParams {
    /// For a model's `drag` (1/s) and `floor`.
    pub fn new(drag: f32, floor: Option<Floor<f32>>, dt: f32) -> Self {
        let drag = drag as f64;
        // As the core: v *= exp(-drag dt), the factor computed in f64.
        let factor = if drag != 0.0 { (-drag * dt as f64).exp() as f32 } else { 1.0 };
        let (h, e, mu) = floor.map_or((0.0, 0.0, 0.0), |f| (f.height, f.restitution, f.friction));
        Self { has_floor: floor.is_some(), has_drag: drag != 0.0, floor: [h, e, mu, factor] }
    }
}

/// Parameter slots being filled while plans are compiled.
#[derive(Default)]
pub(crate) struct Slots {
    bytes: Vec<u8>,
}

impl Slots {
    fn push(&mut self, params: &[u8]) -> u32 {
        let slot = (self.bytes.len() as u64 / SLOT) as u32;
        self.bytes.extend_from_slice(params);
        self.bytes.resize(((slot as u64 + 1) * SLOT) as usize, 0);
        slot
    }

    pub fn count(&self) -> u64 {
        self.bytes.len() as u64 / SLOT
    }

    pub fn bytes(&self) -> &[u8] {
        &self.bytes
    }
}

/// The projective passes' parameters common to every op of a step.
fn projective_params(
    model: &DeviceModel,
    layout: &FieldLayout,
    at: &dyn Fn(Field) -> u64,
    finish: FinishParams,
    k: Coefficients,
) -> ProjectiveParams {
    let (w, h, families) = model.projective_grid();
    ProjectiveParams {
        n: model.nodes,
        stride: layout.stride as u32,
        x: at(Field::X) as u32,
        v: at(Field::V) as u32,
        xhat: at(Field::XHat) as u32,
        y: at(Field::Target) as u32,
        accel: at(Field::A) as u32,
        history_x: at(Field::HistoryX) as u32,
        history_v: at(Field::HistoryV) as u32,
        control: layout.control() as u32,
        partials: layout.partials() as u32,
        groups: FieldLayout::groups(model.nodes as usize),
        w,
        h,
        has_floor: finish.has_floor as u32,
        has_drag: finish.has_drag as u32,
        dt: k.dt,
        beta: k.beta,
        beta2: k.beta2,
        inv_beta: k.inv_beta,
        rho2: k.rho2,
        gravity: model.gravity(),
        floor: finish.floor,
        families,
        ..Default::default()
    }
}

/// Compiles ops into dispatches, with fields at the element offsets `at(field)`.
///
/// # Errors
/// `Validation` for projective iterations on a model uploaded without their data.
pub(crate) fn compile(
    ops: &[Op],
    model: &DeviceModel,
    layout: &FieldLayout,
    at: &dyn Fn(Field) -> u64,
    finish: FinishParams,
    slots: &mut Slots,
) -> Result<Vec<Dispatch>> {
    let mut out = Vec::new();
    for op in ops {
        match op {
            Op::Eval { x, v, out: a } => {
                for (pass, params, threads) in model.eval(layout, at(*x), at(*v), at(*a)) {
                    out.push(Dispatch { pass, slot: slots.push(bytemuck::bytes_of(&params)), threads });
                }
            }
            Op::Update { lines, finish: fin } => {
                debug_assert!(lines.len() <= MAX_LINES, "an update has at most {MAX_LINES} lines");
                let mut p = UpdateParams {
                    n: model.nodes,
                    stride: layout.stride as u32,
                    lines: lines.len() as u32,
                    finish: *fin as u32,
                    finish_x: at(Field::X) as u32,
                    finish_v: at(Field::V) as u32,
                    has_floor: finish.has_floor as u32,
                    has_drag: finish.has_drag as u32,
                    floor: finish.floor,
                    ..Default::default()
                };
                for (slot, l) in p.line.iter_mut().zip(lines) {
                    let (terms, s, x, w, z) = match l.term {
                        Term::Copy => (0, 0.0, l.y, 0.0, l.y),
                        Term::Scaled { s, x } => (1, s, x, 0.0, x),
                        Term::ScaledSum { s, x, w, z } => (2, s, x, w, z),
                    };
                    *slot = LineParams {
                        out: at(l.out) as u32,
                        y: at(l.y) as u32,
                        x: at(x) as u32,
                        z: at(z) as u32,
                        s,
                        w,
                        terms,
                        _pad: 0,
                    };
                }
                out.push(Dispatch {
                    pass: Pass::Update,
                    slot: slots.push(bytemuck::bytes_of(&p)),
                    threads: model.nodes,
                });
            }
            Op::Predict { start, iterates, k } => {
                let [first, second, third] = iterates.map(|f| at(f) as u32);
                let p = ProjectiveParams {
                    iterate: first,
                    previous: second,
                    next: third,
                    start: match start {
                        Start::State => 0,
                        Start::History => 1,
                        Start::Restart => 2,
                    },
                    ..projective_params(model, layout, at, finish, *k)
                };
                out.push(Dispatch {
                    pass: Pass::ProjectivePredict,
                    slot: slots.push(bytemuck::bytes_of(&p)),
                    threads: model.nodes,
                });
            }
            Op::Iterate { x, prev, next, first, norm, k } => {
                let p = ProjectiveParams {
                    iterate: at(*x) as u32,
                    previous: at(*prev) as u32,
                    next: at(*next) as u32,
                    first: *first as u32,
                    sum_norm: *norm as u32,
                    ..projective_params(model, layout, at, finish, *k)
                };
                let pass = model.iteration_pass().ok_or_else(|| {
                    GpuError::Validation("projective iterations on a model uploaded without their data".into())
                })?;
                out.push(Dispatch { pass, slot: slots.push(bytemuck::bytes_of(&p)), threads: model.nodes });
            }
            Op::Weigh { first, k } => {
                let p = ProjectiveParams { first: *first as u32, ..projective_params(model, layout, at, finish, *k) };
                out.push(Dispatch {
                    pass: Pass::ProjectiveNorm,
                    slot: slots.push(bytemuck::bytes_of(&p)),
                    threads: WORKGROUP,
                });
            }
            Op::Conclude { z, midpoint, history, k } => {
                let p = ProjectiveParams {
                    iterate: at(*z) as u32,
                    midpoint: *midpoint as u32,
                    history: *history as u32,
                    ..projective_params(model, layout, at, finish, *k)
                };
                out.push(Dispatch {
                    pass: Pass::ProjectiveFinish,
                    slot: slots.push(bytemuck::bytes_of(&p)),
                    threads: model.nodes,
                });
            }
        }
    }
    Ok(out)
}

/// Bind groups of every pass a model uses, over one fields buffer and one uniform buffer.
pub(crate) struct Launcher {
    groups: Vec<(Pass, std::sync::Arc<crate::kernels::Kernel>, wgpu::BindGroup)>,
    uniforms: wgpu::Buffer,
    max_groups: u32,
}

impl Launcher {
    /// Bind groups for every pass `plans` dispatch, and a uniform buffer holding `slots`.
    ///
    /// # Errors
    /// Allocation errors of the uniform buffer; `Validation` from the bind groups.
    pub fn new(
        gpu: &Gpu,
        model: &DeviceModel,
        fields: &wgpu::Buffer,
        slots: &Slots,
        plans: &[&[Dispatch]],
    ) -> Result<Self> {
        let uniforms = gpu.buffer(
            "dispatch parameters",
            slots.count().max(1) * SLOT,
            wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        )?;
        gpu.write(&uniforms, 0, slots.bytes());
        let device = gpu.device();
        let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
        let mut passes: Vec<Pass> = Vec::new();
        for d in plans.iter().flat_map(|p| p.iter()) {
            if !passes.contains(&d.pass) {
                passes.push(d.pass);
            }
        }
        let mut groups = Vec::new();
        for pass in passes {
            let kernel = gpu.kernels().get(device, pass, model.terms);
            let inputs = model.inputs(pass);
            let mut entries = vec![wgpu::BindGroupEntry {
                binding: 0,
                resource: wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                    buffer: &uniforms,
                    offset: 0,
                    size: wgpu::BufferSize::new(SLOT),
                }),
            }];
            for (i, b) in inputs.iter().enumerate() {
                entries.push(wgpu::BindGroupEntry { binding: 1 + i as u32, resource: b.as_entire_binding() });
            }
            entries
                .push(wgpu::BindGroupEntry { binding: 1 + inputs.len() as u32, resource: fields.as_entire_binding() });
            let group = device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some(pass.label()),
                layout: &kernel.layout,
                entries: &entries,
            });
            groups.push((pass, kernel, group));
        }
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(GpuError::Validation(format!("binding the passes: {e}")));
        }
        Ok(Self { groups, uniforms, max_groups: gpu.max_groups() })
    }

    /// Replaces the parameters with `slots` of a plan of the same shape (a new dt).
    ///
    /// # Errors
    /// `Validation` when the slot count differs from the buffer's.
    pub fn rewrite(&self, gpu: &Gpu, slots: &Slots) -> Result<()> {
        if slots.count().max(1) * SLOT != self.uniforms.size() {
            return Err(GpuError::Validation(format!(
                "{} parameter slots for a buffer of {}",
                slots.count(),
                self.uniforms.size() / SLOT
            )));
        }
        gpu.write(&self.uniforms, 0, slots.bytes());
        Ok(())
    }

    /// Bytes of the uniform buffer.
    pub fn bytes(&self) -> u64 {
        self.uniforms.size()
    }

    /// Records the dispatches into an open compute pass.
    pub fn record(&self, pass: &mut wgpu::ComputePass<'_>, dispatches: &[Dispatch]) {
        for d in dispatches {
            if d.threads == 0 {
                continue;
            }
            let Some((_, kernel, group)) = self.groups.iter().find(|(p, _, _)| *p == d.pass) else { continue };
            pass.set_pipeline(&kernel.pipeline);
            pass.set_bind_group(0, group, &[(d.slot as u64 * SLOT) as u32]);
            let (x, y) = tile(d.threads, self.max_groups);
            pass.dispatch_workgroups(x, y, 1);
        }
    }
}
