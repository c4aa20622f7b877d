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
