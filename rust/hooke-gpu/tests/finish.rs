//! The finishing step on the device: floor contact (restitution, friction)
//! and drag, against CPU serial, node by node.

mod common;

use hooke::hooke_mesh::{Resolution, Shape};
use hooke::{Cpu, IntegratorKind, Scene, Simulation};
use hooke_gpu::{GpuHybrid, GpuSimulation, SimOptions};

/// A small box 1 cm above the floor, thrown down and sideways, with drag.
fn thrown_box(drag: f32) -> Scene<f32> {
    let mut scene = hooke::TetSpec::shape(Shape::Box, Resolution::Small).build::<f32>().expect("box");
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

#[test]
fn floor_contact_and_drag_match_serial_node_by_node() {
    let Some(gpu) = common::gpu() else { return };
    for drag in [0.0, 3.0] {
        let scene = thrown_box(drag);
        for kind in IntegratorKind::ALL {
            let want = common::serial_state(&scene, kind, common::STEPS);
            let on_floor = want.pos.y.iter().filter(|&&y| y <= 0.0).count();
            assert!(on_floor > 0, "the test must reach the floor");
            let mut got = Vec::new();
            if let Ok(mut sim) = GpuSimulation::new(&gpu, &scene, kind, SimOptions::default()) {
                sim.run(common::STEPS).expect("run");
                got.push(("gpu", sim.positions().expect("readback")));
            } else {
                assert!(
                    !common::on_device(kind),
                    "{}: only the pairs without a device program are refused",
                    kind.name()
                );
            }
            let backend = GpuHybrid::new(&gpu, Cpu::threads(2).expect("threads"));
            let mut sim = Simulation::new(scene.clone(), kind, Box::new(backend), None).expect("sim");
            for _ in 0..common::STEPS {
                sim.step();
            }
            got.push(("gpu-hybrid", sim.state().pos.clone()));
            for (backend, pos) in got {
                let diff = common::max_diff(&pos, &want.pos);
                let rel = common::relative(pos.sum_f64()[1], want.pos.sum_f64()[1]);
                eprintln!(
                    "box thrown drag {drag} {:<9} {backend:<11} nodes on floor {on_floor:>3}, max |dx| {diff:.2e} m, sum_y rel {rel:.2e}",
                    kind.name()
                );
                assert!(diff <= 1e-5, "{} {backend} drag {drag}: nodes differ by {diff} m", kind.name());
                assert!(rel <= common::TOLERANCE, "{} {backend} drag {drag}: sum_y rel {rel}", kind.name());
            }
        }
    }
}
