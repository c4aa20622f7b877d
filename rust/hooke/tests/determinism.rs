//! Serial and threaded runs, and the list layouts, give the same bits.

use hooke::{Backend, ClothSpec, Cpu, IntegratorKind, Layout, Scene, Simulation, State};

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

/// Steps for the 1,000-step checks (fewer in unoptimised builds, where they are slow);
/// `HOOKE_DETERMINISM_STEPS` sets it (the emulated aarch64 run in `make test` takes 100).
fn steps() -> u64 {
    let default = if cfg!(debug_assertions) { 60 } else { 1000 };
    std::env::var("HOOKE_DETERMINISM_STEPS").ok().and_then(|s| s.parse().ok()).unwrap_or(default)
}

#[test]
fn cloth_serial_equals_threads_for_every_integrator() {
    // 3 threads on 64 rows: uneven bands, each recomputing the rows above it.
    let scene = ClothSpec::new(40, 64).build::<f32>().unwrap();
    for kind in IntegratorKind::ALL {
        let serial = run(&scene, kind, Box::new(Cpu::serial()), steps());
        let threads = run(&scene, kind, Box::new(Cpu::threads(3).unwrap().with_min_parallel(0)), steps());
        assert!(same_bits(&serial, &threads), "{kind:?}: serial and threads differ");
        assert!(serial.pos.sum_f64()[1] < 0.0, "{kind:?}: the cloth should fall");
    }
}

#[test]
fn cloth_big_enough_to_split_by_default_matches() {
    let scene = ClothSpec::new(100, 80).build::<f32>().unwrap();
    let serial = run(&scene, IntegratorKind::Euler, Box::new(Cpu::serial()), steps() / 4);
    let threads = run(&scene, IntegratorKind::Euler, Box::new(Cpu::threads(2).unwrap()), steps() / 4);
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
    let colored = |b: Cpu<f32>| run(&scene, IntegratorKind::Rk4, Box::new(b.with_layout(Some(Layout::Colored))), 200);
    let (c1, c2) = (colored(Cpu::serial()), colored(Cpu::threads(3).unwrap().with_min_parallel(0)));
    assert!(same_bits(&c1, &c2), "colored: serial and threads differ");
    let stencil = run(&scene, IntegratorKind::Rk4, Box::new(Cpu::serial()), 200);
    let (a, b) = (stencil.pos.sum_f64()[1], pairs.pos.sum_f64()[1]);
    assert!(((a - b) / a).abs() < 1e-5, "stencil {a} vs pairs {b}");
}

#[test]
fn tet_scenes_serial_equal_threads_for_every_integrator() {
    use hooke::TetSpec;
    use hooke::hooke_mesh::{Resolution, Shape};
    for shape in [Shape::Box, Shape::Sphere, Shape::Torus] {
        let scene = TetSpec::shape(shape, Resolution::Small).build::<f32>().unwrap();
        for kind in IntegratorKind::ALL {
            let serial = run(&scene, kind, Box::new(Cpu::serial()), steps());
            let threads = run(&scene, kind, Box::new(Cpu::threads(3).unwrap().with_min_parallel(0)), steps());
            assert!(same_bits(&serial, &threads), "{shape:?} {kind:?}: serial and threads differ");
        }
    }
}

#[test]
fn drop_scene_serial_equals_threads() {
    let scene = hooke::DropSpec { target_nodes: 7282 }.to_tet().unwrap().build::<f32>().unwrap();
    assert!(scene.model.bodies.len() >= 3);
    let serial = run(&scene, IntegratorKind::Verlet, Box::new(Cpu::serial()), steps() / 4);
    let threads = run(&scene, IntegratorKind::Verlet, Box::new(Cpu::threads(2).unwrap()), steps() / 4);
    assert!(same_bits(&serial, &threads));
}

