//! The exported API from Rust: the same promises the Kotlin and Swift tests check.

use std::sync::Arc;

use hooke_ffi::{
    Backend, GlobalSolve, HookeError, Integrator, ModelKind, SceneConfig, Scheme, Simulation, Vector3,
    available_backends,
};

fn config(model: ModelKind, resolution: &str) -> SceneConfig {
    SceneConfig::new(model, resolution, Integrator::Euler, Backend::Serial)
}

fn floats(bytes: &[u8]) -> Vec<f32> {
    bytes.chunks_exact(4).map(|b| f32::from_le_bytes(b.try_into().unwrap())).collect()
}

#[test]
fn every_model_steps_and_its_bytes_decode() {
    for (model, res) in [
        (ModelKind::Cloth, "12x10"),
        (ModelKind::Box, "small"),
        (ModelKind::Sphere, "small"),
        (ModelKind::Torus, "small"),
        (ModelKind::Drop, "400"),
    ] {
        let sim = Simulation::new(config(model, res)).unwrap();
        assert_eq!(sim.config().resolution, res);
        let r = sim.step(2).unwrap();
        assert!(r.steps > 0 && r.sim_time > 0.0 && r.energy.is_finite(), "{model:?}: {r:?}");
        let n = sim.node_count() as usize;
        let pos = floats(&sim.positions_bytes());
        assert_eq!(pos.len(), 3 * n, "{model:?}");
        assert!(pos.iter().all(|p| p.is_finite()));
        let tri = sim.triangle_indices_bytes();
        assert_eq!(tri.len(), 12 * sim.triangle_count() as usize);
        assert!(sim.triangle_count() > 0);
        assert!(tri.chunks_exact(4).all(|b| (u32::from_le_bytes(b.try_into().unwrap()) as usize) < n));
    }
}

#[test]
fn an_empty_resolution_is_the_models_default() {
    for (model, default) in
        [(ModelKind::Cloth, "50x50"), (ModelKind::Box, "small"), (ModelKind::Torus, "small"), (ModelKind::Drop, "3858")]
    {
        let sim = Simulation::new(config(model, "")).unwrap();
        assert_eq!(sim.config().resolution, default);
    }
}

#[test]
fn a_frame_advances_the_frame_time_in_steps_of_dt() {
    let sim = Simulation::new(SceneConfig { dt: Some(1e-3), ..config(ModelKind::Cloth, "10x10") }).unwrap();
    let mut steps = 0;
    for _ in 0..6 {
        steps += sim.step(1).unwrap().steps;
    }
    // 6 frames of 1/60 s = 0.1 s = 100 steps of 1 ms, split 17/16/17/...
    assert_eq!(steps, 100);
    let r = sim.step(0).unwrap();
    assert_eq!(r.steps, 0);
    assert!(r.energy.is_finite());
    sim.set_report_energy(false);
    assert!(sim.step(1).unwrap().energy.is_nan());
    assert!((r.sim_time - 0.1).abs() < 1e-6, "{}", r.sim_time); // dt is stored in f32
}

#[test]
fn swaps_keep_the_state() {
    let sim = Simulation::new(config(ModelKind::Cloth, "16x16")).unwrap();
    sim.step(3).unwrap();
    let mut before = sim.positions_bytes();
    for b in available_backends() {
        sim.set_backend(b).unwrap();
        assert!(sim.positions_bytes() == before, "{b:?} moved the nodes");
        sim.step(1).unwrap();
        before = sim.positions_bytes();
    }
    // Projective does not run on gpu-hybrid, the last one listed where a GPU is.
    sim.set_backend(Backend::Serial).unwrap();
    for i in [
        Integrator::Midpoint,
        Integrator::Rk4,
        Integrator::Verlet,
        Integrator::Implicit,
        Integrator::Projective,
        Integrator::Euler,
    ] {
        sim.set_integrator(i).unwrap();
        assert!(sim.positions_bytes() == before, "{i:?} moved the nodes");
        sim.step(1).unwrap();
        before = sim.positions_bytes();
    }
    assert_eq!(sim.config().integrator, Integrator::Euler);
    sim.reset().unwrap();
    let initial = Simulation::new(config(ModelKind::Cloth, "16x16")).unwrap().positions_bytes();
    assert!(sim.positions_bytes() == initial, "reset returns to the initial state");
}

