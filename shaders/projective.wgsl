// Shared by the projective dynamics passes (rust/hooke/src/integrator/projective/):
// their parameter block, field loads and stores, and (for the two iteration passes)
// one spring's terms of the global residual and the Jacobi/Chebyshev update of a
// node. rust/hooke-gpu/src/kernels.rs prepends this file to every projective_*.wgsl
// pass; it uses the pass's own `params` and `fields` bindings.
//
// Everything that depends on dt (h, β, β², 1/β, ρ², the drag factor) arrives
// here, in the parameters, so a dt change rewrites parameters and uploads no model.

// One stencil spring family: stiffness N/m, rest length m, dashpot N s/m.
struct Family {
    k: f32,
    rest: f32,
    c: f32,
    _pad: f32,
}

// Layout shared with `ProjectiveParams` in rust/hooke-gpu/src/kernels.rs.
struct Params {
    n: u32,          // nodes
    stride: u32,     // elements between the components of a field
    x: u32,          // the state's positions x₀ (the finish writes x₁ there)
    v: u32,          // the state's velocities v₀ (the finish writes v₁ there)
    xhat: u32,       // x̂
    y: u32,          // the inertial target y = x̂ + β v̂ + β² g
    iterate: u32,    // x_k (predict: receives x⁰ = y; finish: the last iterate z)
    previous: u32,   // x_{k-1} (predict: a second iterate that holds the pinned nodes)
    next: u32,       // x_{k+1} (predict: the third iterate)
    accel: u32,      // a₀ = a(x₀, v₀), BDF2 restarts only
    history_x: u32,  // BDF2: x₋₁
    history_v: u32,  // BDF2: v₋₁
    control: u32,    // the Chebyshev control: ω, iterations since the (re)start, smallest norm since
    partials: u32,   // per-workgroup sums of step·r of the last iteration
    groups: u32,     // how many partial sums there are
    start: u32,      // predict: 0 x̂ = x₀, 1 BDF2 from its history, 2 BDF2 restart from a₀
    first: u32,      // iterate, norm: 1 on the first iteration of the step
    sum_norm: u32,   // iterate: 1 to sum step·r (every iteration whose weight follows)
    midpoint: u32,   // finish: 1 for implicit midpoint (x₁ = 2z − x̂)
    history: u32,    // finish: 1 to write the BDF2 history
    w: u32,          // grid width (stencil only)
    h: u32,          // grid height (stencil only)
    has_floor: u32,  // finish: the model has a floor
    has_drag: u32,   // finish: drag is not zero
    dt: f32,         // h, s
    beta: f32,       // β: h, 2h/3 (BDF2) or h/2 (midpoint), s
    beta2: f32,      // β², s²
    inv_beta: f32,   // 1/β, 1/s
    rho2: f32,       // ρ², the squared spectral radius of the Jacobi iteration
    _pad0: f32,
    _pad1: f32,
    _pad2: f32,
    gravity: vec4<f32>, // m/s², xyz
    floor: vec4<f32>,   // floor height (m), restitution, friction, drag factor exp(-drag dt)
    structural: Family,
    shear: Family,
    bending: Family,
}

// Component c of node i of the field starting at element `field` is fields[field + c * stride + i].
fn load(field: u32, i: u32) -> vec3<f32> {
    let s = params.stride;
    return vec3<f32>(fields[field + i], fields[field + s + i], fields[field + 2u * s + i]);
}

fn store(field: u32, i: u32, p: vec3<f32>) {
    let s = params.stride;
    fields[field + i] = p.x;
    fields[field + s + i] = p.y;
    fields[field + 2u * s + i] = p.z;
}

// Set per pipeline from the model (rust/hooke-gpu/src/kernels.rs): false when no
// spring has a dashpot, so the iterations neither load x̂ nor add the dashpot
// terms (`Operator::damped` in rust/hooke).
override DAMPED: bool = true;

