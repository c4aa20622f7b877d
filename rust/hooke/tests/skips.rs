//! Each skip, proved by the work counters (never by timing): no floor, no
//! floor tests; pinned nodes never integrated; surface-only floor tests;
//! sleeping bodies cost nothing and wake on a poke or a parameter change;
//! zero coefficients remove their springs; sleeping changes no result while
//! bodies move.

use hooke::{
    ClothSpec, Contact, Cpu, DropSpec, IntegratorKind, Scene, Scheme, Simulation, State, TetSpec, Work,
    hooke_mesh::{Resolution, Shape},
};

fn sim(scene: Scene<f32>, kind: IntegratorKind) -> Simulation<f32> {
    Simulation::new(scene, kind, Box::new(Cpu::serial()), None).unwrap()
}

/// Work per step over `steps` steps.
fn work_of(sim: &mut Simulation<f32>, steps: u64) -> Work {
    sim.take_times();
    for _ in 0..steps {
        sim.step();
    }
    let w = sim.take_times().work;
    Work {
        springs_evaluated: w.springs_evaluated / steps,
        nodes_integrated: w.nodes_integrated / steps,
        collision_tests: w.collision_tests / steps,
    }
}

fn same_bits(a: &State<f32>, b: &State<f32>) -> bool {
    let bits = |s: &State<f32>| {
        [&s.pos.x, &s.pos.y, &s.pos.z, &s.vel.x, &s.vel.y, &s.vel.z]
            .iter()
            .flat_map(|c| c.iter().map(|v| v.to_bits()))
            .collect::<Vec<u32>>()
    };
    bits(a) == bits(b)
}

#[test]
fn a_cloth_without_floor_makes_no_collision_tests_and_never_integrates_its_pins() {
    for kind in IntegratorKind::ALL {
        let scene = ClothSpec::new(30, 20).build::<f32>().unwrap();
        let pinned: Vec<usize> = (0..600).filter(|&i| scene.model.node_inv_mass[i] == 0.0).collect();
        assert_eq!(pinned, vec![0, 29]);
        let initial = scene.initial.clone();
        let mut s = sim(scene, kind);
        let w = work_of(&mut s, 50);
        assert_eq!(w.collision_tests, 0, "{}", kind.name());
        // Every force evaluation hands the 598 free nodes over, never the two pins
        // (projective: its one update a step, plus BDF2's first-step evaluation
        // or TR-BDF2's evaluation every step).
        let evals = kind.evals_per_step() as u64;
        let tr_bdf2 = matches!(kind, IntegratorKind::Projective(p) if p.scheme == Scheme::TrBdf2);
        assert!(
            w.nodes_integrated == 598 * evals
                || (kind == IntegratorKind::Verlet && w.nodes_integrated >= 598)
                || (tr_bdf2 && w.nodes_integrated == 2 * 598)
                || (kind.is_projective() && !tr_bdf2 && (598..=598 + 598 / 10).contains(&w.nodes_integrated)),
            "{}: {} nodes per step",
            kind.name(),
            w.nodes_integrated
        );
        for i in pinned {
            assert_eq!(s.state().pos.get_t(i), initial.pos.get_t(i), "{} pin {i} moved", kind.name());
            assert_eq!(s.state().vel.get_t(i), [0.0; 3]);
        }
        assert!(s.state().pos.sum_f64()[1] < -1e-3, "{}: the cloth falls", kind.name());
    }
}

#[test]
fn tet_bodies_test_every_node_or_only_their_surface() {
    let mut spec = TetSpec::shape(Shape::Sphere, Resolution::Small);
    let all = spec.build::<f32>().unwrap();
    let n = all.model.node_count() as u64;
    spec.contact = Contact::Surface;
    let surface_scene = spec.build::<f32>().unwrap();
    let surface = surface_scene.model.surface_nodes.as_ref().unwrap().len() as u64;
    assert!(surface > n / 3 && surface < n, "surface {surface} of {n} nodes");
    for kind in [IntegratorKind::Euler, IntegratorKind::Rk4, IntegratorKind::Verlet] {
        let w = work_of(&mut sim(all.clone(), kind), 20);
        assert_eq!(w.collision_tests, n, "{}: all nodes, once per step", kind.name());
        let w = work_of(&mut sim(surface_scene.clone(), kind), 20);
        assert_eq!(w.collision_tests, surface, "{}: surface nodes only", kind.name());
    }
}

#[test]
fn zero_bending_removes_the_bending_springs() {
    let (w, h) = (40usize, 30usize);
    let mut spec = ClothSpec::new(w, h);
    let with = work_of(&mut sim(spec.build::<f32>().unwrap(), IntegratorKind::Euler), 10);
    assert_eq!(with.springs_evaluated, spec.build::<f32>().unwrap().model.spring_count() as u64);
    spec.bending_k = 0.0;
    let scene = spec.build::<f32>().unwrap();
    let without = work_of(&mut sim(scene, IntegratorKind::Euler), 10);
    let bending = ((w - 2) * h + w * (h - 2)) as u64;
    assert_eq!(without.springs_evaluated, with.springs_evaluated - bending);
}

