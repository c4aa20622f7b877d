//! Projective dynamics with the `chebyshev` solve on `gpu` against the CPU
//! serial backend: the same f32 scene, dt and iterations, node by node.
//!
//! The two cannot agree bit for bit: the residual norm that drives the
//! Chebyshev weights is summed in another order (f32 workgroup sums on the
//! device, f64 block sums on the CPU), the weights and the diagonal are
//! formed in f32, and Vulkan lets a driver divide by a reciprocal. The device
//! follows the CPU to round-off (1e-11 to 1e-7 m over the first steps), but
//! the CPU path itself amplifies round-off over long runs at large steps:
//! every restart of the weights is a yes/no decision on two nearly equal
//! norms, and a few unconverged sweeps a step are not stable on stiff
//! scenes. So the 1e-4 m bound is tested where the CPU run is well
//! conditioned (few steps, or plain sweeps whose weights never change), every
//! single step of a bouncing box is held to it, and the long runs at 1/60 s
//! and 1/30 s are held to the CPU's own spread: the f32 run's distance from
//! the same run in f64.

mod common;

use hooke::hooke_mesh::{Resolution, Shape};
use hooke::integrator::projective::{GlobalSolve, ProjectiveSettings, Scheme};
use hooke::{ClothSpec, Cpu, IntegratorKind, Scene, Simulation, State};
use hooke_gpu::{ForceLayout, Gpu, GpuError, GpuSimulation, SimOptions};

/// Largest node distance from the CPU allowed, m.
const BOUND: f64 = 1e-4;

/// How far beyond the CPU's own spread a long run may land: the device and
/// the CPU each land about the spread away from the f64 run, so twice it.
const SPREAD_FACTOR: f64 = 2.0;

const FRAME: f64 = 1.0 / 60.0;

/// The schemes with a device program, as `support` declares them (TR-BDF2
/// has none; a test below holds its refusal).
fn device_schemes() -> Vec<Scheme> {
    Scheme::ALL
        .into_iter()
        .filter(|&s| hooke_gpu::support::check(chebyshev(s, 1), hooke_gpu::DeviceBackend::Gpu).is_ok())
        .collect()
}

fn chebyshev(scheme: Scheme, iterations: u32) -> IntegratorKind {
    IntegratorKind::Projective(ProjectiveSettings {
        scheme,
        solve: GlobalSolve::Chebyshev,
        iterations,
        anderson: false,
    })
}

fn box_small() -> Scene<f32> {
    hooke::TetSpec::shape(Shape::Box, Resolution::Small).build::<f32>().expect("box")
}

/// The small box 1 cm above the floor, thrown down and sideways: it meets
/// the floor on the first step.
fn thrown_box(drag: f32) -> Scene<f32> {
    let mut scene = box_small();
    let lowest = scene.initial.pos.y.iter().copied().fold(f32::INFINITY, f32::min);
    for y in &mut scene.initial.pos.y {
        *y -= lowest - 0.01;
    }
    let n = scene.initial.node_count();
    scene.initial.vel.x = vec![0.8; n];
    scene.initial.vel.y = vec![-2.0; n];
    scene.initial.vel.z = vec![0.3; n];
    scene.model.drag = drag;
    scene
}

/// The CPU serial run: `steps` steps at each `(dt, steps)` in turn. Sleeping
/// is off: the device keeps every body awake.
fn serial<T: hooke::Real>(scene: &Scene<T>, kind: IntegratorKind, legs: &[(f64, u64)]) -> State<T> {
    let mut sim = Simulation::new(scene.clone(), kind, Box::new(Cpu::serial()), Some(legs[0].0)).expect("sim");
    sim.set_sleep(None);
    for &(dt, steps) in legs {
        sim.set_dt(dt).expect("dt");
        for _ in 0..steps {
            sim.step();
        }
    }
    sim.state().clone()
}

/// The same run on `gpu`: one simulation, its dt changed between legs.
fn device(
    gpu: &Gpu,
    scene: &Scene<f32>,
    kind: IntegratorKind,
    legs: &[(f64, u64)],
    layout: Option<ForceLayout>,
) -> State<f32> {
    let options = SimOptions { dt: Some(legs[0].0), layout, ..SimOptions::default() };
    let mut sim = GpuSimulation::new(gpu, scene, kind, options).expect("gpu simulation");
    for &(dt, steps) in legs {
        sim.set_dt(dt).expect("dt");
        sim.run(steps).expect("run");
    }
    sim.state().expect("readback")
}

