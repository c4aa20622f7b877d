//! `gpu-hybrid`: the paper's split. Spring forces on the GPU, node updates on
//! CPU threads, as a core [`Backend`], so every integrator of the core runs on it.
//!
//! Each evaluation uploads `x` and `v` (structure of arrays, straight from
//! [`Vec3s`]: no conversion), runs the force passes, reads the accelerations
//! back and hands them to the integrator's update in node blocks on a CPU
//! thread pool. The round trip per evaluation is the cost of this design and
//! the point of measuring it beside `gpu`.

use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use hooke::{ActiveSet, Backend, Cpu, Model, PhaseTimes, Vec3s, Work};

use crate::context::Gpu;
use crate::error::{GpuError, Result};
use crate::launch::{Dispatch, FinishParams, Launcher, Slots, compile};
use crate::model::{DeviceModel, FieldLayout, ForceLayout};
use crate::program::{Field, Op};

/// The device side of one model: static data, the x/v/a fields, the readback buffer.
struct Device {
    model: DeviceModel,
    layout: FieldLayout,
    buffer: wgpu::Buffer,
    launcher: Launcher,
    eval: Vec<Dispatch>,
    staging: wgpu::Buffer,
    nodes: usize,
}

const FIELDS: [Field; 3] = [Field::X, Field::V, Field::A];

impl Device {
    fn new(gpu: &Gpu, model: &Model<f32>, layout: Option<ForceLayout>) -> Result<Self> {
        let layout = ForceLayout::resolve(layout, model)?;
        let fl = FieldLayout::new(model.node_count(), FIELDS.len(), DeviceModel::scratch_springs(layout, model), false);
        if fl.bytes() / 4 >= u32::MAX as u64 {
            return Err(GpuError::TooLarge { what: "fields", need: fl.bytes(), limit: 4 * u32::MAX as u64 });
        }
        let dm = DeviceModel::upload(gpu, model, layout, false)?;
        let buffer = gpu.buffer(
            "fields",
            fl.bytes(),
            wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC | wgpu::BufferUsages::COPY_DST,
        )?;
        let staging =
            gpu.buffer("readback", fl.field_bytes(2).1, wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST)?;
        let at = |f: Field| fl.field(FIELDS.iter().position(|g| *g == f).unwrap_or(0));
        let mut slots = Slots::default();
        let ops = [Op::Eval { x: Field::X, v: Field::V, out: Field::A }];
        let eval = compile(&ops, &dm, &fl, &at, FinishParams::default(), &mut slots)?;
        let launcher = Launcher::new(gpu, &dm, &buffer, &slots, &[&eval])?;
        Ok(Self { model: dm, layout: fl, buffer, launcher, eval, staging, nodes: model.node_count() })
    }

    /// Bytes allocated on the device.
    fn bytes(&self) -> u64 {
        self.buffer.size() + self.model.bytes() + self.launcher.bytes() + self.staging.size()
    }
}

/// Where a [`GpuHybrid`] leaves the cause of a failed evaluation; a clone
/// stays readable after the backend moved into a `Simulation`.
#[derive(Clone, Debug, Default)]
pub struct ErrorSlot(Arc<Mutex<Option<GpuError>>>);

impl ErrorSlot {
    /// The first error since the last call.
    pub fn take(&self) -> Option<GpuError> {
        self.0.lock().unwrap_or_else(|p| p.into_inner()).take()
    }

    fn set(&self, e: GpuError) {
        self.0.lock().unwrap_or_else(|p| p.into_inner()).get_or_insert(e);
    }
}

/// The paper's GPU design: forces on the GPU, updates on CPU threads.
pub struct GpuHybrid {
    gpu: Gpu,
    cpu: Cpu<f32>,
    layout: Option<ForceLayout>,
    device: Option<Device>,
    times: PhaseTimes,
    error: ErrorSlot,
}

impl std::fmt::Debug for GpuHybrid {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("GpuHybrid")
            .field("adapter", &self.gpu.adapter_name())
            .field("threads", &self.cpu_threads())
            .finish()
    }
}

impl GpuHybrid {
    /// Forces on `gpu`, updates on `cpu` (`Cpu::threads(n)` for the paper's
    /// threads, `Cpu::serial()` for one).
    pub fn new(gpu: &Gpu, cpu: Cpu<f32>) -> Self {
        Self {
            gpu: gpu.clone(),
            cpu,
            layout: None,
            device: None,
            times: PhaseTimes::default(),
            error: ErrorSlot::default(),
        }
    }

    /// Forces a force layout (default: [`ForceLayout::best_for`] each model).
    ///
    /// # Errors
    /// None here; a layout that cannot run a model is reported by [`GpuHybrid::prepare`].
    pub fn with_layout(mut self, layout: Option<ForceLayout>) -> Self {
        self.layout = layout;
        self.device = None;
        self
    }

    fn cpu_threads(&self) -> usize {
        Backend::<f32>::threads(&self.cpu)
    }

    /// Uploads a model's static data now (it is otherwise uploaded on the first
    /// evaluation, and again only when the model's version changes).
    ///
    /// # Errors
    /// `Layout`, allocation and validation errors.
    pub fn prepare(&mut self, model: &Model<f32>) -> Result<()> {
        if self.device.as_ref().is_some_and(|d| d.model.version == model.version && d.nodes == model.node_count()) {
            return Ok(());
        }
        self.device = None;
        self.device = Some(Device::new(&self.gpu, model, self.layout)?);
        Ok(())
    }

