//! The renderer's pixels: the mesh where the camera puts it, the background
//! elsewhere, the floor below a body, the lit side brighter than the shadowed
//! one, a device-resident simulation drawn from its own buffer matching the
//! same state drawn from host memory. Skips without an adapter except under
//! `CI=true` (tests/common).

mod common;

use hooke::hooke_mesh::{Resolution, Shape};
use hooke::{ClothSpec, Cpu, IntegratorKind, Scene, Simulation, TetSpec};
use hooke_gpu::render::{BACKGROUND, OrbitCamera};
use hooke_gpu::{GpuSimulation, Positions, Renderer, SimOptions};

const W: u32 = 320;
const H: u32 = 240;

/// An RGBA8 frame.
struct Image {
    rgba: Vec<u8>,
    width: u32,
    height: u32,
}

impl Image {
    fn px(&self, x: u32, y: u32) -> [u8; 3] {
        let i = 4 * (y * self.width + x) as usize;
        [self.rgba[i], self.rgba[i + 1], self.rgba[i + 2]]
    }
    fn save(&self, name: &str) {
        if let Ok(dir) = std::env::var("HOOKE_RENDER_OUT") {
            let png = hooke_gpu::encode_png(&self.rgba, self.width, self.height).unwrap();
            std::fs::write(format!("{dir}/{name}.png"), png).unwrap();
        }
    }
}

/// sRGB8 of a linear value (what the sRGB target stores).
fn srgb8(linear: f32) -> u8 {
    let c = if linear <= 0.0031308 { 12.92 * linear } else { 1.055 * linear.powf(1.0 / 2.4) - 0.055 };
    (c * 255.0).round() as u8
}

fn is_background(p: [u8; 3]) -> bool {
    let bg = BACKGROUND.map(srgb8);
    p.iter().zip(bg).all(|(a, b)| a.abs_diff(b) <= 2)
}

/// The mesh's orange: red well above green, green above blue.
fn is_mesh(p: [u8; 3]) -> bool {
    let [r, g, b] = p.map(i32::from);
    r > 40 && r > g + 20 && g >= b
}

/// The floor's grey: channels close together, brighter than the background.
fn is_floor(p: [u8; 3]) -> bool {
    let [r, g, b] = p.map(i32::from);
    (r - b).abs() <= 12 && (r - g).abs() <= 12 && r > 40
}

fn render(renderer: &mut Renderer, scene: &Scene<f32>, pos: &hooke::Vec3s<f32>) -> Image {
    let rgba = renderer.render_to_rgba(scene, Positions::Host(pos), W, H).expect("render");
    Image { rgba, width: W, height: H }
}

/// Whether `p` is inside the convex polygon `poly` (either winding).
fn inside(poly: &[[f64; 2]], p: [f64; 2]) -> bool {
    let mut sign = 0.0;
    for k in 0..poly.len() {
        let (a, b) = (poly[k], poly[(k + 1) % poly.len()]);
        let cross = (b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0]);
        if cross * sign < 0.0 {
            return false;
        }
        if cross != 0.0 {
            sign = cross;
        }
    }
    true
}

/// `poly` scaled about its centroid by `s`.
fn scaled(poly: &[[f64; 2]], s: f64) -> Vec<[f64; 2]> {
    let n = poly.len() as f64;
    let c = [poly.iter().map(|p| p[0]).sum::<f64>() / n, poly.iter().map(|p| p[1]).sum::<f64>() / n];
    poly.iter().map(|p| [c[0] + s * (p[0] - c[0]), c[1] + s * (p[1] - c[1])]).collect()
}

/// The flat cloth (y = 0, the unit square in x and z) seen from `pitch` above the horizon.
fn flat_cloth_camera(pitch: f64) -> OrbitCamera {
    OrbitCamera {
        yaw: 0.3,
        pitch,
        distance: 2.2,
        target: [0.5, 0.0, 0.5],
        fov: OrbitCamera::DEFAULT_FOV,
        scene_radius: 0.75,
    }
}

