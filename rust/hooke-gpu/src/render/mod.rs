//! The renderer: a lit, shaded mesh of a simulation, a floor and an orbit
//! camera, drawn into an offscreen texture (read back as RGBA or PNG) or a
//! window surface.
//!
//! Positions are read where the simulation keeps them, never converted:
//! a [`GpuSimulation`](crate::GpuSimulation)'s own structure-of-arrays buffer
//! ([`Positions::Device`]: read in place, no copy to the host) or a CPU
//! state ([`Positions::Host`]: one `queue.write_buffer` per component per
//! frame into a buffer of the same layout).
//!
//! Normals are computed per frame on the GPU from that same position buffer
//! (`shaders/normals.wgsl`, one thread per render vertex gathering over its
//! incident triangles, writing the position and normal the mesh pass draws).
//! On the GPU because the device-resident simulation's positions never come
//! to the CPU, and a CPU simulation then uploads 12 bytes a node instead of
//! 24 and spends no CPU time on normals; one dispatch over the vertices costs
//! far less than the simulation's own force pass. A node on a sharp crease
//! at rest (a box's edges and corners) has one render vertex per smooth fan
//! of triangles around it ([`crease`]), so each face keeps its own normal up
//! to the edge; a smooth mesh has one per node.
//!
//! Cloth is two-sided (a back face is shaded with its normal flipped); tet
//! bodies are drawn by their surface triangles ([`hooke::Scene::triangles`]).
//! The floor is drawn when the model has one.

mod camera;
mod crease;
mod encode;
mod mesh;
mod target;

use bytemuck::{Pod, Zeroable};
use glam::Vec3;
use hooke::{Scene, Vec3s};

pub use camera::{Bounds, OrbitCamera, pick_node};
pub use encode::encode_png;
#[cfg(target_os = "android")]
pub use target::android_window_surface;
#[cfg(target_vendor = "apple")]
pub use target::metal_layer_surface;
pub use target::{MAX_FRAME_SIDE, OFFSCREEN_FORMAT, SurfaceFrame, check_size};

use crate::context::Gpu;
use crate::error::{GpuError, Result};
use crate::sim::PositionBuffer;
use mesh::{Mesh, MeshKey, NormalsPass};
use target::Window;

const RENDER_SHADER: &str = include_str!("../../../../shaders/render.wgsl");

/// Depth buffer format.
const DEPTH: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

/// The clear colour, linear RGB (a dark blue-grey).
pub const BACKGROUND: [f32; 3] = [0.012, 0.015, 0.022];

/// The body's colour, linear RGB (a warm orange).
pub const MESH_COLOR: [f32; 3] = [0.80, 0.28, 0.07];

/// Unit direction towards the key light: above, to the right of and in front
/// of the default camera.
pub const LIGHT_DIRECTION: [f32; 3] = [0.35, 0.85, 0.40];

/// Where a frame's positions are.
#[derive(Clone, Copy, Debug)]
pub enum Positions<'a> {
    /// A device-resident simulation's buffer on the renderer's GPU: drawn in place.
    Device(PositionBuffer<'a>),
    /// Positions in host memory (a CPU simulation): uploaded once per frame.
    Host(&'a Vec3s<f32>),
}

/// Per-frame parameters of the mesh and floor passes (`Frame` in `render.wgsl`).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable)]
struct FrameUniform {
    view_proj: [[f32; 4]; 4],
    eye: [f32; 4],
    light: [f32; 4],
    mesh_color: [f32; 4],
    background: [f32; 4],
    floor: [f32; 4],
    floor_center: [f32; 4],
}

/// A uniform buffer binding visible to `visibility`.
fn uniform_entry(binding: u32, visibility: wgpu::ShaderStages) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Uniform,
            has_dynamic_offset: false,
            min_binding_size: None,
        },
        count: None,
    }
}

/// The pipelines drawing into one colour format.
struct Pipelines {
    format: wgpu::TextureFormat,
    mesh: wgpu::RenderPipeline,
    floor: wgpu::RenderPipeline,
}

/// Draws simulations. Owns its GPU objects; the simulation is passed to each frame.
pub struct Renderer {
    gpu: Gpu,
    /// The camera; the owner turns and zooms it, [`Renderer::fit_camera`] fits it to a scene.
    pub camera: OrbitCamera,
    frame_uniform: wgpu::Buffer,
    frame_group: wgpu::BindGroup,
    render_layout: wgpu::PipelineLayout,
    render_module: wgpu::ShaderModule,
    pipelines: Vec<Pipelines>,
    normals: NormalsPass,
    mesh: Option<Mesh>,
    /// The scene the camera was last fitted to (a new one is fitted on its first frame).
    fitted: Option<MeshKey>,
    depth: Option<(wgpu::TextureView, u32, u32)>,
    offscreen: Option<(wgpu::Texture, wgpu::Buffer, u32, u32)>,
    /// The last offscreen frame not read back ([`Renderer::render_offscreen`]): the next one waits for it.
    in_flight: Option<wgpu::SubmissionIndex>,
    window: Option<Window>,
}

