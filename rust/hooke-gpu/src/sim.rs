// Long: set-up, stepping, readback and the `Stepper` impl of one device simulation, all over the same buffers and plans.
//! `gpu`: a device-resident simulation. Forces, integration and floor contact
//! run on the device; many steps go into one submit; the state is read back
//! only when asked.

use std::time::{Duration, Instant};

use hooke::{IntegratorKind, Model, Scene, SimError, State, Stepper, Vec3s};

use crate::context::Gpu;
use crate::error::{GpuError, Result};
use crate::kernels::SLOT;
use crate::launch::{Dispatch, FinishParams, Launcher, Slots, compile};
use crate::model::{DeviceModel, FieldLayout, ForceLayout, model_bytes};
use crate::program::{self, Field, Op};

/// Options of a [`GpuSimulation`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SimOptions {
    /// Time step in seconds. Default: the scene's.
    pub dt: Option<f64>,
    /// Force layout. Default: [`ForceLayout::best_for`] the model.
    pub layout: Option<ForceLayout>,
    /// Most steps recorded into one command buffer (one submit). Default 64:
    /// enough to amortise a submit, few enough that the device starts while
    /// the next batch is being recorded.
    pub steps_per_submit: u32,
}

impl Default for SimOptions {
    fn default() -> Self {
        Self { dt: None, layout: None, steps_per_submit: 64 }
    }
}

/// Bytes of device memory a simulation allocates, by purpose.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Footprint {
    /// State, stage and scratch fields (one buffer).
    pub fields: u64,
    /// Static model data: inverse masses and spring topology.
    pub model: u64,
    /// Dispatch parameters.
    pub uniforms: u64,
    /// Readback staging for positions and velocities.
    pub staging: u64,
}

impl Footprint {
    pub fn total(&self) -> u64 {
        self.fields + self.model + self.uniforms + self.staging
    }
}

/// Where a simulation's positions are on the device (for a renderer that draws from them).
#[derive(Clone, Copy, Debug)]
pub struct PositionBuffer<'a> {
    /// The fields buffer (usage includes `VERTEX` and `STORAGE`).
    pub buffer: &'a wgpu::Buffer,
    /// Byte offsets of the x, y and z arrays (each `nodes` little-endian f32, 256-byte aligned).
    pub offsets: [u64; 3],
    pub nodes: usize,
}

/// The ops of both step variants (velocity Verlet's first step evaluates
/// `a0`; a BDF2 restart evaluates `a₀` and starts without history).
fn programs(kind: IntegratorKind, dt: f32, radius: f64) -> Result<(Vec<Op>, Vec<Op>)> {
    Ok((program::step(kind, dt, false, radius)?, program::step(kind, dt, true, radius)?))
}

/// The spectral radius the `chebyshev` projective solve weighs its
/// iterations with, computed on the CPU as the core does (once per model,
/// dt and scheme); 0 for the other integrators, which do not use it.
fn radius(model: &Model<f32>, kind: IntegratorKind, dt: f32) -> f64 {
    match kind {
        IntegratorKind::Projective(p) => hooke::integrator::projective::chebyshev_radius(model, dt as f64, p.scheme),
        _ => 0.0,
    }
}

/// Checks a time step and rounds it to the device's f32.
fn device_dt(dt: f64) -> Result<f32> {
    if !dt.is_finite() || dt <= 0.0 || dt as f32 <= 0.0 {
        return Err(GpuError::InvalidDt(dt));
    }
    Ok(dt as f32)
}

/// Every field either variant touches, `X` and `V` first.
fn field_set(first: &[Op], steady: &[Op]) -> Vec<Field> {
    let mut f = program::fields(first);
    for g in program::fields(steady) {
        if !f.contains(&g) {
            f.push(g);
        }
    }
    f
}

