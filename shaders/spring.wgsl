// The spring force and node loads shared by the force passes (mirrors
// hooke::force::spring_force). rust/hooke-gpu/src/kernels.rs prepends this file to
// force_stencil.wgsl, force_gather.wgsl and spring_pairs.wgsl, so the three cannot
// drift apart. It uses the pass's own `params` (stride) and `fields` bindings.

// Set per pipeline from the model (rust/hooke-gpu/src/kernels.rs): false when no
// spring has a dashpot, so the passes neither load velocities nor add the term
// (the pipeline is compiled with it fixed: no runtime branch). Mirrors the
// DAMP kernels of hooke::force.
override DAMPED: bool = true;

// Force on end a of a spring with d = x_b - x_a, dv = v_b - v_a: (k (l - L) + c dv·u) u.
fn spring_force(d: vec3<f32>, dv: vec3<f32>, k: f32, rest: f32, c: f32) -> vec3<f32> {
    let l = sqrt(d.x * d.x + d.y * d.y + d.z * d.z);
    // A zero-length spring has no direction: no force (not NaN).
    let inv = select(0.0, 1.0 / l, l > 0.0);
    var coef = (k * (l - rest)) * inv;
    if DAMPED {
        let dvd = d.x * dv.x + d.y * dv.y + d.z * dv.z;
        coef = (k * (l - rest) + c * dvd * inv) * inv;
    }
    return coef * d;
}

// Velocity of node `o` relative to `vi`, read only when DAMPED (`load` is the pass's own).
fn relative_velocity(v_field: u32, o: u32, vi: vec3<f32>) -> vec3<f32> {
    if DAMPED {
        return load(v_field, o) - vi;
    }
    return vec3<f32>(0.0);
}

// Component c of node i of the field starting at element `field` is fields[field + c * stride + i].
fn load(field: u32, i: u32) -> vec3<f32> {
    let s = params.stride;
    return vec3<f32>(fields[field + i], fields[field + s + i], fields[field + 2u * s + i]);
}