#[test]
fn tet_bodies_fall_bounce_and_stay_above_the_floor() {
    use hooke::TetSpec;
    use hooke::hooke_mesh::{Resolution, Shape};
    let scene = TetSpec::shape(Shape::Sphere, Resolution::Small).build::<f32>().unwrap();
    let dt = scene.dt;
    let mut sim = Simulation::new(scene, IntegratorKind::Euler, Box::new(Cpu::serial()), None).unwrap();
    let lowest = |s: &State<f32>| s.pos.y.iter().copied().fold(f32::INFINITY, f32::min);
    let y0 = lowest(sim.state());
    // Falling 0.5 m takes about 0.32 s; run 1.5 s.
    let steps = (1.5 / dt) as u64;
    let mut min_seen = f32::INFINITY;
    for _ in 0..steps / 100 {
        sim.run(100).unwrap();
        min_seen = min_seen.min(lowest(sim.state()));
    }
    assert!(y0 > 0.49, "starts 0.5 m up: {y0}");
    assert!(min_seen >= 0.0, "never below the floor: {min_seen}");
    assert!(min_seen < 1e-3, "reached the floor: {min_seen}");
    let vy: f64 = sim.state().vel.y.iter().map(|v| *v as f64).sum::<f64>() / sim.state().node_count() as f64;
    assert!(vy.abs() < 1.0, "settling, mean vy {vy}");
}

#[test]
fn steps_in_place_give_the_bits_of_two_states() {
    use hooke::model::Floor;
    use hooke::{ActiveSet, Vec3s};
    // The paper cloth, and one that drags, falls onto a floor and sleeps; on
    // 64 rows, 2 and 3 threads give even and uneven bands, and 9 rows on 5
    // threads bands of one or two rows, whose held edge rows overlap.
    let mut floored = ClothSpec { drag: 0.5, ..ClothSpec::new(40, 64) }.build::<f32>().unwrap();
    floored.model.floor = Some(Floor { height: -0.3, restitution: 0.2, friction: 0.4 });
    let scenes =
        [ClothSpec::new(40, 64).build::<f32>().unwrap(), floored, ClothSpec::new(33, 9).build::<f32>().unwrap()];
    // Euler steps its state in place, RK4 its middle stages.
    for kind in [IntegratorKind::Euler, IntegratorKind::Rk4] {
        for (i, scene) in scenes.iter().enumerate() {
            let two_states = run(scene, kind, Box::new(Cpu::serial().with_in_place(false)), steps());
            for threads in [1, 2, 3, 5] {
                let cpu = Cpu::threads(threads).unwrap().with_min_parallel(0);
                let in_place = run(scene, kind, Box::new(cpu), steps());
                assert!(same_bits(&two_states, &in_place), "{kind:?}, scene {i}, {threads} threads: in place differs");
            }
            let serial = run(scene, kind, Box::new(Cpu::serial()), steps());
            assert!(same_bits(&two_states, &serial), "{kind:?}, scene {i}, serial: in place differs");
        }
    }
    // Only the stencil takes the in-place path; a list layout declines.
    let model = &scenes[0].model;
    let active = ActiveSet::all(model);
    let (mut x, mut v) = (scenes[0].initial.pos.clone(), Vec3s::zeros(model.node_inv_mass.len()));
    let nodes = std::sync::atomic::AtomicUsize::new(0);
    let count = |b: &mut hooke::Block, _: [&mut [f32]; 3], _: [&mut [f32]; 3], _: [&[f32]; 3]| {
        nodes.fetch_add(b.len(), std::sync::atomic::Ordering::Relaxed);
    };
    assert!(Cpu::threads(3).unwrap().with_min_parallel(0).eval_in_place(model, &active, &mut x, &mut v, &count));
    assert_eq!(nodes.load(std::sync::atomic::Ordering::Relaxed), active.node_count(), "each active node once");
    let mut pairs = Cpu::serial().with_layout(Some(Layout::Pairs));
    assert!(!pairs.eval_in_place(model, &active, &mut x, &mut v, &count));
    assert!(!Cpu::serial().with_in_place(false).eval_in_place(model, &active, &mut x, &mut v, &count));
}