fn describe(kind: IntegratorKind) -> String {
    match kind {
        IntegratorKind::Projective(p) => format!("{:<14} {:>2} iterations", p.scheme.name(), p.iterations),
        _ => kind.name().to_string(),
    }
}

fn fastest(state: &State<f32>) -> f32 {
    let v = &state.vel;
    (0..v.len()).map(|i| (v.x[i] * v.x[i] + v.y[i] * v.y[i] + v.z[i] * v.z[i]).sqrt()).fold(0.0, f32::max)
}

/// Runs both; returns the largest node distance, m (printed with the case).
fn compare(
    gpu: &Gpu,
    name: &str,
    scene: &Scene<f32>,
    kind: IntegratorKind,
    legs: &[(f64, u64)],
    layout: Option<ForceLayout>,
) -> f64 {
    let want = serial(scene, kind, legs);
    let got = device(gpu, scene, kind, legs, layout);
    assert!(want.is_finite() && got.is_finite(), "{name} {}: not finite", describe(kind));
    let diff = common::max_diff(&got.pos, &want.pos);
    eprintln!(
        "[{}] {name:<16} {} legs {legs:?} layout {}: max |dx| {diff:.2e} m (CPU: fastest node {:.2} m/s)",
        gpu.adapter_name(),
        describe(kind),
        layout.map_or("default", ForceLayout::name),
        fastest(&want),
    );
    diff
}

/// Asserts every case within the bound, listing the ones beyond it.
fn within(cases: &[(String, f64)]) {
    let beyond: Vec<_> = cases.iter().filter(|(_, d)| *d > BOUND).collect();
    assert!(beyond.is_empty(), "beyond {BOUND} m: {beyond:#?}");
}

/// Two iterations are plain Jacobi sweeps (the weights start at the third),
/// so no restart decision can differ: 60 frame steps stay within the bound.
/// (Implicit midpoint with two sweeps a step grows on this cloth, on the CPU too.)
#[test]
fn plain_sweeps_agree_over_60_frame_steps_on_the_50x50_cloth() {
    let Some(gpu) = common::gpu() else { return };
    let scene = common::cloth(50, 50);
    let mut cases = Vec::new();
    for scheme in [Scheme::BackwardEuler, Scheme::Bdf2] {
        let kind = chebyshev(scheme, 2);
        cases.push((describe(kind), compare(&gpu, "cloth 50x50", &scene, kind, &[(FRAME, 60)], None)));
    }
    within(&cases);
}

/// The weights and their restarts over a few frame steps, for iteration
/// counts with one weighted iteration (3), two (4), and many.
#[test]
fn weighted_iterations_agree_over_short_runs() {
    let Some(gpu) = common::gpu() else { return };
    let scene = common::cloth(20, 20);
    let mut cases = Vec::new();
    for iterations in [1, 3, 4, 10, 30] {
        for scheme in device_schemes() {
            let kind = chebyshev(scheme, iterations);
            cases.push((describe(kind), compare(&gpu, "cloth 20x20", &scene, kind, &[(FRAME, 5)], None)));
        }
    }
    within(&cases);
}

/// Floor contact (restitution, friction), drag, and BDF2's history restart
/// at the nodes the floor moved: the box meets the floor on the first step.
#[test]
fn floor_contact_drag_and_history_agree() {
    let Some(gpu) = common::gpu() else { return };
    let mut cases = Vec::new();
    for (name, scene) in [
        ("thrown box", thrown_box(0.0)),
        ("thrown box d=3", thrown_box(3.0)),
        ("cloth 20x20 d=3", ClothSpec { drag: 3.0, ..ClothSpec::new(20, 20) }.build::<f32>().expect("cloth")),
    ] {
        for scheme in device_schemes() {
            let kind = chebyshev(scheme, 30);
            cases.push((format!("{name} {}", describe(kind)), compare(&gpu, name, &scene, kind, &[(FRAME, 5)], None)));
        }
    }
    let want = serial(&thrown_box(0.0), chebyshev(Scheme::Bdf2, 30), &[(FRAME, 5)]);
    assert!(want.pos.y.iter().filter(|&&y| y <= 0.0).count() > 10, "the box must reach the floor");
    within(&cases);
}