    /// Where failed evaluations leave their cause. An evaluation cannot
    /// return an error, so one that fails on the device hands NaN
    /// accelerations to the update (the simulation's blow-up check then stops
    /// the run) and leaves the cause here.
    pub fn errors(&self) -> ErrorSlot {
        self.error.clone()
    }

    pub fn gpu(&self) -> &Gpu {
        &self.gpu
    }

    pub fn adapter_name(&self) -> &str {
        self.gpu.adapter_name()
    }

    /// Bytes allocated on the device for the current model (0 before the first evaluation).
    pub fn device_bytes(&self) -> u64 {
        self.device.as_ref().map_or(0, Device::bytes)
    }

    /// The layout in use for the current model.
    pub fn layout(&self) -> Option<ForceLayout> {
        self.device.as_ref().map(|d| d.model.layout)
    }

    /// Uploads `(x, v)`, runs the force passes and hands the accelerations to `update`.
    fn try_eval(
        &mut self,
        model: &Model<f32>,
        active: &ActiveSet,
        x: &Vec3s<f32>,
        v: &Vec3s<f32>,
        update: &hooke::backend::Update<f32>,
    ) -> Result<Duration> {
        self.prepare(model)?;
        let Self { gpu, cpu, device, .. } = self;
        let Some(dev) = device.as_ref() else { return Err(GpuError::Readback("no device model".into())) };
        let n = dev.nodes;
        if x.len() != n || v.len() != n {
            return Err(GpuError::StateShape { got: x.len(), want: n });
        }
        let stride = dev.layout.stride;
        for (f, values) in [(0usize, x), (1, v)] {
            let base = 4 * dev.layout.field(f);
            for (c, comp) in values.components().iter().enumerate() {
                gpu.write(&dev.buffer, base + 4 * c as u64 * stride, bytemuck::cast_slice(comp));
            }
        }
        let (a_offset, a_size) = dev.layout.field_bytes(2);
        let mut enc =
            gpu.device().create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("hybrid eval") });
        {
            let mut pass =
                enc.begin_compute_pass(&wgpu::ComputePassDescriptor { label: Some("forces"), timestamp_writes: None });
            dev.launcher.record(&mut pass, &dev.eval);
        }
        enc.copy_buffer_to_buffer(&dev.buffer, a_offset, &dev.staging, 0, a_size);
        gpu.queue().submit([enc.finish()]);
        gpu.check()?;
        let s = stride as usize;
        let mut update_time = Duration::ZERO;
        gpu.map_read(&dev.staging, a_size, |bytes| {
            let owned;
            let a: &[f32] = match bytemuck::try_cast_slice(bytes) {
                Ok(a) => a,
                Err(_) => {
                    owned = bytemuck::pod_collect_to_vec::<u8, f32>(bytes);
                    &owned
                }
            };
            let start = Instant::now();
            cpu.pass(active.nodes(), &|block| {
                let r = block.range();
                let comps = [&a[r.clone()], &a[s + r.start..s + r.end], &a[2 * s + r.start..2 * s + r.end]];
                update(block, comps);
            });
            update_time = start.elapsed();
        })?;
        Ok(update_time)
    }
}

impl Backend<f32> for GpuHybrid {
    fn name(&self) -> &'static str {
        "gpu-hybrid"
    }

    fn threads(&self) -> usize {
        self.cpu_threads()
    }

    fn eval(
        &mut self,
        model: &Model<f32>,
        active: &ActiveSet,
        x: &Vec3s<f32>,
        v: &Vec3s<f32>,
        update: &hooke::backend::Update<f32>,
    ) {
        if active.is_empty() {
            self.times.evals += 1;
            return;
        }
        let start = Instant::now();
        let integrate = match self.try_eval(model, active, x, v, update) {
            Ok(t) => t,
            Err(e) => {
                log::error!("gpu-hybrid: {e}");
                self.error.set(e);
                // Hand NaN accelerations on, so the state stops being finite and
                // the simulation's check stops the run (an eval cannot return errors).
                let n = model.node_count();
                let nan = vec![f32::NAN; n];
                let start = Instant::now();
                self.cpu.pass(active.nodes(), &|block| {
                    let r = block.range();
                    update(block, [&nan[r.clone()], &nan[r.clone()], &nan[r]]);
                });
                start.elapsed()
            }
        };
        // The pass timed itself as integration in the CPU backend's counters; keep only its floor tests.
        let contacts = self.cpu.take_times().work.collision_tests;
        let total = start.elapsed();
        let work = Work {
            // The device evaluates every spring (the paper's split keeps no active set on the GPU).
            springs_evaluated: model.spring_count() as u64,
            nodes_integrated: active.node_count() as u64,
            collision_tests: contacts,
        };
        self.times.add(PhaseTimes { force: total.saturating_sub(integrate), integrate, evals: 1, work });
    }

    fn pass(&mut self, ranges: &[std::ops::Range<usize>], f: &hooke::backend::Pass) {
        self.cpu.pass(ranges, f);
        let t = self.cpu.take_times();
        self.times.add(t);
    }

    fn tasks(&mut self, count: usize, f: &(dyn Fn(usize) + Sync)) {
        self.cpu.tasks(count, f);
        let t = self.cpu.take_times();
        self.times.add(t);
    }

    fn take_times(&mut self) -> PhaseTimes {
        std::mem::take(&mut self.times)
    }
}