/// A simulation that lives on the GPU.
///
/// Mirrors [`hooke::Simulation`]: a fixed model uploaded once, a state that
/// stays on the device, and an integrator expressed as device ops
/// ([`crate::program`]). `run(n)` records `n` steps in batches of
/// [`SimOptions::steps_per_submit`] per submit and returns without waiting;
/// [`GpuSimulation::state`] waits and reads back.
pub struct GpuSimulation {
    gpu: Gpu,
    kind: IntegratorKind,
    dt: f32,
    /// What a new dt needs of the model: drag and floor for the finish, and
    /// for projective dynamics the whole model, for the spectral radius.
    drag: f32,
    floor: Option<hooke::model::Floor<f32>>,
    host_model: Option<Model<f32>>,
    model: DeviceModel,
    layout: FieldLayout,
    fields: Vec<Field>,
    buffer: wgpu::Buffer,
    launcher: Launcher,
    first: Vec<Dispatch>,
    steady: Vec<Dispatch>,
    /// What the last device step carried (Verlet's acceleration, BDF2's
    /// history) belongs to the state: the `steady` plan runs.
    carried: bool,
    nodes: usize,
    time: f64,
    step: u64,
    steps_per_submit: u32,
    staging: Option<wgpu::Buffer>,
    footprint: Footprint,
    /// Wall time spent recording and submitting since the last `take_record_time`.
    record_time: Duration,
}

impl std::fmt::Debug for GpuSimulation {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("GpuSimulation")
            .field("integrator", &self.kind)
            .field("layout", &self.model.layout)
            .field("nodes", &self.nodes)
            .field("step", &self.step)
            .finish()
    }
}

impl GpuSimulation {
    /// Device memory `kind` needs for `model` in `layout` (default: the model's best),
    /// computed from the same sizes the constructor allocates.
    ///
    /// # Errors
    /// `Unsupported` for implicit Euler and the factorising projective
    /// solves, `Layout` for the stencil on a list.
    pub fn plan_footprint(model: &Model<f32>, kind: IntegratorKind, layout: Option<ForceLayout>) -> Result<Footprint> {
        let layout = ForceLayout::resolve(layout, model)?;
        // The plan's shape does not depend on dt or the radius.
        let (first, steady) = programs(kind, 1.0, 0.0)?;
        let iterative = program::iterative(&steady);
        let fields = FieldLayout::new(
            model.node_count(),
            field_set(&first, &steady).len(),
            DeviceModel::scratch_springs(layout, model),
            iterative,
        );
        let per_eval = if layout == ForceLayout::Pairs { 2 } else { 1 };
        let slots: usize = [&first, &steady]
            .iter()
            .flat_map(|ops| ops.iter())
            .map(|op| if matches!(op, Op::Eval { .. }) { per_eval } else { 1 })
            .sum();
        Ok(Footprint {
            fields: fields.bytes(),
            model: model_bytes(model, layout, iterative),
            uniforms: slots.max(1) as u64 * SLOT,
            staging: 2 * fields.field_bytes(0).1,
        })
    }

