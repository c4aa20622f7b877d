//! Stability: bounds from `ω_max`, measured stable steps, implicit Euler at
//! large steps, typed blow-ups, the auto step, and energy without drift.

use hooke::model::{Body, SpringList, Springs};
use hooke::study::stability::{self, StabilityConfig, Verdict};
use hooke::study::{self, Bound, PowerIteration, Prepared, spectrum};
use hooke::{
    ActiveSet, Backend, ClothSpec, Cpu, IntegratorKind, Model, PaperMutex, Scene, SimError, Simulation, State,
    TimeStep, Vec3s, energy,
};

const SQRT8: f64 = 2.0 * std::f64::consts::SQRT_2;

fn undamped_cloth(n: usize) -> Scene<f64> {
    ClothSpec { damping: 0.0, ..ClothSpec::new(n, n) }.build::<f64>().unwrap()
}

#[test]
fn test_equation_bounds_are_the_textbook_ones() {
    let w = 1234.5;
    let close = |b: Bound, want: f64| {
        let got = b.dt().expect("a finite bound");
        assert!((got * w / want - 1.0).abs() < 1e-9, "{got} vs {}", want / w);
    };
    close(stability::bound(IntegratorKind::Euler, w, 0.0), 2.0);
    close(stability::bound(IntegratorKind::Verlet, w, 0.0), 2.0);
    close(stability::bound(IntegratorKind::Rk4, w, 0.0), SQRT8);
    assert_eq!(stability::bound(IntegratorKind::Midpoint, w, 0.0), Bound::Never);
    assert_eq!(stability::bound(IntegratorKind::Implicit, w, 0.0), Bound::Always);
    // Damping gives midpoint a finite range and shrinks symplectic Euler's.
    let mid = stability::bound(IntegratorKind::Midpoint, w, 0.05).dt().unwrap();
    assert!(mid > 0.0 && mid * w < 2.0);
    assert!(stability::bound(IntegratorKind::Euler, w, 0.05).dt().unwrap() * w < 2.0);
    // |R(iy)|² = 1 + y⁴/4 for midpoint.
    for y in [0.01, 0.1, 1.0] {
        let g = stability::growth_per_step(IntegratorKind::Midpoint, y, 0.0);
        assert!((g / (y.powi(4) / 4.0) - 1.0).abs() < 1e-6, "y {y}: {g}");
    }
}

/// A one-spring model: node 0 pinned at the origin, node 1 at (1, 0, 0) with
/// mass 1 and spring `k = ω²`, dashpot `c = 2ζω`: along the spring axis this
/// is exactly the test equation.
fn oscillator(w: f64, zeta: f64) -> Model<f64> {
    let list = SpringList::new(2, vec![0], vec![1], vec![1.0], vec![w * w], vec![2.0 * zeta * w]);
    Model {
        node_inv_mass: vec![0.0, 1.0],
        node_mass: vec![1.0, 1.0],
        springs: Springs::List(list),
        floor: None,
        surface_nodes: None,
        gravity: [0.0; 3],
        drag: 0.0,
        bodies: vec![Body { name: "oscillator".into(), nodes: 0..2, springs: 0..1 }],
        version: Model::<f64>::next_version(),
    }
}

#[test]
fn step_matrices_match_the_integrators() {
    let (w, amp) = (10.0, 1e-4);
    for kind in IntegratorKind::ALL {
        for zeta in [0.0, 0.1] {
            for y in [0.1, 0.7, 1.9] {
                let model = oscillator(w, zeta);
                let want = stability::step_matrix(kind, y, zeta);
                let mut backend = Cpu::serial();
                let mut integ = kind.make::<f64>();
                // Columns: a unit (scaled) displacement, then a unit velocity.
                for (col, (dx, dv)) in [(amp / w, 0.0), (0.0, amp)].into_iter().enumerate() {
                    let mut s = State::at_rest(Vec3s::from_f64(&[[0.0; 3], [1.0 + dx, 0.0, 0.0]]));
                    s.vel.set(1, [dv, 0.0, 0.0]);
                    let mut out = s.clone();
                    integ.step(&model, &ActiveSet::all(&model), &mut backend, &s, &mut out, y / w);
                    let got = [w * (out.pos.get(1)[0] - 1.0) / amp, out.vel.get(1)[0] / amp];
                    for row in 0..2 {
                        let e = (got[row] - want[row][col]).abs();
                        assert!(
                            e < 1e-6 * (1.0 + want[row][col].abs()),
                            "{} ζ {zeta} y {y} [{row}][{col}]: {} vs {}",
                            kind.name(),
                            got[row],
                            want[row][col]
                        );
                    }
                }
            }
        }
    }
}