#[test]
fn each_integrator_in_place_gives_the_bits_of_its_two_state_step() {
    use hooke::ActiveSet;
    use hooke::TetSpec;
    use hooke::hooke_mesh::{Resolution, Shape};
    // The trait directly: `step` into a second state against `step_in_place`
    // wherever the integrator offers it, on a grid (the stencil evaluates in
    // place) and on a tet body (spring lists: only what needs no backend help).
    let cloth = ClothSpec::new(24, 30).build::<f32>().unwrap();
    let torus = TetSpec::shape(Shape::Torus, Resolution::Small).build::<f32>().unwrap();
    let n = if cfg!(debug_assertions) { 20 } else { 200 };
    for (name, scene) in [("cloth", &cloth), ("torus", &torus)] {
        for kind in IntegratorKind::ALL {
            let backend = || Cpu::<f32>::threads(3).unwrap().with_min_parallel(0);
            let active = ActiveSet::all(&scene.model);
            let dt = scene.dt as f32;
            let (mut two, mut b2, mut i2) = ([scene.initial.clone(), scene.initial.clone()], backend(), kind.make());
            let (mut one, mut b1, mut i1) = (scene.initial.clone(), backend(), kind.make());
            let mut in_place = 0;
            for s in 0..n {
                let (a, b) = two.split_at_mut(1);
                let (s_in, s_out) = if s % 2 == 0 { (&a[0], &mut b[0]) } else { (&b[0], &mut a[0]) };
                i2.step(&scene.model, &active, &mut b2, s_in, s_out, dt);
                if i1.step_in_place(&scene.model, &active, &mut b1, &mut one, dt) {
                    in_place += 1;
                } else {
                    let before = one.clone();
                    i1.step(&scene.model, &active, &mut b1, &before, &mut one, dt);
                }
            }
            assert!(same_bits(&two[n % 2], &one), "{name} {kind:?}: in place differs");
            assert_eq!(two[n % 2].time, one.time);
            let expected = match kind {
                IntegratorKind::Midpoint => n,
                IntegratorKind::Euler if name == "cloth" => n,
                _ => 0,
            };
            assert_eq!(in_place, expected, "{name} {kind:?}: steps taken in place");
        }
    }
}

#[test]
fn chained_stages_give_the_bits_of_stages_one_by_one() {
    use hooke::model::Floor;
    // Midpoint's and RK4's stages as one pass over the rows (serial, the
    // stencil) against the same stages one after the other: the paper cloth
    // (pinned corners), one with drag and a floor, grids of 2 and 3 rows
    // (the stages' rows overlap from the start), widths across the kernels'
    // chunk ends, wide grids whose blocks are 6 rows and 1 row (their rings
    // wrap often), and each force term left out.
    let mut floored = ClothSpec { drag: 0.5, ..ClothSpec::new(40, 64) }.build::<f32>().unwrap();
    floored.model.floor = Some(Floor { height: -0.3, restitution: 0.2, friction: 0.4 });
    let mut scenes = vec![("paper 40x64".to_string(), ClothSpec::new(40, 64).build::<f32>().unwrap())];
    scenes.push(("drag and floor".into(), floored));
    for (w, h) in [(2, 2), (3, 2), (5, 3), (17, 4), (33, 9), (300, 17), (2100, 6)] {
        scenes.push((format!("{w}x{h}"), ClothSpec::new(w, h).build().unwrap()));
    }
    scenes.push(("no bending".into(), ClothSpec { bending_k: 0.0, ..ClothSpec::new(19, 7) }.build().unwrap()));
    scenes.push(("no damping".into(), ClothSpec { damping: 0.0, ..ClothSpec::new(19, 7) }.build().unwrap()));
    scenes.push(("no gravity".into(), ClothSpec { gravity: [0.0; 3], ..ClothSpec::new(19, 7) }.build().unwrap()));
    let n = steps() / 4;
    for kind in [IntegratorKind::Midpoint, IntegratorKind::Rk4] {
        for (name, scene) in &scenes {
            let one_by_one = run(scene, kind, Box::new(Cpu::serial().with_chains(false)), n);
            let two_states = run(scene, kind, Box::new(Cpu::serial().with_chains(false).with_in_place(false)), n);
            let chained = run(scene, kind, Box::new(Cpu::serial()), n);
            let threads = run(scene, kind, Box::new(Cpu::threads(3).unwrap().with_min_parallel(0)), n);
            assert!(same_bits(&one_by_one, &two_states), "{kind:?}, {name}: in place differs");
            assert!(same_bits(&one_by_one, &chained), "{kind:?}, {name}: the chain differs");
            assert!(same_bits(&one_by_one, &threads), "{kind:?}, {name}: threads differ");
            assert!(chained.pos.all_finite() && chained.pos != scene.initial.pos, "{kind:?}, {name}: should move");
        }
    }
    // f64 runs the portable kernel's rows.
    let scene = ClothSpec::new(21, 13).build::<f64>().unwrap();
    let run64 = |cpu: Cpu<f64>| {
        let mut sim = Simulation::new(scene.clone(), IntegratorKind::Rk4, Box::new(cpu), None).unwrap();
        sim.run(n).unwrap();
        sim.state().clone()
    };
    let (a, b) = (run64(Cpu::serial()), run64(Cpu::serial().with_chains(false)));
    let bits = |s: &State<f64>| s.pos.x.iter().chain(&s.vel.y).map(|v| v.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&a), bits(&b), "f64: the chain differs");
}

