//! The `Renderer` object: draws a [`Simulation`] into the app's window
//! (Android `ANativeWindow`, iOS `CAMetalLayer`) or offscreen (PNG bytes),
//! with an orbit camera the app turns and zooms, and a pick for touches.
//!
//! It uses the process's one GPU (`crate::gpu::shared_gpu`), the same device
//! the `gpu` backend steps on, so a `gpu` simulation is drawn from its own
//! position buffer with no copy; a CPU simulation's positions are uploaded
//! once per frame. A renderer may draw any simulation, one per call.

use std::sync::{Arc, Mutex, MutexGuard, PoisonError};
use std::time::Instant;

use hooke_gpu::{OrbitCamera, Positions};

use crate::config::Vector3;
use crate::error::{HookeError, Result, guarded, guarded_or};
use crate::gpu::{gpu_error, shared_gpu};
use crate::simulation::{Frame, FramePositions, Simulation};

/// Draws simulations. Safe to call from any thread (calls take turns on an
/// internal lock); the apps call it from their render thread. Kotlin:
/// `Renderer()`, `close()` when done.
#[derive(uniffi::Object)]
pub struct Renderer {
    inner: Mutex<Inner>,
}

struct Inner {
    renderer: hooke_gpu::Renderer,
    /// `reset_camera` was asked: the next frame fits the default view to its scene.
    reset_pending: bool,
    /// The last offscreen frame's size (what `pick` maps pixels against when no surface is attached).
    offscreen_size: Option<(u32, u32)>,
}

/// A frame's positions as the GPU crate takes them.
///
/// # Errors
/// `Internal` when a device simulation lives on another GPU (cannot happen:
/// both use the shared one).
fn positions<'a>(renderer: &hooke_gpu::Renderer, frame: &Frame<'a>) -> Result<Positions<'a>> {
    Ok(match &frame.positions {
        FramePositions::Device(buffer, gpu) => {
            if !renderer.gpu().same_device(gpu) {
                return Err(HookeError::Internal { reason: "the simulation is on another GPU device".into() });
            }
            Positions::Device(*buffer)
        }
        FramePositions::Host(p) => Positions::Host(p),
    })
}

impl Inner {
    /// The camera for this frame's scene: the default view after `reset_camera`,
    /// a fitted one for a new model, else as the user left it.
    fn camera_for(&mut self, scene: &hooke::Scene<f32>) {
        if std::mem::take(&mut self.reset_pending) {
            self.renderer.reset_camera(scene);
        } else {
            self.renderer.fit_camera_if_new(scene);
        }
    }
}

/// A window size as the GPU crate takes it.
///
/// # Errors
/// `InvalidConfig` for a zero side or one above 8192.
fn checked_size(width: u32, height: u32) -> Result<()> {
    hooke_gpu::render::check_size(width, height).map_err(gpu_error)
}

#[uniffi::export]
impl Renderer {
    /// A renderer on the shared GPU.
    ///
    /// # Errors
    /// `GpuUnavailable` when there is no adapter.
    #[uniffi::constructor]
    pub fn new() -> Result<Arc<Self>> {
        guarded("Renderer()", || {
            let gpu = shared_gpu()?;
            let renderer = hooke_gpu::Renderer::new(&gpu).map_err(gpu_error)?;
            Ok(Arc::new(Self { inner: Mutex::new(Inner { renderer, reset_pending: false, offscreen_size: None }) }))
        })
    }

    /// Draws into an Android window from now on: `window` is an
    /// `ANativeWindow*` as an integer, from `HookeSurface.windowFromSurface`
    /// (which holds a reference). Keep that reference until after `detach()`
    /// (or `close()`), then `HookeSurface.releaseWindow(window)`. Replaces any
    /// attached surface. Sizes are in pixels.
    ///
    /// # Errors
    /// `InvalidConfig` on other platforms, for a null window, a bad size or a
    /// window wgpu cannot present to.
    pub fn attach_android_window(&self, window: u64, width: u32, height: u32) -> Result<()> {
        guarded("attach_android_window", || {
            checked_size(width, height)?;
            let mut inner = self.lock()?;
            let surface = android_surface(&inner, window)?;
            inner.renderer.attach(surface, width, height).map_err(gpu_error)
        })
    }

