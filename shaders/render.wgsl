// The mesh and floor passes of the renderer (rust/hooke-gpu/src/render/mod.rs):
// one directional key light with a sky/ground fill, Blinn-Phong highlights,
// two-sided shading (a back face is lit with its normal flipped, so a cloth
// reads correctly from both sides), and a checkered floor that fades into
// the background. Colours are computed in linear RGB; `light.w` says
// whether the target is not sRGB and needs the encoding done here.

// Layout shared with `FrameUniform` in rust/hooke-gpu/src/render/mod.rs.
struct Frame {
    view_proj: mat4x4<f32>,
    eye: vec4<f32>,          // camera position, m (w unused)
    light: vec4<f32>,        // unit direction towards the key light; w: 1 = encode sRGB here
    mesh_color: vec4<f32>,   // linear RGB of the body
    background: vec4<f32>,   // linear RGB of the clear colour (the floor fades into it)
    floor: vec4<f32>,        // height (m), half size (m), checker square (m), unused
    floor_center: vec4<f32>, // x, z of the floor's centre (m), unused, unused
}

@group(0) @binding(0) var<uniform> frame: Frame;

struct MeshOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) world: vec3<f32>,
    @location(1) normal: vec3<f32>,
}

// Render vertices as the normals pass (normals.wgsl) wrote them: a node's
// position and the normal of one smooth fan around it.
@vertex
fn vs_mesh(@location(0) position: vec3<f32>, @location(1) normal: vec3<f32>) -> MeshOut {
    var out: MeshOut;
    out.world = position;
    out.clip = frame.view_proj * vec4<f32>(out.world, 1.0);
    out.normal = normal;
    return out;
}

fn shade(base: vec3<f32>, n: vec3<f32>, world: vec3<f32>) -> vec3<f32> {
    let l = frame.light.xyz;
    let v = normalize(frame.eye.xyz - world);
    let diffuse = max(dot(n, l), 0.0);
    let fill = 0.10 + 0.12 * (0.5 + 0.5 * n.y); // brighter sky above than ground below
    let h = normalize(l + v);
    let spec = select(0.0, pow(max(dot(n, h), 0.0), 48.0), diffuse > 0.0);
    return base * (fill + 0.85 * diffuse) + vec3<f32>(0.18 * spec);
}

fn encode(c: vec3<f32>) -> vec4<f32> {
    let clamped = clamp(c, vec3<f32>(0.0), vec3<f32>(1.0));
    if (frame.light.w > 0.5) {
        return vec4<f32>(pow(clamped, vec3<f32>(1.0 / 2.2)), 1.0);
    }
    return vec4<f32>(clamped, 1.0);
}

@fragment
fn fs_mesh(in: MeshOut, @builtin(front_facing) front: bool) -> @location(0) vec4<f32> {
    var n = normalize(in.normal);
    if (!front) {
        n = -n;
    }
    return encode(shade(frame.mesh_color.rgb, n, in.world));
}

struct FloorOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) world: vec3<f32>,
}

// Two triangles covering the floor square.
@vertex
fn vs_floor(@builtin(vertex_index) i: u32) -> FloorOut {
    var corners = array<vec2<f32>, 6>(
        vec2<f32>(-1.0, -1.0), vec2<f32>(1.0, 1.0), vec2<f32>(1.0, -1.0),
        vec2<f32>(-1.0, -1.0), vec2<f32>(-1.0, 1.0), vec2<f32>(1.0, 1.0),
    );
    let c = corners[i] * frame.floor.y;
    var out: FloorOut;
    out.world = vec3<f32>(frame.floor_center.x + c.x, frame.floor.x, frame.floor_center.y + c.y);
    out.clip = frame.view_proj * vec4<f32>(out.world, 1.0);
    return out;
}

@fragment
fn fs_floor(in: FloorOut) -> @location(0) vec4<f32> {
    let cell = floor(in.world.xz / frame.floor.z);
    let odd = (i32(cell.x) + i32(cell.y)) & 1;
    let base = select(vec3<f32>(0.30, 0.31, 0.33), vec3<f32>(0.42, 0.43, 0.45), odd == 1);
    let lit = shade(base, vec3<f32>(0.0, 1.0, 0.0), in.world);
    let r = length(in.world.xz - frame.floor_center.xy) / frame.floor.y;
    return encode(mix(lit, frame.background.rgb, smoothstep(0.55, 1.0, r)));
}
