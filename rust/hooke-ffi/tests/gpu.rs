//! The GPU backends through the exported API: every integrator on `gpu` and
//! `gpu-hybrid`, hot-swaps between CPU and GPU that keep the state, the
//! implicit/gpu and projective/gpu-hybrid pairs refused by name, projective
//! on `gpu` as far as the device runs it, and `gpu` reporting energy, touches,
//! resets and blow-ups as `serial` does. Skips with a message where no adapter
//! exists, except under `CI=true`, where a missing adapter fails.

use hooke_ffi::{
    Backend, GlobalSolve, HookeError, Integrator, ModelKind, Renderer, SceneConfig, Simulation, available_backends,
};

fn config(model: ModelKind, resolution: &str, integrator: Integrator, backend: Backend) -> SceneConfig {
    SceneConfig { threads: Some(2), ..SceneConfig::new(model, resolution, integrator, backend) }
}

fn floats(bytes: &[u8]) -> Vec<f32> {
    bytes.chunks_exact(4).map(|b| f32::from_le_bytes(b.try_into().unwrap())).collect()
}

/// Whether the GPU backends are listed; under `CI=true` they must be.
fn have_gpu() -> bool {
    let have = available_backends().contains(&Backend::Gpu);
    if !have {
        let why = Simulation::new(config(ModelKind::Cloth, "4x4", Integrator::Euler, Backend::Gpu)).err();
        if std::env::var("CI").is_ok_and(|v| v == "true") {
            panic!("CI=true and no GPU adapter: {why:?}");
        }
        eprintln!("skipping GPU FFI test: {why:?}");
    }
    have
}

#[test]
fn every_integrator_runs_on_both_gpu_backends_and_matches_serial() {
    if !have_gpu() {
        return;
    }
    for integrator in
        [Integrator::Euler, Integrator::Midpoint, Integrator::Rk4, Integrator::Verlet, Integrator::Implicit]
    {
        let serial = Simulation::new(config(ModelKind::Cloth, "16x16", integrator, Backend::Serial)).unwrap();
        serial.step(5).unwrap();
        let want = floats(&serial.positions_bytes());
        for backend in [Backend::Gpu, Backend::GpuHybrid] {
            let made = Simulation::new(config(ModelKind::Cloth, "16x16", integrator, backend));
            if integrator == Integrator::Implicit && backend == Backend::Gpu {
                match made {
                    Err(HookeError::InvalidConfig { reason }) => {
                        assert!(reason.contains("implicit") && reason.contains("gpu"), "{reason}")
                    }
                    other => panic!("implicit on gpu: {:?}", other.map(|_| ())),
                }
                continue;
            }
            let sim = made.unwrap_or_else(|e| panic!("{integrator:?} {backend:?}: {e}"));
            let r = sim.step(5).unwrap();
            assert!(r.steps > 0 && r.total_ms > 0.0 && r.energy.is_finite(), "{backend:?}: {r:?}");
            if backend == Backend::Gpu {
                assert!(r.force_ms.is_nan() && r.integrate_ms.is_nan(), "the device does not split: {r:?}");
            }
            let got = floats(&sim.positions_bytes());
            let worst = got.iter().zip(&want).map(|(a, b)| (a - b).abs()).fold(0.0f32, f32::max);
            assert!(worst < 1e-4, "{integrator:?} {backend:?}: off by {worst} m");
        }
    }
}