#[test]
fn parameter_changes_keep_the_state() {
    let sim = Simulation::new(config(ModelKind::Box, "small")).unwrap();
    sim.step(2).unwrap();
    let before = sim.positions_bytes();
    sim.set_stiffness_scale(2.0).unwrap();
    sim.set_damping(2e-3).unwrap();
    sim.set_drag(0.1).unwrap();
    sim.set_gravity(0.0, -1.62, 0.0).unwrap();
    assert!(sim.positions_bytes() == before, "a parameter change moved the nodes");
    let c = sim.config();
    assert_eq!(c.stiffness, Some(4.0e4));
    assert_eq!(c.gravity, Some(Vector3 { x: 0.0, y: -1.62, z: 0.0 }));
    sim.step(2).unwrap();
    for bad in [f64::NAN, -1.0, f64::INFINITY] {
        assert!(matches!(sim.set_damping(bad), Err(HookeError::InvalidConfig { .. })), "{bad}");
        assert!(matches!(sim.set_stiffness_scale(bad), Err(HookeError::InvalidConfig { .. })), "{bad}");
        assert!(matches!(sim.set_drag(bad), Err(HookeError::InvalidConfig { .. })), "{bad}");
    }
    assert!(matches!(sim.set_gravity(f64::NAN, 0.0, 0.0), Err(HookeError::InvalidConfig { .. })));
    assert_eq!(sim.config(), c, "a refused change changes nothing");
}

#[test]
fn a_poke_adds_its_impulse_as_momentum() {
    let sim = Simulation::new(SceneConfig {
        gravity: Some(Vector3 { x: 0.0, y: 0.0, z: 0.0 }),
        ..config(ModelKind::Cloth, "20x20")
    })
    .unwrap();
    assert_eq!(sim.poke(0.5, 0.0, 0.5, 1e-6, 0.0, 1.0, 0.0).unwrap(), 0, "nothing that close but a node");
    let moved = sim.poke(0.5, 0.0, 0.5, 0.2, 0.0, 1e-3, 0.0).unwrap();
    assert!(moved > 10, "{moved}");
    let e = sim.step(1).unwrap().energy;
    assert!(e > 0.0, "the impulse adds kinetic energy: {e}");
    assert!(matches!(sim.poke(f64::NAN, 0.0, 0.0, 0.1, 0.0, 0.0, 0.0), Err(HookeError::InvalidConfig { .. })));
    assert!(matches!(sim.poke(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0), Err(HookeError::InvalidConfig { .. })));
}

