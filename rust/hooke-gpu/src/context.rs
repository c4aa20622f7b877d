//! Device setup: adapter selection, the device and queue, compiled passes and
//! the error sink that turns wgpu's uncaptured errors into [`GpuError`]s.

use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use crate::error::{GpuError, Result};
use crate::kernels::Kernels;

/// Longest wait for a readback's map callback.
const MAP_TIMEOUT: Duration = Duration::from_secs(60);

/// Environment variable that picks an adapter by name (a case-insensitive substring).
pub const ADAPTER_ENV: &str = "HOOKE_GPU_ADAPTER";

/// How to choose and open a GPU.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct GpuOptions {
    /// Use the best adapter whose name contains this (case-insensitive).
    /// Default: the best adapter (discrete, then integrated, virtual, CPU).
    pub adapter: Option<String>,
    /// Most workgroups per dispatch dimension before a dispatch tiles into 2-D.
    /// Default: the WebGPU default limit, 65,535 (smaller values test the tiling).
    pub max_workgroups_per_dim: Option<u32>,
}

impl GpuOptions {
    /// Defaults, with the adapter name from `HOOKE_GPU_ADAPTER` if set.
    pub fn from_env() -> Self {
        Self { adapter: std::env::var(ADAPTER_ENV).ok().filter(|s| !s.trim().is_empty()), ..Self::default() }
    }
}

/// What the adapter is, for reports.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct AdapterSummary {
    /// The adapter's name as the driver reports it (e.g. "NVIDIA H100 80GB HBM3", "llvmpipe (LLVM 15.0.6, 256 bits)").
    pub name: String,
    /// "Vulkan", "Metal", "Dx12", "Gl".
    pub backend: String,
    /// "DiscreteGpu", "IntegratedGpu", "VirtualGpu", "Cpu", "Other".
    pub device_type: String,
    pub driver: String,
}

/// An open GPU: device, queue and the compiled passes. Cheap to clone (shared).
#[derive(Clone)]
pub struct Gpu {
    inner: Arc<Inner>,
}

struct Inner {
    /// The instance the adapter came from: a window surface must be created
    /// from it to be presentable with this device.
    instance: wgpu::Instance,
    /// The adapter the device was opened on (a surface's capabilities are asked of it).
    adapter: wgpu::Adapter,
    device: wgpu::Device,
    queue: wgpu::Queue,
    summary: AdapterSummary,
    kernels: Kernels,
    max_groups: u32,
    /// Errors wgpu reported outside an error scope, oldest first.
    errors: Arc<Mutex<Vec<String>>>,
}

impl std::fmt::Debug for Gpu {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Gpu").field("adapter", &self.inner.summary).finish()
    }
}

/// Rank of an adapter type: lower is better.
fn rank(t: wgpu::DeviceType) -> u32 {
    match t {
        wgpu::DeviceType::DiscreteGpu => 0,
        wgpu::DeviceType::IntegratedGpu => 1,
        wgpu::DeviceType::VirtualGpu => 2,
        wgpu::DeviceType::Cpu => 3,
        wgpu::DeviceType::Other => 4,
    }
}

impl Gpu {
    /// Opens the best adapter (or the one `options.adapter` names).
    ///
    /// Backends follow `WGPU_BACKEND` (e.g. `vulkan`); every native backend otherwise.
    ///
    /// # Errors
    /// `GpuUnavailable` when no adapter with compute shaders exists (or none matches
    /// the name), `Device` when it refuses to open, `Validation` when a pass does not compile.
    pub fn new(options: &GpuOptions) -> Result<Self> {
        let desc = wgpu::InstanceDescriptor::new_without_display_handle_from_env();
        let backends = desc.backends;
        let instance = wgpu::Instance::new(desc);
        let mut adapters: Vec<wgpu::Adapter> = pollster::block_on(instance.enumerate_adapters(backends))
            .into_iter()
            .filter(|a| a.get_downlevel_capabilities().flags.contains(wgpu::DownlevelFlags::COMPUTE_SHADERS))
            .collect();
        if adapters.is_empty() {
            // Some platforms only answer `request_adapter`.
            let opts = wgpu::RequestAdapterOptions {
                power_preference: wgpu::PowerPreference::HighPerformance,
                ..Default::default()
            };
            if let Ok(a) = pollster::block_on(instance.request_adapter(&opts)) {
                adapters.push(a);
            }
        }
        let names: Vec<String> = adapters.iter().map(|a| a.get_info().name).collect();
        if let Some(want) = &options.adapter {
            let want = want.to_lowercase();
            adapters.retain(|a| a.get_info().name.to_lowercase().contains(&want));
            if adapters.is_empty() {
                let have = if names.is_empty() { "none".to_string() } else { names.join(", ") };
                return Err(GpuError::GpuUnavailable(format!(
                    "no adapter's name contains {want:?} (adapters: {have})"
                )));
            }
        }
        // Stable: among equals, the first enumerated wins.
        adapters.sort_by_key(|a| rank(a.get_info().device_type));
        let adapter = adapters.into_iter().next().ok_or_else(|| {
            GpuError::GpuUnavailable(format!(
                "no adapter with compute shaders on backends {backends:?} (install a Vulkan driver, e.g. mesa-vulkan-drivers for lavapipe)"
            ))
        })?;
        Self::open(instance, adapter, options)
    }

