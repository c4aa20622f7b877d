//! Where frames are drawn: an offscreen texture read back as RGBA or PNG, or
//! a window surface (Android `ANativeWindow`, Apple `CAMetalLayer`), and the
//! depth buffer both share.

use std::time::{Duration, Instant};

use hooke::Scene;

use super::encode::encode_png;
use super::{DEPTH, Positions, Renderer};
#[cfg(any(target_os = "android", target_vendor = "apple"))]
use crate::context::Gpu;
use crate::error::{GpuError, Result};

/// Format of offscreen frames (sRGB: what a PNG viewer expects).
pub const OFFSCREEN_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8UnormSrgb;

/// Largest side of a frame, pixels (wgpu's default 2-D texture limit).
pub const MAX_FRAME_SIDE: u32 = 8192;

/// A frame size checked against the limits.
///
/// # Errors
/// `Surface` for a zero side or one above [`MAX_FRAME_SIDE`].
pub fn check_size(width: u32, height: u32) -> Result<()> {
    if width == 0 || height == 0 || width > MAX_FRAME_SIDE || height > MAX_FRAME_SIDE {
        return Err(GpuError::Surface(format!("frame size {width}x{height}: each side must be 1 to {MAX_FRAME_SIDE}")));
    }
    Ok(())
}

/// A window surface and its configuration.
pub(super) struct Window {
    surface: wgpu::Surface<'static>,
    pub(super) config: wgpu::SurfaceConfiguration,
}

impl Renderer {
    /// The depth buffer for a frame size (made when the size changes).
    pub(super) fn prepare_depth(&mut self, width: u32, height: u32) -> Result<()> {
        if self.depth.as_ref().is_some_and(|(_, w, h)| *w == width && *h == height) {
            return Ok(());
        }
        check_size(width, height)?;
        let texture = self.gpu.device().create_texture(&wgpu::TextureDescriptor {
            label: Some("depth"),
            size: wgpu::Extent3d { width, height, depth_or_array_layers: 1 },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: DEPTH,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
            view_formats: &[],
        });
        self.depth = Some((texture.create_view(&Default::default()), width, height));
        Ok(())
    }

