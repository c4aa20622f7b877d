//! Every force layout and the 2-D dispatch tiling give the same physics.

mod common;

use hooke::IntegratorKind;
use hooke::hooke_mesh::{Resolution, Shape};
use hooke_gpu::{ForceLayout, Gpu, GpuHybrid, GpuOptions, GpuSimulation, SimOptions};

#[test]
fn every_layout_matches_serial_on_cloth_and_tets() {
    let Some(gpu) = common::gpu() else { return };
    let cloth = common::cloth(50, 50);
    let tet = hooke::TetSpec::shape(Shape::Sphere, Resolution::Small).build::<f32>().expect("sphere");
    for (name, scene, layouts) in [
        ("cloth 50x50", &cloth, &ForceLayout::ALL[..]),
        ("sphere small", &tet, &[ForceLayout::Gather, ForceLayout::Pairs][..]),
    ] {
        for kind in [IntegratorKind::Euler, IntegratorKind::Rk4] {
            let want = common::serial_sum_y(scene, kind, common::STEPS);
            for &layout in layouts {
                let options = SimOptions { layout: Some(layout), ..SimOptions::default() };
                let got = common::gpu_sum_y(&gpu, scene, kind, common::STEPS, options);
                let backend = GpuHybrid::new(&gpu, hooke::Cpu::serial()).with_layout(Some(layout));
                let mut sim = hooke::Simulation::new(scene.clone(), kind, Box::new(backend), None).expect("sim");
                for _ in 0..common::STEPS {
                    sim.step();
                }
                let hybrid = sim.state().pos.sum_f64()[1];
                for (backend, v) in [("gpu", got), ("gpu-hybrid", hybrid)] {
                    let rel = common::relative(v, want);
                    eprintln!("{name} {} {} {backend}: rel {rel:.2e}", kind.name(), layout.name());
                    assert!(rel <= common::TOLERANCE, "{name} {} {} {backend}: rel {rel}", kind.name(), layout.name());
                }
            }
        }
    }
}

#[test]
fn stencil_on_a_spring_list_is_a_typed_error() {
    let Some(gpu) = common::gpu() else { return };
    let tet = hooke::TetSpec::shape(Shape::Box, Resolution::Small).build::<f32>().expect("box");
    let options = SimOptions { layout: Some(ForceLayout::Stencil), ..SimOptions::default() };
    let err = GpuSimulation::new(&gpu, &tet, IntegratorKind::Euler, options).unwrap_err();
    assert!(matches!(err, hooke_gpu::GpuError::Layout(_)), "{err}");
}

#[test]
fn tiled_dispatches_give_identical_bits() {
    let Some(gpu) = common::gpu() else { return };
    // 50x50 = 2500 nodes = 40 workgroups: at 3 per dimension that is 3 x 14,
    // with a partly empty last row, as 2,094,002 springs would be past 65,535.
    let options = GpuOptions { max_workgroups_per_dim: Some(3), ..GpuOptions::from_env() };
    let tiled = Gpu::new(&options).expect("same adapter");
    let cloth = common::cloth(50, 50);
    let tet = hooke::TetSpec::shape(Shape::Torus, Resolution::Small).build::<f32>().expect("torus");
    for (scene, layout) in [(&cloth, ForceLayout::Stencil), (&tet, ForceLayout::Gather), (&tet, ForceLayout::Pairs)] {
        for kind in [IntegratorKind::Rk4, IntegratorKind::Verlet] {
            let options = SimOptions { layout: Some(layout), ..SimOptions::default() };
            let mut a = GpuSimulation::new(&gpu, scene, kind, options).expect("plain");
            let mut b = GpuSimulation::new(&tiled, scene, kind, options).expect("tiled");
            a.run(20).expect("run");
            b.run(20).expect("run");
            let (sa, sb) = (a.state().expect("read"), b.state().expect("read"));
            assert_eq!(sa.pos, sb.pos, "{} {}", layout.name(), kind.name());
            assert_eq!(sa.vel, sb.vel, "{} {}", layout.name(), kind.name());
        }
    }
}