#[test]
fn verlet_carried_matrix_matches_the_integrator() {
    // Verlet carries a(x₁, v*) into the next step; its running map acts on (x, v, a).
    let (w, zeta, h) = (10.0, 0.2, 0.15);
    let model = oscillator(w, zeta);
    let want = stability::verlet_carried_matrix(h, w * w, 2.0 * zeta * w);
    let mut integ = IntegratorKind::Verlet.make::<f64>();
    for (col, (dx, dv, da)) in [(1e-4, 0.0, 0.0), (0.0, 1e-4, 0.0), (0.0, 0.0, 1e-4)].into_iter().enumerate() {
        let mut s = State::at_rest(Vec3s::from_f64(&[[0.0; 3], [1.0 + dx, 0.0, 0.0]]));
        s.vel.set(1, [dv, 0.0, 0.0]);
        s.accel = Vec3s::from_f64(&[[0.0; 3], [da, 0.0, 0.0]]);
        s.accel_valid = true;
        let mut out = s.clone();
        integ.step(&model, &ActiveSet::all(&model), &mut Cpu::serial(), &s, &mut out, h);
        let got = [out.pos.get(1)[0] - 1.0, out.vel.get(1)[0], out.accel.get(1)[0]].map(|g| g / 1e-4);
        for row in 0..3 {
            assert!(
                (got[row] - want[row][col]).abs() < 1e-6 * (1.0 + want[row][col].abs()),
                "[{row}][{col}]: {} vs {}",
                got[row],
                want[row][col]
            );
        }
    }
    // Its limit with damping is below the fresh-state one, and matches 2/ω undamped.
    let running = stability::bound(IntegratorKind::Verlet, w, 0.2).dt().unwrap();
    let fresh = stability::bound(IntegratorKind::Euler, w, 0.0).dt().unwrap();
    assert!(running < fresh);
    assert!((stability::bound(IntegratorKind::Verlet, w, 0.0).dt().unwrap() * w - 2.0).abs() < 1e-9);
    assert!((stability::radius_squared3([[0.5, 0.0, 0.0], [0.0, -0.9, 0.0], [0.0, 0.0, 0.2]]) - 0.81).abs() < 1e-12);
}

#[test]
#[cfg_attr(debug_assertions, ignore = "release only (about 1 s there)")]
fn measured_stable_dt_matches_the_bounds_on_an_undamped_cloth() {
    let scene = undamped_cloth(20);
    let config = StabilityConfig::default();
    let prepared = Prepared::new(&scene, false, &config);
    let w = prepared.spectrum.w_max;
    assert!(w > 0.0 && prepared.spectrum.w_gershgorin >= w);
    for (kind, limit) in [(IntegratorKind::Euler, 2.0), (IntegratorKind::Rk4, SQRT8), (IntegratorKind::Verlet, 2.0)] {
        let r = prepared.measure(kind, &mut Cpu::serial(), &config);
        let ratio = r.dt_stable.unwrap() * w / limit;
        println!("{}: measured dt {:.4e} = {ratio:.4} x {limit:.3}/w_max", kind.name(), r.dt_stable.unwrap());
        assert!((ratio - 1.0).abs() < 0.1, "{}: {ratio}", kind.name());
        assert!(!r.stable_at_every_dt);
    }
    // Midpoint: energy grows at every dt tried, as |R(iy)|² = 1 + y⁴/4 says.
    let r = prepared.measure(IntegratorKind::Midpoint, &mut Cpu::serial(), &config);
    assert_eq!(r.dt_stable, None);
    assert_eq!(r.bound, Bound::Never);
    assert!(r.trials.iter().all(|t| t.verdict != Verdict::Stable));
    let measured: Vec<_> = r.trials.iter().filter(|t| t.growth_per_step.is_finite()).collect();
    assert!(measured.len() >= 5, "growth measured at {} dts", measured.len());
    for t in measured {
        let theory = t.y.powi(4) / 4.0;
        println!("midpoint y {:.3}: growth {:.4e} per step, theory {theory:.4e}", t.y, t.growth_per_step);
        assert!((t.growth_per_step / theory - 1.0).abs() < 0.05, "{} vs {theory}", t.growth_per_step);
    }
}

#[test]
#[cfg_attr(debug_assertions, ignore = "release only")]
fn a_nan_counts_as_a_blow_up() {
    let scene = undamped_cloth(8);
    let config = StabilityConfig::default();
    let prepared = Prepared::new(&scene, false, &config);
    let t = prepared.trial(IntegratorKind::Euler, &mut Cpu::serial(), 1e6, &config);
    assert!(matches!(t.verdict, Verdict::NonFinite | Verdict::BlowUp), "{t:?}");
    assert!(!t.verdict.is_stable());
}