// A spring's weights at β (mirrors `operator::Weights::of`): the off-diagonal
// weight w = βc + β²k (kg), the projection scale κL = β²k L (kg m) and βc (kg).
struct Weights {
    w: f32,
    kl: f32,
    c: f32,
}

fn weights(k: f32, rest: f32, c: f32) -> Weights {
    let b2k = params.beta2 * k;
    return Weights(params.beta * c + b2k, b2k * rest, params.beta * c);
}

// One node's sums over its springs, in the core's order: the residual's spring
// part, the diagonal D_i = m_i + Σ w (started at m_i, as the core sums it) and
// the dashpots' β C x̂ part.
struct Gather {
    acc: vec3<f32>,
    diag: f32,
    dc: vec3<f32>,
}

// Adds the spring from node i (at xi, with x̂_i = hi) to node j (mirrors the list
// arm of `Operator::gather` with `Edge::Projected` or `Edge::ProjectedDamped`,
// `Operator::gather_damping` for β C x̂ and `Operator::new` for the diagonal).
// The core gathers β C x̂ once per step; here it is summed again each iteration
// from the x̂ loads the dashpot correction makes anyway (the same bits, no field).
fn edge(g: ptr<function, Gather>, xi: vec3<f32>, hi: vec3<f32>, j: u32, k: f32, rest: f32, c: f32) {
    let wt = weights(k, rest, c);
    let xj = load(params.iterate, j);
    let d = xj - xi;
    let l2 = d.x * d.x + d.y * d.y + d.z * d.z;
    // Zero length: no direction to project onto.
    let pos = l2 > 0.0;
    let s = select(wt.w, wt.w - wt.kl / sqrt(l2), pos);
    (*g).diag += wt.w;
    if DAMPED {
        let hj = load(params.xhat, j);
        let inv2 = select(0.0, 1.0 / l2, pos);
        let dl = (xi - hi) - (xj - hj);
        let along = (d.x * dl.x + d.y * dl.y + d.z * dl.z) * inv2;
        (*g).acc += s * d + wt.c * (dl - along * d);
        (*g).dc += wt.c * (hi - hj);
    } else {
        (*g).acc += s * d;
    }
}

// The rest of one iteration at free node i of mass m at xi (mirrors `residual`
// and the Chebyshev arm of `Projective::step`): r = M (y − x) + β C x̂ + the
// springs, one Jacobi sweep x + D⁻¹ r, then the weight ω read from the control
// (1 on the first iteration: the control is not set yet). Writes x_{k+1} and
// returns Σ step·r, the node's part of the residual norm.
fn sweep(i: u32, m: f32, xi: vec3<f32>, g: Gather) -> f32 {
    var r = g.acc + m * (load(params.y, i) - xi);
    if DAMPED {
        r += g.dc;
    }
    var omega = 1.0;
    if params.first == 0u {
        omega = fields[params.control];
    }
    // ω = 1 is a plain sweep (and x_{k-1} may not exist yet).
    let plain = omega == 1.0;
    let step = r / g.diag;
    let jacobi = xi + step;
    var out = jacobi;
    if !plain {
        let p = load(params.previous, i);
        out = omega * (jacobi - p) + p;
    }
    store(params.next, i, out);
    return step.x * r.x + step.y * r.y + step.z * r.z;
}

// Per-workgroup sums of the nodes' step·r, added in a fixed tree order.
var<workgroup> norm_sums: array<f32, 64>;

// Sums `part` over the workgroup into partials[group] (all 64 lanes must call it).
fn sum_workgroup(part: f32, lane: u32, group: u32) {
    norm_sums[lane] = part;
    workgroupBarrier();
    for (var s = 32u; s > 0u; s = s / 2u) {
        if lane < s {
            norm_sums[lane] += norm_sums[lane + s];
        }
        workgroupBarrier();
    }
    if lane == 0u && group < params.groups {
        fields[params.partials + group] = norm_sums[0];
    }
}
