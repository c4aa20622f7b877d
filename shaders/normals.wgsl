// Smooth vertex normals of a triangle mesh from the positions buffer, one
// thread per vertex: the sum of the area-weighted normals of the triangles
// around the vertex, normalised. Each vertex gathers over its own incidence
// list (CSR, like force_gather.wgsl), so there are no atomics and the result
// does not depend on thread order. Run once per frame before the mesh pass
// (rust/hooke-gpu/src/render.rs).

// Layout shared with `NormalParams` in rust/hooke-gpu/src/render.rs.
struct Params {
    n: u32,      // vertices (nodes)
    stride: u32, // elements between the x, y and z arrays of the positions
    base: u32,   // first element of the x array
    _pad: u32,
}

@group(0) @binding(0) var<uniform> params: Params;
// Entries 0..=n: vertex i's incident triangles are k in adjacency[i]..adjacency[i + 1];
// then, per k, the triangle's two other corners in winding order (at n + 1 + 2k, n + 2 + 2k).
@group(0) @binding(1) var<storage, read> adjacency: array<u32>;
// Structure of arrays: component c of node i at base + c * stride + i (a simulation's own buffer).
@group(0) @binding(2) var<storage, read> positions: array<f32>;
// Written: x, y, z of vertex i at 3i, 3i + 1, 3i + 2.
@group(0) @binding(3) var<storage, read_write> normals: array<f32>;

fn position(i: u32) -> vec3<f32> {
    let at = params.base + i;
    return vec3<f32>(positions[at], positions[at + params.stride], positions[at + 2u * params.stride]);
}

@compute @workgroup_size(64)
fn main(
    @builtin(workgroup_id) group: vec3<u32>,
    @builtin(num_workgroups) groups: vec3<u32>,
    @builtin(local_invocation_index) lane: u32,
) {
    let i = (group.y * groups.x + group.x) * 64u + lane;
    if (i >= params.n) {
        return;
    }
    let p = position(i);
    let corners = params.n + 1u;
    var sum = vec3<f32>(0.0, 0.0, 0.0);
    for (var k = adjacency[i]; k < adjacency[i + 1u]; k = k + 1u) {
        let b = position(adjacency[corners + 2u * k]);
        let c = position(adjacency[corners + 2u * k + 1u]);
        sum = sum + cross(b - p, c - p);
    }
    // A vertex in no triangle (a tet body's interior node), a degenerate fan
    // or a non-finite position gets "up" rather than NaN.
    let len = length(sum);
    var n = vec3<f32>(0.0, 1.0, 0.0);
    if (len > 0.0 && len < 3.0e38) {
        n = sum / len;
    }
    normals[3u * i] = n.x;
    normals[3u * i + 1u] = n.y;
    normals[3u * i + 2u] = n.z;
}