    /// Uploads the scene and its initial state.
    ///
    /// # Errors
    /// `Unsupported` for implicit Euler and the factorising projective
    /// solves; `InvalidDt`; `Layout`; allocation and validation errors.
    pub fn new(gpu: &Gpu, scene: &Scene<f32>, kind: IntegratorKind, options: SimOptions) -> Result<Self> {
        let dt = device_dt(options.dt.unwrap_or(scene.dt))?;
        let model = &scene.model;
        let layout = ForceLayout::resolve(options.layout, model)?;
        // Refuse an unsupported pair before the spectral radius costs anything.
        programs(kind, dt, 0.0)?;
        let (first_ops, steady_ops) = programs(kind, dt, radius(model, kind, dt))?;
        let fields = field_set(&first_ops, &steady_ops);
        let iterative = program::iterative(&steady_ops);
        let fl =
            FieldLayout::new(model.node_count(), fields.len(), DeviceModel::scratch_springs(layout, model), iterative);
        if fl.bytes() / 4 >= u32::MAX as u64 {
            return Err(GpuError::TooLarge { what: "fields", need: fl.bytes(), limit: 4 * u32::MAX as u64 });
        }
        let dm = DeviceModel::upload(gpu, model, layout, iterative)?;
        let buffer = gpu.buffer(
            "fields",
            fl.bytes(),
            wgpu::BufferUsages::STORAGE
                | wgpu::BufferUsages::COPY_SRC
                | wgpu::BufferUsages::COPY_DST
                | wgpu::BufferUsages::VERTEX,
        )?;
        let at = |f: Field| fl.field(fields.iter().position(|g| *g == f).unwrap_or(0));
        let fin = FinishParams::new(model.drag, model.floor, dt);
        let mut slots = Slots::default();
        let first = compile(&first_ops, &dm, &fl, &at, fin, &mut slots)?;
        let steady = compile(&steady_ops, &dm, &fl, &at, fin, &mut slots)?;
        let launcher = Launcher::new(gpu, &dm, &buffer, &slots, &[&first, &steady])?;
        let footprint = Footprint {
            fields: buffer.size(),
            model: dm.bytes(),
            uniforms: launcher.bytes(),
            staging: 2 * fl.field_bytes(0).1,
        };
        let mut sim = Self {
            gpu: gpu.clone(),
            kind,
            dt,
            drag: model.drag,
            floor: model.floor,
            host_model: kind.is_projective().then(|| model.clone()),
            model: dm,
            layout: fl,
            fields,
            buffer,
            launcher,
            first,
            steady,
            carried: false,
            nodes: model.node_count(),
            time: 0.0,
            step: 0,
            steps_per_submit: options.steps_per_submit.max(1),
            staging: None,
            footprint,
            record_time: Duration::ZERO,
        };
        sim.set_state(&scene.initial)?;
        Ok(sim)
    }

    /// Replaces the state (positions, velocities, time, step count).
    ///
    /// # Errors
    /// `StateShape` when the node count differs; errors wgpu reported.
    pub fn set_state(&mut self, state: &State<f32>) -> Result<()> {
        if state.pos.len() != self.nodes || state.vel.len() != self.nodes {
            return Err(GpuError::StateShape { got: state.pos.len(), want: self.nodes });
        }
        for (field, values) in [(Field::X, &state.pos), (Field::V, &state.vel)] {
            let base = 4 * self.at(field);
            for (c, comp) in values.components().iter().enumerate() {
                self.gpu.write(&self.buffer, base + 4 * c as u64 * self.layout.stride, bytemuck::cast_slice(comp));
            }
        }
        self.carried = false;
        self.time = state.time;
        self.step = state.step;
        self.gpu.check()
    }

    /// Changes the time step: the plans' parameters are rewritten (and the
    /// spectral radius recomputed for projective dynamics); the model and the
    /// state stay on the device as they are. BDF2 restarts from the state, as
    /// the core does after a dt change.
    ///
    /// # Errors
    /// `InvalidDt` (the step is unchanged then); errors wgpu reported.
    pub fn set_dt(&mut self, dt: f64) -> Result<()> {
        let dt = device_dt(dt)?;
        let radius = self.host_model.as_ref().map_or(0.0, |m| radius(m, self.kind, dt));
        let (first_ops, steady_ops) = programs(self.kind, dt, radius)?;
        let (fields, layout) = (&self.fields, &self.layout);
        let at = |f: Field| layout.field(fields.iter().position(|g| *g == f).unwrap_or(0));
        let fin = FinishParams::new(self.drag, self.floor, dt);
        let mut slots = Slots::default();
        let first = compile(&first_ops, &self.model, layout, &at, fin, &mut slots)?;
        let steady = compile(&steady_ops, &self.model, layout, &at, fin, &mut slots)?;
        self.launcher.rewrite(&self.gpu, &slots)?;
        (self.first, self.steady, self.dt) = (first, steady, dt);
        // Verlet's acceleration does not depend on dt; BDF2's history does.
        self.carried &= !self.kind.is_projective();
        self.gpu.check()
    }

    fn at(&self, f: Field) -> u64 {
        self.layout.field(self.fields.iter().position(|g| *g == f).unwrap_or(0))
    }