    fn open(instance: wgpu::Instance, adapter: wgpu::Adapter, options: &GpuOptions) -> Result<Self> {
        let info = adapter.get_info();
        let summary = AdapterSummary {
            name: info.name.clone(),
            backend: format!("{:?}", info.backend),
            device_type: format!("{:?}", info.device_type),
            driver: [info.driver.as_str(), info.driver_info.as_str()]
                .iter()
                .filter(|s| !s.is_empty())
                .copied()
                .collect::<Vec<_>>()
                .join(" "),
        };
        let have = adapter.limits();
        // The WebGPU defaults where the adapter has them (its own otherwise), with
        // buffer sizes raised to what the adapter allows so large scenes fit.
        let base = if wgpu::Limits::defaults().check_limits(&have) { wgpu::Limits::defaults() } else { have.clone() };
        let limits = wgpu::Limits {
            max_storage_buffer_binding_size: have
                .max_storage_buffer_binding_size
                .max(base.max_storage_buffer_binding_size),
            max_buffer_size: have.max_buffer_size.max(base.max_buffer_size),
            ..base
        };
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("hooke"),
            required_features: wgpu::Features::empty(),
            required_limits: limits.clone(),
            ..Default::default()
        }))
        .map_err(|e| GpuError::Device { adapter: summary.name.clone(), reason: e.to_string() })?;
        let errors = Arc::new(Mutex::new(Vec::new()));
        {
            let sink = errors.clone();
            device.on_uncaptured_error(Arc::new(move |e: wgpu::Error| {
                log::error!("wgpu: {e}");
                sink.lock().unwrap_or_else(|p| p.into_inner()).push(e.to_string());
            }));
            let sink = errors.clone();
            device.set_device_lost_callback(move |reason, msg| {
                if reason != wgpu::DeviceLostReason::Destroyed {
                    sink.lock().unwrap_or_else(|p| p.into_inner()).push(format!("device lost ({reason:?}): {msg}"));
                }
            });
        }
        let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
        let kernels = Kernels::new();
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(GpuError::Validation(format!("compiling the compute passes: {e}")));
        }
        let device_max = limits.max_compute_workgroups_per_dimension.clamp(1, 65_535);
        let max_groups = options.max_workgroups_per_dim.map_or(device_max, |m| m.clamp(1, device_max));
        log::info!("GPU: {} ({}, {})", summary.name, summary.backend, summary.device_type);
        Ok(Self { inner: Arc::new(Inner { instance, adapter, device, queue, summary, kernels, max_groups, errors }) })
    }

    /// Whether `other` is this same opened device (a clone), whose buffers this one can use.
    pub fn same_device(&self, other: &Gpu) -> bool {
        Arc::ptr_eq(&self.inner, &other.inner)
    }

    /// The adapter in use.
    pub fn adapter(&self) -> &AdapterSummary {
        &self.inner.summary
    }

    /// The adapter's name (what `hooke bench --json` reports as `adapter`).
    pub fn adapter_name(&self) -> &str {
        &self.inner.summary.name
    }

    /// The wgpu device (for a renderer that draws from the simulation's buffers).
    pub fn device(&self) -> &wgpu::Device {
        &self.inner.device
    }

    /// The wgpu instance the device belongs to (window surfaces are created from it).
    pub fn instance(&self) -> &wgpu::Instance {
        &self.inner.instance
    }

    /// The wgpu adapter the device was opened on.
    pub fn wgpu_adapter(&self) -> &wgpu::Adapter {
        &self.inner.adapter
    }

    pub fn queue(&self) -> &wgpu::Queue {
        &self.inner.queue
    }

    pub(crate) fn kernels(&self) -> &Kernels {
        &self.inner.kernels
    }

    /// Most workgroups per dispatch dimension.
    pub(crate) fn max_groups(&self) -> u32 {
        self.inner.max_groups
    }

    /// The first error wgpu reported since the last call, as a typed error.
    pub(crate) fn check(&self) -> Result<()> {
        let mut errs = self.inner.errors.lock().unwrap_or_else(|p| p.into_inner());
        if errs.is_empty() {
            return Ok(());
        }
        let all = std::mem::take(&mut *errs);
        Err(GpuError::Validation(all.join("; ")))
    }

    /// Waits until every submitted command has run.
    pub fn wait(&self) -> Result<()> {
        self.inner.device.poll(wgpu::PollType::wait_indefinitely()).map_err(|e| GpuError::Readback(e.to_string()))?;
        self.check()
    }

    /// Creates a buffer, catching out-of-memory and validation errors.
    pub(crate) fn buffer(&self, what: &'static str, size: u64, usage: wgpu::BufferUsages) -> Result<wgpu::Buffer> {
        let limits = self.inner.device.limits();
        if size > limits.max_buffer_size {
            return Err(GpuError::TooLarge { what, need: size, limit: limits.max_buffer_size });
        }
        if usage.contains(wgpu::BufferUsages::STORAGE) && size > limits.max_storage_buffer_binding_size {
            return Err(GpuError::TooLarge { what, need: size, limit: limits.max_storage_buffer_binding_size });
        }
        let device = &self.inner.device;
        let oom = device.push_error_scope(wgpu::ErrorFilter::OutOfMemory);
        let val = device.push_error_scope(wgpu::ErrorFilter::Validation);
        let buffer = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some(what),
            size: size.max(16).next_multiple_of(wgpu::COPY_BUFFER_ALIGNMENT),
            usage,
            mapped_at_creation: false,
        });
        let val = pollster::block_on(val.pop());
        let oom = pollster::block_on(oom.pop());
        if oom.is_some() {
            return Err(GpuError::OutOfMemory { what });
        }
        if let Some(e) = val {
            return Err(GpuError::Validation(format!("{what}: {e}")));
        }
        Ok(buffer)
    }

    /// A storage buffer holding `data` (static model data, uploaded once).
    pub(crate) fn storage_init(&self, what: &'static str, data: &[u8]) -> Result<wgpu::Buffer> {
        let buffer =
            self.buffer(what, data.len() as u64, wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST)?;
        self.write(&buffer, 0, data);
        Ok(buffer)
    }

    /// Writes bytes into a buffer (queued before the next submit).
    pub(crate) fn write(&self, buffer: &wgpu::Buffer, offset: u64, data: &[u8]) {
        if data.is_empty() {
            return;
        }
        // Copies must be whole 4-byte words; every caller writes f32/u32 arrays.
        debug_assert!(data.len().is_multiple_of(4) && offset.is_multiple_of(4));
        self.inner.queue.write_buffer(buffer, offset, data);
    }

    /// Copies the `(offset, size)` byte ranges of `src`, back to back, into `staging` and reads them.
    pub(crate) fn read(&self, staging: &wgpu::Buffer, src: &wgpu::Buffer, ranges: &[(u64, u64)]) -> Result<Vec<f32>> {
        let mut enc =
            self.inner.device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("readback") });
        let mut at = 0;
        for &(offset, size) in ranges {
            enc.copy_buffer_to_buffer(src, offset, staging, at, size);
            at += size;
        }
        self.inner.queue.submit([enc.finish()]);
        let out = self.map_read(staging, at, bytemuck::pod_collect_to_vec);
        self.check()?;
        out
    }

    /// Maps the first `size` bytes of `staging`, hands them to `f`, unmaps.
    pub(crate) fn map_read<R>(&self, staging: &wgpu::Buffer, size: u64, f: impl FnOnce(&[u8]) -> R) -> Result<R> {
        let (tx, rx) = std::sync::mpsc::channel();
        staging.map_async(wgpu::MapMode::Read, 0..size, move |r| {
            let _ = tx.send(r);
        });
        // Another thread polling the same device may be the one that runs the
        // callback, a moment after our own wait returns: wait for it too.
        let deadline = Instant::now() + MAP_TIMEOUT;
        let mapped = loop {
            self.inner
                .device
                .poll(wgpu::PollType::wait_indefinitely())
                .map_err(|e| GpuError::Readback(e.to_string()))?;
            match rx.recv_timeout(Duration::from_millis(5)) {
                Ok(r) => break r,
                Err(_) if Instant::now() < deadline => continue,
                Err(_) => return Err(GpuError::Readback("the map request did not complete".into())),
            }
        };
        mapped.map_err(|e| GpuError::Readback(e.to_string()))?;
        let result = {
            let view = staging.get_mapped_range(0..size).map_err(|e| GpuError::Readback(e.to_string()))?;
            f(&view)
        };
        staging.unmap();
        Ok(result)
    }
}