    /// Draws one frame of `scene` at `positions` offscreen and reads it back:
    /// `width * height` RGBA8 pixels (sRGB), rows top to bottom.
    ///
    /// # Errors
    /// `Surface` for a bad size; `StateShape` when the positions do not match
    /// the scene; device errors.
    pub fn render_to_rgba<T: hooke::Real>(
        &mut self,
        scene: &Scene<T>,
        positions: Positions<'_>,
        width: u32,
        height: u32,
    ) -> Result<Vec<u8>> {
        let (texture, staging, row) = self.offscreen_target(width, height)?;
        let view = texture.create_view(&Default::default());
        let mut enc = self
            .gpu
            .device()
            .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("offscreen frame") });
        self.record(&mut enc, &view, OFFSCREEN_FORMAT, width, height, scene, positions)?;
        enc.copy_texture_to_buffer(
            texture.as_image_copy(),
            wgpu::TexelCopyBufferInfo {
                buffer: &staging,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(row),
                    rows_per_image: Some(height),
                },
            },
            wgpu::Extent3d { width, height, depth_or_array_layers: 1 },
        );
        self.gpu.queue().submit([enc.finish()]);
        self.gpu.check()?;
        let rgba = self.gpu.map_read(&staging, row as u64 * height as u64, |bytes| {
            let mut out = Vec::with_capacity(4 * (width * height) as usize);
            for r in bytes.chunks_exact(row as usize) {
                out.extend_from_slice(&r[..4 * width as usize]);
            }
            out
        })?;
        self.gpu.check()?;
        Ok(rgba)
    }

    /// The offscreen texture and readback buffer for a frame size (made when the size changes).
    fn offscreen_target(&mut self, width: u32, height: u32) -> Result<(wgpu::Texture, wgpu::Buffer, u32)> {
        check_size(width, height)?;
        let row = (4 * width).next_multiple_of(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT);
        if let Some((texture, staging, w, h)) = &self.offscreen
            && *w == width
            && *h == height
        {
            return Ok((texture.clone(), staging.clone(), row));
        }
        self.offscreen = None;
        let texture = self.gpu.device().create_texture(&wgpu::TextureDescriptor {
            label: Some("offscreen"),
            size: wgpu::Extent3d { width, height, depth_or_array_layers: 1 },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: OFFSCREEN_FORMAT,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
            view_formats: &[],
        });
        let staging = self.gpu.buffer(
            "offscreen readback",
            row as u64 * height as u64,
            wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
        )?;
        self.offscreen = Some((texture.clone(), staging.clone(), width, height));
        Ok((texture, staging, row))
    }

    /// Draws one frame offscreen and submits it without reading it back: what
    /// an app frame costs the CPU, without a window (benchmarks, headless
    /// runs). One frame is in flight at a time, as with a swap chain: this
    /// first waits for the previous offscreen frame to finish.
    ///
    /// # Errors
    /// As [`Renderer::render_to_rgba`].
    pub fn render_offscreen<T: hooke::Real>(
        &mut self,
        scene: &Scene<T>,
        positions: Positions<'_>,
        width: u32,
        height: u32,
    ) -> Result<()> {
        let (texture, ..) = self.offscreen_target(width, height)?;
        if let Some(previous) = self.in_flight.take() {
            self.gpu
                .device()
                .poll(wgpu::PollType::Wait { submission_index: Some(previous), timeout: None })
                .map_err(|e| GpuError::Readback(e.to_string()))?;
        }
        let view = texture.create_view(&Default::default());
        let mut enc = self
            .gpu
            .device()
            .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("offscreen frame") });
        self.record(&mut enc, &view, OFFSCREEN_FORMAT, width, height, scene, positions)?;
        self.in_flight = Some(self.gpu.queue().submit([enc.finish()]));
        self.gpu.check()
    }

    /// As [`Renderer::render_to_rgba`], encoded as a PNG file's bytes.
    ///
    /// # Errors
    /// As [`Renderer::render_to_rgba`]; `Surface` when encoding fails.
    pub fn render_to_png<T: hooke::Real>(
        &mut self,
        scene: &Scene<T>,
        positions: Positions<'_>,
        width: u32,
        height: u32,
    ) -> Result<Vec<u8>> {
        let rgba = self.render_to_rgba(scene, positions, width, height)?;
        encode_png(&rgba, width, height)
    }

    /// Draws into `surface` from now on (replacing any other), sized `width` x `height`.
    ///
    /// # Errors
    /// `Surface` when the adapter cannot present to it or the size is bad.
    pub fn attach(&mut self, surface: wgpu::Surface<'static>, width: u32, height: u32) -> Result<()> {
        check_size(width, height)?;
        self.window = None;
        let caps = surface.get_capabilities(self.gpu.wgpu_adapter());
        let Some(&format) = caps.formats.iter().find(|f| f.is_srgb()).or(caps.formats.first()) else {
            return Err(GpuError::Surface(format!(
                "the adapter {} cannot present to this surface",
                self.gpu.adapter_name()
            )));
        };
        let config = wgpu::SurfaceConfiguration {
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
            format,
            width,
            height,
            present_mode: wgpu::PresentMode::Fifo,
            desired_maximum_frame_latency: 2,
            alpha_mode: caps.alpha_modes.first().copied().unwrap_or(wgpu::CompositeAlphaMode::Auto),
            view_formats: vec![],
            color_space: wgpu::SurfaceColorSpace::Auto,
        };
        let scope = self.gpu.device().push_error_scope(wgpu::ErrorFilter::Validation);
        surface.configure(self.gpu.device(), &config);
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(GpuError::Surface(format!("configuring the surface: {e}")));
        }
        self.pipelines_for(format)?;
        self.window = Some(Window { surface, config });
        Ok(())
    }

    /// Resizes the attached surface (nothing when none is attached).
    ///
    /// # Errors
    /// `Surface` for a bad size.
    pub fn resize(&mut self, width: u32, height: u32) -> Result<()> {
        check_size(width, height)?;
        if let Some(w) = &mut self.window {
            w.config.width = width;
            w.config.height = height;
            w.surface.configure(self.gpu.device(), &w.config);
        }
        Ok(())
    }

    /// Drops the surface (the window is going away); [`Renderer::attach`] again later.
    pub fn detach(&mut self) {
        self.window = None;
    }

    /// The attached surface's size, if one is attached.
    pub fn surface_size(&self) -> Option<(u32, u32)> {
        self.window.as_ref().map(|w| (w.config.width, w.config.height))
    }

    /// The attached surface's next texture, or `None` when there is nothing
    /// to draw into (no surface attached, or it is out of date or hidden: it
    /// is reconfigured and a later frame draws). Blocks until the display
    /// frees a texture (vsync), so call it before taking any lock a
    /// simulation's stepping needs.
    ///
    /// # Errors
    /// `Validation` when wgpu refuses the acquisition.
    pub fn acquire_surface_frame(&mut self) -> Result<Option<SurfaceFrame>> {
        let Some(window) = &self.window else { return Ok(None) };
        let texture = match window.surface.get_current_texture() {
            wgpu::CurrentSurfaceTexture::Success(t) => t,
            // Still presentable: draw it. (Android reports this for every frame whose
            // rotation differs from the surface's; reconfiguring each frame would not help.)
            wgpu::CurrentSurfaceTexture::Suboptimal(t) => t,
            wgpu::CurrentSurfaceTexture::Outdated | wgpu::CurrentSurfaceTexture::Lost => {
                window.surface.configure(self.gpu.device(), &window.config);
                return Ok(None);
            }
            wgpu::CurrentSurfaceTexture::Timeout | wgpu::CurrentSurfaceTexture::Occluded => return Ok(None),
            wgpu::CurrentSurfaceTexture::Validation => {
                return Err(GpuError::Validation("acquiring the surface texture".into()));
            }
        };
        let c = &window.config;
        Ok(Some(SurfaceFrame { texture, format: c.format, width: c.width, height: c.height }))
    }

    /// Draws `scene` at `positions` into an acquired surface texture and
    /// presents it. Returns the CPU time spent recording, submitting and presenting.
    ///
    /// # Errors
    /// `StateShape` when the positions do not match the scene; device errors.
    pub fn present<T: hooke::Real>(
        &mut self,
        frame: SurfaceFrame,
        scene: &Scene<T>,
        positions: Positions<'_>,
    ) -> Result<Duration> {
        let start = Instant::now();
        let view = frame.texture.texture.create_view(&Default::default());
        let mut enc =
            self.gpu.device().create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("surface frame") });
        self.record(&mut enc, &view, frame.format, frame.width, frame.height, scene, positions)?;
        self.gpu.queue().submit([enc.finish()]);
        self.gpu.queue().present(frame.texture);
        self.gpu.check()?;
        Ok(start.elapsed())
    }

    /// [`Renderer::acquire_surface_frame`] then [`Renderer::present`]: the
    /// CPU time of the frame after the texture was acquired (acquiring waits
    /// for the display), or `None` when nothing was drawn.
    ///
    /// # Errors
    /// As the two.
    pub fn render_to_surface<T: hooke::Real>(
        &mut self,
        scene: &Scene<T>,
        positions: Positions<'_>,
    ) -> Result<Option<Duration>> {
        match self.acquire_surface_frame()? {
            Some(frame) => self.present(frame, scene, positions).map(Some),
            None => Ok(None),
        }
    }
}

