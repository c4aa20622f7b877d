// One local/global iteration of projective dynamics with the `chebyshev` global
// solve on a regular cloth grid (`Springs::Grid`), one thread per node.
//
// Each free node gathers its up to 12 stencil springs in the core's order
// (`operator::OFFSETS`: structural i±1, j±1; shear (1,1), (-1,-1), (-1,1), (1,-1);
// bending i±2, j±2), each spring from both ends, so no index arrays are needed and
// no two threads write the same node. Then one Jacobi sweep with the Chebyshev
// weight into x_{k+1}, and the workgroup's sum of step·r for the weights. Mirrors
// the Chebyshev arm of `Projective::step` with the grid arm of `Operator::gather`.
// `Params`, `edge`, `sweep` and `sum_workgroup` come from shaders/projective.wgsl.

// Fixed per pipeline from the model, like DAMPED: false when the bending family is absent.
override BENDING: bool = true;

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<storage, read> node_mass: array<f32>;
@group(0) @binding(2) var<storage, read_write> fields: array<f32>;

// The spring from node i to node o of family p.
fn family_edge(g: ptr<function, Gather>, xi: vec3<f32>, hi: vec3<f32>, o: u32, p: Family) {
    edge(g, xi, hi, o, p.k, p.rest, p.c);
}

// x_{k+1} at node i; returns its step·r (0 at pinned nodes, which never move).
fn iterate_node(i: u32) -> f32 {
    let m = node_mass[i];
    if m == 0.0 {
        return 0.0;
    }
    let w = params.w;
    let h = params.h;
    let ci = i % w;
    let cj = i / w;
    let xi = load(params.iterate, i);
    var hi = vec3<f32>(0.0);
    if DAMPED { hi = load(params.xhat, i); }
    var g = Gather(vec3<f32>(0.0), m, vec3<f32>(0.0));
    // Structural.
    if ci + 1u < w { family_edge(&g, xi, hi, i + 1u, params.structural); }
    if ci >= 1u { family_edge(&g, xi, hi, i - 1u, params.structural); }
    if cj + 1u < h { family_edge(&g, xi, hi, i + w, params.structural); }
    if cj >= 1u { family_edge(&g, xi, hi, i - w, params.structural); }
    // Shear, in the core's order of the four diagonals.
    if ci + 1u < w && cj + 1u < h { family_edge(&g, xi, hi, i + w + 1u, params.shear); }
    if ci >= 1u && cj >= 1u { family_edge(&g, xi, hi, i - w - 1u, params.shear); }
    if ci >= 1u && cj + 1u < h { family_edge(&g, xi, hi, i + w - 1u, params.shear); }
    if ci + 1u < w && cj >= 1u { family_edge(&g, xi, hi, i - w + 1u, params.shear); }
    // Bending.
    if BENDING {
        if ci + 2u < w { family_edge(&g, xi, hi, i + 2u, params.bending); }
        if ci >= 2u { family_edge(&g, xi, hi, i - 2u, params.bending); }
        if cj + 2u < h { family_edge(&g, xi, hi, i + 2u * w, params.bending); }
        if cj >= 2u { family_edge(&g, xi, hi, i - 2u * w, params.bending); }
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
