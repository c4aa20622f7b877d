//! The surface mesh the renderer draws and its normals: render vertices
//! (nodes split along creases, [`crease`](super::crease)), triangle indices
//! in them, the vertex-to-triangle incidence the normals pass gathers over,
//! and where a frame's positions are read from.

use bytemuck::{Pod, Zeroable};
use hooke::{Scene, Vec3s};

use super::camera::{Bounds, pick_node};
use super::crease;
use super::{Positions, Renderer, uniform_entry};
use crate::context::Gpu;
use crate::error::{GpuError, Result};

const NORMALS_SHADER: &str = include_str!("../../../../shaders/normals.wgsl");

/// Parameters of the normals pass (`Params` in `normals.wgsl`).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable)]
struct NormalParams {
    n: u32,
    stride: u32,
    base: u32,
    _pad: u32,
}

/// Which mesh the GPU buffers were built for: a new scene (another model, a
/// rebuilt topology) has another triangle list.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) struct MeshKey {
    pub(super) nodes: usize,
    pub(super) triangles: usize,
    at: usize,
    first: [u32; 3],
    last: [u32; 3],
}

impl MeshKey {
    pub(super) fn of<T: hooke::Real>(scene: &Scene<T>) -> Self {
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
pub(super) struct Mesh {
    pub(super) key: MeshKey,
    pub(super) index: wgpu::Buffer,
    pub(super) index_count: u32,
    /// Render vertices: at least one per node, more on creases.
    vertex_count: usize,
    adjacency: wgpu::Buffer,
    /// Position and normal of each render vertex, written by the normals pass, drawn by the mesh pass.
    pub(super) vertices: wgpu::Buffer,
    /// Created on the first host-positions frame.
    host_positions: Option<wgpu::Buffer>,
    /// The normals pass's bind group and the position buffer, base and stride it was made for.
    bind: Option<(wgpu::BindGroup, wgpu::Buffer, u32, u32)>,
    /// Nodes on the drawn surface (what a touch can pick).
    surface_nodes: Vec<u32>,
    /// Where the scene moves ([`Bounds::framing`]).
    pub(super) framing: Bounds,
    pub(super) floor: Option<f32>,
}

/// Elements between components of the host positions buffer (as the device
/// fields: the node count rounded up to 64, so each array starts 256-byte aligned).
fn host_stride(nodes: usize) -> u64 {
    crate::model::stride_for(nodes)
}

impl Mesh {
    /// The buffer holding x, y and z for this frame and the byte offset of
    /// each: the simulation's own buffer, or ours after one upload. `None`
    /// when the host buffer could not be kept.
    pub(super) fn positions(
        &mut self,
        gpu: &Gpu,
        positions: Positions<'_>,
    ) -> Result<Option<(wgpu::Buffer, [u64; 3])>> {
        let n = self.key.nodes;
        Ok(Some(match positions {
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
                if self.host_positions.is_none() {
                    self.host_positions = Some(gpu.buffer(
                        "host positions",
                        3 * stride,
                        wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
                    )?);
                }
                let Some(b) = self.host_positions.as_ref() else { return Ok(None) };
                for (c, comp) in p.components().iter().enumerate() {
                    gpu.write(b, c as u64 * stride, bytemuck::cast_slice(comp));
                }
                (b.clone(), [0, stride, 2 * stride])
            }
        }))
    }
}

/// The normals pass (`shaders/normals.wgsl`): one thread per render vertex
/// gathering over its incident triangles, writing its position and normal.
pub(super) struct NormalsPass {
    layout: wgpu::BindGroupLayout,
    pipeline: wgpu::ComputePipeline,
    params: wgpu::Buffer,
}

impl NormalsPass {
    /// Compiles the pass; the caller's error scope catches what wgpu rejects.
    pub(super) fn new(device: &wgpu::Device) -> Self {
        let storage_entry = crate::kernels::storage_entry;
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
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
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let pipeline = device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
            label: Some("normals"),
            layout: Some(&normals_pipeline_layout),
            module: &normals_module,
            entry_point: Some("main"),
            compilation_options: Default::default(),
            cache: None,
        });
        let params = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("normals params"),
            size: std::mem::size_of::<NormalParams>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        Self { layout, pipeline, params }
    }

    /// Binds the pass to `mesh` and the position buffer (a new bind group
    /// only when the buffer, base or stride changed) and writes its parameters.
    pub(super) fn prepare(&self, gpu: &Gpu, mesh: &mut Mesh, buffer: &wgpu::Buffer, offsets: [u64; 3]) {
        let n = mesh.vertex_count;
        let base = (offsets[0] / 4) as u32;
        let stride = ((offsets[1] - offsets[0]) / 4) as u32;
        if !mesh.bind.as_ref().is_some_and(|(_, b, ba, st)| b == buffer && *ba == base && *st == stride) {
            let group = gpu.device().create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("normals"),
                layout: &self.layout,
                entries: &[
                    wgpu::BindGroupEntry { binding: 0, resource: self.params.as_entire_binding() },
                    wgpu::BindGroupEntry { binding: 1, resource: mesh.adjacency.as_entire_binding() },
                    wgpu::BindGroupEntry { binding: 2, resource: buffer.as_entire_binding() },
                    wgpu::BindGroupEntry { binding: 3, resource: mesh.vertices.as_entire_binding() },
                ],
            });
            mesh.bind = Some((group, buffer.clone(), base, stride));
        }
        gpu.write(&self.params, 0, bytemuck::bytes_of(&NormalParams { n: n as u32, stride, base, _pad: 0 }));
    }

    /// Records the pass over every render vertex of `mesh`.
    pub(super) fn dispatch(&self, gpu: &Gpu, enc: &mut wgpu::CommandEncoder, mesh: &Mesh) {
        let n = mesh.vertex_count;
        let mut pass =
            enc.begin_compute_pass(&wgpu::ComputePassDescriptor { label: Some("normals"), timestamp_writes: None });
        pass.set_pipeline(&self.pipeline);
        if let Some((group, ..)) = &mesh.bind {
            pass.set_bind_group(0, group, &[]);
        }
        let groups = (n as u32).div_ceil(64).max(1);
        let x = groups.min(gpu.max_groups());
        pass.dispatch_workgroups(x, groups.div_ceil(x), 1);
    }
}