#[test]
fn only_the_serial_stencil_runs_a_chain_and_each_stage_sees_each_active_node_once() {
    use std::sync::atomic::{AtomicUsize, Ordering};

    use hooke::{ActiveSet, Chain, ChainRows, Vec3s};
    let scene = ClothSpec::new(30, 11).build::<f32>().unwrap();
    let model = &scene.model;
    let active = ActiveSet::all(model);
    let seen = [(); 3].map(|_| AtomicUsize::new(0));
    let shapes = AtomicUsize::new(0);
    let count = |b: &mut hooke::Block, r: ChainRows<f32>| {
        seen[r.stage].fetch_add(b.len(), Ordering::Relaxed);
        // Stage 0 evaluates at the state, the last writes no next point, two sums throughout.
        let ok = r.at.is_some() == (r.stage > 0)
            && r.next.is_some() == (r.stage < 2)
            && r.carried.iter().all(|c| c[0].len() == b.len())
            && r.a[2].len() == b.len();
        shapes.fetch_add(usize::from(!ok), Ordering::Relaxed);
    };
    let chain = Chain { stages: 3, carried: 2, update: &count };
    let (mut x, mut v) = (scene.initial.pos.clone(), Vec3s::zeros(model.node_inv_mass.len()));
    assert!(Cpu::serial().eval_chain(model, &active, &mut x, &mut v, &chain));
    for (s, n) in seen.iter().enumerate() {
        assert_eq!(n.load(Ordering::Relaxed), active.node_count(), "stage {s}: each active node once");
    }
    assert_eq!(shapes.load(Ordering::Relaxed), 0, "the fields handed to each stage");
    assert!(active.node_count() < 330, "the pinned corners are not handed over");
    // Declined, having done nothing: bands (threads on a split grid), spring lists, or switched off.
    for mut cpu in [
        Cpu::threads(3).unwrap().with_min_parallel(0),
        Cpu::serial().with_layout(Some(Layout::Pairs)),
        Cpu::serial().with_chains(false),
    ] {
        let before = seen[0].load(Ordering::Relaxed);
        assert!(!cpu.eval_chain(model, &active, &mut x, &mut v, &chain));
        assert_eq!(seen[0].load(Ordering::Relaxed), before);
    }
    // Threads on a grid too small to split run it on the calling thread.
    assert!(Cpu::threads(2).unwrap().eval_chain(model, &active, &mut x, &mut v, &chain));
}
