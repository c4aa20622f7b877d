// The shared finishing step of every integrator on the device: drag, then floor
// contact with restitution and friction (mirrors `integrator::Finish::apply` and
// `integrator::contact` in rust/hooke). rust/hooke-gpu/src/kernels.rs prepends this
// file to update.wgsl and projective_finish.wgsl, so the two cannot drift apart.

// A node's height and velocity after the finishing step.
struct Finished {
    y: f32,
    v: vec3<f32>,
}

// `floor`: height (m), restitution, friction, drag factor exp(-drag dt).
fn finish_node(y_in: f32, v_in: vec3<f32>, has_drag: u32, has_floor: u32, floor: vec4<f32>) -> Finished {
    var y = y_in;
    var v = v_in;
    if has_drag != 0u {
        v = v * floor.w;
    }
    if has_floor != 0u {
        let height = floor.x;
        let restitution = floor.y;
        let friction = floor.z;
        if y < height {
            // Project onto the floor; reflect the normal speed with restitution and
            // remove tangential speed by Coulomb friction on that impulse.
            y = height;
            if v.y < 0.0 {
                let vn = -v.y;
                v.y = restitution * vn;
                let vt = sqrt(v.x * v.x + v.z * v.z);
                let dv = friction * (1.0 + restitution) * vn;
                var keep = 0.0;
                if vt > dv {
                    keep = (vt - dv) / vt;
                }
                v.x = v.x * keep;
                v.z = v.z * keep;
            }
        }
    }
    return Finished(y, v);
}