#[test]
fn a_resting_body_sleeps_costs_nothing_and_wakes_when_poked() {
    let scene = TetSpec::shape(Shape::Box, Resolution::Small).build::<f32>().unwrap();
    let (n, springs) = (scene.model.node_count() as u64, scene.model.spring_count() as u64);
    let mut s = sim(scene, IntegratorKind::Euler);
    let frame = s.steps_per_check();
    let awake = work_of(&mut s, frame);
    assert_eq!((awake.springs_evaluated, awake.nodes_integrated, awake.collision_tests), (springs, n, n));
    let mut t = 0.0;
    while s.sleeping_bodies() == 0 {
        s.run(frame).unwrap();
        t = s.state().time;
        assert!(t < 10.0, "the box has not come to rest in 10 s");
    }
    let asleep = work_of(&mut s, 100);
    assert_eq!(asleep, Work::default(), "asleep at t = {t:.2} s");
    let before = s.state().clone();
    assert_eq!(before.vel.sum_f64(), [0.0; 3]);
    // A poke at the box's top wakes it and the work comes back.
    let top = (0..n as usize).max_by(|&a, &b| before.pos.y[a].total_cmp(&before.pos.y[b])).unwrap();
    let p = before.pos.get(top);
    assert!(s.apply_impulse(p, 0.05, [0.0, -0.01, 0.0]) > 0);
    assert_eq!(s.sleeping_bodies(), 0);
    let woken = work_of(&mut s, 10);
    assert_eq!((woken.springs_evaluated, woken.nodes_integrated), (springs, n));
    assert!(s.state().vel.sum_f64()[1] != 0.0);
}

#[test]
fn bodies_sleep_one_by_one_and_a_parameter_change_wakes_all() {
    let scene = DropSpec { target_nodes: 3858 }.to_tet().unwrap().build::<f32>().unwrap();
    let bodies = scene.model.bodies.clone();
    assert_eq!(bodies.len(), 2);
    let next = scene.clone();
    let mut s = sim(scene, IntegratorKind::Euler);
    let frame = s.steps_per_check();
    while s.sleeping_bodies() < 2 {
        s.run(frame).unwrap();
        if s.sleeping_bodies() == 1 {
            // Only the awake body is stepped.
            let w = work_of(&mut s, 1);
            let awake = bodies.iter().find(|b| s.active().nodes().iter().any(|r| r.start == b.nodes.start)).unwrap();
            assert_eq!(w.nodes_integrated, awake.nodes.len() as u64);
            assert_eq!(w.springs_evaluated, awake.springs.len() as u64);
        }
        assert!(s.state().time < 10.0);
    }
    // Poking one body wakes that body only.
    let b1 = &bodies[1];
    let p = s.state().pos.get(b1.nodes.start);
    s.apply_impulse(p, 0.02, [0.0, 0.001, 0.0]);
    assert_eq!(s.sleeping_bodies(), 1);
    assert_eq!(work_of(&mut s, 1).nodes_integrated, b1.nodes.len() as u64);
    // A parameter change (a new scene of the same shape) wakes every body.
    s.run(frame).unwrap();
    s.set_scene(next).unwrap();
    assert_eq!(s.sleeping_bodies(), 0);
    assert_eq!(work_of(&mut s, 1).nodes_integrated, 3860);
}

#[test]
fn sleeping_changes_nothing_until_the_first_body_sleeps() {
    for kind in [IntegratorKind::Euler, IntegratorKind::Verlet] {
        let scene = DropSpec { target_nodes: 3858 }.to_tet().unwrap().build::<f32>().unwrap();
        let mut on = sim(scene.clone(), kind);
        let mut off = sim(scene, kind);
        off.set_sleep(None);
        let frame = on.steps_per_check();
        let mut frames = 0;
        while on.sleeping_bodies() == 0 {
            on.run(frame).unwrap();
            off.run(frame).unwrap();
            frames += 1;
            if on.sleeping_bodies() == 0 {
                assert!(same_bits(on.state(), off.state()), "{}: differ at frame {frames}", kind.name());
            }
            assert!(frames < 1000, "{}: no body slept in 1000 frames", kind.name());
        }
        assert!(frames > 60, "{}: slept after only {frames} frames", kind.name());
        assert_eq!(off.sleeping_bodies(), 0);
    }
}

#[test]
fn a_settled_cloth_with_drag_sleeps() {
    let mut spec = ClothSpec::new(30, 30);
    spec.drag = 2.0;
    let mut s = sim(spec.build::<f32>().unwrap(), IntegratorKind::Euler);
    let frame = s.steps_per_check();
    while s.sleeping_bodies() == 0 {
        s.run(frame).unwrap();
        assert!(s.state().time < 30.0, "the cloth has not settled in 30 s");
    }
    assert_eq!(work_of(&mut s, 10), Work::default());
    // Hanging from its pins, below them.
    assert!(s.state().pos.sum_f64()[1] < -10.0);
}