/// Every force layout: BDF2's restart evaluates `a₀` through it, and the
/// iterations walk the model's own springs (a grid's stencil, a list's
/// incidence, uploaded for them under `pairs`).
#[test]
fn every_layout_agrees() {
    let Some(gpu) = common::gpu() else { return };
    let kind = chebyshev(Scheme::Bdf2, 10);
    let mut cases = Vec::new();
    let legs = [(FRAME, 5)];
    for (name, scene, layouts) in [
        ("cloth 30x30", common::cloth(30, 30), &ForceLayout::ALL[..]),
        ("thrown box", thrown_box(0.0), &[ForceLayout::Gather, ForceLayout::Pairs][..]),
    ] {
        for &layout in layouts {
            let diff = compare(&gpu, name, &scene, kind, &legs, Some(layout));
            cases.push((format!("{name} {}", layout.name()), diff));
        }
    }
    within(&cases);
}

/// A dt change rewrites the parameters only (the same simulation, no model
/// upload) and restarts BDF2, as the core does; every leg agrees.
#[test]
fn a_dt_change_mid_run_agrees() {
    let Some(gpu) = common::gpu() else { return };
    let mut cases = Vec::new();
    // The box's contact makes its run the more sensitive one: shorter legs.
    for (name, scene, iterations, steps) in
        [("cloth 20x20", common::cloth(20, 20), 10, 3), ("thrown box", thrown_box(0.0), 30, 2)]
    {
        let legs = [(FRAME, steps), (1.0 / 90.0, steps), (FRAME, steps)];
        for scheme in device_schemes() {
            let kind = chebyshev(scheme, iterations);
            cases.push((format!("{name} {}", describe(kind)), compare(&gpu, name, &scene, kind, &legs, None)));
        }
    }
    within(&cases);
}

/// A new state restarts BDF2 from it (one evaluation), as on the CPU.
#[test]
fn set_state_restarts_bdf2() {
    let Some(gpu) = common::gpu() else { return };
    let scene = thrown_box(0.0);
    let kind = chebyshev(Scheme::Bdf2, 30);
    let mid = serial(&scene, kind, &[(FRAME, 5)]);
    let mut cpu = Simulation::new(scene.clone(), kind, Box::new(Cpu::serial()), Some(FRAME)).expect("sim");
    cpu.set_sleep(None);
    assert!(cpu.set_state(mid.clone()));
    for _ in 0..5 {
        cpu.step();
    }
    let options = SimOptions { dt: Some(FRAME), ..SimOptions::default() };
    let mut sim = GpuSimulation::new(&gpu, &scene, kind, options).expect("gpu simulation");
    sim.run(3).expect("run");
    sim.set_state(&mid).expect("state");
    sim.run(5).expect("run");
    let diff = common::max_diff(&sim.state().expect("readback").pos, &cpu.state().pos);
    eprintln!("thrown box bdf2 after set_state: max |dx| {diff:.2e} m");
    within(&[("set_state".into(), diff)]);
}

/// Without dashpots the iterations are compiled without the dashpot terms.
#[test]
fn an_undamped_cloth_agrees() {
    let Some(gpu) = common::gpu() else { return };
    let scene = ClothSpec { damping: 0.0, ..ClothSpec::new(20, 20) }.build::<f32>().expect("cloth");
    let mut cases = Vec::new();
    for scheme in device_schemes() {
        let kind = chebyshev(scheme, 10);
        cases.push((describe(kind), compare(&gpu, "cloth 20x20 c=0", &scene, kind, &[(FRAME, 10)], None)));
    }
    within(&cases);
}

/// 60 steps of 1/60 s and of 1/30 s: finite, and as close to the CPU as the
/// CPU in f32 is to the same run in f64 (or within the bound). Round-off
/// enters both f32 runs at every operation and grows fastest while a body
/// bounces on the floor, so the f32 run's own distance from f64 is the
/// scale a correct device lands on; a single nudge at the start is damped
/// away before the run turns sensitive and would understate it.
fn long_runs(name: &str, scene: &Scene<f32>, exact: &Scene<f64>, iterations: u32, schemes: &[Scheme]) {
    let Some(gpu) = common::gpu() else { return };
    let mut beyond = Vec::new();
    for dt in [FRAME, 1.0 / 30.0] {
        for &scheme in schemes {
            let kind = chebyshev(scheme, iterations);
            let legs = [(dt, 60)];
            let diff = compare(&gpu, name, scene, kind, &legs, None);
            let spread =
                common::max_diff(&serial(scene, kind, &legs).pos, &serial(exact, kind, &legs).cast::<f32>().pos);
            eprintln!(
                "    {name} {} dt 1/{:.0}: gpu vs cpu {diff:.2e} m, cpu f32 vs f64 {spread:.2e} m",
                describe(kind),
                1.0 / dt
            );
            if diff > BOUND.max(SPREAD_FACTOR * spread) {
                beyond.push((describe(kind), dt, diff, spread));
            }
        }
    }
    assert!(beyond.is_empty(), "beyond {BOUND} m and {SPREAD_FACTOR}x the CPU's spread: {beyond:#?}");
}

