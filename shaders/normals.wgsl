// Smooth vertex normals of a triangle mesh from the positions buffer, one
// thread per render vertex: the sum of the area-weighted normals of the
// triangles in its fan, normalised, written with the vertex's position for
// the mesh pass. A node on a crease has one render vertex per smooth fan
// around it (rust/hooke-gpu/src/render/crease.rs), so a box's edge is shaded
// by each face's own normal. Each render vertex gathers over its own
// incidence list (CSR, like force_gather.wgsl), so there are no atomics and
// the result does not depend on thread order. Run once per frame before the
// mesh pass (rust/hooke-gpu/src/render/mod.rs).

// Layout shared with `NormalParams` in rust/hooke-gpu/src/render/mesh.rs.
struct Params {
    n: u32,      // render vertices
    stride: u32, // elements between the x, y and z arrays of the positions
    base: u32,   // first element of the x array
    _pad: u32,
}

@group(0) @binding(0) var<uniform> params: Params;
// Entries 0..=n: render vertex i's incident triangles are k in adjacency[i]..adjacency[i + 1];
// then, at n + 1 + i, the node render vertex i is drawn at;
// then, per k, the triangle's two other corners (nodes) in winding order, at 2n + 1 + 2k and 2n + 2 + 2k.
@group(0) @binding(1) var<storage, read> adjacency: array<u32>;
// Structure of arrays: component c of node i at base + c * stride + i (a simulation's own buffer).
@group(0) @binding(2) var<storage, read> positions: array<f32>;
// Written: render vertex i's position at 6i..6i + 3 and its normal at 6i + 3..6i + 6.
@group(0) @binding(3) var<storage, read_write> vertices: array<f32>;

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
    let p = position(adjacency[params.n + 1u + i]);
    let corners = 2u * params.n + 1u;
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
    vertices[6u * i] = p.x;
    vertices[6u * i + 1u] = p.y;
    vertices[6u * i + 2u] = p.z;
    vertices[6u * i + 3u] = n.x;
    vertices[6u * i + 4u] = n.y;
    vertices[6u * i + 5u] = n.z;
}
