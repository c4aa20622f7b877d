//! Hooke for Kotlin and Swift: a thin UniFFI layer over the `hooke` core.
//!
//! - [`Simulation`]: built from a [`SceneConfig`], stepped by display frames
//!   ([`Simulation::step`] returns a [`StepReport`] of timings), with
//!   integrator and backend hot-swaps and parameter changes that keep the
//!   state, a touch poke, and bulk data as little-endian bytes
//!   ([`Simulation::positions_bytes`], [`Simulation::triangle_indices_bytes`]).
//!   It locks internally, so any thread may call it.
//! - [`Renderer`]: draws a simulation into an Android `ANativeWindow` or an
//!   iOS `CAMetalLayer` (a `gpu` one from its own buffers, a CPU one by one
//!   upload a frame), or offscreen as PNG bytes; an orbit camera and a touch
//!   pick. On Android two JNI entry points (`HookeSurface`, `android.rs`)
//!   turn a Java `Surface` into the window pointer.
//! - [`recommended_method`]: the method a work-precision study named for a
//!   model and size ([`MethodTable`]), and [`apply_method`] to open a scene with it.
//! - [`available_backends`], [`init_logging`].
//! - [`HookeError`] (Kotlin: `HookeException`): every failure is a typed
//!   case, and every exported call catches panics, so none crosses the FFI.
//!
//! The generated bindings are Kotlin package `dev.hooke` and Swift module
//! `Hooke` (`uniffi.toml`); `make bindings` writes them.

uniffi::setup_scaffolding!();

#[cfg(target_os = "android")]
mod android;
mod backend;
mod config;
mod error;
mod gpu;
mod logging;
mod methods;
mod renderer;
mod simulation;

pub use backend::{Backend, MAX_THREADS, available_backends};
pub use config::{
    DEFAULT_FRAME_TIME, GlobalSolve, Integrator, MAX_ITERATIONS, MAX_STEPS_PER_FRAME, ModelKind, SceneConfig, Scheme,
    Vector3,
};
pub use error::{HookeError, Result};
pub use logging::{LogLevel, init_logging};
pub use methods::{MethodChoice, MethodGoal, MethodTable, apply_method, recommended_method};
pub use renderer::{CameraPose, Renderer};
pub use simulation::{GPU_CHECK_EVERY_CALLS, MAX_STEPS_PER_CALL, Simulation, StepReport};
