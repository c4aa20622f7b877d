// The start of a projective dynamics step, one thread per node: x̂ and v̂, the
// inertial target y = x̂ + β v̂ + β² g and the first iterate x⁰ = y (mirrors step 1
// of `Projective::step`):
// - backward Euler and midpoint: x̂ = x₀, v̂ = v₀;
// - BDF2 with its history: x̂ = 4/3 x₀ − 1/3 x₋₁, v̂ = 4/3 v₀ − 1/3 v₋₁;
// - BDF2 restart (first step, new state, new dt), from a₀ = a(x₀, v₀):
//   x̂ = x₀ + (h/3)(v₀ − ½h a₀), v̂ = v₀ + (h/3) a₀.
// Pinned nodes keep x₀ in x̂ and in all three iterates, which the iterations read
// and never write (`ActiveSet::hold_fixed` in the core).
// `Params`, `load` and `store` come from shaders/projective.wgsl.

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<storage, read> node_mass: array<f32>;
@group(0) @binding(2) var<storage, read_write> fields: array<f32>;

// The core's f32 constants 1/3, 4/3 and 1/2 (`T::from_f64`).
const THIRD: f32 = 0.33333334;
const FOUR_THIRDS: f32 = 1.3333334;
const HALF: f32 = 0.5;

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
    let x0 = load(params.x, i);
    if node_mass[i] == 0.0 {
        store(params.xhat, i, x0);
        store(params.iterate, i, x0);
        store(params.previous, i, x0);
        store(params.next, i, x0);
        return;
    }
    let v0 = load(params.v, i);
    let h = params.dt;
    var xhat = x0;
    var vhat = v0;
    if params.start == 1u {
        let xp = load(params.history_x, i);
        let vp = load(params.history_v, i);
        xhat = FOUR_THIRDS * x0 - THIRD * xp;
        vhat = FOUR_THIRDS * v0 - THIRD * vp;
    } else if params.start == 2u {
        // x₋₁ = x₀ − h v₀ + ½h² a₀, v₋₁ = v₀ − h a₀.
        let a0 = load(params.accel, i);
        xhat = x0 + (THIRD * h) * (v0 - (HALF * h) * a0);
        vhat = v0 + (THIRD * h) * a0;
    }
    let y = xhat + params.beta * vhat + params.beta2 * params.gravity.xyz;
    store(params.xhat, i, xhat);
    store(params.iterate, i, y);
    store(params.y, i, y);
}
