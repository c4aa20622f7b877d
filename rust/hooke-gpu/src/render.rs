//! The renderer: a lit, shaded mesh of a simulation, a floor and an orbit
//! camera, drawn into an offscreen texture (read back as RGBA or PNG) or a
//! window surface.
//!
//! Positions come from where the simulation keeps them, never converted:
//! a [`GpuSimulation`](crate::GpuSimulation)'s own structure-of-arrays buffer
//! ([`Positions::Device`]: bound as three vertex buffers, no copy) or a CPU
//! state ([`Positions::Host`]: one `queue.write_buffer` per component per
//! frame into a buffer of the same layout).
//!
//! Normals are computed per frame on the GPU from that same position buffer
//! (`shaders/normals.wgsl`, one thread per vertex gathering over its incident
//! triangles). On the GPU because the device-resident simulation's positions
//! never come to the CPU, and a CPU simulation then uploads 12 bytes a node
//! instead of 24 and spends no CPU time on normals; one dispatch over the
//! vertices costs far less than the simulation's own force pass.
//!
//! Cloth is two-sided (a back face is shaded with its normal flipped); tet
//! bodies are drawn by their surface triangles ([`hooke::Scene::triangles`]).
//! The floor is drawn when the model has one.

use std::time::{Duration, Instant};

use bytemuck::{Pod, Zeroable};
use glam::{Mat4, Vec3, Vec4};
use hooke::{Scene, Vec3s};

use crate::context::Gpu;
use crate::error::{GpuError, Result};
use crate::sim::PositionBuffer;

const RENDER_SHADER: &str = include_str!("../../../shaders/render.wgsl");
const NORMALS_SHADER: &str = include_str!("../../../shaders/normals.wgsl");

/// Depth buffer format.
const DEPTH: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

/// Format of offscreen frames (sRGB: what a PNG viewer expects).
pub const OFFSCREEN_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8UnormSrgb;

/// The clear colour, linear RGB (a dark blue-grey).
pub const BACKGROUND: [f32; 3] = [0.012, 0.015, 0.022];

/// The body's colour, linear RGB (a warm orange).
pub const MESH_COLOR: [f32; 3] = [0.80, 0.28, 0.07];

/// Unit direction towards the key light: above, to the right of and in front
/// of the default camera.
pub const LIGHT_DIRECTION: [f32; 3] = [0.35, 0.85, 0.40];

/// Largest side of a frame, pixels (wgpu's default 2-D texture limit).
pub const MAX_FRAME_SIDE: u32 = 8192;

/// Where a frame's positions are.
#[derive(Clone, Copy, Debug)]
pub enum Positions<'a> {
    /// A device-resident simulation's buffer on the renderer's GPU: drawn in place.
    Device(PositionBuffer<'a>),
    /// Positions in host memory (a CPU simulation): uploaded once per frame.
    Host(&'a Vec3s<f32>),
}

/// An axis-aligned box, m.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bounds {
    pub min: [f64; 3],
    pub max: [f64; 3],
}

impl Bounds {
    /// The box around `points` (a unit box at the origin when there are none or they are not finite).
    pub fn of<T: hooke::Real>(points: &Vec3s<T>) -> Self {
        let (mut min, mut max) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
        for i in 0..points.len() {
            let p = points.get(i);
            if p.iter().all(|v| v.is_finite()) {
                for c in 0..3 {
                    min[c] = min[c].min(p[c]);
                    max[c] = max[c].max(p[c]);
                }
            }
        }
        if min.iter().chain(&max).all(|v| v.is_finite()) {
            Self { min, max }
        } else {
            Self { min: [-0.5; 3], max: [0.5; 3] }
        }
    }

    /// The box the scene's motion stays in, from its model and initial state:
    /// the initial positions; below them as far as the widest side when nodes
    /// are pinned (the body will hang); down to the floor when there is one
    /// (the body will fall). Fixed per scene, so the camera does not follow the body.
    pub fn framing<T: hooke::Real>(scene: &Scene<T>) -> Self {
        let mut b = Self::of(&scene.initial.pos);
        if scene.model.node_inv_mass.iter().any(|m| *m <= T::ZERO) {
            let wide = (b.max[0] - b.min[0]).max(b.max[2] - b.min[2]);
            b.min[1] -= wide;
        }
        if let Some(floor) = &scene.model.floor {
            b.min[1] = b.min[1].min(floor.height.to_f64());
        }
        b
    }