    /// Draws into a `CAMetalLayer` from now on: `layer` is the layer's
    /// pointer as an integer (`UInt64(UInt(bitPattern: Unmanaged.passUnretained(layer).toOpaque()))`);
    /// the view must keep the layer alive until after `detach()`. Replaces any
    /// attached surface. Sizes are in pixels (points times the screen scale).
    ///
    /// # Errors
    /// `InvalidConfig` on other platforms, for a null layer, a bad size or a
    /// layer wgpu cannot present to.
    pub fn attach_metal_layer(&self, layer: u64, width: u32, height: u32) -> Result<()> {
        guarded("attach_metal_layer", || {
            checked_size(width, height)?;
            let mut inner = self.lock()?;
            let surface = metal_surface(&inner, layer)?;
            inner.renderer.attach(surface, width, height).map_err(gpu_error)
        })
    }

    /// The attached surface's new size in pixels (rotation, split screen);
    /// nothing happens when none is attached.
    ///
    /// # Errors
    /// `InvalidConfig` for a zero side or one above 8192.
    pub fn resize(&self, width: u32, height: u32) -> Result<()> {
        guarded("resize", || {
            checked_size(width, height)?;
            self.lock()?.renderer.resize(width, height).map_err(gpu_error)
        })
    }

    /// Drops the surface (the window is going away: Android's
    /// `surfaceDestroyed`, backgrounding). Simulations are not affected;
    /// attach again when a new window exists.
    pub fn detach(&self) {
        guarded_or("detach", (), || self.read().renderer.detach());
    }

    /// Draws one frame of `simulation` into the attached surface and
    /// presents it. Returns the CPU milliseconds spent recording and
    /// submitting the frame (after the surface texture was acquired; that
    /// waits for the display). With no surface attached, or when the surface
    /// is out of date or hidden (it is reconfigured for the next frame), it
    /// draws nothing and returns 0.
    ///
    /// # Errors
    /// `Internal` after a panic in this simulation or renderer (`reset()` it);
    /// `GpuUnavailable` when the device is lost.
    pub fn render(&self, simulation: Arc<Simulation>) -> Result<f64> {
        guarded("render", || {
            let mut inner = self.lock()?;
            let inner = &mut *inner;
            // Acquire first, outside the simulation's lock: it waits for the display, and
            // the simulation must stay free to step meanwhile.
            let Some(target) = inner.renderer.acquire_surface_frame().map_err(gpu_error)? else { return Ok(0.0) };
            simulation.with_frame(|frame| {
                inner.camera_for(frame.scene);
                let positions = positions(&inner.renderer, &frame)?;
                let spent = inner.renderer.present(target, frame.scene, positions).map_err(gpu_error)?;
                Ok(spent.as_secs_f64() * 1e3)
            })
        })
    }

    /// Draws one frame of `simulation` offscreen at `width` x `height` and
    /// submits it without reading it back: an app frame's cost without a
    /// window (benchmarks, headless runs). One frame is in flight at a time,
    /// as with a window: a call first waits for the previous one. Returns the
    /// milliseconds spent inside the call (that wait included).
    ///
    /// # Errors
    /// `InvalidConfig` for a bad size; as `render` otherwise.
    pub fn render_offscreen(&self, simulation: Arc<Simulation>, width: u32, height: u32) -> Result<f64> {
        guarded("render_offscreen", || {
            let start = Instant::now();
            checked_size(width, height)?;
            let mut inner = self.lock()?;
            let inner = &mut *inner;
            simulation.with_frame(|frame| {
                inner.camera_for(frame.scene);
                let positions = positions(&inner.renderer, &frame)?;
                inner.renderer.render_offscreen(frame.scene, positions, width, height).map_err(gpu_error)
            })?;
            inner.offscreen_size = Some((width, height));
            Ok(start.elapsed().as_secs_f64() * 1e3)
        })
    }

    /// Turns the camera about its target: `d_yaw` about the vertical,
    /// `d_pitch` up or down (radians; pitch stops short of straight up or down).
    pub fn orbit(&self, d_yaw: f64, d_pitch: f64) {
        guarded_or("orbit", (), || self.read().renderer.camera.orbit(d_yaw, d_pitch));
    }

    /// Moves the camera `factor` times as far from its target (< 1 closer;
    /// pinch out = 1 / pinch scale), within 1/100 and 100 scene radii; a
    /// factor that is not finite and > 0 is ignored.
    pub fn zoom(&self, factor: f64) {
        guarded_or("zoom", (), || self.read().renderer.camera.zoom(factor));
    }

    /// Back to the default view of the next frame's scene.
    pub fn reset_camera(&self) {
        guarded_or("reset_camera", (), || self.read().reset_pending = true);
    }

