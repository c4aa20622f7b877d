// The acceleration write shared by the passes that end in node accelerations
// (mirrors hooke::force::set_accel). rust/hooke-gpu/src/kernels.rs prepends this file
// to force_stencil.wgsl, force_gather.wgsl and gather_pairs.wgsl; it uses the pass's
// own `params` (out, stride, gravity), `node_inv_mass` and `fields` bindings.

// Fixed per pipeline from the model: false when gravity is off (no add, no branch at run time).
override GRAVITY: bool = true;

// Writes node i's acceleration from its net spring force f; pinned nodes (inverse mass 0) get none.
fn store_accel(i: u32, f: vec3<f32>) {
    let im = node_inv_mass[i];
    var a = vec3<f32>(0.0);
    if im > 0.0 {
        a = im * f;
        if GRAVITY { a += params.gravity.xyz; }
    }
    let s = params.stride;
    fields[params.out + i] = a.x;
    fields[params.out + s + i] = a.y;
    fields[params.out + 2u * s + i] = a.z;
}