    pub fn center(&self) -> [f64; 3] {
        std::array::from_fn(|c| 0.5 * (self.min[c] + self.max[c]))
    }

    /// Half the diagonal, m (at least 1 mm).
    pub fn radius(&self) -> f64 {
        let d2: f64 = (0..3).map(|c| (self.max[c] - self.min[c]).powi(2)).sum();
        (0.5 * d2.sqrt()).max(1e-3)
    }
}

/// An orbit camera: it looks at `target` from `distance` away, at `yaw`
/// about the vertical axis and `pitch` above the horizon.
///
/// At yaw 0 the camera is on the +z side looking towards -z; positive yaw
/// moves it towards +x; positive pitch raises it. The vertical field of view
/// is `fov_y` in landscape frames and applies to the horizontal in portrait
/// ones, so the fitted scene stays in view on a phone held upright.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OrbitCamera {
    /// Radians; default [`OrbitCamera::DEFAULT_YAW`].
    pub yaw: f64,
    /// Radians, within ±[`OrbitCamera::MAX_PITCH`]; default [`OrbitCamera::DEFAULT_PITCH`].
    pub pitch: f64,
    /// Metres from the target; [`OrbitCamera::fit`] sets it so the scene fills the view.
    pub distance: f64,
    /// The point looked at, m.
    pub target: [f64; 3],
    /// Field of view of the frame's shorter side, radians; default 45°.
    pub fov: f64,
    /// The scene radius the near and far planes are set from, m.
    pub scene_radius: f64,
}

impl Default for OrbitCamera {
    fn default() -> Self {
        Self::fit(&Bounds { min: [-0.5; 3], max: [0.5; 3] })
    }
}

impl OrbitCamera {
    pub const DEFAULT_YAW: f64 = 0.5;
    pub const DEFAULT_PITCH: f64 = 0.35;
    /// Pitch stays short of straight up or down, where the view's up vector degenerates.
    pub const MAX_PITCH: f64 = 1.50;
    pub const DEFAULT_FOV: f64 = std::f64::consts::FRAC_PI_4;

    /// The default view of a box: its centre as target, far enough that its
    /// bounding sphere fits the field of view.
    pub fn fit(bounds: &Bounds) -> Self {
        let mut cam = Self {
            yaw: Self::DEFAULT_YAW,
            pitch: Self::DEFAULT_PITCH,
            distance: 1.0,
            target: bounds.center(),
            fov: Self::DEFAULT_FOV,
            scene_radius: bounds.radius(),
        };
        cam.refit(bounds);
        cam
    }

    /// Keeps yaw and pitch; target and distance fit `bounds`.
    pub fn refit(&mut self, bounds: &Bounds) {
        self.target = bounds.center();
        self.scene_radius = bounds.radius();
        self.distance = 1.05 * self.scene_radius / (0.5 * self.fov).sin();
    }

    /// Turns the camera about the target (radians); pitch is clamped to ±`MAX_PITCH`.
    pub fn orbit(&mut self, d_yaw: f64, d_pitch: f64) {
        if d_yaw.is_finite() {
            self.yaw = (self.yaw + d_yaw).rem_euclid(std::f64::consts::TAU);
        }
        if d_pitch.is_finite() {
            self.pitch = (self.pitch + d_pitch).clamp(-Self::MAX_PITCH, Self::MAX_PITCH);
        }
    }

    /// Multiplies the distance by `factor` (< 1 moves closer), within
    /// 1/100 and 100 scene radii; a factor that is not finite and > 0 is ignored.
    pub fn zoom(&mut self, factor: f64) {
        if factor.is_finite() && factor > 0.0 {
            let r = self.scene_radius;
            self.distance = (self.distance * factor).clamp(0.01 * r, 100.0 * r);
        }
    }

