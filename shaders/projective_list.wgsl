// One local/global iteration of projective dynamics with the `chebyshev` global
// solve on a spring list (`Springs::List`), one thread per node.
//
// Each free node walks its incidence (CSR: entries `node_first[i]..node_first[i+1]`,
// in the core's incidence order) and takes every incident spring from its own end,
// so no two threads write the same node. Then one Jacobi sweep with the Chebyshev
// weight into x_{k+1}, and the workgroup's sum of step·r for the weights. Mirrors
// the Chebyshev arm of `Projective::step` with the list arm of `Operator::gather`.
// `Params`, `edge`, `sweep` and `sum_workgroup` come from shaders/projective.wgsl.

// One incidence entry: the spring seen from this node (as in force_gather.wgsl).
struct Entry {
    other: u32, // the spring's other end
    rest: f32,  // rest length, m
    k: f32,     // stiffness, N/m
    c: f32,     // dashpot, N s/m
}

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<storage, read> node_mass: array<f32>;
@group(0) @binding(2) var<storage, read> node_first: array<u32>;
@group(0) @binding(3) var<storage, read> entries: array<Entry>;
@group(0) @binding(4) var<storage, read_write> fields: array<f32>;

// x_{k+1} at node i; returns its step·r (0 at pinned nodes, which never move).
fn iterate_node(i: u32) -> f32 {
    let m = node_mass[i];
    if m == 0.0 {
        return 0.0;
    }
    let xi = load(params.iterate, i);
    var hi = vec3<f32>(0.0);
    if DAMPED { hi = load(params.xhat, i); }
    var g = Gather(vec3<f32>(0.0), m, vec3<f32>(0.0));
    for (var e = node_first[i]; e < node_first[i + 1u]; e++) {
        let s = entries[e];
        edge(&g, xi, hi, s.other, s.k, s.rest, s.c);
    }
    return sweep(i, m, xi, g);
}

@compute @workgroup_size(64)
fn main(
    @builtin(workgroup_id) group: vec3<u32>,
    @builtin(num_workgroups) groups: vec3<u32>,
    @builtin(local_invocation_index) lane: u32,
) {
    let flat = group.y * groups.x + group.x;
    let i = flat * 64u + lane;
    // Threads past the end still take part in the workgroup's sum.
    var part = 0.0;
    if i < params.n {
        part = iterate_node(i);
    }
    if params.sum_norm != 0u {
        sum_workgroup(part, lane, flat);
    }
}
