// The Chebyshev control of projective dynamics between two iterations, one
// workgroup: sums the iteration pass's per-workgroup partials of step·r into the
// residual norm (in a fixed order), then its first thread restarts the
// acceleration when the norm grew and sets the next iteration's weight ω
// (mirrors the Chebyshev arm of `Projective::step` after its pass, and
// `Chebyshev::omega`). The control lives in `fields` at `params.control`:
// ω, the iterations since the last (re)start (a whole number in f32) and the
// smallest norm seen since then. Nothing is read back: the next iteration pass
// reads ω on the device.
// `Params` comes from shaders/projective.wgsl.

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<storage, read_write> fields: array<f32>;

// Plain Jacobi sweeps after a (re)start (`chebyshev::PLAIN_ITERATIONS`).
const PLAIN_ITERATIONS: f32 = 2.0;

var<workgroup> sums: array<f32, 64>;

// The weight of the iteration `since` iterations after the (re)start, given the previous weight.
fn omega(since: f32, previous: f32) -> f32 {
    let r2 = params.rho2;
    if since < PLAIN_ITERATIONS {
        return 1.0;
    }
    if since == PLAIN_ITERATIONS {
        return 2.0 / (2.0 - r2);
    }
    return 4.0 / (4.0 - r2 * previous);
}

@compute @workgroup_size(64)
fn main(@builtin(local_invocation_index) lane: u32) {
    var part = 0.0;
    for (var g = lane; g < params.groups; g += 64u) {
        part += fields[params.partials + g];
    }
    sums[lane] = part;
    workgroupBarrier();
    for (var s = 32u; s > 0u; s = s / 2u) {
        if lane < s {
            sums[lane] += sums[lane + s];
        }
        workgroupBarrier();
    }
    if lane != 0u {
        return;
    }
    let now = sums[0];
    let c = params.control;
    var w = fields[c];
    var since = fields[c + 1u];
    var last = fields[c + 2u];
    if params.first != 0u {
        // After the step's first iteration (ω = 1): one iteration since the start.
        w = 1.0;
        since = 1.0;
        last = now;
    } else {
        // A growing residual means the weights overshoot the nonlinear
        // iteration: start the acceleration again.
        if now > last {
            since = 0.0;
            last = now;
        }
        last = min(last, now);
    }
    w = omega(since, w);
    since += 1.0;
    fields[c] = w;
    fields[c + 1u] = since;
    fields[c + 2u] = last;
}