    /// The camera's position, m.
    pub fn eye(&self) -> [f64; 3] {
        let (sy, cy) = self.yaw.sin_cos();
        let (sp, cp) = self.pitch.sin_cos();
        let t = self.target;
        [t[0] + self.distance * cp * sy, t[1] + self.distance * sp, t[2] + self.distance * cp * cy]
    }

    /// The vertical field of view for a frame of this aspect (width / height).
    pub fn fov_y(&self, aspect: f64) -> f64 {
        if aspect >= 1.0 { self.fov } else { 2.0 * ((0.5 * self.fov).tan() / aspect).atan() }
    }

    /// World to clip space (wgpu's: depth 0..1, y up), right-handed, for a frame of `aspect`.
    pub fn view_proj(&self, aspect: f64) -> Mat4 {
        let v = |a: [f64; 3]| Vec3::new(a[0] as f32, a[1] as f32, a[2] as f32);
        let view = Mat4::look_at_rh(v(self.eye()), v(self.target), Vec3::Y);
        let near = (self.distance - 2.0 * self.scene_radius).max(self.distance * 1e-3).max(1e-4);
        let far = self.distance + 4.0 * self.scene_radius;
        let proj = Mat4::perspective_rh(self.fov_y(aspect) as f32, aspect as f32, near as f32, far as f32);
        proj * view
    }

    /// Where `p` lands in a `width` x `height` frame, in pixels (x right, y
    /// down, pixel centres at +0.5); `None` behind the camera.
    pub fn project(&self, p: [f64; 3], width: u32, height: u32) -> Option<[f64; 2]> {
        let clip = self.view_proj(width as f64 / height as f64) * Vec4::new(p[0] as f32, p[1] as f32, p[2] as f32, 1.0);
        if clip.w <= 0.0 {
            return None;
        }
        let (x, y) = (clip.x / clip.w, clip.y / clip.w);
        Some([(x as f64 + 1.0) * 0.5 * width as f64, (1.0 - y as f64) * 0.5 * height as f64])
    }

    /// The ray through pixel `(x, y)` of a `width` x `height` frame: origin
    /// (the eye) and unit direction.
    pub fn ray(&self, x: f64, y: f64, width: u32, height: u32) -> ([f64; 3], [f64; 3]) {
        let inv = self.view_proj(width as f64 / height as f64).inverse();
        let ndc = Vec3::new((2.0 * x / width as f64 - 1.0) as f32, (1.0 - 2.0 * y / height as f64) as f32, 1.0);
        let far = inv.project_point3(ndc);
        let eye = self.eye();
        let d = [far.x as f64 - eye[0], far.y as f64 - eye[1], far.z as f64 - eye[2]];
        let len = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt().max(f64::MIN_POSITIVE);
        (eye, [d[0] / len, d[1] / len, d[2] / len])
    }
}

/// The node of `positions` nearest the camera among the `candidates` within
/// `radius` of the ray `(origin, dir)` (unit), if any: what a touch picks.
pub fn pick_node(
    positions: &Vec3s<f32>,
    candidates: &[u32],
    origin: [f64; 3],
    dir: [f64; 3],
    radius: f64,
) -> Option<usize> {
    let mut best: Option<(f64, usize)> = None;
    for &i in candidates {
        let i = i as usize;
        if i >= positions.len() {
            continue;
        }
        let p = positions.get(i);
        let d = [p[0] - origin[0], p[1] - origin[1], p[2] - origin[2]];
        let along = d[0] * dir[0] + d[1] * dir[1] + d[2] * dir[2];
        let off2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2] - along * along;
        if along > 0.0 && off2 <= radius * radius && best.is_none_or(|(t, _)| along < t) {
            best = Some((along, i));
        }
    }
    best.map(|(_, i)| i)
}

/// Parameters of the normals pass (`Params` in `normals.wgsl`).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable)]
struct NormalParams {
    n: u32,
    stride: u32,
    base: u32,
    _pad: u32,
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

/// Which mesh the GPU buffers were built for: a new scene (another model, a
/// rebuilt topology) has another triangle list.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct MeshKey {
    nodes: usize,
    triangles: usize,
    at: usize,
    first: [u32; 3],
    last: [u32; 3],
}

