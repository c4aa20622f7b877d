//! `DeviceSimulation` against the CPU `Simulation` on a small cloth: the
//! same step from the same rule, and after steps, a touch, a reset, a handed
//! state, a dt change, a parameter change and an integrator change the same
//! positions and energy to f32 round-off; a blow-up is `Unstable` with the
//! step the CPU simulation suggests.

mod common;

use hooke::{Cpu, IntegratorKind, Scene, SimError, Simulation, Stepper, TimeStep};
use hooke_gpu::DeviceSimulation;

fn cpu_sim(scene: &Scene<f32>, kind: IntegratorKind, time_step: TimeStep) -> Simulation<f32> {
    let mut sim = Simulation::with_time_step(scene.clone(), kind, Box::new(Cpu::serial()), time_step).unwrap();
    // The device keeps every body awake.
    sim.set_sleep(None);
    sim
}

/// Steps both `steps` steps and asserts they agree: time, positions within
/// 2e-5 m, energy within 1e-4 of its terms' size, both checks passing.
fn step_and_compare(what: &str, cpu: &mut Simulation<f32>, device: &mut DeviceSimulation, steps: u64) {
    cpu.run(steps).unwrap();
    device.advance(steps).unwrap();
    device.finish().unwrap();
    device.check().unwrap_or_else(|e| panic!("{what}: {e}"));
    assert_eq!(device.time(), cpu.state().time, "{what}");
    let (got, want) = (device.state().unwrap().clone(), cpu.state());
    let worst = [(&got.pos.x, &want.pos.x), (&got.pos.y, &want.pos.y), (&got.pos.z, &want.pos.z)]
        .iter()
        .flat_map(|(a, b)| a.iter().zip(b.iter()).map(|(a, b)| (a - b).abs()))
        .fold(0.0f32, f32::max);
    assert!(worst < 2e-5, "{what}: positions off by {worst} m");
    // Relative to the size of its terms: the total may sit near 0 J.
    let (model, s) = (cpu.model(), cpu.state());
    let scale =
        [hooke::energy::kinetic(model, s), hooke::energy::gravitational(model, s), hooke::energy::elastic(model, s)]
            .iter()
            .map(|e| e.abs())
            .sum::<f64>();
    let (e_gpu, e_cpu) = (device.energy().unwrap(), cpu.energy());
    assert!((e_gpu - e_cpu).abs() <= 1e-4 * scale, "{what}: energy {e_gpu} vs {e_cpu} J (terms {scale} J)");
}

#[test]
fn a_device_simulation_agrees_with_the_cpu_simulation_through_every_change() {
    let Some(gpu) = common::gpu() else { return };
    let scene = common::cloth(12, 12);
    let kind = IntegratorKind::Verlet;
    let mut cpu = cpu_sim(&scene, kind, TimeStep::Auto);
    let mut device = DeviceSimulation::new(&gpu, scene.clone(), kind, TimeStep::Auto).unwrap();
    assert_eq!(device.dt(), cpu.dt(), "the same auto step");
    assert!(device.dt() > 0.0 && device.dt() < 1.0 / 60.0);
    step_and_compare("steps", &mut cpu, &mut device, 40);

    let (at, radius, impulse) = ([0.0, 0.0, 0.0], 0.3, [0.0, 2e-3, 1e-3]);
    let moved = device.apply_impulse(at, radius, impulse).unwrap();
    assert!(moved > 0, "the touch reaches the cloth");
    assert_eq!(moved, cpu.apply_impulse(at, radius, impulse));
    assert_eq!(device.apply_impulse(at, radius, [f64::NAN, 0.0, 0.0]).unwrap(), 0);
    step_and_compare("after a touch", &mut cpu, &mut device, 20);

    device.reset().unwrap();
    cpu.reset();
    assert_eq!((device.time(), &device.state().unwrap().pos), (0.0, &scene.initial.pos));
    step_and_compare("after a reset", &mut cpu, &mut device, 10);

    device.set_state(cpu.state().clone()).unwrap();
    step_and_compare("from a handed state", &mut cpu, &mut device, 10);

    let half = cpu.dt() / 2.0;
    device.set_time_step(TimeStep::Fixed(half)).unwrap();
    cpu.set_time_step(TimeStep::Fixed(half)).unwrap();
    assert_eq!(device.dt(), cpu.dt());
    assert!(matches!(device.set_time_step(TimeStep::Fixed(-1.0)), Err(hooke_gpu::GpuError::InvalidDt(_))));
    assert_eq!(device.dt(), cpu.dt(), "a refused step changes nothing");
    step_and_compare("at half the step", &mut cpu, &mut device, 10);

    let mut dragged = scene.clone();
    dragged.model.drag = 0.5;
    device.set_time_step(TimeStep::Auto).unwrap();
    cpu.set_time_step(TimeStep::Auto).unwrap();
    device.set_scene(dragged.clone()).unwrap();
    cpu.set_scene(dragged).unwrap();
    assert_eq!(device.dt(), cpu.dt());
    step_and_compare("with drag", &mut cpu, &mut device, 10);

    device.set_integrator(IntegratorKind::Rk4).unwrap();
    cpu.set_integrator(IntegratorKind::Rk4);
    assert_eq!(device.dt(), cpu.dt(), "the auto step chosen again for RK4");
    step_and_compare("on RK4", &mut cpu, &mut device, 10);
    assert!(matches!(device.set_integrator(IntegratorKind::Implicit), Err(hooke_gpu::GpuError::Unsupported { .. })));
    assert_eq!(device.integrator(), IntegratorKind::Rk4, "a refused integrator changes nothing");

    // A CPU run handed over continues on the device.
    let mut device = DeviceSimulation::from_simulation(&gpu, &cpu).unwrap();
    assert_eq!((device.dt(), device.time()), (cpu.dt(), cpu.state().time));
    step_and_compare("taken over from the CPU", &mut cpu, &mut device, 10);
}

#[test]
fn a_blow_up_is_unstable_with_the_step_the_cpu_simulation_suggests() {
    let Some(gpu) = common::gpu() else { return };
    let scene = common::cloth(20, 20);
    let kind = IntegratorKind::Euler;
    let cpu = cpu_sim(&scene, kind, TimeStep::Fixed(0.01));
    let mut device = DeviceSimulation::new(&gpu, scene, kind, TimeStep::Fixed(0.01)).unwrap();
    device.check().unwrap();
    let err = (0..200).find_map(|_| device.advance(1).and_then(|()| device.check()).err());
    match err {
        Some(SimError::Unstable { step, time, suggested_dt }) => {
            assert!(step > 0 && (time - step as f64 * 0.01).abs() < 1e-6, "step {step} at t = {time}");
            assert_eq!(suggested_dt, cpu.suggested_dt());
            assert!(suggested_dt < 0.9 * 0.01, "well below the step that failed: {suggested_dt}");
        }
        other => panic!("expected Unstable, got {other:?}"),
    }
}
