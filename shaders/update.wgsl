// The element-wise part of an integrator step, one thread per node: up to five
// lines `out = y`, `out = y + s x` or `out = y + s (x + w z)` run in order (a
// line sees the lines before it at the same node), then optionally the shared
// finishing step (`finish_node` from shaders/finish.wgsl, prepended when the pass
// is built): drag, then floor contact with restitution and friction.
// Mirrors the update closures of rust/hooke/src/integrator/*.rs and
// `integrator::Finish::apply`.

// One line: field arguments are first elements of structure-of-arrays fields.
struct Line {
    out: u32,
    y: u32,
    x: u32,
    z: u32,
    s: f32,
    w: f32,
    terms: u32, // 0: out = y; 1: out = y + s x; 2: out = y + s (x + w z)
    _pad: u32,
}

// Layout shared with `UpdateParams` in rust/hooke-gpu/src/kernels.rs.
struct Params {
    n: u32,         // nodes
    stride: u32,    // elements between the components of a field
    lines: u32,     // lines to run, at most 5
    finish: u32,    // 1: run the finishing step on (finish_x, finish_v)
    finish_x: u32,  // positions field of the finishing step
    finish_v: u32,  // velocities field of the finishing step
    has_floor: u32, // 1: the model has a floor
    has_drag: u32,  // 1: drag is not zero
    floor: vec4<f32>, // floor height (m), restitution, friction, drag factor exp(-drag dt)
    line: array<Line, 5>,
}

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<storage, read_write> fields: array<f32>;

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
    let st = params.stride;
    for (var l = 0u; l < params.lines; l++) {
        let ln = params.line[l];
        for (var c = 0u; c < 3u; c++) {
            let e = c * st + i;
            var r = fields[ln.y + e];
            if ln.terms == 1u {
                r = r + ln.s * fields[ln.x + e];
            } else if ln.terms == 2u {
                r = r + ln.s * (fields[ln.x + e] + ln.w * fields[ln.z + e]);
            }
            fields[ln.out + e] = r;
        }
    }
    if params.finish == 0u {
        return;
    }
    let fx = params.finish_x;
    let fv = params.finish_v;
    let v = vec3<f32>(fields[fv + i], fields[fv + st + i], fields[fv + 2u * st + i]);
    let f = finish_node(fields[fx + st + i], v, params.has_drag, params.has_floor, params.floor);
    fields[fx + st + i] = f.y;
    fields[fv + i] = f.v.x;
    fields[fv + st + i] = f.v.y;
    fields[fv + 2u * st + i] = f.v.z;
}