#[test]
#[cfg_attr(debug_assertions, ignore = "release only (about 3 s there)")]
fn implicit_stays_finite_and_bounded_at_100x_the_explicit_limit() {
    let scene = ClothSpec::new(50, 50).build::<f64>().unwrap();
    let w = spectrum(&scene.model, &scene.initial.pos, PowerIteration::default()).w_max;
    let dt = 100.0 * 2.0 / w;
    let mut sim = Simulation::new(scene.clone(), IntegratorKind::Implicit, Box::new(Cpu::serial()), Some(dt)).unwrap();
    let e0 = sim.energy();
    let mut e_max = e0;
    let steps = 20;
    for _ in 0..steps {
        // `run` also checks the speeds against the scene's energy ceiling.
        sim.run(1).unwrap();
        let s = sim.state();
        assert!(s.is_finite());
        e_max = e_max.max(sim.energy());
        for i in 0..s.node_count() {
            let (p, p0) = (s.pos.get(i), scene.initial.pos.get(i));
            let d = ((p[0] - p0[0]).powi(2) + (p[1] - p0[1]).powi(2) + (p[2] - p0[2]).powi(2)).sqrt();
            assert!(d < 3.0, "node {i} moved {d} m");
        }
    }
    // Linearised once per step, the first large steps overshoot (the flat
    // cloth has no transverse stiffness at rest), then the energy decays to
    // the hanging equilibrium: below where it started.
    assert!(sim.energy() < e0, "energy {} J did not settle below {e0} J", sim.energy());
    // A hanging cloth: it fell and stayed in one piece.
    let list = scene.model.springs.as_list();
    let s = sim.state();
    let strain = (0..list.len())
        .map(|k| {
            let (a, b) = (s.pos.get(list.a[k] as usize), s.pos.get(list.b[k] as usize));
            let l = ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt();
            (l / list.rest[k] - 1.0).abs()
        })
        .fold(0.0, f64::max);
    println!(
        "dt {dt:.3e} s (100 x 2/w_max), {steps} steps: max strain {strain:.3}, energy {e0:.4} -> {:.4} J (peak {e_max:.4} J)",
        sim.energy()
    );
    assert!(strain < 1.0, "max strain {strain}");
    assert!(s.pos.sum_f64()[1] < 0.0);
}

#[test]
fn blow_up_is_a_typed_error_with_a_safe_suggestion() {
    let scene = ClothSpec::new(10, 10).build::<f64>().unwrap();
    let spec = spectrum(&scene.model, &scene.initial.pos, PowerIteration::default());
    let dt = 10.0 * 2.0 / spec.w_max;
    let mut sim = Simulation::new(scene, IntegratorKind::Euler, Box::new(Cpu::serial()), Some(dt)).unwrap();
    let frame = sim.steps_per_check();
    match sim.run(100 * frame) {
        Err(SimError::Unstable { step, time, suggested_dt }) => {
            assert!(step <= 100 * frame && time > 0.0);
            let auto = study::auto_dt(IntegratorKind::Euler, &spec);
            assert!((suggested_dt / auto - 1.0).abs() < 1e-9, "{suggested_dt} vs {auto}");
            assert!(suggested_dt < 2.0 / spec.w_max);
        }
        other => panic!("expected Unstable, got {other:?}"),
    }
}

#[test]
fn runaway_is_caught_before_it_overflows() {
    // Undamped midpoint without gravity at ω_max dt = 1.5, where its energy
    // grows 2.3x a step: overflow is about 1000 steps away, the speed ceiling
    // a dozen.
    let spec = ClothSpec { damping: 0.0, gravity: [0.0; 3], ..ClothSpec::new(6, 6) };
    let mut scene = spec.build::<f64>().unwrap();
    scene.initial.vel.set(10, [0.1, 0.2, 0.0]);
    let w = spectrum(&scene.model, &scene.initial.pos, PowerIteration::default()).w_max;
    let mut sim = Simulation::new(scene, IntegratorKind::Midpoint, Box::new(Cpu::serial()), Some(1.5 / w)).unwrap();
    let err = sim.run(1_000_000).unwrap_err();
    let SimError::Unstable { step, .. } = err else { panic!("{err:?}") };
    // Caught as a runaway while the state was still finite.
    assert!(step < 1_000_000);
    assert!(sim.state().is_finite(), "caught only at overflow (step {step})");
}