    /// Records and submits `steps` steps, `steps_per_submit` per command buffer,
    /// without waiting for them to run.
    ///
    /// # Errors
    /// Errors wgpu reported while recording or submitting.
    pub fn run(&mut self, steps: u64) -> Result<()> {
        let start = Instant::now();
        let mut left = steps;
        while left > 0 {
            let batch = left.min(self.steps_per_submit as u64);
            let mut enc =
                self.gpu.device().create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("steps") });
            {
                let mut pass = enc
                    .begin_compute_pass(&wgpu::ComputePassDescriptor { label: Some("steps"), timestamp_writes: None });
                for _ in 0..batch {
                    let plan = if self.carried { &self.steady } else { &self.first };
                    self.launcher.record(&mut pass, plan);
                    // Velocity Verlet carries an acceleration and BDF2 a history;
                    // their first variants make them.
                    self.carried = true;
                    self.time += self.dt as f64;
                    self.step += 1;
                }
            }
            self.gpu.queue().submit([enc.finish()]);
            left -= batch;
        }
        self.record_time += start.elapsed();
        self.gpu.check()
    }

    /// One step (one submit; prefer [`GpuSimulation::run`] for many).
    ///
    /// # Errors
    /// As [`GpuSimulation::run`].
    pub fn step(&mut self) -> Result<()> {
        self.run(1)
    }

    /// Waits until every submitted step has run.
    ///
    /// # Errors
    /// Errors the device reported, a lost device.
    pub fn wait(&self) -> Result<()> {
        self.gpu.wait()
    }

    /// Wall time spent recording and submitting since the last call.
    pub fn take_record_time(&mut self) -> Duration {
        std::mem::take(&mut self.record_time)
    }

    fn staging(&mut self) -> Result<wgpu::Buffer> {
        if let Some(b) = &self.staging {
            return Ok(b.clone());
        }
        let b = self.gpu.buffer(
            "readback",
            self.footprint.staging,
            wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
        )?;
        self.staging = Some(b.clone());
        Ok(b)
    }

    /// Reads fields back (waits for the submitted steps).
    fn read(&mut self, which: &[Field]) -> Result<Vec<Vec3s<f32>>> {
        let staging = self.staging()?;
        let ranges: Vec<(u64, u64)> = which.iter().map(|&f| (4 * self.at(f), self.layout.field_bytes(0).1)).collect();
        let floats = self.gpu.read(&staging, &self.buffer, &ranges)?;
        let (n, s) = (self.nodes, self.layout.stride as usize);
        Ok((0..which.len())
            .map(|k| {
                let c = |i: usize| floats[(3 * k + i) * s..(3 * k + i) * s + n].to_vec();
                Vec3s { x: c(0), y: c(1), z: c(2) }
            })
            .collect())
    }

    /// The state (waits for the submitted steps and reads positions and velocities back).
    ///
    /// # Errors
    /// `Readback` when mapping fails or the device was lost.
    pub fn state(&mut self) -> Result<State<f32>> {
        let mut f = self.read(&[Field::X, Field::V])?;
        let vel = f.pop().unwrap_or_default();
        let pos = f.pop().unwrap_or_default();
        Ok(State { pos, vel, time: self.time, step: self.step, accel: Vec3s::default(), accel_valid: false })
    }

    /// Positions only (waits and reads back).
    ///
    /// # Errors
    /// As [`GpuSimulation::state`].
    pub fn positions(&mut self) -> Result<Vec3s<f32>> {
        Ok(self.read(&[Field::X])?.pop().unwrap_or_default())
    }

    /// Where the positions are on the device, for drawing without a copy.
    pub fn position_buffer(&self) -> PositionBuffer<'_> {
        let base = 4 * self.at(Field::X);
        let s = 4 * self.layout.stride;
        PositionBuffer { buffer: &self.buffer, offsets: [base, base + s, base + 2 * s], nodes: self.nodes }
    }

    /// Device memory allocated (the readback staging counted as allocated).
    pub fn footprint(&self) -> Footprint {
        self.footprint
    }

    pub fn gpu(&self) -> &Gpu {
        &self.gpu
    }

    pub fn adapter_name(&self) -> &str {
        self.gpu.adapter_name()
    }

    pub fn integrator(&self) -> IntegratorKind {
        self.kind
    }

    pub fn layout(&self) -> ForceLayout {
        self.model.layout
    }

    /// Time step, seconds.
    pub fn dt(&self) -> f64 {
        self.dt as f64
    }

    /// Simulated time of the last submitted step, seconds.
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Steps submitted since the initial state.
    pub fn steps(&self) -> u64 {
        self.step
    }

    pub fn node_count(&self) -> usize {
        self.nodes
    }

    /// Dispatches per step (after the first).
    pub fn dispatches_per_step(&self) -> usize {
        self.steady.len()
    }

    /// Force evaluations per step (after the first; projective dynamics makes none).
    pub fn evals_per_step(&self) -> usize {
        // Rebuilt from the plan's shape (the count does not depend on dt).
        programs(self.kind, 1.0, 0.0).map_or(0, |(_, steady)| program::evals(&steady))
    }

    /// Steps recorded into one submit.
    pub fn steps_per_submit(&self) -> u32 {
        self.steps_per_submit
    }

    /// Sets the steps recorded into one submit (at least 1).
    pub fn set_steps_per_submit(&mut self, steps: u32) {
        self.steps_per_submit = steps.max(1);
    }

    /// Springs in the model.
    pub fn spring_count(&self) -> usize {
        self.model.springs
    }
}