impl Renderer {
    /// The mesh buffers for `scene`, built when the scene is new.
    pub(super) fn prepare_mesh<T: hooke::Real>(&mut self, scene: &Scene<T>) -> Result<()> {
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
        let rest = &scene.initial.pos;
        let split = crease::split(n, tris, |i| rest.get(i));
        let m = split.node.len();
        // CSR incidence: for render vertex i, each triangle of its fan as its two other corners
        // (nodes, whose positions the pass reads) in winding order, after the node each vertex draws.
        let mut count = vec![0u32; m + 1];
        for t in &split.triangles {
            for &v in t {
                count[v as usize + 1] += 1;
            }
        }
        for i in 0..m {
            count[i + 1] += count[i];
        }
        let mut adjacency = count.clone();
        adjacency.extend_from_slice(&split.node);
        let corners = adjacency.len();
        adjacency.resize(corners + 6 * tris.len(), 0);
        let mut next = count;
        for (t, r) in tris.iter().zip(&split.triangles) {
            for c in 0..3 {
                let (b, d) = (t[(c + 1) % 3], t[(c + 2) % 3]);
                let k = next[r[c] as usize] as usize;
                next[r[c] as usize] += 1;
                adjacency[corners + 2 * k] = b;
                adjacency[corners + 2 * k + 1] = d;
            }
        }
        let indices: Vec<u32> = split.triangles.iter().flatten().copied().collect();
        // Picking answers nodes, not render vertices.
        let mut surface_nodes: Vec<u32> = tris.iter().flatten().copied().collect();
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
        let vertices =
            gpu.buffer("mesh vertices", 24 * m as u64, wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::VERTEX)?;
        self.mesh = Some(Mesh {
            key,
            index,
            index_count: indices.len() as u32,
            vertex_count: m,
            adjacency,
            vertices,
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
}