/// A surface texture to draw the next frame into ([`Renderer::acquire_surface_frame`]).
pub struct SurfaceFrame {
    texture: wgpu::SurfaceTexture,
    format: wgpu::TextureFormat,
    width: u32,
    height: u32,
}

impl std::fmt::Debug for SurfaceFrame {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SurfaceFrame").field("format", &self.format).field("size", &(self.width, self.height)).finish()
    }
}

/// A surface on an Android `ANativeWindow`.
///
/// # Safety
/// `window` must be a valid `ANativeWindow*` whose reference the caller holds
/// until the surface is dropped ([`Renderer::detach`], or dropping the renderer).
///
/// # Errors
/// `Surface` when wgpu refuses the window.
#[cfg(target_os = "android")]
pub unsafe fn android_window_surface(
    gpu: &Gpu,
    window: std::ptr::NonNull<std::ffi::c_void>,
) -> Result<wgpu::Surface<'static>> {
    use wgpu::rwh::{AndroidDisplayHandle, AndroidNdkWindowHandle, RawDisplayHandle, RawWindowHandle};
    let target = wgpu::SurfaceTargetUnsafe::RawHandle {
        raw_display_handle: Some(RawDisplayHandle::Android(AndroidDisplayHandle::new())),
        raw_window_handle: RawWindowHandle::AndroidNdk(AndroidNdkWindowHandle::new(window)),
    };
    // SAFETY: the caller keeps the window valid for the surface's life.
    unsafe { gpu.instance().create_surface_unsafe(target) }
        .map_err(|e| GpuError::Surface(format!("a surface on the ANativeWindow: {e}")))
}

/// A surface on a `CAMetalLayer`.
///
/// # Safety
/// `layer` must be a valid `CAMetalLayer*` that outlives the surface.
///
/// # Errors
/// `Surface` when wgpu refuses the layer.
#[cfg(target_vendor = "apple")]
pub unsafe fn metal_layer_surface(
    gpu: &Gpu,
    layer: std::ptr::NonNull<std::ffi::c_void>,
) -> Result<wgpu::Surface<'static>> {
    let target = wgpu::SurfaceTargetUnsafe::CoreAnimationLayer(layer.as_ptr());
    // SAFETY: the caller keeps the layer valid for the surface's life.
    unsafe { gpu.instance().create_surface_unsafe(target) }
        .map_err(|e| GpuError::Surface(format!("a surface on the CAMetalLayer: {e}")))
}
