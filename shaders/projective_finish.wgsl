// The end of a projective dynamics step, one thread per free node (mirrors step 3
// of `Projective::step`): from the last iterate z,
// - midpoint: x₁ = 2z − x̂, v₁ = 2 (z − x̂)/β − v₀;
// - otherwise: x₁ = z, v₁ = (z − x̂)/β;
// then the shared finishing step (`finish_node`, shaders/finish.wgsl: drag, floor
// contact) into the state, and for BDF2 the next step's history: a node the
// floor moved restarts from uniform motion (x₋₁ = x₁ − h v₁, v₋₁ = v₁), every
// other node keeps x₋₁ = x₀, v₋₁ = v₀. Each thread reads only its own node, so
// the state is updated in place. Pinned nodes are left as they are.
// `Params`, `load` and `store` come from shaders/projective.wgsl.

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<storage, read> node_mass: array<f32>;
@group(0) @binding(2) var<storage, read_write> fields: array<f32>;

@compute @workgroup_size(64)
fn main(
    @builtin(workgroup_id) group: vec3<u32>,
    @builtin(num_workgroups) groups: vec3<u32>,
    @builtin(local_invocation_index) lane: u32,
) {
    let i = (group.y * groups.x + group.x) * 64u + lane;
    if i >= params.n || node_mass[i] == 0.0 {
        return;
    }
    let z = load(params.iterate, i);
    let xhat = load(params.xhat, i);
    let x0 = load(params.x, i);
    let v0 = load(params.v, i);
    var x1 = z;
    var v1 = (z - xhat) * params.inv_beta;
    if params.midpoint != 0u {
        x1 = 2.0 * z - xhat;
        v1 = 2.0 * ((z - xhat) * params.inv_beta) - v0;
    }
    let f = finish_node(x1.y, v1, params.has_drag, params.has_floor, params.floor);
    x1.y = f.y;
    v1 = f.v;
    store(params.x, i, x1);
    store(params.v, i, v1);
    if params.history != 0u {
        // A node the floor moved restarts from uniform motion.
        let moved = params.has_floor != 0u && x1.y != z.y;
        if moved {
            store(params.history_x, i, x1 - params.dt * v1);
            store(params.history_v, i, v1);
        } else {
            store(params.history_x, i, x0);
            store(params.history_v, i, v0);
        }
    }
}
