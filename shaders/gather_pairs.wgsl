// Node accelerations from per-spring forces, one thread per node: the second
// half of the `pairs` layout. Each node sums its incident springs' forces from
// `spring_pairs.wgsl` through the incidence CSR, negated where it is the
// spring's b end (bit 31 of the entry), so no two threads write the same node.
// Mirrors `force::list::gather_pairs`.

// Layout shared with `EvalParams` in rust/hooke-gpu/src/kernels.rs.
struct Params {
    n: u32,            // nodes
    stride: u32,       // elements between the components of a node field
    x: u32,            // unused here
    v: u32,            // unused here
    out: u32,          // first element of the accelerations field
    w: u32,            // unused here
    h: u32,            // unused here
    force: u32,        // first element of the per-spring force scratch
    force_stride: u32, // elements between its components
    _pad0: u32,
    _pad1: u32,
    _pad2: u32,
    gravity: vec4<f32>, // m/s², xyz
}

// Bit 31 of an incidence entry: the node is the spring's b end.
const INCIDENCE_B: u32 = 0x80000000u;

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<storage, read> node_inv_mass: array<f32>;
@group(0) @binding(2) var<storage, read> node_first: array<u32>;
@group(0) @binding(3) var<storage, read> incidence: array<u32>;

@group(0) @binding(4) var<storage, read_write> fields: array<f32>;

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
    let fs = params.force_stride;
    var f = vec3<f32>(0.0);
    for (var e = node_first[i]; e < node_first[i + 1u]; e++) {
        let entry = incidence[e];
        let s = params.force + (entry & ~INCIDENCE_B);
        let sign = select(1.0, -1.0, (entry & INCIDENCE_B) != 0u);
        f += sign * vec3<f32>(fields[s], fields[s + fs], fields[s + 2u * fs]);
    }
    store_accel(i, f);
}