#[test]
fn the_cloth_is_drawn_where_the_camera_puts_its_corners() {
    let Some(gpu) = common::gpu() else { return };
    let scene = ClothSpec::new(24, 24).build::<f32>().unwrap();
    let mut renderer = Renderer::new(&gpu).unwrap();
    renderer.camera = flat_cloth_camera(0.6);
    // The initial state is flat: corners (0,0,0), (1,0,0), (1,0,1), (0,0,1).
    let img = render(&mut renderer, &scene, &scene.initial.pos);
    img.save("cloth-top");
    let quad: Vec<[f64; 2]> = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 0.0, 1.0], [0.0, 0.0, 1.0]]
        .iter()
        .map(|&c| renderer.camera.project(c, W, H).expect("in front of the camera"))
        .collect();
    let (inner, outer) = (scaled(&quad, 0.9), scaled(&quad, 1.1));
    let (mut mesh_in, mut total_in, mut bg_out, mut total_out) = (0, 0, 0, 0);
    for y in 0..H {
        for x in 0..W {
            let p = [x as f64 + 0.5, y as f64 + 0.5];
            let c = img.px(x, y);
            if inside(&inner, p) {
                total_in += 1;
                mesh_in += is_mesh(c) as u32;
            } else if !inside(&outer, p) {
                total_out += 1;
                bg_out += is_background(c) as u32;
            }
        }
    }
    assert!(total_in > 2000, "the cloth covers a real part of the frame ({total_in} px)");
    assert_eq!(mesh_in, total_in, "every pixel well inside the projected cloth is mesh-coloured");
    assert_eq!(bg_out, total_out, "every pixel well outside it is background (no floor in this scene)");
    // The projected quad is where the camera's own math says: the target, the cloth's centre, is mid-frame.
    let centre = renderer.camera.project([0.5, 0.0, 0.5], W, H).unwrap();
    assert!((centre[0] - W as f64 / 2.0).abs() < 1.0 && (centre[1] - H as f64 / 2.0).abs() < 1.0, "{centre:?}");
    assert!(is_mesh(img.px(W / 2, H / 2)));
}

#[test]
fn the_lit_top_is_brighter_than_the_underside_seen_from_below() {
    let Some(gpu) = common::gpu() else { return };
    let scene = ClothSpec::new(24, 24).build::<f32>().unwrap();
    let mut renderer = Renderer::new(&gpu).unwrap();
    let mut mean_red = |pitch: f64, name: &str| {
        renderer.camera = flat_cloth_camera(pitch);
        let img = render(&mut renderer, &scene, &scene.initial.pos);
        img.save(name);
        let quad: Vec<[f64; 2]> = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 0.0, 1.0], [0.0, 0.0, 1.0]]
            .iter()
            .map(|&c| renderer.camera.project(c, W, H).unwrap())
            .collect();
        let inner = scaled(&quad, 0.8);
        let reds: Vec<f64> = (0..H)
            .flat_map(|y| (0..W).map(move |x| (x, y)))
            .filter(|&(x, y)| inside(&inner, [x as f64 + 0.5, y as f64 + 0.5]))
            .map(|(x, y)| img.px(x, y)[0] as f64)
            .collect();
        assert!(reds.len() > 1000, "{name}: {} px", reds.len());
        reds.iter().sum::<f64>() / reds.len() as f64
    };
    let top = mean_red(0.6, "cloth-top");
    let bottom = mean_red(-0.6, "cloth-bottom");
    // The light is above: the top is lit, the underside (a back face, shaded
    // with its normal flipped to face down) has only the fill light.
    assert!(top > 1.5 * bottom && bottom > 10.0, "top {top:.1}, bottom {bottom:.1}");
}

#[test]
fn a_body_stands_on_a_floor_that_shows_below_it() {
    let Some(gpu) = common::gpu() else { return };
    let scene = TetSpec::shape(Shape::Box, Resolution::Small).build::<f32>().unwrap();
    let floor = scene.model.floor.as_ref().expect("tet scenes have a floor").height as f64;
    let mut renderer = Renderer::new(&gpu).unwrap();
    renderer.reset_camera(&scene);
    let img = render(&mut renderer, &scene, &scene.initial.pos);
    img.save("box");
    // The body's nodes project into the frame, onto mesh-coloured pixels near their centroid.
    let pts: Vec<[f64; 2]> =
        (0..scene.initial.pos.len()).filter_map(|i| renderer.camera.project(scene.initial.pos.get(i), W, H)).collect();
    let n = pts.len() as f64;
    let c = [pts.iter().map(|p| p[0]).sum::<f64>() / n, pts.iter().map(|p| p[1]).sum::<f64>() / n];
    assert!(is_mesh(img.px(c[0] as u32, c[1] as u32)), "{:?} at {c:?}", img.px(c[0] as u32, c[1] as u32));
    // The floor point under the body's centre, straight below it on the frame: floor-coloured.
    let t = renderer.camera.target;
    let below = renderer.camera.project([t[0], floor, t[2] + 0.0], W, H).unwrap();
    let lowest = pts.iter().map(|p| p[1]).fold(0.0f64, f64::max);
    let probe_y = ((lowest + H as f64) / 2.0).min(H as f64 - 2.0) as u32;
    assert!(
        is_floor(img.px(c[0] as u32, probe_y)),
        "{:?} at ({}, {probe_y}), floor centre at {below:?}",
        img.px(c[0] as u32, probe_y),
        c[0]
    );
    // The top corners are background (the floor fades out before the frame's edge at this distance).
    assert!(is_background(img.px(1, 1)) && is_background(img.px(W - 2, 1)));
    let floor_px = (0..H).flat_map(|y| (0..W).map(move |x| (x, y))).filter(|&(x, y)| is_floor(img.px(x, y))).count();
    assert!(floor_px > (W * H / 20) as usize, "floor pixels: {floor_px}");
}