#[test]
fn hostile_configs_are_typed_errors() {
    let cloth = || config(ModelKind::Cloth, "10x10");
    let bad: Vec<SceneConfig> = vec![
        config(ModelKind::Cloth, "0x0"),
        config(ModelKind::Cloth, "1x50"),
        config(ModelKind::Cloth, "-5x5"),
        config(ModelKind::Cloth, "nanxnan"),
        config(ModelKind::Cloth, "99999999x99999999"),
        config(ModelKind::Cloth, "100000x100000"),
        config(ModelKind::Cloth, "18446744073709551616x2"),
        config(ModelKind::Box, "huge"),
        config(ModelKind::Sphere, "0"),
        config(ModelKind::Drop, "0"),
        config(ModelKind::Drop, "-1"),
        config(ModelKind::Drop, "999999999999"),
        SceneConfig { stiffness: Some(f64::NAN), ..cloth() },
        SceneConfig { stiffness: Some(-50.0), ..cloth() },
        SceneConfig { stiffness: Some(0.0), ..cloth() },
        SceneConfig { stiffness: Some(1e30), ..cloth() },
        SceneConfig { stiffness: Some(f64::NAN), ..config(ModelKind::Torus, "small") },
        SceneConfig { damping: Some(-1.0), ..cloth() },
        SceneConfig { density: Some(0.0), ..cloth() },
        SceneConfig { density: Some(f64::NAN), ..config(ModelKind::Box, "small") },
        SceneConfig { drag: Some(f64::INFINITY), ..cloth() },
        SceneConfig { gravity: Some(Vector3 { x: 0.0, y: f64::NAN, z: 0.0 }), ..config(ModelKind::Box, "small") },
        SceneConfig { dt: Some(-1e-3), ..cloth() },
        SceneConfig { dt: Some(0.0), ..cloth() },
        SceneConfig { dt: Some(f64::NAN), ..cloth() },
        SceneConfig { dt: Some(1e-300), ..cloth() },
        SceneConfig { dt: Some(1e-12), ..cloth() },
        SceneConfig { frame_time: Some(0.0), ..cloth() },
        SceneConfig { frame_time: Some(f64::INFINITY), ..cloth() },
        SceneConfig { frame_time: Some(-1.0 / 60.0), ..cloth() },
        SceneConfig { backend: Backend::Threads, threads: Some(0), ..cloth() },
        SceneConfig { backend: Backend::PaperMutex, threads: Some(100_000), ..cloth() },
        SceneConfig { iterations: Some(0), ..cloth() },
        SceneConfig { integrator: Integrator::Projective, iterations: Some(100_001), ..cloth() },
        SceneConfig {
            integrator: Integrator::Projective,
            global_solve: Some(GlobalSolve::Multigrid),
            ..config(ModelKind::Box, "small")
        },
    ];
    for c in bad {
        match Simulation::new(c.clone()) {
            Err(HookeError::InvalidConfig { reason }) => assert!(!reason.is_empty()),
            Err(other) => panic!("{c:?}: expected InvalidConfig, got {other:?}"),
            Ok(_) => panic!("{c:?}: accepted"),
        }
    }
    // Without an adapter the GPU backends are a typed refusal (tests/gpu.rs runs them with one).
    let gpu_listed = available_backends().contains(&Backend::Gpu);
    for b in [Backend::Gpu, Backend::GpuHybrid] {
        let r = Simulation::new(SceneConfig { backend: b, ..cloth() });
        assert_eq!(r.is_ok(), gpu_listed, "{b:?}");
        assert!(gpu_listed || matches!(r, Err(HookeError::GpuUnavailable { .. })), "{b:?}");
    }
    let sim = Simulation::new(cloth()).unwrap();
    for dt in [Some(-1.0), Some(f64::NAN), Some(1e-12)] {
        assert!(matches!(sim.set_dt(dt), Err(HookeError::InvalidConfig { .. })), "{dt:?}");
    }
    assert!(gpu_listed || matches!(sim.set_backend(Backend::Gpu), Err(HookeError::GpuUnavailable { .. })));
    assert!(matches!(sim.step(u32::MAX), Err(HookeError::InvalidConfig { .. })));
    sim.step(1).unwrap();
}

#[test]
fn too_large_a_fixed_step_is_unstable_with_a_smaller_suggestion() {
    let sim = Simulation::new(SceneConfig { dt: Some(0.01), ..config(ModelKind::Cloth, "30x30") }).unwrap();
    let err = (0..100).find_map(|_| sim.step(1).err()).expect("blows up");
    match err {
        HookeError::Unstable { step, suggested_dt, .. } => assert!(step > 0 && suggested_dt < 0.01),
        other => panic!("expected Unstable, got {other:?}"),
    }
    sim.reset().unwrap();
    sim.set_dt(None).unwrap();
    sim.step(5).unwrap();
}