#[test]
fn batching_does_not_change_the_result() {
    let Some(gpu) = common::gpu() else { return };
    let scene = common::cloth(30, 20);
    let one = SimOptions { steps_per_submit: 1, ..SimOptions::default() };
    let many = SimOptions { steps_per_submit: 64, ..SimOptions::default() };
    for kind in [IntegratorKind::Midpoint, IntegratorKind::Verlet] {
        let mut a = GpuSimulation::new(&gpu, &scene, kind, one).expect("sim");
        let mut b = GpuSimulation::new(&gpu, &scene, kind, many).expect("sim");
        a.run(50).expect("run");
        // In pieces, with a readback between them: the carried state survives.
        b.run(17).expect("run");
        let mid = b.state().expect("read");
        assert_eq!(mid.step, 17);
        b.run(33).expect("run");
        let (sa, sb) = (a.state().expect("read"), b.state().expect("read"));
        assert_eq!(sa.pos, sb.pos, "{}", kind.name());
        assert_eq!((sa.step, sb.step), (50, 50));
        assert!((sa.time - 50.0 * a.dt()).abs() < 1e-12);
    }
}

/// The passes compiled without the dashpot, bending or gravity terms (WGSL
/// `override` constants) move the nodes as the CPU's specialised kernels do.
#[test]
fn passes_specialised_for_zero_terms_match_serial() {
    let Some(gpu) = common::gpu() else { return };
    let shaken = |mut scene: hooke::Scene<f32>| {
        // A swirl of initial velocities (free nodes: pins never move), so a
        // scene without gravity moves too.
        for i in (0..scene.initial.node_count()).filter(|&i| scene.model.node_inv_mass[i] > 0.0) {
            let p = scene.initial.pos.get(i);
            scene.initial.vel.set(i, [(3.0 * p[2]).sin() * 0.3, (5.0 * p[0]).cos() * 0.3, 0.1]);
        }
        scene
    };
    let cloth = |damping: f64, bending: f64, gravity: f64| {
        let mut spec = hooke::ClothSpec::new(40, 30);
        (spec.damping, spec.bending_k, spec.gravity) = (damping, bending, [0.0, -gravity, 0.0]);
        shaken(spec.build::<f32>().expect("cloth"))
    };
    let sphere = |damping: f64| {
        let mut spec = hooke::TetSpec::shape(Shape::Sphere, Resolution::Small);
        spec.material.damping = damping;
        shaken(spec.build::<f32>().expect("sphere"))
    };
    let cases = [
        ("cloth, no damping", cloth(0.0, 10.0, 9.81), &ForceLayout::ALL[..]),
        ("cloth, no bending", cloth(0.002, 0.0, 9.81), &ForceLayout::ALL[..]),
        ("cloth, no gravity", cloth(0.002, 10.0, 0.0), &ForceLayout::ALL[..]),
        ("cloth, none of the three", cloth(0.0, 0.0, 0.0), &ForceLayout::ALL[..]),
        ("sphere, no damping", sphere(0.0), &[ForceLayout::Gather, ForceLayout::Pairs][..]),
    ];
    for (name, scene, layouts) in cases {
        let mut serial =
            hooke::Simulation::new(scene.clone(), IntegratorKind::Euler, Box::new(hooke::Cpu::serial()), None)
                .expect("serial");
        serial.set_sleep(None);
        for _ in 0..common::STEPS {
            serial.step();
        }
        let want = serial.state().pos.clone();
        let moved = (0..want.len()).map(|i| (want.get(i)[0] - scene.initial.pos.get(i)[0]).abs()).fold(0.0, f64::max);
        assert!(moved > 1e-3, "{name}: the scene moves ({moved} m)");
        for &layout in layouts {
            let options = SimOptions { layout: Some(layout), ..SimOptions::default() };
            let mut sim = GpuSimulation::new(&gpu, &scene, IntegratorKind::Euler, options).expect("gpu");
            sim.run(common::STEPS).expect("run");
            let got = sim.positions().expect("readback");
            let worst = (0..want.len())
                .flat_map(|i| (0..3).map(move |c| (i, c)))
                .map(|(i, c)| (got.get(i)[c] - want.get(i)[c]).abs())
                .fold(0.0, f64::max);
            eprintln!("{name} {}: max |Δx| {worst:.2e} m", layout.name());
            assert!(worst < 1e-5, "{name} {}: max |Δx| {worst} m", layout.name());
        }
    }
}