#[test]
fn hot_swaps_between_cpu_and_gpu_keep_the_state() {
    if !have_gpu() {
        return;
    }
    let sim = Simulation::new(config(ModelKind::Box, "small", Integrator::Verlet, Backend::Serial)).unwrap();
    sim.step(3).unwrap();
    for backend in [Backend::Gpu, Backend::Threads, Backend::GpuHybrid, Backend::Gpu, Backend::Serial] {
        let before = sim.positions_bytes();
        let time = sim.step(0).unwrap().sim_time;
        sim.set_backend(backend).unwrap();
        assert_eq!(before, sim.positions_bytes(), "{backend:?}");
        assert_eq!(time, sim.step(0).unwrap().sim_time, "{backend:?}");
        let r = sim.step(2).unwrap();
        assert!(r.sim_time > time && floats(&sim.positions_bytes()).iter().all(|p| p.is_finite()), "{backend:?}");
    }
    // On gpu: implicit is refused and nothing changes; changes and pokes still apply.
    sim.set_backend(Backend::Gpu).unwrap();
    assert!(matches!(sim.set_integrator(Integrator::Implicit), Err(HookeError::InvalidConfig { .. })));
    assert_eq!(sim.config().integrator, Integrator::Verlet);
    sim.set_integrator(Integrator::Rk4).unwrap();
    sim.set_dt(Some(1e-4)).unwrap();
    sim.set_drag(0.1).unwrap();
    let before = sim.positions_bytes();
    assert!(sim.poke(0.0, 0.5, 0.0, 10.0, 0.0, 1e-3, 0.0).unwrap() > 0);
    assert_eq!(before, sim.positions_bytes(), "a poke changes velocities only");
    sim.step(1).unwrap();
    sim.reset().unwrap();
    assert_eq!(sim.step(0).unwrap().sim_time, 0.0);
    let fresh = Simulation::new(config(ModelKind::Box, "small", Integrator::Rk4, Backend::Serial)).unwrap();
    assert_eq!(fresh.positions_bytes(), sim.positions_bytes());
    sim.set_backend(Backend::Serial).unwrap();
    assert!(matches!(sim.set_integrator(Integrator::Implicit), Ok(())));
    assert!(matches!(sim.set_backend(Backend::Gpu), Err(HookeError::InvalidConfig { .. })));
    assert_eq!(sim.config().backend, Backend::Serial);
}

#[test]
fn a_blow_up_on_gpu_is_unstable_with_a_suggestion() {
    if !have_gpu() {
        return;
    }
    let mut c = config(ModelKind::Cloth, "30x30", Integrator::Euler, Backend::Gpu);
    c.dt = Some(0.01);
    let sim = Simulation::new(c).unwrap();
    let err = (0..100).find_map(|_| sim.step(1).err());
    match err {
        Some(HookeError::Unstable { step, suggested_dt, .. }) => assert!(step > 0 && suggested_dt < 0.01),
        other => panic!("expected Unstable, got {other:?}"),
    }
}

/// (width, height, RGBA8) of PNG bytes.
fn decode_png(bytes: &[u8]) -> (u32, u32, Vec<u8>) {
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "PNG signature");
    let mut reader = png::Decoder::new(std::io::Cursor::new(bytes)).read_info().expect("PNG header");
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).expect("PNG data");
    buf.truncate(info.buffer_size());
    (info.width, info.height, buf)
}

fn is_mesh(p: &[u8]) -> bool {
    let (r, g, b) = (p[0] as i32, p[1] as i32, p[2] as i32);
    r > 40 && r > g + 20 && g >= b
}

