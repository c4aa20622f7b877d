//! `Simulation::apply_impulse` and `Simulation::set_scene` (added for the FFI's poke and
//! parameter changes): momentum is conserved exactly, and a scene swap keeps the state.

use hooke::{ClothSpec, Cpu, IntegratorKind, Simulation, TimeStep};

fn momentum(sim: &Simulation<f64>) -> [f64; 3] {
    let s = sim.state();
    let mut p = [0.0; 3];
    for i in 0..s.node_count() {
        let v = s.vel.get(i);
        for c in 0..3 {
            p[c] += sim.model().node_mass[i] * v[c];
        }
    }
    p
}

fn cloth(k: f64) -> hooke::Scene<f64> {
    let mut spec = ClothSpec::new(20, 20);
    spec.structural_k = k;
    spec.build().unwrap()
}

#[test]
fn an_impulse_adds_exactly_its_momentum_to_the_free_nodes_near_it() {
    let mut sim = Simulation::new(cloth(50.0), IntegratorKind::Euler, Box::new(Cpu::serial()), None).unwrap();
    let p0 = momentum(&sim);
    let j = [0.002, -0.001, 0.003];
    // Around pinned node 0 at the origin: it must not move, its neighbours must.
    let moved = sim.apply_impulse([0.0, 0.0, 0.0], 0.2, j);
    assert!(moved > 5, "{moved}");
    assert_eq!(sim.state().vel.get(0), [0.0; 3], "pinned nodes do not move");
    let p1 = momentum(&sim);
    for c in 0..3 {
        assert!((p1[c] - p0[c] - j[c]).abs() < 1e-15, "component {c}: {} vs {}", p1[c] - p0[c], j[c]);
    }
    // Far from the nodes, NaN or a bad radius: nothing moves.
    let before = sim.state().clone();
    assert_eq!(sim.apply_impulse([10.0, 10.0, 10.0], 0.1, j), 0);
    assert_eq!(sim.apply_impulse([f64::NAN, 0.0, 0.0], 0.1, j), 0);
    assert_eq!(sim.apply_impulse([0.5, 0.0, 0.5], 0.0, j), 0);
    assert_eq!(sim.apply_impulse([0.5, 0.0, 0.5], 0.1, [f64::INFINITY, 0.0, 0.0]), 0);
    assert_eq!(sim.state(), &before);
    // The runaway check takes the impulse's energy as its new baseline.
    sim.run(100).unwrap();
}

#[test]
fn a_scene_swap_keeps_the_state_and_rechooses_the_auto_step() {
    let mut sim =
        Simulation::with_time_step(cloth(50.0), IntegratorKind::Euler, Box::new(Cpu::serial()), TimeStep::Auto)
            .unwrap();
    sim.run(50).unwrap();
    let (state, dt) = (sim.state().clone(), sim.dt());
    sim.set_scene(cloth(200.0)).unwrap();
    assert_eq!(sim.state().pos, state.pos);
    assert_eq!(sim.state().vel, state.vel);
    assert_eq!(sim.state().time, state.time);
    // Four times the stiffness: the stiffest mode is faster, so the auto step is smaller.
    assert!(sim.dt() < 0.75 * dt, "{} vs {dt}", sim.dt());
    sim.run(50).unwrap();
    sim.reset();
    assert_eq!(sim.state().pos, cloth(200.0).initial.pos, "reset goes to the new scene's start");
    // A scene of another size starts from its own initial state.
    sim.set_scene(ClothSpec::new(8, 8).build().unwrap()).unwrap();
    assert_eq!(sim.state().node_count(), 64);
    assert_eq!(sim.state().time, 0.0);
    sim.run(10).unwrap();
}
