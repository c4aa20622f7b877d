// Spring accelerations of a regular cloth grid (`Springs::Grid`), one thread per node.
//
// Each node gathers its up to 12 stencil springs: structural (i±1, j), (i, j±1);
// shear (i±1, j±1); bending (i±2, j), (i, j±2). Each spring is evaluated once
// from each end, so no two threads write the same node and no index arrays are
// needed. Mirrors `force::spring_force` and `force::accel` in rust/hooke.
//
// Fields are structure-of-arrays f32 in one buffer: component c of node i of the
// field starting at element f is `fields[f + c * stride + i]`.

struct Family {
    k: f32,     // stiffness, N/m
    rest: f32,  // rest length, m
    c: f32,     // dashpot, N s/m
    _pad: f32,
}

// Layout shared with `EvalParams` in rust/hooke-gpu/src/kernels.rs.
struct Params {
    n: u32,            // nodes
    stride: u32,       // elements between the components of a field
    x: u32,            // first element of the positions field
    v: u32,            // first element of the velocities field
    out: u32,          // first element of the accelerations field
    w: u32,            // grid width (nodes per row)
    h: u32,            // grid height (rows)
    force: u32,        // unused here
    force_stride: u32, // unused here
    _pad0: u32,
    _pad1: u32,
    _pad2: u32,
    gravity: vec4<f32>, // m/s², xyz
    structural: Family,
    shear: Family,
    bending: Family,
}

// Fixed per pipeline from the model, like DAMPED in spring.wgsl (GRAVITY: accel.wgsl).
override BENDING: bool = true;

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<storage, read> node_inv_mass: array<f32>;
@group(0) @binding(2) var<storage, read_write> fields: array<f32>;

// One stencil family's spring; spring_force comes from shaders/spring.wgsl.
fn family_force(d: vec3<f32>, dv: vec3<f32>, p: Family) -> vec3<f32> {
    return spring_force(d, dv, p.k, p.rest, p.c);
}

// Force on node `i` (at xi, vi) from the spring to node `o`.
fn pull(o: u32, xi: vec3<f32>, vi: vec3<f32>, p: Family) -> vec3<f32> {
    return family_force(load(params.x, o) - xi, relative_velocity(params.v, o, vi), p);
}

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
    let w = params.w;
    let h = params.h;
    let ci = i % w;
    let cj = i / w;
    let xi = load(params.x, i);
    var vi = vec3<f32>(0.0);
    if DAMPED { vi = load(params.v, i); }
    var f = vec3<f32>(0.0);
    // Structural.
    if ci + 1u < w { f += pull(i + 1u, xi, vi, params.structural); }
    if ci >= 1u { f += pull(i - 1u, xi, vi, params.structural); }
    if cj + 1u < h { f += pull(i + w, xi, vi, params.structural); }
    if cj >= 1u { f += pull(i - w, xi, vi, params.structural); }
    // Shear: both diagonals of the four cells around the node.
    if ci + 1u < w && cj + 1u < h { f += pull(i + w + 1u, xi, vi, params.shear); }
    if ci >= 1u && cj >= 1u { f += pull(i - w - 1u, xi, vi, params.shear); }
    if ci + 1u < w && cj >= 1u { f += pull(i - w + 1u, xi, vi, params.shear); }
    if ci >= 1u && cj + 1u < h { f += pull(i + w - 1u, xi, vi, params.shear); }
    // Bending.
    if BENDING {
        if ci + 2u < w { f += pull(i + 2u, xi, vi, params.bending); }
        if ci >= 2u { f += pull(i - 2u, xi, vi, params.bending); }
        if cj + 2u < h { f += pull(i + 2u * w, xi, vi, params.bending); }
        if cj >= 2u { f += pull(i - 2u * w, xi, vi, params.bending); }
    }
    store_accel(i, f);
}