#[test]
fn the_renderer_draws_cpu_and_gpu_simulations_offscreen_and_picks_the_body() {
    if !have_gpu() {
        return;
    }
    let renderer = Renderer::new().unwrap();
    // No surface on Linux: the attach calls are typed refusals, render() draws nothing.
    for r in [renderer.attach_android_window(0x1000, 64, 64), renderer.attach_metal_layer(0x1000, 64, 64)] {
        match r {
            Err(HookeError::InvalidConfig { reason }) => assert!(reason.contains("not on this platform"), "{reason}"),
            other => panic!("{other:?}"),
        }
    }
    renderer.resize(64, 64).unwrap();
    assert!(matches!(renderer.resize(0, 64), Err(HookeError::InvalidConfig { .. })));
    renderer.detach();
    let mut frames = Vec::new();
    for backend in [Backend::Serial, Backend::Gpu, Backend::GpuHybrid] {
        let sim = Simulation::new(config(ModelKind::Sphere, "small", Integrator::Verlet, backend)).unwrap();
        sim.step(10).unwrap();
        assert_eq!(renderer.render(sim.clone()).unwrap(), 0.0, "no surface: nothing drawn");
        let png = renderer.render_png(sim.clone(), 160, 120).unwrap();
        let (w, h, rgba) = decode_png(&png);
        assert_eq!((w, h), (160, 120));
        let mesh = rgba.chunks_exact(4).filter(|p| is_mesh(p)).count();
        assert!(mesh > 300, "{backend:?}: {mesh} mesh pixels");
        // The sphere is the target: a touch mid-frame picks a point on it, a corner misses.
        let hit = renderer.pick(sim.clone(), 80.0, 60.0).unwrap_or_else(|| panic!("{backend:?}: missed the sphere"));
        assert!(sim.poke(hit.x, hit.y, hit.z, 0.05, 0.0, 1e-3, 0.0).unwrap() > 0);
        assert_eq!(renderer.pick(sim.clone(), 1.0, 1.0), None);
        assert!(renderer.render_offscreen(sim.clone(), 160, 120).unwrap() > 0.0);
        frames.push(rgba);
        sim.reset().unwrap();
    }
    // The same steps and the same camera: the same picture, wherever the positions lived (f32 round-off aside).
    let differ = frames[0].chunks_exact(4).zip(frames[1].chunks_exact(4)).filter(|(a, b)| a != b).count();
    assert!(differ < 160 * 120 / 50, "serial vs gpu: {differ} pixels differ");
    // The camera moves and comes back.
    let pose = renderer.camera();
    renderer.orbit(0.3, -0.2);
    renderer.zoom(0.5);
    let moved = renderer.camera();
    assert!((moved.distance - 0.5 * pose.distance).abs() < 1e-9 && moved.pitch < pose.pitch);
    renderer.orbit(f64::NAN, f64::INFINITY);
    renderer.zoom(-1.0);
    assert_eq!(renderer.camera(), moved, "non-finite moves are ignored");
    renderer.reset_camera();
    let sim = Simulation::new(config(ModelKind::Sphere, "small", Integrator::Verlet, Backend::Serial)).unwrap();
    renderer.render_png(sim, 16, 16).unwrap();
    assert_eq!(renderer.camera(), pose);
    assert!(matches!(
        renderer.render_png(
            Simulation::new(config(ModelKind::Cloth, "4x4", Integrator::Euler, Backend::Serial)).unwrap(),
            0,
            10
        ),
        Err(HookeError::InvalidConfig { .. })
    ));
}

/// The reason of an `InvalidConfig`, failing on anything else.
fn invalid<T>(r: Result<T, HookeError>) -> String {
    match r {
        Err(HookeError::InvalidConfig { reason }) => reason,
        Err(other) => panic!("expected InvalidConfig, got {other:?}"),
        Ok(_) => panic!("expected InvalidConfig, got Ok"),
    }
}

#[test]
fn projective_runs_on_gpu_where_the_device_has_its_solve_and_never_on_gpu_hybrid() {
    if !have_gpu() {
        return;
    }
    let cloth = |backend| config(ModelKind::Cloth, "16x16", Integrator::Projective, backend);
    let reason = invalid(Simulation::new(cloth(Backend::GpuHybrid)));
    assert!(reason.contains("projective") && reason.contains("gpu-hybrid"), "{reason}");
    // Every projective setting is handed to the device, which names what it cannot run
    // (the direct solve needs a factor: never on the device).
    let reason = invalid(Simulation::new(cloth(Backend::Gpu)));
    assert!(reason.contains("projective") && reason.contains("direct") && reason.contains("gpu"), "{reason}");
    let chebyshev =
        SceneConfig { global_solve: Some(GlobalSolve::Chebyshev), iterations: Some(4), ..cloth(Backend::Gpu) };
    match Simulation::new(chebyshev.clone()) {
        Ok(sim) => {
            let r = sim.step(2).unwrap();
            assert!(r.steps == 2 && r.realtime_factor > 0.0, "{r:?}");
            let serial = Simulation::new(SceneConfig { backend: Backend::Serial, ..chebyshev }).unwrap();
            serial.step(2).unwrap();
            let (got, want) = (floats(&sim.positions_bytes()), floats(&serial.positions_bytes()));
            let worst = got.iter().zip(&want).map(|(a, b)| (a - b).abs()).fold(0.0f32, f32::max);
            assert!(worst < 1e-3, "projective chebyshev on gpu is off serial by {worst} m");
        }
        Err(HookeError::InvalidConfig { reason }) => {
            assert!(reason.contains("projective") && reason.contains("chebyshev") && reason.contains("gpu"), "{reason}")
        }
        Err(other) => panic!("projective chebyshev on gpu: {other:?}"),
    }
    // Swaps into a refused pair keep what runs.
    let sim = Simulation::new(config(ModelKind::Cloth, "16x16", Integrator::Euler, Backend::GpuHybrid)).unwrap();
    sim.step(1).unwrap();
    let before = sim.positions_bytes();
    assert!(invalid(sim.set_integrator(Integrator::Projective)).contains("gpu-hybrid"));
    assert_eq!((sim.config().integrator, sim.positions_bytes()), (Integrator::Euler, before));
    sim.set_backend(Backend::Serial).unwrap();
    sim.set_integrator(Integrator::Projective).unwrap();
    assert!(invalid(sim.set_backend(Backend::GpuHybrid)).contains("projective"));
    assert!(invalid(sim.set_backend(Backend::Gpu)).contains("direct"));
    assert_eq!(sim.config().backend, Backend::Serial);
    assert!(sim.step(1).unwrap().iterations > 0);
}