    /// The world point (m) on `simulation`'s body under the pixel `(x, y)`
    /// of the attached surface (of the last offscreen frame when none is
    /// attached), pixels from the top left: the surface node nearest the
    /// camera within 3% of the scene's size from the touch's ray. `None`
    /// (null/nil) on a miss. Pass it to `simulation.poke(...)`.
    pub fn pick(&self, simulation: Arc<Simulation>, x: f64, y: f64) -> Option<Vector3> {
        guarded_or("pick", None, || {
            let mut inner = self.read();
            let size = inner.renderer.surface_size().or(inner.offscreen_size)?;
            let hit = simulation.with_positions(|scene, pos| {
                inner.camera_for(scene);
                inner.renderer.pick(scene, pos, x, y, size.0, size.1).map_err(gpu_error)
            });
            match hit {
                Ok(p) => p.map(|[x, y, z]| Vector3 { x, y, z }),
                Err(e) => {
                    log::warn!("pick: {e}");
                    None
                }
            }
        })
    }

    /// One frame of `simulation` drawn offscreen at `width` x `height`, as
    /// the bytes of a PNG file (8-bit RGBA, sRGB). Works without a window
    /// (Linux, lavapipe); the camera is this renderer's.
    ///
    /// # Errors
    /// `InvalidConfig` for a bad size; as `render` otherwise.
    pub fn render_png(&self, simulation: Arc<Simulation>, width: u32, height: u32) -> Result<Vec<u8>> {
        guarded("render_png", || {
            checked_size(width, height)?;
            let mut inner = self.lock()?;
            let inner = &mut *inner;
            let png = simulation.with_frame(|frame| {
                inner.camera_for(frame.scene);
                let positions = positions(&inner.renderer, &frame)?;
                inner.renderer.render_to_png(frame.scene, positions, width, height).map_err(gpu_error)
            })?;
            inner.offscreen_size = Some((width, height));
            Ok(png)
        })
    }

    /// The camera's yaw, pitch (radians) and distance (m), for the apps to show or restore.
    pub fn camera(&self) -> CameraPose {
        guarded_or("camera", CameraPose { yaw: 0.0, pitch: 0.0, distance: 0.0 }, || {
            let c: OrbitCamera = self.read().renderer.camera;
            CameraPose { yaw: c.yaw, pitch: c.pitch, distance: c.distance }
        })
    }
}

/// Where the orbit camera is: yaw about the vertical and pitch above the
/// horizon (radians), distance from the target (m).
#[derive(Clone, Copy, Debug, PartialEq, uniffi::Record)]
pub struct CameraPose {
    pub yaw: f64,
    pub pitch: f64,
    pub distance: f64,
}

impl Renderer {
    /// # Errors
    /// `Internal` after a call panicked while holding the lock.
    fn lock(&self) -> Result<MutexGuard<'_, Inner>> {
        self.inner.lock().map_err(|_| HookeError::Internal {
            reason: "an earlier renderer call panicked; make a new Renderer".into(),
        })
    }

    /// For calls that only move the camera or drop the surface (safe after a panic).
    fn read(&self) -> MutexGuard<'_, Inner> {
        self.inner.lock().unwrap_or_else(PoisonError::into_inner)
    }
}

#[cfg(target_os = "android")]
fn android_surface(inner: &Inner, window: u64) -> Result<hooke_gpu::wgpu::Surface<'static>> {
    let ptr = std::ptr::NonNull::new(window as usize as *mut std::ffi::c_void)
        .ok_or_else(|| HookeError::invalid("attach_android_window: the window is null (0)"))?;
    // SAFETY: the app holds the window's reference (windowFromSurface) until after detach().
    unsafe { hooke_gpu::render::android_window_surface(inner.renderer.gpu(), ptr) }.map_err(gpu_error)
}

#[cfg(not(target_os = "android"))]
fn android_surface(_: &Inner, _: u64) -> Result<hooke_gpu::wgpu::Surface<'static>> {
    Err(HookeError::invalid("attach_android_window: not on this platform (Android only)"))
}

#[cfg(target_vendor = "apple")]
fn metal_surface(inner: &Inner, layer: u64) -> Result<hooke_gpu::wgpu::Surface<'static>> {
    let ptr = std::ptr::NonNull::new(layer as usize as *mut std::ffi::c_void)
        .ok_or_else(|| HookeError::invalid("attach_metal_layer: the layer is null (0)"))?;
    // SAFETY: the app keeps the layer alive until after detach().
    unsafe { hooke_gpu::render::metal_layer_surface(inner.renderer.gpu(), ptr) }.map_err(gpu_error)
}

#[cfg(not(target_vendor = "apple"))]
fn metal_surface(_: &Inner, _: u64) -> Result<hooke_gpu::wgpu::Surface<'static>> {
    Err(HookeError::invalid("attach_metal_layer: not on this platform (iOS and macOS only)"))
}
