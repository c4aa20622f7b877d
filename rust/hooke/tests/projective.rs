//! Projective dynamics: the iteration's properties (the objective falls, it
//! converges to the implicit step), the schemes' orders, pins, the factor's
//! reuse, determinism, stability at large steps, floor contact, and the
//! dashpot form leaving free fall alone.

use hooke::{
    ActiveSet, Backend, ClothSpec, Cpu, GlobalSolve, Integrator, IntegratorKind, Projective, ProjectiveSettings, Scene,
    Scheme, Simulation, State, TetSpec,
};

fn settings(scheme: Scheme, solve: GlobalSolve, iterations: u32, anderson: bool) -> ProjectiveSettings {
    ProjectiveSettings { scheme, solve, iterations, anderson }
}

fn kind(scheme: Scheme, solve: GlobalSolve, iterations: u32) -> IntegratorKind {
    IntegratorKind::Projective(settings(scheme, solve, iterations, true))
}

/// The cloth state after `steps` converged backward-Euler steps of `dt`:
/// a scene in motion, stretched and folding.
fn moving_cloth(w: usize, h: usize, damping: f64, dt: f64, steps: usize) -> (Scene<f64>, State<f64>) {
    let mut spec = ClothSpec::new(w, h);
    spec.damping = damping;
    let scene = spec.build::<f64>().unwrap();
    let mut sim = Simulation::new(
        scene.clone(),
        kind(Scheme::BackwardEuler, GlobalSolve::Direct, 200),
        Box::new(Cpu::serial()),
        Some(dt),
    )
    .unwrap();
    sim.set_sleep(None);
    sim.run(steps as u64).unwrap();
    (scene, sim.state().clone())
}

/// One step of `p` from `s`, with its objective traced.
fn traced_step(scene: &Scene<f64>, s: &State<f64>, p: ProjectiveSettings, dt: f64) -> (Vec<f64>, State<f64>) {
    let mut integ = Projective::<f64>::new(p);
    integ.trace_objective(true);
    let active = ActiveSet::all(&scene.model);
    let mut out = s.clone();
    integ.step(&scene.model, &active, &mut Cpu::serial(), s, &mut out, dt);
    (integ.objective_trace().to_vec(), out)
}

#[test]
fn the_objective_decreases_with_every_iteration() {
    // Undamped, so the objective is exactly the one the iterations minimise.
    let (scene, s) = moving_cloth(12, 12, 0.0, 1.0 / 60.0, 20);
    for scheme in Scheme::ALL {
        for anderson in [false, true] {
            for solve in [GlobalSolve::Direct, GlobalSolve::Multigrid] {
                let (trace, _) = traced_step(&scene, &s, settings(scheme, solve, 30, anderson), 1.0 / 60.0);
                assert_eq!(trace.len(), 31);
                let first_drop = trace[0] - trace[1];
                assert!(first_drop > 0.0, "{scheme:?} {solve:?}: the first iteration must lower the objective");
                if !anderson {
                    // Block coordinate descent: monotone (to round-off of the objective's f64 sum).
                    for k in 1..trace.len() {
                        assert!(
                            trace[k] <= trace[k - 1] + 1e-12 * trace[0].abs(),
                            "{scheme:?} {solve:?}: iteration {k} raised the objective: {} -> {}",
                            trace[k - 1],
                            trace[k]
                        );
                    }
                } else {
                    // Accelerated: not monotone step by step, but ends lower than plain iterations.
                    let (plain, _) = traced_step(&scene, &s, settings(scheme, solve, 30, false), 1.0 / 60.0);
                    assert!(trace[30] <= plain[30], "{scheme:?} {solve:?}: anderson ends higher than plain");
                }
            }
        }
    }
}