impl std::fmt::Debug for Renderer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Renderer")
            .field("adapter", &self.gpu.adapter_name())
            .field("camera", &self.camera)
            .field("surface", &self.window.as_ref().map(|w| (w.config.width, w.config.height, w.config.format)))
            .finish()
    }
}

impl Renderer {
    /// Compiles the passes on `gpu`.
    ///
    /// # Errors
    /// `Validation` when a shader or pipeline is rejected.
    pub fn new(gpu: &Gpu) -> Result<Self> {
        let device = gpu.device();
        let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
        let frame_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("render frame"),
            entries: &[uniform_entry(0, wgpu::ShaderStages::VERTEX_FRAGMENT)],
        });
        let frame_uniform = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("render frame"),
            size: std::mem::size_of::<FrameUniform>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let frame_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("render frame"),
            layout: &frame_layout,
            entries: &[wgpu::BindGroupEntry { binding: 0, resource: frame_uniform.as_entire_binding() }],
        });
        let render_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("render"),
            bind_group_layouts: &[Some(&frame_layout)],
            immediate_size: 0,
        });
        let render_module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("render.wgsl"),
            source: wgpu::ShaderSource::Wgsl(RENDER_SHADER.into()),
        });
        let normals = NormalsPass::new(device);
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(GpuError::Validation(format!("compiling the render passes: {e}")));
        }
        let mut renderer = Self {
            gpu: gpu.clone(),
            camera: OrbitCamera::default(),
            frame_uniform,
            frame_group,
            render_layout,
            render_module,
            pipelines: Vec::new(),
            normals,
            mesh: None,
            fitted: None,
            depth: None,
            offscreen: None,
            in_flight: None,
            window: None,
        };
        // The offscreen pipelines now, so a bad shader fails here and not on the first frame.
        renderer.pipelines_for(OFFSCREEN_FORMAT)?;
        Ok(renderer)
    }

    pub fn gpu(&self) -> &Gpu {
        &self.gpu
    }

    /// Fits the camera to `scene` ([`Bounds::framing`]), keeping yaw and pitch.
    pub fn fit_camera<T: hooke::Real>(&mut self, scene: &Scene<T>) {
        self.camera.refit(&Bounds::framing(scene));
        self.fitted = Some(MeshKey::of(scene));
    }

    /// Fits the camera to `scene` when it is another model than the one last
    /// fitted (another node or triangle count), keeping yaw and pitch; a
    /// parameter change or reset of the same model keeps the camera as it is.
    pub fn fit_camera_if_new<T: hooke::Real>(&mut self, scene: &Scene<T>) {
        let key = MeshKey::of(scene);
        if self.fitted.is_none_or(|k| k.nodes != key.nodes || k.triangles != key.triangles) {
            self.fit_camera(scene);
        }
    }

    /// Back to the default yaw, pitch and distance for `scene`.
    pub fn reset_camera<T: hooke::Real>(&mut self, scene: &Scene<T>) {
        self.camera = OrbitCamera::fit(&Bounds::framing(scene));
        self.fitted = Some(MeshKey::of(scene));
    }

    fn pipelines_for(&mut self, format: wgpu::TextureFormat) -> Result<usize> {
        if let Some(i) = self.pipelines.iter().position(|p| p.format == format) {
            return Ok(i);
        }
        let device = self.gpu.device();
        let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
        let depth_stencil = Some(wgpu::DepthStencilState {
            format: DEPTH,
            depth_write_enabled: Some(true),
            depth_compare: Some(wgpu::CompareFunction::Less),
            stencil: wgpu::StencilState::default(),
            bias: wgpu::DepthBiasState::default(),
        });
        let target = [Some(wgpu::ColorTargetState { format, blend: None, write_mask: wgpu::ColorWrites::ALL })];
        // What the normals pass writes per render vertex: position, then normal.
        let attributes = wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3];
        let buffers = [Some(wgpu::VertexBufferLayout {
            array_stride: 24,
            step_mode: wgpu::VertexStepMode::Vertex,
            attributes: &attributes,
        })];
        let pipeline = |label, vs, fs, buffers: &[Option<wgpu::VertexBufferLayout<'_>>]| {
            device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some(label),
                layout: Some(&self.render_layout),
                vertex: wgpu::VertexState {
                    module: &self.render_module,
                    entry_point: Some(vs),
                    compilation_options: Default::default(),
                    buffers,
                },
                primitive: wgpu::PrimitiveState {
                    topology: wgpu::PrimitiveTopology::TriangleList,
                    front_face: wgpu::FrontFace::Ccw,
                    // Two-sided: cloth is seen from both sides; fs_mesh flips the back faces' normals.
                    cull_mode: None,
                    ..Default::default()
                },
                depth_stencil: depth_stencil.clone(),
                multisample: wgpu::MultisampleState::default(),
                fragment: Some(wgpu::FragmentState {
                    module: &self.render_module,
                    entry_point: Some(fs),
                    compilation_options: Default::default(),
                    targets: &target,
                }),
                multiview_mask: None,
                cache: None,
            })
        };
        let mesh = pipeline("mesh", "vs_mesh", "fs_mesh", &buffers);
        let floor = pipeline("floor", "vs_floor", "fs_floor", &[]);
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(GpuError::Validation(format!("render pipelines for {format:?}: {e}")));
        }
        self.pipelines.push(Pipelines { format, mesh, floor });
        Ok(self.pipelines.len() - 1)
    }

    /// Records the frame: normals from the positions, then floor and mesh into `view`.
    #[allow(clippy::too_many_arguments)]
    fn record<T: hooke::Real>(
        &mut self,
        enc: &mut wgpu::CommandEncoder,
        view: &wgpu::TextureView,
        format: wgpu::TextureFormat,
        width: u32,
        height: u32,
        scene: &Scene<T>,
        positions: Positions<'_>,
    ) -> Result<()> {
        self.prepare_mesh(scene)?;
        let pipelines = self.pipelines_for(format)?;
        self.prepare_depth(width, height)?;
        let gpu = self.gpu.clone();
        let Some(mesh) = self.mesh.as_mut() else { return Ok(()) };
        let Some((buffer, offsets)) = mesh.positions(&gpu, positions)? else { return Ok(()) };
        self.normals.prepare(&gpu, mesh, &buffer, offsets);

        let aspect = width as f64 / height as f64;
        let eye = self.camera.eye();
        let light = Vec3::from(LIGHT_DIRECTION).normalize();
        let encode_srgb = if format.is_srgb() { 0.0 } else { 1.0 };
        let framing = mesh.framing;
        let center = framing.center();
        let floor = mesh.floor.map(|h| {
            // Below the resting bodies by a hair, so their bottom faces do not fight it for depth.
            let r = framing.radius();
            [h - (1e-3 * r) as f32, (4.0 * r) as f32, checker(r) as f32, 0.0]
        });
        let uniform = FrameUniform {
            view_proj: self.camera.view_proj(aspect).to_cols_array_2d(),
            eye: [eye[0] as f32, eye[1] as f32, eye[2] as f32, 1.0],
            light: [light.x, light.y, light.z, encode_srgb],
            mesh_color: [MESH_COLOR[0], MESH_COLOR[1], MESH_COLOR[2], 1.0],
            background: [BACKGROUND[0], BACKGROUND[1], BACKGROUND[2], 1.0],
            floor: floor.unwrap_or_default(),
            floor_center: [center[0] as f32, center[2] as f32, 0.0, 0.0],
        };
        gpu.write(&self.frame_uniform, 0, bytemuck::bytes_of(&uniform));

        self.normals.dispatch(&gpu, enc, mesh);
        let Some((depth, ..)) = &self.depth else { return Ok(()) };
        let p = &self.pipelines[pipelines];
        let bg = BACKGROUND.map(|c| c as f64);
        let mut pass = enc.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("mesh"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(clear_color(bg, format.is_srgb())),
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: depth,
                depth_ops: Some(wgpu::Operations { load: wgpu::LoadOp::Clear(1.0), store: wgpu::StoreOp::Discard }),
                stencil_ops: None,
            }),
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        pass.set_bind_group(0, &self.frame_group, &[]);
        if floor.is_some() {
            pass.set_pipeline(&p.floor);
            pass.draw(0..6, 0..1);
        }
        if mesh.index_count > 0 {
            pass.set_pipeline(&p.mesh);
            pass.set_vertex_buffer(0, mesh.vertices.slice(..));
            pass.set_index_buffer(mesh.index.slice(..), wgpu::IndexFormat::Uint32);
            pass.draw_indexed(0..mesh.index_count, 0, 0..1);
        }
        Ok(())
    }
}

/// The floor's checker square for a scene of `radius`: a round number of metres near radius / 4.
fn checker(radius: f64) -> f64 {
    let raw = (radius / 4.0).max(1e-3);
    let p = 10f64.powf(raw.log10().floor());
    let m = raw / p;
    p * if m < 2.0 {
        1.0
    } else if m < 5.0 {
        2.0
    } else {
        5.0
    }
}

/// The clear colour for a target: sRGB targets take linear values (the
/// hardware encodes); others take what the shader's own encoding would write.
fn clear_color(linear: [f64; 3], srgb_target: bool) -> wgpu::Color {
    let c = |v: f64| if srgb_target { v } else { v.powf(1.0 / 2.2) };
    wgpu::Color { r: c(linear[0]), g: c(linear[1]), b: c(linear[2]), a: 1.0 }
}
