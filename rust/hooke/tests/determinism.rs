//! Serial and threaded runs, every layout and every SIMD level give the same bits.

use hooke::{Backend, ClothSpec, Cpu, IntegratorKind, Layout, Scene, SimdLevel, Simulation, State};

fn run(scene: &Scene<f32>, kind: IntegratorKind, backend: Box<dyn Backend<f32>>, steps: u64) -> State<f32> {
    let mut sim = Simulation::new(scene.clone(), kind, backend, None).unwrap();
    sim.run(steps).unwrap();
    sim.state().clone()
}

fn same_bits(a: &State<f32>, b: &State<f32>) -> bool {
    let bits = |s: &State<f32>| -> Vec<u32> {
        [&s.pos.x, &s.pos.y, &s.pos.z, &s.vel.x, &s.vel.y, &s.vel.z]
            .iter()
            .flat_map(|c| c.iter().map(|v| v.to_bits()))
            .collect()
    };
    bits(a) == bits(b)
}

/// Steps for the 1,000-step checks (fewer in unoptimised builds, where they are slow).
const STEPS: u64 = if cfg!(debug_assertions) { 60 } else { 1000 };

#[test]
fn cloth_serial_equals_threads_for_every_integrator() {
    // 3 threads on 64 rows: uneven bands, each recomputing the rows above it.
    let scene = ClothSpec::new(40, 64).build::<f32>().unwrap();
    for kind in IntegratorKind::ALL {
        let serial = run(&scene, kind, Box::new(Cpu::serial()), STEPS);
        let threads = run(&scene, kind, Box::new(Cpu::threads(3).unwrap().with_min_parallel(0)), STEPS);
        assert!(same_bits(&serial, &threads), "{kind:?}: serial and threads differ");
        assert!(serial.pos.sum_f64()[1] < 0.0, "{kind:?}: the cloth should fall");
    }
}

#[test]
fn cloth_big_enough_to_split_by_default_matches() {
    let scene = ClothSpec::new(100, 80).build::<f32>().unwrap();
    let serial = run(&scene, IntegratorKind::Euler, Box::new(Cpu::serial()), STEPS / 4);
    let threads = run(&scene, IntegratorKind::Euler, Box::new(Cpu::threads(2).unwrap()), STEPS / 4);
    assert!(same_bits(&serial, &threads));
}

#[test]
fn list_layouts_match_each_other_on_the_cloth() {
    // Pairs subtracts the spring force at end b, Gather recomputes it from b with
    // d negated: the same bits. The stencil sums in another order, so only close.
    let scene = ClothSpec::new(30, 20).build::<f32>().unwrap();
    let pairs = run(&scene, IntegratorKind::Rk4, Box::new(Cpu::serial().with_layout(Some(Layout::Pairs))), 200);
    let gather = run(
        &scene,
        IntegratorKind::Rk4,
        Box::new(Cpu::threads(2).unwrap().with_layout(Some(Layout::Gather)).with_min_parallel(0)),
        200,
    );
    assert!(same_bits(&pairs, &gather));
    let stencil = run(&scene, IntegratorKind::Rk4, Box::new(Cpu::serial()), 200);
    let (a, b) = (stencil.pos.sum_f64()[1], pairs.pos.sum_f64()[1]);
    assert!(((a - b) / a).abs() < 1e-5, "stencil {a} vs pairs {b}");
}

#[test]
fn simd_levels_give_identical_bits() {
    let scene = ClothSpec::new(37, 23).build::<f32>().unwrap();
    let mut results = Vec::new();
    for level in [SimdLevel::Baseline, SimdLevel::Avx2, SimdLevel::Avx512] {
        SimdLevel::force(Some(level));
        results.push(run(&scene, IntegratorKind::Midpoint, Box::new(Cpu::serial()), 100));
    }
    SimdLevel::force(None);
    assert!(same_bits(&results[0], &results[1]) && same_bits(&results[1], &results[2]));
}