#[test]
fn two_threads_share_one_simulation() {
    let sim = Simulation::new(config(ModelKind::Cloth, "20x20")).unwrap();
    let threads: Vec<_> = (0..2)
        .map(|t| {
            let sim = Arc::clone(&sim);
            std::thread::spawn(move || {
                for _ in 0..20 {
                    sim.step(1).unwrap();
                    assert_eq!(sim.positions_bytes().len(), 12 * 400);
                    if t == 1 {
                        sim.set_backend(Backend::Threads).unwrap();
                        sim.set_backend(Backend::Serial).unwrap();
                    }
                }
            })
        })
        .collect();
    for t in threads {
        t.join().unwrap();
    }
    let r = sim.step(0).unwrap();
    assert!((r.sim_time - 40.0 / 60.0).abs() < 1e-3, "{}", r.sim_time);
}

fn projective(model: ModelKind, resolution: &str) -> SceneConfig {
    SceneConfig::new(model, resolution, Integrator::Projective, Backend::Serial)
}

fn invalid_reason<T>(r: Result<T, HookeError>) -> String {
    match r {
        Err(HookeError::InvalidConfig { reason }) => reason,
        Err(other) => panic!("expected InvalidConfig, got {other:?}"),
        Ok(_) => panic!("expected InvalidConfig, got Ok"),
    }
}

#[test]
fn projective_steps_a_display_frame_and_reports_its_iterations() {
    let sim = Simulation::new(projective(ModelKind::Cloth, "20x20")).unwrap();
    // Auto dt: one 60 Hz frame (stored in f32).
    assert!((sim.dt() - 1.0 / 60.0).abs() < 1e-8, "{}", sim.dt());
    let r = sim.step(3).unwrap();
    assert_eq!(r.steps, 3);
    assert_eq!(
        (r.iterations, r.linear_iterations),
        (20, 0),
        "the default: TR-BDF2, 10 iterations a stage, direct solve"
    );
    // Simulated seconds per wall second over the stepping: steps x dt / (steps x total_ms).
    let expected = r.dt / (r.total_ms * 1e-3);
    assert!(r.realtime_factor > 0.0 && (r.realtime_factor / expected - 1.0).abs() < 1e-9, "{r:?}");
    assert!(floats(&sim.positions_bytes()).iter().all(|p| p.is_finite()));
    let idle = sim.step(0).unwrap();
    assert_eq!((idle.steps, idle.realtime_factor), (0, 0.0));
    // Chebyshev counts its linear sweeps; an explicit integrator has no iterations.
    sim.set_projective(Some(Scheme::Midpoint), Some(GlobalSolve::Chebyshev), Some(4), None).unwrap();
    let r = sim.step(1).unwrap();
    assert!(r.iterations == 4 && r.linear_iterations > 0, "{r:?}");
    sim.set_integrator(Integrator::Euler).unwrap();
    let r = sim.step(1).unwrap();
    assert!(r.steps > 1 && r.iterations == 0 && r.linear_iterations == 0 && r.realtime_factor > 0.0, "{r:?}");
}

#[test]
fn every_scheme_and_solve_runs_where_the_scene_allows_it() {
    for scheme in [Scheme::BackwardEuler, Scheme::Bdf2, Scheme::Midpoint, Scheme::TrBdf2] {
        // TR-BDF2 iterates twice a step, once a stage.
        let stages = if scheme == Scheme::TrBdf2 { 2 } else { 1 };
        for solve in [GlobalSolve::Direct, GlobalSolve::Chebyshev, GlobalSolve::Multigrid] {
            for (model, res) in [(ModelKind::Cloth, "17x17"), (ModelKind::Sphere, "small")] {
                let c = SceneConfig {
                    scheme: Some(scheme),
                    global_solve: Some(solve),
                    iterations: Some(3),
                    anderson: Some(false),
                    ..projective(model, res)
                };
                let what = format!("{scheme:?} {solve:?} {model:?}");
                if solve == GlobalSolve::Multigrid && model != ModelKind::Cloth {
                    let reason = invalid_reason(Simulation::new(c));
                    assert!(reason.contains("global_solve") && reason.contains("multigrid"), "{what}: {reason}");
                    continue;
                }
                let sim = Simulation::new(c).unwrap_or_else(|e| panic!("{what}: {e}"));
                let r = sim.step(2).unwrap();
                assert!(r.steps == 2 && r.iterations == 3 * stages && r.energy.is_finite(), "{what}: {r:?}");
                assert!(floats(&sim.positions_bytes()).iter().all(|p| p.is_finite()), "{what}");
                let c = sim.config();
                assert_eq!(
                    (c.scheme, c.global_solve, c.iterations, c.anderson),
                    (Some(scheme), Some(solve), Some(3), Some(false))
                );
            }
        }
    }
}