#[test]
fn gpu_reports_energy_touches_resets_and_blow_ups_as_serial_does() {
    if !have_gpu() {
        return;
    }
    let make = |backend| Simulation::new(config(ModelKind::Cloth, "12x12", Integrator::Verlet, backend)).unwrap();
    let (serial, gpu) = (make(Backend::Serial), make(Backend::Gpu));
    assert_eq!(gpu.dt(), serial.dt(), "the same auto step");
    let rest = floats(&serial.positions_bytes());
    // The energy's terms, not its total, set the tolerance: falling from rest
    // the kinetic and gravitational terms cancel and the total sits near 0 J.
    // Their size is the weight times the mean drop (144 nodes of 0.1 h² kg).
    let weight = 144.0 * 0.1 / (11.0f64 * 11.0) * 9.81;
    let terms = |b: &Simulation| {
        let y = floats(&b.positions_bytes());
        let drop = y.iter().zip(&rest).skip(1).step_by(3).map(|(p, q)| f64::from((p - q).abs())).sum::<f64>();
        2.0 * weight * drop / 144.0
    };
    let close = |what: &str, a: &Simulation, b: &Simulation| {
        let (ra, rb) = (a.step(0).unwrap(), b.step(0).unwrap());
        assert_eq!(ra.sim_time, rb.sim_time, "{what}");
        let scale = rb.energy.abs() + terms(b);
        assert!(
            (ra.energy - rb.energy).abs() <= 1e-4 * scale,
            "{what}: {} vs {} J (terms about {scale} J)",
            ra.energy,
            rb.energy
        );
        let worst = floats(&a.positions_bytes())
            .iter()
            .zip(&floats(&b.positions_bytes()))
            .map(|(x, y)| (x - y).abs())
            .fold(0.0f32, f32::max);
        assert!(worst < 1e-4, "{what}: off by {worst} m");
    };
    for sim in [&serial, &gpu] {
        sim.step(3).unwrap();
    }
    close("three frames", &gpu, &serial);
    let moved = [&serial, &gpu].map(|sim| sim.poke(0.0, 0.0, 0.0, 0.3, 0.0, 2e-3, 1e-3).unwrap());
    assert!(moved[0] > 0 && moved[0] == moved[1], "the same nodes within 0.3 m: {moved:?}");
    for sim in [&serial, &gpu] {
        sim.step(2).unwrap();
    }
    close("after a touch", &gpu, &serial);
    for sim in [&serial, &gpu] {
        sim.set_dt(Some(1e-3)).unwrap();
        sim.set_gravity(0.0, -5.0, 0.0).unwrap();
        sim.step(2).unwrap();
    }
    close("at a fixed step under weaker gravity", &gpu, &serial);
    for sim in [&serial, &gpu] {
        sim.reset().unwrap();
    }
    assert_eq!(gpu.positions_bytes(), serial.positions_bytes(), "a reset returns to the same initial state");
    // Too large a step: both report the blow-up typed, with the same smaller step to try.
    let unstable = |backend| {
        let sim = Simulation::new(SceneConfig {
            dt: Some(0.01),
            ..config(ModelKind::Cloth, "30x30", Integrator::Euler, backend)
        })
        .unwrap();
        match (0..100).find_map(|_| sim.step(1).err()) {
            Some(HookeError::Unstable { suggested_dt, .. }) => suggested_dt,
            other => panic!("{backend:?}: expected Unstable, got {other:?}"),
        }
    };
    let suggested = unstable(Backend::Gpu);
    assert!(suggested < 0.9 * 0.01, "{suggested}");
    assert_eq!(suggested, unstable(Backend::Serial), "the same suggestion as the CPU simulation's");
}