#[test]
fn auto_dt_is_a_safe_fraction_of_the_bound_and_runs() {
    let scene = ClothSpec::new(10, 10).build::<f64>().unwrap();
    let spec = spectrum(&scene.model, &scene.initial.pos, PowerIteration::default());
    for kind in IntegratorKind::ALL {
        let mut sim = Simulation::with_time_step(scene.clone(), kind, Box::new(Cpu::serial()), TimeStep::Auto).unwrap();
        let dt = sim.dt();
        match study::bound_for(kind, &spec) {
            Bound::Finite(b) => {
                assert!((dt / b - study::AUTO_SAFETY).abs() < 1e-9, "{}", kind.name());
                // Light damping: the safer bound is within a few percent of the one at w_max.
                let plain = stability::bound(kind, spec.w_max, spec.zeta).dt().unwrap();
                assert!(b <= plain && b > 0.95 * plain, "{}: {b} vs {plain}", kind.name());
            }
            Bound::Always => assert!(dt * spec.w_max > 2.0, "implicit takes large steps"),
            Bound::Never => unreachable!("the benchmark cloth is damped"),
        }
        // A quarter of a second of the hanging cloth at the auto step.
        let steps = (0.25 / dt).ceil() as u64;
        sim.run(steps).unwrap_or_else(|e| panic!("{}: {e}", kind.name()));
    }
    // Switching integrator under Auto picks the new one's step.
    let mut sim =
        Simulation::with_time_step(scene, IntegratorKind::Euler, Box::new(Cpu::serial()), TimeStep::Auto).unwrap();
    let euler = sim.dt();
    sim.set_integrator(IntegratorKind::Rk4);
    assert!(sim.dt() > euler);
    assert_eq!(sim.time_step(), TimeStep::Auto);
}

#[test]
#[cfg_attr(debug_assertions, ignore = "release only (about 1 s there)")]
fn symplectic_euler_energy_does_not_drift_over_10_s() {
    // The undamped hanging 10x10 cloth at the benchmark step for 10 s. The
    // energy error of symplectic Euler is O(dt) and oscillates; its envelope
    // widens as the swinging cloth feeds its stiff modes, but its trend (a
    // least-squares line through it) stays a small fraction of its swing.
    // RK4, dissipative, is the contrast: a tiny error that only trends down.
    let trend = |kind: IntegratorKind| {
        let scene = undamped_cloth(10);
        let dt = scene.dt;
        let mut sim = Simulation::new(scene, kind, Box::new(Cpu::serial()), None).unwrap();
        let e0 = sim.energy();
        let steps = (10.0 / dt).round() as u64;
        let mut samples = Vec::new();
        let mut kinetic = 0.0f64;
        for _ in 0..steps / 20 {
            sim.run(20).unwrap();
            samples.push((sim.state().time, sim.energy() - e0));
            kinetic = kinetic.max(energy::kinetic(sim.model(), sim.state()));
        }
        let n = samples.len() as f64;
        let (mt, me) = samples.iter().fold((0.0, 0.0), |a, s| (a.0 + s.0 / n, a.1 + s.1 / n));
        let (sxy, sxx) =
            samples.iter().fold((0.0, 0.0), |a, s| (a.0 + (s.0 - mt) * (s.1 - me), a.1 + (s.0 - mt).powi(2)));
        let drift = sxy / sxx * 10.0;
        let swing = samples.iter().map(|s| s.1.abs()).fold(0.0, f64::max);
        println!(
            "{}: max |E - E0| {swing:.3e} J, trend over 10 s {drift:.3e} J, kinetic energy up to {kinetic:.3e} J",
            kind.name()
        );
        (swing, drift, kinetic)
    };
    let (swing, drift, kinetic) = trend(IntegratorKind::Euler);
    assert!(swing < 1e-2 * kinetic, "bounded and small: {swing:e} J against {kinetic:e} J in motion");
    assert!(drift.abs() < 0.25 * swing, "no drift: trend {drift:e} J against a swing of {swing:e} J");
    let (swing, drift, _) = trend(IntegratorKind::Rk4);
    assert!(drift < 0.0 && drift.abs() > 0.5 * swing, "RK4 loses energy steadily: {drift:e} vs {swing:e}");
}

#[test]
#[cfg_attr(debug_assertions, ignore = "release only")]
fn implicit_runs_on_every_cpu_backend_with_identical_results() {
    // 80x80 = 6400 nodes: above the threaded backends' parallel threshold.
    let scene = ClothSpec::new(80, 80).build::<f32>().unwrap();
    let run = |backend: Box<dyn Backend<f32>>| {
        let mut sim = Simulation::new(scene.clone(), IntegratorKind::Implicit, backend, Some(4.0 * scene.dt)).unwrap();
        sim.run(5).unwrap();
        sim.state().pos.clone()
    };
    let serial = run(Box::new(Cpu::serial()));
    assert_eq!(serial, run(Box::new(Cpu::threads(2).unwrap())), "threads differ from serial");
    // The paper's mutex backend sums forces in scheduling order: close, not identical.
    let mutex = run(Box::new(PaperMutex::new(2).unwrap()));
    let d = (0..serial.len())
        .map(|i| (0..3).map(|c| (serial.get(i)[c] - mutex.get(i)[c]).abs()).fold(0.0, f64::max))
        .fold(0.0, f64::max);
    assert!(d < 1e-4, "paper-mutex differs by {d} m");
}
