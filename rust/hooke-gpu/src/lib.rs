//! Hooke on the GPU with wgpu: two compute backends beside the CPU ones.
//!
//! - [`GpuSimulation`] (`gpu`): device-resident. The model is uploaded once,
//!   the state stays on the device, forces, integration and floor contact run
//!   as compute passes, many steps are recorded into one submit, and the state
//!   is read back only when asked (a renderer draws from
//!   [`GpuSimulation::position_buffer`]). Each integrator of the core is a
//!   short list of device ops ([`program`]) that mirrors its CPU file.
//!   [`DeviceSimulation`] wraps one with what a host asks of a whole
//!   simulation: its scene, the time-step rule, the state last read back, the
//!   core's blow-up check and energy on it, reset, touches, parameter changes.
//! - [`GpuHybrid`] (`gpu-hybrid`): the paper's split, a core
//!   [`hooke::Backend`]: spring forces on the GPU, node updates on CPU
//!   threads, with an upload and a readback per force evaluation.
//!
//! - [`Renderer`] ([`render`]): a lit, shaded mesh with a floor and an orbit
//!   camera, drawn from a `gpu` simulation's own buffer or a CPU state, into
//!   an offscreen texture (RGBA, PNG) or a window surface.
//!
//! Both share the force passes (`shaders/*.wgsl`, one file per pass) and the
//! device [`Gpu`]. Buffers are f32 structure of arrays, like [`hooke::Vec3s`],
//! so uploads and readbacks are plain byte copies. No adapter is a typed
//! [`GpuError::GpuUnavailable`], never a panic.
//!
//! ```no_run
//! use hooke::{ClothSpec, IntegratorKind};
//! use hooke_gpu::{Gpu, GpuOptions, GpuSimulation, SimOptions};
//! let gpu = Gpu::new(&GpuOptions::from_env())?;
//! let scene = ClothSpec::new(50, 50).build::<f32>().unwrap();
//! let mut sim = GpuSimulation::new(&gpu, &scene, IntegratorKind::Euler, SimOptions::default())?;
//! sim.run(100)?;
//! let y: f64 = sim.positions()?.sum_f64()[1];
//! # Ok::<(), hooke_gpu::GpuError>(())
//! ```

mod context;
mod device;
mod error;
mod hybrid;
mod kernels;
mod launch;
mod model;
pub mod program;
pub mod render;
mod sim;
pub mod support;

/// The wgpu this crate is built on (surfaces and handles for the FFI's renderer).
pub use wgpu;

pub use context::{ADAPTER_ENV, AdapterSummary, Gpu, GpuOptions};
pub use device::DeviceSimulation;
pub use error::{GpuError, Result, integrator_label};
pub use hybrid::{ErrorSlot, GpuHybrid};
pub use model::ForceLayout;
pub use render::{Bounds, OrbitCamera, Positions, Renderer, SurfaceFrame, encode_png};
pub use sim::{Footprint, GpuSimulation, PositionBuffer, SimOptions};
pub use support::DeviceBackend;