/// A device error as the stepping interface's: the one failure left once a
/// simulation runs (a bad dt is refused before).
pub(crate) fn device_error(e: GpuError) -> SimError {
    match e {
        GpuError::InvalidDt(dt) => SimError::InvalidDt(dt),
        other => SimError::Device(other.to_string()),
    }
}

impl Stepper<f32> for GpuSimulation {
    fn integrator(&self) -> IntegratorKind {
        self.kind
    }

    fn dt(&self) -> f64 {
        GpuSimulation::dt(self)
    }

    fn set_dt(&mut self, dt: f64) -> std::result::Result<(), SimError> {
        GpuSimulation::set_dt(self, dt).map_err(device_error)
    }

    fn time(&self) -> f64 {
        self.time
    }

    fn advance(&mut self, steps: u64) -> std::result::Result<(), SimError> {
        self.run(steps).map_err(device_error)
    }

    fn finish(&mut self) -> std::result::Result<(), SimError> {
        self.wait().map_err(device_error)
    }

    /// Finite positions and velocities (one readback). The device keeps no
    /// spectrum of the model, so the step suggested is a quarter of this one.
    fn check(&mut self) -> std::result::Result<(), SimError> {
        let state = self.state().map_err(device_error)?;
        if state.is_finite() {
            Ok(())
        } else {
            let suggested_dt = hooke::stepper::step_after_blowup(GpuSimulation::dt(self), None);
            Err(SimError::Unstable { step: state.step, time: state.time, suggested_dt })
        }
    }

    fn read_state(&mut self) -> std::result::Result<State<f32>, SimError> {
        self.state().map_err(device_error)
    }

    fn take_times(&mut self) -> Option<hooke::PhaseTimes> {
        None
    }

    fn evals_per_step(&self) -> f64 {
        GpuSimulation::evals_per_step(self) as f64
    }

    /// A sample spans up to four submits, so recording overlaps execution as in a real run.
    fn steps_per_sample(&self, steps: u64) -> u64 {
        (steps / 10).clamp(1, 4 * self.steps_per_submit as u64)
    }

    fn solver_stats(&self) -> Option<hooke::integrator::SolverStats> {
        None
    }

    /// The device keeps every body awake.
    fn sleeping_bodies(&self) -> Option<usize> {
        None
    }
}

// Apps step simulations on worker threads: both GPU backends must be `Send`.
const _: fn() = || {
    fn send<T: Send>() {}
    send::<GpuSimulation>();
    send::<crate::GpuHybrid>();
    send::<Gpu>();
};
