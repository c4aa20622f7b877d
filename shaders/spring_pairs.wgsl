// Per-spring forces of a spring list, one thread per spring: the first half of
// the `pairs` layout (each spring once), written to a per-spring scratch that
// `gather_pairs.wgsl` then sums per node. Mirrors `force::list::pair_forces`.

// One spring: ends a and b; forces are +f on a, -f on b.
struct Spring {
    a: u32,
    b: u32,
    rest: f32, // rest length, m
    k: f32,    // stiffness, N/m
    c: f32,    // dashpot, N s/m
}

// Layout shared with `EvalParams` in rust/hooke-gpu/src/kernels.rs.
struct Params {
    n: u32,            // springs
    stride: u32,       // elements between the components of a node field
    x: u32,            // first element of the positions field
    v: u32,            // first element of the velocities field
    out: u32,          // unused here
    w: u32,            // unused here
    h: u32,            // unused here
    force: u32,        // first element of the per-spring force scratch
    force_stride: u32, // elements between its components
    _pad0: u32,
    _pad1: u32,
    _pad2: u32,
    gravity: vec4<f32>, // unused here
}

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<storage, read> springs: array<Spring>;
@group(0) @binding(2) var<storage, read_write> fields: array<f32>;

// spring_force comes from shaders/spring.wgsl, prepended when the pass is built.

@compute @workgroup_size(64)
fn main(
    @builtin(workgroup_id) group: vec3<u32>,
    @builtin(num_workgroups) groups: vec3<u32>,
    @builtin(local_invocation_index) lane: u32,
) {
    let s = (group.y * groups.x + group.x) * 64u + lane;
    if s >= params.n {
        return;
    }
    let sp = springs[s];
    let d = load(params.x, sp.b) - load(params.x, sp.a);
    var dv = vec3<f32>(0.0);
    if DAMPED { dv = load(params.v, sp.b) - load(params.v, sp.a); }
    let f = spring_force(d, dv, sp.k, sp.rest, sp.c);
    let fs = params.force_stride;
    fields[params.force + s] = f.x;
    fields[params.force + fs + s] = f.y;
    fields[params.force + 2u * fs + s] = f.z;
}
