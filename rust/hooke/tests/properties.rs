//! Property tests over randomized scenes: stiffness 1e-2…1e6 N/m, dt over six
//! decades, masses, damping, drag, gravity, every integrator, f32 and f64.
//! Whatever the draw: no panic, and after one frame either a finite state or
//! a typed `Unstable`; invalid parameters are a typed `SceneError`.
//!
//! A fixed-seed generator (SplitMix64) keeps failures reproducible: the case
//! number and its parameters are printed on failure. `HOOKE_PROPERTY_CASES`
//! sets the number of cases (default 48 in release, 6 in debug builds).

use hooke::{ClothSpec, Cpu, IntegratorKind, Real, SimError, Simulation, TimeStep};

struct Rng(u64);

impl Rng {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Log-uniform in [lo, hi].
    fn log(&mut self, lo: f64, hi: f64) -> f64 {
        (lo.ln() + self.next() * (hi.ln() - lo.ln())).exp()
    }

    fn pick<T: Copy>(&mut self, items: &[T]) -> T {
        items[((self.next() * items.len() as f64) as usize).min(items.len() - 1)]
    }

    fn chance(&mut self, p: f64) -> bool {
        self.next() < p
    }
}

fn cases() -> u64 {
    let default = if cfg!(debug_assertions) { 6 } else { 48 };
    std::env::var("HOOKE_PROPERTY_CASES").ok().and_then(|s| s.parse().ok()).unwrap_or(default)
}

fn random_spec(rng: &mut Rng) -> ClothSpec {
    let n = 2 + (rng.next() * 7.0) as usize;
    let m = 2 + (rng.next() * 7.0) as usize;
    let mut spec = ClothSpec::new(n, m);
    spec.structural_k = rng.log(1e-2, 1e6);
    spec.shear_k = if rng.chance(0.2) { 0.0 } else { rng.log(1e-2, 1e6) };
    spec.bending_k = if rng.chance(0.2) { 0.0 } else { rng.log(1e-2, 1e6) };
    spec.damping = if rng.chance(0.3) { 0.0 } else { rng.log(1e-6, 1e2) };
    spec.areal_density = rng.log(1e-3, 1e3);
    spec.drag = if rng.chance(0.7) { 0.0 } else { rng.log(1e-3, 1e2) };
    spec.gravity = if rng.chance(0.2) {
        [0.0; 3]
    } else {
        [20.0 * rng.next() - 10.0, -30.0 * rng.next(), 20.0 * rng.next() - 10.0]
    };
    spec.pin_corners = rng.chance(0.7);
    spec
}

/// One frame of a random scene at a random dt: finite, or a typed `Unstable`.
fn one_frame<T: Real>(spec: &ClothSpec, kind: IntegratorKind, dt: f64, label: &str) {
    let scene = spec.build::<T>().unwrap_or_else(|e| panic!("{label}: valid spec refused: {e}"));
    let mut sim =
        Simulation::new(scene, kind, Box::new(Cpu::serial()), Some(dt)).unwrap_or_else(|e| panic!("{label}: {e}"));
    let frame = sim.steps_per_check();
    match sim.run(frame) {
        Ok(()) => assert!(sim.state().is_finite(), "{label}: Ok but not finite"),
        Err(SimError::Unstable { suggested_dt, step, .. }) => {
            assert!(suggested_dt.is_finite() && suggested_dt > 0.0, "{label}: suggested dt {suggested_dt}");
            assert!(step <= frame, "{label}: caught at step {step}, after the frame of {frame} steps");
        }
        Err(e) => panic!("{label}: unexpected {e}"),
    }
}

#[test]
fn random_scenes_one_frame_finite_or_typed_unstable() {
    let mut rng = Rng(0x4B_4F4F_4B45);
    for case in 0..cases() {
        let spec = random_spec(&mut rng);
        let kind = rng.pick(&IntegratorKind::ALL);
        let dt = rng.log(1e-6, 1.0);
        let f64_run = rng.chance(0.5);
        let label =
            format!("case {case}: {} dt {dt:.3e} {} {spec:?}", kind.name(), if f64_run { "f64" } else { "f32" });
        if f64_run { one_frame::<f64>(&spec, kind, dt, &label) } else { one_frame::<f32>(&spec, kind, dt, &label) }
    }
}

#[test]
fn random_scenes_at_the_auto_step_run_a_frame() {
    let mut rng = Rng(0xA070);
    for case in 0..cases() {
        let spec = random_spec(&mut rng);
        let kind = rng.pick(&IntegratorKind::ALL);
        let label = format!("case {case}: {} auto {spec:?}", kind.name());
        let scene = spec.build::<f64>().unwrap();
        let mut sim = Simulation::with_time_step(scene, kind, Box::new(Cpu::serial()), TimeStep::Auto)
            .unwrap_or_else(|e| panic!("{label}: {e}"));
        let dt = sim.dt();
        assert!(dt > 0.0 && dt <= hooke::study::AUTO_MAX_DT, "{label}: dt {dt}");
        let frame = sim.steps_per_check();
        sim.run(frame).unwrap_or_else(|e| panic!("{label}: dt {dt:.3e}: {e}"));
    }
}

#[test]
fn invalid_parameters_are_typed_errors() {
    let mut rng = Rng(0xBAD);
    for case in 0..4 * cases() {
        let mut spec = random_spec(&mut rng);
        let bad = rng.pick(&[f64::NAN, -1.0, f64::INFINITY, -1e-9]);
        match rng.pick(&[0, 1, 2, 3, 4, 5]) {
            0 => spec.structural_k = bad,
            1 => spec.shear_k = bad,
            2 => spec.bending_k = bad,
            3 => spec.damping = bad,
            4 => spec.areal_density = bad,
            _ => spec.drag = bad,
        }
        assert!(spec.build::<f32>().is_err(), "case {case}: accepted {spec:?}");
        // Bad time steps are typed too.
        let good = ClothSpec::new(3, 3).build::<f64>().unwrap();
        let dt = rng.pick(&[0.0, -1e-3, f64::NAN, f64::INFINITY]);
        let r = Simulation::new(good, IntegratorKind::ALL[case as usize % 5], Box::new(Cpu::serial()), Some(dt));
        assert!(matches!(r, Err(SimError::InvalidDt(_))), "case {case}: dt {dt}");
    }
}