#[test]
fn long_runs_of_the_50x50_cloth_stay_within_the_cpus_spread() {
    long_runs(
        "cloth 50x50",
        &common::cloth(50, 50),
        &ClothSpec::new(50, 50).build::<f64>().expect("cloth"),
        60,
        &device_schemes(),
    );
}

#[test]
fn long_runs_of_the_small_box_stay_within_the_cpus_spread() {
    let exact = hooke::TetSpec::shape(Shape::Box, Resolution::Small).build::<f64>().expect("box");
    long_runs("box small", &box_small(), &exact, 30, &device_schemes());
}

/// The device's single step from each state of the CPU's own run, against
/// the CPU's step from it: round-off at every step of a 60-step bouncing run
/// (the long runs above diverge because the scene amplifies such round-off,
/// not because a step differs). BDF2 is left out: `set_state` restarts its
/// history on the device, not on the CPU.
#[test]
fn every_step_of_a_bouncing_box_agrees() {
    let Some(gpu) = common::gpu() else { return };
    let scene = box_small();
    let mut cases = Vec::new();
    for dt in [FRAME, 1.0 / 30.0] {
        for scheme in [Scheme::BackwardEuler, Scheme::Midpoint] {
            let kind = chebyshev(scheme, 30);
            let mut cpu = Simulation::new(scene.clone(), kind, Box::new(Cpu::serial()), Some(dt)).expect("sim");
            cpu.set_sleep(None);
            let options = SimOptions { dt: Some(dt), ..SimOptions::default() };
            let mut dev = GpuSimulation::new(&gpu, &scene, kind, options).expect("gpu simulation");
            let (mut worst, mut contacts) = (0.0f64, 0usize);
            for _ in 0..60 {
                dev.set_state(cpu.state()).expect("set state");
                dev.run(1).expect("run");
                cpu.step();
                let got = dev.state().expect("readback");
                worst = worst.max(common::max_diff(&got.pos, &cpu.state().pos));
                contacts += cpu.state().pos.y.iter().filter(|&&y| y <= 0.0).count();
            }
            eprintln!(
                "box small {} dt 1/{:.0}: worst step {worst:.2e} m, {contacts} node-steps on the floor",
                describe(kind),
                1.0 / dt
            );
            assert!(contacts > 0, "the box must reach the floor");
            cases.push((format!("{} dt 1/{:.0}", describe(kind), 1.0 / dt), worst));
        }
    }
    within(&cases);
}

#[test]
fn factorising_solves_are_unsupported_naming_the_pair() {
    let Some(gpu) = common::gpu() else { return };
    let scene = common::cloth(10, 10);
    for solve in [GlobalSolve::Direct, GlobalSolve::Multigrid] {
        let kind = IntegratorKind::Projective(ProjectiveSettings {
            solve,
            scheme: Scheme::Bdf2,
            ..ProjectiveSettings::DEFAULT
        });
        let err = GpuSimulation::new(&gpu, &scene, kind, SimOptions::default()).unwrap_err();
        assert!(matches!(err, GpuError::Unsupported { integrator, backend: "gpu", .. } if integrator == kind), "{err}");
        let message = err.to_string();
        let pair = format!("the projective ({} solve) integrator does not run on the gpu backend: ", solve.name());
        assert!(message.starts_with(&pair), "{message}");
        assert!(matches!(GpuSimulation::plan_footprint(&scene.model, kind, None), Err(GpuError::Unsupported { .. })));
    }
    // TR-BDF2 has no device program, whatever the solve.
    let kind = chebyshev(Scheme::TrBdf2, 3);
    let err = GpuSimulation::new(&gpu, &scene, kind, SimOptions::default()).unwrap_err();
    assert!(err.to_string().contains("two-stage scheme") && err.to_string().contains("bdf2"), "{err}");
}