/// The gradient of the backward-Euler objective (undamped):
/// `M (x − y) + h² Σ k (|e| − L) ∂|e|/∂x`, as an RMS over free nodes, N/kg·s² (m).
fn be_gradient_rms(scene: &Scene<f64>, s: &State<f64>, x: &State<f64>, h: f64) -> f64 {
    let m = &scene.model;
    let n = s.node_count();
    let mut grad = vec![[0.0f64; 3]; n];
    for (i, gi) in grad.iter_mut().enumerate() {
        if m.node_inv_mass[i] > 0.0 {
            let (p, v, q) = (s.pos.get(i), s.vel.get(i), x.pos.get(i));
            for c in 0..3 {
                let y = p[c] + h * v[c] + h * h * m.gravity[c];
                gi[c] += m.node_mass[i] * (q[c] - y);
            }
        }
    }
    m.springs.for_each(|a, b, k, rest, _| {
        let (pa, pb) = (x.pos.get(a), x.pos.get(b));
        let e = [pb[0] - pa[0], pb[1] - pa[1], pb[2] - pa[2]];
        let l = (e[0] * e[0] + e[1] * e[1] + e[2] * e[2]).sqrt();
        let f = h * h * k * (l - rest) / l;
        for c in 0..3 {
            grad[a][c] -= f * e[c];
            grad[b][c] += f * e[c];
        }
    });
    let free: Vec<usize> = (0..n).filter(|&i| m.node_inv_mass[i] > 0.0).collect();
    let sum: f64 = free.iter().map(|&i| grad[i].iter().map(|g| g * g).sum::<f64>()).sum();
    // Scaled by the node mass: a position residual, m.
    (sum / free.len() as f64).sqrt() / m.node_mass[free[0]]
}

#[test]
fn iterations_converge_to_the_implicit_step() {
    // The backward-Euler step is the objective's minimiser: its gradient
    // vanishes there. It falls with the iterations, to round-off.
    let (scene, s) = moving_cloth(10, 10, 0.0, 1.0 / 60.0, 15);
    let h = 1.0 / 60.0;
    let mut last = f64::INFINITY;
    for it in [1, 4, 16, 64, 256] {
        let (_, x) = traced_step(&scene, &s, settings(Scheme::BackwardEuler, GlobalSolve::Direct, it, false), h);
        let g = be_gradient_rms(&scene, &s, &x, h);
        assert!(g < last, "{it} iterations: gradient {g:e} did not fall below {last:e}");
        last = g;
    }
    // Anderson acceleration: 60 iterations beat 256 plain ones; 150 converge to 1e-10 m.
    let (_, x) = traced_step(&scene, &s, settings(Scheme::BackwardEuler, GlobalSolve::Direct, 60, true), h);
    let g = be_gradient_rms(&scene, &s, &x, h);
    assert!(g < last, "60 accelerated iterations: gradient {g:e} m, plain 256: {last:e}");
    let (_, x) = traced_step(&scene, &s, settings(Scheme::BackwardEuler, GlobalSolve::Direct, 150, true), h);
    let g = be_gradient_rms(&scene, &s, &x, h);
    assert!(g < 1e-10, "150 accelerated iterations: gradient {g:e} m, expected a converged step");
}

/// RMS position error at `t_end` against `reference`.
fn rms(a: &State<f64>, b: &State<f64>) -> f64 {
    let n = a.node_count();
    let s: f64 = (0..n)
        .map(|i| {
            let (p, q) = (a.pos.get(i), b.pos.get(i));
            (0..3).map(|c| (p[c] - q[c]).powi(2)).sum::<f64>()
        })
        .sum();
    (s / n as f64).sqrt()
}

fn run_to(scene: &Scene<f64>, k: IntegratorKind, dt: f64, t_end: f64) -> State<f64> {
    let mut sim = Simulation::new(scene.clone(), k, Box::new(Cpu::serial()), Some(dt)).unwrap();
    sim.set_sleep(None);
    sim.run((t_end / dt).round() as u64).unwrap();
    sim.state().clone()
}

#[test]
fn backward_euler_is_first_order_and_the_others_second_order() {
    let scene = ClothSpec::new(8, 8).build::<f64>().unwrap();
    let t_end = 0.08;
    let reference = run_to(&scene, IntegratorKind::Rk4, 2e-5, t_end);
    for (scheme, order) in
        [(Scheme::BackwardEuler, 1.0), (Scheme::Bdf2, 2.0), (Scheme::Midpoint, 2.0), (Scheme::TrBdf2, 2.0)]
    {
        let dts = [2e-3, 1e-3, 5e-4];
        let errs: Vec<f64> = dts
            .iter()
            .map(|&dt| rms(&run_to(&scene, kind(scheme, GlobalSolve::Direct, 60), dt, t_end), &reference))
            .collect();
        let slope = (errs[0] / errs[2]).ln() / (dts[0] / dts[2]).ln();
        assert!(
            (slope - order).abs() < 0.25,
            "{scheme:?}: observed order {slope:.3} (errors {errs:?}), expected {order}"
        );
    }
}

