// Spring accelerations of a spring list (`Springs::List`), one thread per node.
//
// Each node walks its incidence (CSR: entries `node_first[i]..node_first[i+1]`)
// and evaluates every incident spring from its own end, so each spring is
// evaluated twice and no two threads write the same node (no atomics). The
// entries are in the core's incidence order, so a node's forces are summed in
// the same order as the CPU `gather` layout. Mirrors `force::list::gather_nodes`.

// One incidence entry: the spring seen from this node.
struct Entry {
    other: u32, // the spring's other end
    rest: f32,  // rest length, m
    k: f32,     // stiffness, N/m
    c: f32,     // dashpot, N s/m
}

// Layout shared with `EvalParams` in rust/hooke-gpu/src/kernels.rs.
struct Params {
    n: u32,            // nodes
    stride: u32,       // elements between the components of a field
    x: u32,            // first element of the positions field
    v: u32,            // first element of the velocities field
    out: u32,          // first element of the accelerations field
    w: u32,            // unused here
    h: u32,            // unused here
    force: u32,        // unused here
    force_stride: u32, // unused here
    _pad0: u32,
    _pad1: u32,
    _pad2: u32,
    gravity: vec4<f32>, // m/s², xyz
}


@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<storage, read> node_inv_mass: array<f32>;
@group(0) @binding(2) var<storage, read> node_first: array<u32>;
@group(0) @binding(3) var<storage, read> entries: array<Entry>;
@group(0) @binding(4) var<storage, read_write> fields: array<f32>;

// spring_force comes from shaders/spring.wgsl, prepended when the pass is built.

@compute @workgroup_size(64)
fn main(
    @builtin(workgroup_id) group: vec3<u32>,
    @builtin(num_workgroups) groups: vec3<u32>,
    @builtin(local_invocation_index) lane: u32,
) {
    let i = (group.y * groups.x + group.x) * 64u + lane;
    if i >= params.n {
        return;
    }
    let xi = load(params.x, i);
    var vi = vec3<f32>(0.0);
    if DAMPED { vi = load(params.v, i); }
    var f = vec3<f32>(0.0);
    for (var e = node_first[i]; e < node_first[i + 1u]; e++) {
        let s = entries[e];
        f += spring_force(load(params.x, s.other) - xi, relative_velocity(params.v, s.other, vi), s.k, s.rest, s.c);
    }
    store_accel(i, f);
}
