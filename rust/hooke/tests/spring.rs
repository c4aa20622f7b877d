//! One spring against its analytic solution, and each integrator's order.

use hooke::model::{Body, SpringList, Springs};
use hooke::{Cpu, IntegratorKind, Model, Scene, Simulation, State, Vec3s};

/// Node 0 pinned at the origin, node 1 (mass m) on a spring of stiffness k and
/// rest length L along x, released from L + a at rest: x(t) = L + a cos(ω t).
fn one_spring(k: f64, m: f64, rest: f64, a: f64) -> Scene<f64> {
    let list = SpringList::new(2, vec![0], vec![1], vec![rest], vec![k], vec![0.0]);
    let model = Model {
        node_inv_mass: vec![0.0, 1.0 / m],
        node_mass: vec![m, m],
        springs: Springs::List(list),
        floor: None,
        surface_nodes: None,
        gravity: [0.0; 3],
        drag: 0.0,
        bodies: vec![Body { name: "spring".into(), nodes: 0..2, springs: 0..1 }],
        version: Model::<f64>::next_version(),
    };
    let pos = Vec3s::from_f64(&[[0.0, 0.0, 0.0], [rest + a, 0.0, 0.0]]);
    Scene { model, initial: State::at_rest(pos), dt: 1e-3, triangles: vec![] }
}

const K: f64 = 40.0;
const M: f64 = 0.1;
const L: f64 = 0.5;
const A: f64 = 0.05;

fn error_at(kind: IntegratorKind, t_end: f64, steps: u64) -> f64 {
    let dt = t_end / steps as f64;
    let mut sim = Simulation::new(one_spring(K, M, L, A), kind, Box::new(Cpu::serial()), Some(dt)).unwrap();
    sim.run(steps).unwrap();
    let w = (K / M).sqrt();
    let exact = L + A * (w * t_end).cos();
    (sim.state().pos.get(1)[0] - exact).abs()
}

#[test]
fn every_integrator_follows_the_analytic_oscillation() {
    let period = 2.0 * std::f64::consts::PI / (K / M).sqrt();
    for kind in IntegratorKind::ALL {
        let err = error_at(kind, 3.0 * period, 3000);
        // Implicit Euler damps by design: its amplitude decays as (1 + (ω dt)²)^(-n/2), about 6% here.
        let tol = if kind.name() == "implicit" { 0.08 } else { 2e-3 };
        assert!(err < tol * A, "{kind:?}: error {err:e} after three periods");
    }
}

#[test]
fn errors_shrink_at_each_integrators_order() {
    let t_end = 1.0;
    for kind in IntegratorKind::ALL {
        let (coarse, fine) = (error_at(kind, t_end, 400), error_at(kind, t_end, 800));
        let order = (coarse / fine).log2();
        let want = kind.order() as f64;
        assert!((order - want).abs() < 0.25, "{kind:?}: observed order {order:.3}, expected {want}");
    }
}

#[test]
fn undamped_spring_conserves_energy_with_symplectic_euler() {
    let mut sim =
        Simulation::new(one_spring(K, M, L, A), IntegratorKind::Euler, Box::new(Cpu::serial()), Some(1e-3)).unwrap();
    let e0 = sim.energy();
    let mut worst: f64 = 0.0;
    for _ in 0..100 {
        sim.run(100).unwrap();
        worst = worst.max((sim.energy() - e0).abs() / e0);
    }
    // Symplectic: the energy error oscillates at O(ω dt) and never drifts.
    assert!(worst < 0.02, "relative energy error {worst:e}");
}