#[test]
fn pinned_nodes_stay_bitwise_and_the_factor_is_reused() {
    let scene = ClothSpec::new(20, 20).build::<f32>().unwrap();
    for solve in GlobalSolve::ALL {
        // Jacobi sweeps need many more iterations than a solve to hold the cloth up.
        let it = if solve == GlobalSolve::Chebyshev { 60 } else { 5 };
        let mut sim =
            Simulation::new(scene.clone(), kind(Scheme::Bdf2, solve, it), Box::new(Cpu::serial()), Some(1.0 / 60.0))
                .unwrap();
        sim.run(60).unwrap();
        for i in [0, 19] {
            assert_eq!(sim.state().pos.get_t(i), scene.initial.pos.get_t(i), "{solve:?}: pin {i} moved");
            assert_eq!(sim.state().vel.get_t(i), [0.0; 3], "{solve:?}: pin {i} has a velocity");
        }
        assert!(sim.state().pos.sum_f64()[1] < -1.0, "{solve:?}: the cloth should hang down");
        let factored = solve != GlobalSolve::Chebyshev;
        let stats = sim.solver_stats().unwrap();
        assert_eq!(stats.factorizations, u64::from(factored), "{solve:?}: one factor for 60 steps");
        assert_eq!(stats.iterations, it as u64);
        sim.set_dt(1.0 / 120.0).unwrap();
        sim.run(2).unwrap();
        let stats = sim.solver_stats().unwrap();
        assert_eq!(stats.factorizations, 2 * u64::from(factored), "{solve:?}: a new dt refactors once");
        if factored {
            assert!(stats.factor_mb > 0.0 && stats.factor_ms > 0.0);
        }
    }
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

#[test]
fn serial_equals_threads_bit_for_bit() {
    let cloth = ClothSpec::new(36, 30).build::<f32>().unwrap();
    let drop = hooke::DropSpec { target_nodes: 3858 }.to_tet().unwrap().build::<f32>().unwrap();
    for (name, scene) in [("cloth", &cloth), ("drop", &drop)] {
        for solve in GlobalSolve::ALL.into_iter().filter(|s| s.supports(&scene.model)) {
            let it = if solve == GlobalSolve::Chebyshev { 60 } else { 6 };
            let run = |b: Box<dyn Backend<f32>>| {
                let mut sim =
                    Simulation::new(scene.clone(), kind(Scheme::Bdf2, solve, it), b, Some(1.0 / 60.0)).unwrap();
                sim.set_sleep(None);
                sim.run(30).unwrap();
                sim.state().clone()
            };
            let serial = run(Box::new(Cpu::serial()));
            let threads = run(Box::new(Cpu::threads(3).unwrap().with_min_parallel(0)));
            assert!(same_bits(&serial, &threads), "{name} {solve:?}: serial and threads differ");
        }
    }
}

#[test]
fn one_iteration_is_the_same_with_and_without_anderson() {
    // Anderson's first step is the plain one, so a single iteration skips it.
    let cloth = ClothSpec::new(24, 20).build::<f32>().unwrap();
    for solve in [GlobalSolve::Direct, GlobalSolve::Multigrid] {
        for scheme in [Scheme::Bdf2, Scheme::TrBdf2] {
            let run = |anderson: bool| {
                let k = IntegratorKind::Projective(settings(scheme, solve, 1, anderson));
                let mut sim = Simulation::new(cloth.clone(), k, Box::new(Cpu::serial()), Some(1.0 / 60.0)).unwrap();
                sim.set_sleep(None);
                sim.run(20).unwrap();
                sim.state().clone()
            };
            assert!(same_bits(&run(true), &run(false)), "{solve:?} {scheme:?}");
        }
    }
}

/// Largest `|l/L − 1|` over the springs.
fn max_strain<T: hooke::Real>(scene: &Scene<T>, s: &State<T>) -> f64 {
    let mut m = 0.0f64;
    scene.model.springs.for_each(|a, b, _, rest, _| {
        let (p, q) = (s.pos.get(a), s.pos.get(b));
        let l = ((q[0] - p[0]).powi(2) + (q[1] - p[1]).powi(2) + (q[2] - p[2]).powi(2)).sqrt();
        m = m.max((l / rest.to_f64() - 1.0).abs());
    });
    m
}

#[test]
fn stable_at_a_thirtieth_of_a_second_with_any_iteration_count() {
    // The tet bodies' bound: a spring-only tet mesh has no volume term, and
    // after landing its most distorted edges reach 49-63% strain even with
    // explicit Euler at 1e-4 s, so for them the bound is 100%: no edge collapses
    // or doubles.
    let scenes = [
        ("cloth 40x40", ClothSpec::new(40, 40).build::<f32>().unwrap(), 0.5),
        (
            "box",
            TetSpec::shape(hooke::hooke_mesh::Shape::Box, hooke::hooke_mesh::Resolution::Small).build::<f32>().unwrap(),
            1.0,
        ),
        (
            "torus",
            TetSpec::shape(hooke::hooke_mesh::Shape::Torus, hooke::hooke_mesh::Resolution::Small)
                .build::<f32>()
                .unwrap(),
            1.0,
        ),
    ];
    for (name, scene, bound) in &scenes {
        for solve in [GlobalSolve::Direct, GlobalSolve::Multigrid].into_iter().filter(|s| s.supports(&scene.model)) {
            for scheme in [Scheme::BackwardEuler, Scheme::Bdf2, Scheme::TrBdf2] {
                for it in [1, 2, 5] {
                    let k = kind(scheme, solve, it);
                    let mut sim = Simulation::new(scene.clone(), k, Box::new(Cpu::serial()), Some(1.0 / 30.0)).unwrap();
                    sim.run(60).unwrap_or_else(|e| panic!("{name} {}: {e}", k.label()));
                    let strain = max_strain(scene, sim.state());
                    assert!(strain <= *bound, "{name} {}: max strain {strain:.3} after 2 s", k.label());
                }
            }
        }
    }
}

#[test]
fn a_dropped_body_lands_and_rests_on_the_floor() {
    for scheme in [Scheme::Bdf2, Scheme::TrBdf2] {
        lands_and_rests(scheme);
    }
}

fn lands_and_rests(scheme: Scheme) {
    let scene =
        TetSpec::shape(hooke::hooke_mesh::Shape::Sphere, hooke::hooke_mesh::Resolution::Small).build::<f32>().unwrap();
    let mut sim = Simulation::new(
        scene.clone(),
        kind(scheme, GlobalSolve::Direct, 10),
        Box::new(Cpu::serial()),
        Some(1.0 / 60.0),
    )
    .unwrap();
    sim.set_sleep(None);
    sim.run(180).unwrap();
    let n = scene.initial.node_count() as f64;
    let start_y = scene.initial.pos.sum_f64()[1] / n;
    // Over the fourth second: on the floor, at rest (the centre of mass still
    // within 5 mm; contact nodes jitter by about g dt, as with every integrator).
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for _ in 0..60 {
        sim.run(1).unwrap();
        let s = sim.state();
        let lowest = s.pos.y.iter().copied().fold(f32::INFINITY, f32::min);
        assert!(lowest >= 0.0, "{scheme:?}: a node is below the floor: {lowest}");
        let mean_y = s.pos.sum_f64()[1] / n;
        (lo, hi) = (lo.min(mean_y), hi.max(mean_y));
    }
    assert!(
        hi < start_y - 0.4,
        "{scheme:?}: the sphere should have fallen 0.5 m onto the floor (mean height {hi:.3} m)"
    );
    assert!(hi - lo < 5e-3, "{scheme:?}: the sphere still moves: its centre of mass spans {:.1} mm", (hi - lo) * 1e3);
    let s = sim.state();
    let rms_speed =
        (s.vel.x.iter().chain(&s.vel.y).chain(&s.vel.z).map(|v| (*v as f64).powi(2)).sum::<f64>() / n).sqrt();
    assert!(rms_speed < 9.81 / 60.0, "{scheme:?}: RMS speed {rms_speed:.3} m/s, above the contact jitter g dt");
}

#[test]
fn dashpots_do_not_slow_free_fall() {
    // An unpinned cloth in free fall moves rigidly: no relative velocity, no
    // dashpot force, the same motion as without dashpots.
    let mut spec = ClothSpec::new(10, 10);
    spec.pin_corners = false;
    let mut fall = |c: f64| {
        spec.damping = c;
        let mut sim = Simulation::new(
            spec.build::<f64>().unwrap(),
            kind(Scheme::Bdf2, GlobalSolve::Direct, 5),
            Box::new(Cpu::serial()),
            Some(1.0 / 60.0),
        )
        .unwrap();
        sim.set_sleep(None);
        sim.run(30).unwrap();
        sim.state().pos.sum_f64()[1] / 100.0
    };
    let (damped, free) = (fall(0.5), fall(0.0));
    assert!((damped - free).abs() < 1e-9, "dashpots changed free fall: {damped} vs {free}");
    // BDF2 from rest under gravity: within a few percent of −g t²/2 at t = 0.5 s.
    assert!((free + 0.5 * 9.81 * 0.25).abs() < 0.05 * 1.23, "fell {free} m");
}