#[test]
fn hot_swaps_to_and_from_projective_keep_the_state() {
    let sim = Simulation::new(config(ModelKind::Box, "small")).unwrap();
    sim.step(5).unwrap();
    let before = sim.positions_bytes();
    let time = sim.step(0).unwrap().sim_time;
    sim.set_integrator(Integrator::Projective).unwrap();
    assert_eq!(before, sim.positions_bytes());
    assert_eq!(time, sim.step(0).unwrap().sim_time);
    assert!((sim.dt() - 1.0 / 60.0).abs() < 1e-8, "auto dt is chosen again: {}", sim.dt());
    let r = sim.step(2).unwrap();
    assert!(r.steps == 2 && r.iterations == 20 && r.sim_time > time, "{r:?}");
    // New settings swap at once under projective, keeping the state.
    let before = sim.positions_bytes();
    sim.set_projective(Some(Scheme::BackwardEuler), Some(GlobalSolve::Chebyshev), Some(7), Some(false)).unwrap();
    assert_eq!(before, sim.positions_bytes());
    assert_eq!(sim.step(1).unwrap().iterations, 7);
    // Refused settings change nothing.
    let kept = sim.config();
    let reason = invalid_reason(sim.set_projective(None, Some(GlobalSolve::Multigrid), None, None));
    assert!(reason.contains("global_solve"), "{reason}");
    let reason = invalid_reason(sim.set_projective(None, None, Some(0), None));
    assert!(reason.contains("iterations"), "{reason}");
    assert_eq!(sim.config(), kept);
    assert_eq!(sim.step(1).unwrap().iterations, 7);
    // Back to an explicit integrator: the state is kept and the settings wait for the next swap.
    let before = sim.positions_bytes();
    sim.set_integrator(Integrator::Verlet).unwrap();
    assert_eq!(before, sim.positions_bytes());
    assert!(sim.dt() < 0.01, "verlet's auto dt: {}", sim.dt());
    sim.set_projective(None, None, Some(2), None).unwrap();
    assert_eq!(sim.config().integrator, Integrator::Verlet);
    assert_eq!(sim.step(1).unwrap().iterations, 0);
    sim.set_integrator(Integrator::Projective).unwrap();
    // The default scheme, TR-BDF2: 2 iterations in each of its two stages.
    assert_eq!(sim.step(1).unwrap().iterations, 4);
    // Defaults (null) again: TR-BDF2, direct, 10 a stage.
    sim.set_projective(None, None, None, None).unwrap();
    let r = sim.step(1).unwrap();
    assert_eq!((r.iterations, r.linear_iterations), (20, 0));
}

#[test]
fn projective_on_gpu_hybrid_is_refused_by_name() {
    if !available_backends().contains(&Backend::GpuHybrid) {
        // Without an adapter the backend itself is refused first (tests/gpu.rs runs the pair on one).
        let r = Simulation::new(SceneConfig { backend: Backend::GpuHybrid, ..projective(ModelKind::Cloth, "8x8") });
        assert!(matches!(r, Err(HookeError::GpuUnavailable { .. })), "{:?}", r.err());
        return;
    }
    let r = Simulation::new(SceneConfig { backend: Backend::GpuHybrid, ..projective(ModelKind::Cloth, "8x8") });
    let reason = invalid_reason(r);
    assert!(reason.contains("projective") && reason.contains("gpu-hybrid"), "{reason}");
}