impl MeshKey {
    fn of<T: hooke::Real>(scene: &Scene<T>) -> Self {
        let t = &scene.triangles;
        Self {
            nodes: scene.initial.node_count(),
            triangles: t.len(),
            at: t.as_ptr() as usize,
            first: t.first().copied().unwrap_or_default(),
            last: t.last().copied().unwrap_or_default(),
        }
    }
}

/// The GPU side of one mesh: topology, normals, and the host positions buffer for CPU simulations.
struct Mesh {
    key: MeshKey,
    index: wgpu::Buffer,
    index_count: u32,
    adjacency: wgpu::Buffer,
    normals: wgpu::Buffer,
    /// Created on the first host-positions frame.
    host_positions: Option<wgpu::Buffer>,
    /// The normals pass's bind group and the position buffer, base and stride it was made for.
    bind: Option<(wgpu::BindGroup, wgpu::Buffer, u32, u32)>,
    /// Nodes on the drawn surface (what a touch can pick).
    surface_nodes: Vec<u32>,
    /// Where the scene moves ([`Bounds::framing`]).
    framing: Bounds,
    floor: Option<f32>,
}

/// Elements between components of the host positions buffer (as the device
/// fields: the node count rounded up to 64, so each array starts 256-byte aligned).
fn host_stride(nodes: usize) -> u64 {
    crate::model::stride_for(nodes)
}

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

/// The pipelines drawing into one colour format.
struct Pipelines {
    format: wgpu::TextureFormat,
    mesh: wgpu::RenderPipeline,
    floor: wgpu::RenderPipeline,
}

