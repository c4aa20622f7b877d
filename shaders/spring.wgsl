// The spring force shared by the force passes (mirrors hooke::force::spring_force).
// rust/hooke-gpu/src/kernels.rs prepends this file to force_stencil.wgsl,
// force_gather.wgsl and spring_pairs.wgsl, so the three cannot drift apart.

// Force on end a of a spring with d = x_b - x_a, dv = v_b - v_a: (k (l - L) + c dv·u) u.
fn spring_force(d: vec3<f32>, dv: vec3<f32>, k: f32, rest: f32, c: f32) -> vec3<f32> {
    let l = sqrt(d.x * d.x + d.y * d.y + d.z * d.z);
    // A zero-length spring has no direction: no force (not NaN).
    let inv = select(0.0, 1.0 / l, l > 0.0);
    let dvd = d.x * dv.x + d.y * dv.y + d.z * dv.z;
    let coef = (k * (l - rest) + c * dvd * inv) * inv;
    return coef * d;
}

