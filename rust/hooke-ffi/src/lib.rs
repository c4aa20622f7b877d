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
//! - [`TimingWindow`]: the timing overlay's rolling statistics ([`timing`]:
//!   nearest-rank percentiles); [`format`]: the overlay's and tables' numbers;
//!   [`paper`]: the paper's Tables 1 and 3 (also `hooke paper`'s data);
//!   [`benchmark`]: the benchmark screen's rows (Tables 1 and 3 rerun).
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
pub mod benchmark;
mod config;
mod error;
pub mod format;
mod gpu;
mod logging;
mod methods;
pub mod paper;
mod renderer;
mod simulation;
mod stepping;
pub mod timing;

pub use backend::{Backend, MAX_THREADS, available_backends};
pub use benchmark::{
    BenchmarkCell, BenchmarkRow, CellLimits, CellResult, CellTiming, PaperValue, benchmark_cell, benchmark_row,
    benchmark_simulation, default_cell_limits,
};
pub use config::{
    DEFAULT_FRAME_TIME, GlobalSolve, Integrator, MAX_ITERATIONS, MAX_STEPS_PER_FRAME, ModelKind, SceneConfig, Scheme,
    Vector3,
};
pub use error::{HookeError, Result};
pub use logging::{LogLevel, init_logging};
pub use methods::{MethodChoice, MethodGoal, MethodTable, apply_method, recommended_method};
pub use paper::{PaperTable, paper_column, paper_integrator_key, paper_ms, paper_source, paper_table, paper_tables};
pub use renderer::{CameraPose, Renderer};
pub use simulation::{GPU_CHECK_EVERY_CALLS, MAX_STEPS_PER_CALL, Simulation, StepReport};
pub use timing::{
    DEFAULT_TIMING_WINDOW, FrameTiming, TimingSnapshot, TimingSummary, TimingWindow, default_timing_window,
    timing_percentile, timing_summary,
};