/// A window surface and its configuration.
struct Window {
    surface: wgpu::Surface<'static>,
    config: wgpu::SurfaceConfiguration,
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
    normals_layout: wgpu::BindGroupLayout,
    normals_pipeline: wgpu::ComputePipeline,
    normal_params: wgpu::Buffer,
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
        let uniform_entry = |binding, visibility| wgpu::BindGroupLayoutEntry {
            binding,
            visibility,
            ty: wgpu::BindingType::Buffer {
                ty: wgpu::BufferBindingType::Uniform,
                has_dynamic_offset: false,
                min_binding_size: None,
            },
            count: None,
        };
        let storage_entry = |binding, read_only| wgpu::BindGroupLayoutEntry {
            binding,
            visibility: wgpu::ShaderStages::COMPUTE,
            ty: wgpu::BindingType::Buffer {
                ty: wgpu::BufferBindingType::Storage { read_only },
                has_dynamic_offset: false,
                min_binding_size: None,
            },
            count: None,
        };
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
        let normals_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("normals"),
            entries: &[
                uniform_entry(0, wgpu::ShaderStages::COMPUTE),
                storage_entry(1, true),
                storage_entry(2, true),
                storage_entry(3, false),
            ],
        });
        let normals_module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("normals.wgsl"),
            source: wgpu::ShaderSource::Wgsl(NORMALS_SHADER.into()),
        });
        let normals_pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("normals"),
            bind_group_layouts: &[Some(&normals_layout)],
            immediate_size: 0,
        });
        let normals_pipeline = device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
            label: Some("normals"),
            layout: Some(&normals_pipeline_layout),
            module: &normals_module,
            entry_point: Some("main"),
            compilation_options: Default::default(),
            cache: None,
        });
        let normal_params = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("normals params"),
            size: std::mem::size_of::<NormalParams>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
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
            normals_layout,
            normals_pipeline,
            normal_params,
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
        let scalar = |location| wgpu::VertexAttribute {
            format: wgpu::VertexFormat::Float32,
            offset: 0,
            shader_location: location,
        };
        let attrs = [[scalar(0)], [scalar(1)], [scalar(2)]];
        let normal = [wgpu::VertexAttribute { format: wgpu::VertexFormat::Float32x3, offset: 0, shader_location: 3 }];
        let layout = |stride, attributes| {
            Some(wgpu::VertexBufferLayout { array_stride: stride, step_mode: wgpu::VertexStepMode::Vertex, attributes })
        };
        let buffers =
            [layout(4, &attrs[0][..]), layout(4, &attrs[1][..]), layout(4, &attrs[2][..]), layout(12, &normal[..])];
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

    /// The mesh buffers for `scene`, built when the scene is new.
    fn prepare_mesh<T: hooke::Real>(&mut self, scene: &Scene<T>) -> Result<()> {
        let key = MeshKey::of(scene);
        if self.mesh.as_ref().is_some_and(|m| m.key == key) {
            return Ok(());
        }
        self.mesh = None;
        let n = key.nodes;
        let tris = &scene.triangles;
        if tris.iter().flatten().any(|&i| i as usize >= n) {
            return Err(GpuError::Validation("a triangle names a node past the node count".into()));
        }
        // CSR incidence: for vertex i, each triangle around it as its two other corners in winding order.
        let mut count = vec![0u32; n + 1];
        for t in tris {
            for &v in t {
                count[v as usize + 1] += 1;
            }
        }
        for i in 0..n {
            count[i + 1] += count[i];
        }
        let mut adjacency = count.clone();
        adjacency.resize(n + 1 + 6 * tris.len(), 0);
        let mut next = count;
        for t in tris {
            for c in 0..3 {
                let (a, b, d) = (t[c], t[(c + 1) % 3], t[(c + 2) % 3]);
                let k = next[a as usize] as usize;
                next[a as usize] += 1;
                adjacency[n + 1 + 2 * k] = b;
                adjacency[n + 2 + 2 * k] = d;
            }
        }
        let indices: Vec<u32> = tris.iter().flatten().copied().collect();
        let mut surface_nodes = indices.clone();
        surface_nodes.sort_unstable();
        surface_nodes.dedup();
        let gpu = &self.gpu;
        let index = gpu.buffer(
            "mesh indices",
            4 * indices.len() as u64,
            wgpu::BufferUsages::INDEX | wgpu::BufferUsages::COPY_DST,
        )?;
        gpu.write(&index, 0, bytemuck::cast_slice(&indices));
        let adjacency = gpu.storage_init("mesh adjacency", bytemuck::cast_slice(&adjacency))?;
        let normals =
            gpu.buffer("mesh normals", 12 * n as u64, wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::VERTEX)?;
        self.mesh = Some(Mesh {
            key,
            index,
            index_count: indices.len() as u32,
            adjacency,
            normals,
            host_positions: None,
            bind: None,
            surface_nodes,
            framing: Bounds::framing(scene),
            floor: scene.model.floor.as_ref().map(|f| f.height.to_f64() as f32),
        });
        Ok(())
    }

    /// The nodes a touch can pick on `scene` (those on the drawn surface).
    pub fn surface_nodes<T: hooke::Real>(&mut self, scene: &Scene<T>) -> Result<&[u32]> {
        self.prepare_mesh(scene)?;
        Ok(self.mesh.as_ref().map_or(&[][..], |m| &m.surface_nodes))
    }

    /// The world point on `scene` under pixel `(x, y)` of a `width` x
    /// `height` frame seen by the current camera: the surface node nearest
    /// the camera within 3% of the scene's size from the ray, or `None`.
    ///
    /// # Errors
    /// As [`Renderer::render_to_rgba`]'s mesh preparation.
    pub fn pick<T: hooke::Real>(
        &mut self,
        scene: &Scene<T>,
        positions: &Vec3s<f32>,
        x: f64,
        y: f64,
        width: u32,
        height: u32,
    ) -> Result<Option<[f64; 3]>> {
        if !(x.is_finite() && y.is_finite()) || width == 0 || height == 0 {
            return Ok(None);
        }
        let (origin, dir) = self.camera.ray(x, y, width, height);
        let radius = 0.03 * self.camera.scene_radius;
        let nodes = self.surface_nodes(scene)?;
        Ok(pick_node(positions, nodes, origin, dir, radius).map(|i| positions.get(i)))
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
        let n = mesh.key.nodes;
        // Where x, y and z are: the simulation's own buffer, or ours after one upload.
        let (buffer, offsets) = match positions {
            Positions::Device(p) => {
                if p.nodes != n {
                    return Err(GpuError::StateShape { got: p.nodes, want: n });
                }
                (p.buffer.clone(), p.offsets)
            }
            Positions::Host(p) => {
                if p.len() != n {
                    return Err(GpuError::StateShape { got: p.len(), want: n });
                }
                let stride = 4 * host_stride(n);
                if mesh.host_positions.is_none() {
                    mesh.host_positions = Some(gpu.buffer(
                        "host positions",
                        3 * stride,
                        wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
                    )?);
                }
                let Some(b) = mesh.host_positions.as_ref() else { return Ok(()) };
                for (c, comp) in p.components().iter().enumerate() {
                    gpu.write(b, c as u64 * stride, bytemuck::cast_slice(comp));
                }
                (b.clone(), [0, stride, 2 * stride])
            }
        };
        let base = (offsets[0] / 4) as u32;
        let stride = ((offsets[1] - offsets[0]) / 4) as u32;
        if !mesh.bind.as_ref().is_some_and(|(_, b, ba, st)| *b == buffer && *ba == base && *st == stride) {
            let group = gpu.device().create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("normals"),
                layout: &self.normals_layout,
                entries: &[
                    wgpu::BindGroupEntry { binding: 0, resource: self.normal_params.as_entire_binding() },
                    wgpu::BindGroupEntry { binding: 1, resource: mesh.adjacency.as_entire_binding() },
                    wgpu::BindGroupEntry { binding: 2, resource: buffer.as_entire_binding() },
                    wgpu::BindGroupEntry { binding: 3, resource: mesh.normals.as_entire_binding() },
                ],
            });
            mesh.bind = Some((group, buffer.clone(), base, stride));
        }
        gpu.write(&self.normal_params, 0, bytemuck::bytes_of(&NormalParams { n: n as u32, stride, base, _pad: 0 }));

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

        {
            let mut pass =
                enc.begin_compute_pass(&wgpu::ComputePassDescriptor { label: Some("normals"), timestamp_writes: None });
            pass.set_pipeline(&self.normals_pipeline);
            if let Some((group, ..)) = &mesh.bind {
                pass.set_bind_group(0, group, &[]);
            }
            let groups = (n as u32).div_ceil(64).max(1);
            let x = groups.min(gpu.max_groups());
            pass.dispatch_workgroups(x, groups.div_ceil(x), 1);
        }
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
            let bytes = 4 * n as u64;
            for (slot, &offset) in offsets.iter().enumerate() {
                pass.set_vertex_buffer(slot as u32, buffer.slice(offset..offset + bytes));
            }
            pass.set_vertex_buffer(3, mesh.normals.slice(..));
            pass.set_index_buffer(mesh.index.slice(..), wgpu::IndexFormat::Uint32);
            pass.draw_indexed(0..mesh.index_count, 0, 0..1);
        }
        Ok(())
    }

    fn prepare_depth(&mut self, width: u32, height: u32) -> Result<()> {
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

/// RGBA8 pixels (rows top to bottom) as a PNG file's bytes.
///
/// # Errors
/// `Surface` when the pixel count does not match or encoding fails.
pub fn encode_png(rgba: &[u8], width: u32, height: u32) -> Result<Vec<u8>> {
    if rgba.len() as u64 != 4 * width as u64 * height as u64 {
        return Err(GpuError::Surface(format!("{} bytes are not {width}x{height} RGBA pixels", rgba.len())));
    }
    let mut out = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut out, width, height);
        enc.set_color(png::ColorType::Rgba);
        enc.set_depth(png::BitDepth::Eight);
        enc.set_source_srgb(png::SrgbRenderingIntent::Perceptual);
        let bad = |e: png::EncodingError| GpuError::Surface(format!("encoding the PNG: {e}"));
        let mut writer = enc.write_header().map_err(bad)?;
        writer.write_image_data(rgba).map_err(bad)?;
        writer.finish().map_err(bad)?;
    }
    Ok(out)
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