#[test]
fn a_gpu_simulation_draws_from_its_own_buffer_like_the_same_state_from_host_memory() {
    let Some(gpu) = common::gpu() else { return };
    let scene = ClothSpec::new(20, 20).build::<f32>().unwrap();
    let mut device = GpuSimulation::new(&gpu, &scene, IntegratorKind::Euler, SimOptions::default()).unwrap();
    device.run(2000).unwrap();
    let mut renderer = Renderer::new(&gpu).unwrap();
    renderer.reset_camera(&scene);
    let from_device = renderer.render_to_rgba(&scene, Positions::Device(device.position_buffer()), W, H).unwrap();
    let pos = device.positions().unwrap();
    let from_host = renderer.render_to_rgba(&scene, Positions::Host(&pos), W, H).unwrap();
    Image { rgba: from_device.clone(), width: W, height: H }.save("cloth-device");
    assert_eq!(from_device, from_host, "the same positions give the same pixels wherever they come from");
    // And it moved: the hanging cloth is not the flat one.
    let mut cpu = Simulation::new(scene.clone(), IntegratorKind::Euler, Box::new(Cpu::serial()), None).unwrap();
    let flat = renderer.render_to_rgba(&scene, Positions::Host(&cpu.state().pos), W, H).unwrap();
    assert_ne!(flat, from_host);
    cpu.run(2000).unwrap();
    let img = Image { rgba: from_host, width: W, height: H };
    let mesh = (0..H).flat_map(|y| (0..W).map(move |x| (x, y))).filter(|&(x, y)| is_mesh(img.px(x, y))).count();
    assert!(mesh > (W * H / 50) as usize, "mesh pixels: {mesh}");
}

#[test]
fn a_box_face_is_evenly_shaded_up_to_its_edges() {
    let Some(gpu) = common::gpu() else { return };
    let scene = TetSpec::shape(Shape::Box, Resolution::Small).build::<f32>().unwrap();
    let pos = &scene.initial.pos;
    let (lo, hi) = (0..pos.len()).fold(([f64::MAX; 3], [f64::MIN; 3]), |(lo, hi), i| {
        let p = pos.get(i);
        (std::array::from_fn(|c| lo[c].min(p[c])), std::array::from_fn(|c| hi[c].max(p[c])))
    });
    let mut renderer = Renderer::new(&gpu).unwrap();
    renderer.reset_camera(&scene);
    // Looking down at a corner: the top and the two side faces towards the camera show.
    (renderer.camera.yaw, renderer.camera.pitch) = (45f64.to_radians(), 35f64.to_radians());
    let img = render(&mut renderer, &scene, pos);
    img.save("box-corner");
    let faces = [
        ("top", [[lo[0], hi[1], lo[2]], [hi[0], hi[1], lo[2]], [hi[0], hi[1], hi[2]], [lo[0], hi[1], hi[2]]]),
        ("+x", [[hi[0], lo[1], lo[2]], [hi[0], hi[1], lo[2]], [hi[0], hi[1], hi[2]], [hi[0], lo[1], hi[2]]]),
        ("+z", [[lo[0], lo[1], hi[2]], [hi[0], lo[1], hi[2]], [hi[0], hi[1], hi[2]], [lo[0], hi[1], hi[2]]]),
    ];
    let mut means = Vec::new();
    for (name, corners) in faces {
        let quad: Vec<[f64; 2]> = corners.iter().map(|&c| renderer.camera.project(c, W, H).unwrap()).collect();
        // All of the face but a sliver along its outline, so the pixels next to each edge count.
        let inner = scaled(&quad, 0.96);
        let reds: Vec<u8> = (0..H)
            .flat_map(|y| (0..W).map(move |x| (x, y)))
            .filter(|&(x, y)| inside(&inner, [x as f64 + 0.5, y as f64 + 0.5]))
            .map(|(x, y)| img.px(x, y)[0])
            .collect();
        assert!(reds.len() > 500, "{name}: {} px", reds.len());
        let (min, max) = (reds.iter().min().unwrap(), reds.iter().max().unwrap());
        // A flat face has one normal: only the highlight, changing with the view direction, varies.
        assert!(max - min <= 4, "{name}: red from {min} to {max}");
        means.push(reds.iter().map(|&r| r as f64).sum::<f64>() / reds.len() as f64);
    }
    // And the faces differ from each other: the edges between them are sharp.
    assert!((means[0] - means[1]).abs() > 10.0 && (means[0] - means[2]).abs() > 10.0, "{means:?}");
}
