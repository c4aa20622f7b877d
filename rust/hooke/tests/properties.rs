//! Property tests over randomized scenes: stiffness 1e-2…1e6 N/m, dt over six
//! decades, masses, damping, drag, gravity, every integrator, f32 and f64.
//! Whatever the draw: no panic, and after one frame either a finite state or
//! a typed `Unstable`; invalid parameters are a typed `SceneError`.
//!
//! Cases come from `proptest` with a fixed seed, so a run is reproducible; a
//! failure is shrunk to a minimal scene and printed. `HOOKE_PROPERTY_CASES`
//! sets the number of cases (default 48 in release, 6 in debug builds);
//! `PROPTEST_RNG_SEED` draws other cases.

use hooke::{ClothSpec, Cpu, IntegratorKind, Real, SimError, Simulation, TimeStep};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed};

fn cases() -> u32 {
    let default = if cfg!(debug_assertions) { 6 } else { 48 };
    std::env::var("HOOKE_PROPERTY_CASES").ok().and_then(|s| s.parse().ok()).unwrap_or(default)
}

/// `cases` cases from a fixed seed (unless `PROPTEST_RNG_SEED` says otherwise), no files written.
fn config(cases: u32) -> Config {
    let mut config = Config { cases, failure_persistence: None, ..Config::default() };
    if std::env::var_os("PROPTEST_RNG_SEED").is_none() {
        config.rng_seed = RngSeed::Fixed(0x004B_4F4F_4B45);
    }
    config
}

/// Log-uniform in [lo, hi].
fn log_uniform(lo: f64, hi: f64) -> impl Strategy<Value = f64> {
    (lo.ln()..=hi.ln()).prop_map(f64::exp)
}

/// Zero with probability `p_zero` (in percent), else log-uniform in [lo, hi].
fn maybe_zero(p_zero: u32, lo: f64, hi: f64) -> impl Strategy<Value = f64> {
    prop_oneof![p_zero => Just(0.0), (100 - p_zero) => log_uniform(lo, hi)]
}

fn integrator() -> impl Strategy<Value = IntegratorKind> {
    prop::sample::select(IntegratorKind::ALL.to_vec())
}

fn gravity() -> impl Strategy<Value = [f64; 3]> {
    prop_oneof![
        1 => Just([0.0; 3]),
        4 => (-10.0..=10.0, -30.0..=0.0, -10.0..=10.0).prop_map(|(x, y, z)| [x, y, z]),
    ]
}

fn spec() -> impl Strategy<Value = ClothSpec> {
    (
        (2usize..=8, 2usize..=8),
        log_uniform(1e-2, 1e6),
        maybe_zero(20, 1e-2, 1e6),
        maybe_zero(20, 1e-2, 1e6),
        maybe_zero(30, 1e-6, 1e2),
        log_uniform(1e-3, 1e3),
        maybe_zero(70, 1e-3, 1e2),
        gravity(),
        prop::bool::weighted(0.7),
    )
        .prop_map(
            |((w, h), structural_k, shear_k, bending_k, damping, areal_density, drag, gravity, pin_corners)| {
                ClothSpec {
                    structural_k,
                    shear_k,
                    bending_k,
                    damping,
                    areal_density,
                    drag,
                    gravity,
                    pin_corners,
                    ..ClothSpec::new(w, h)
                }
            },
        )
}

/// One frame of a random scene at a random dt: finite, or a typed `Unstable`.
fn one_frame<T: Real>(spec: &ClothSpec, kind: IntegratorKind, dt: f64) -> Result<(), TestCaseError> {
    let scene = spec.build::<T>().map_err(|e| TestCaseError::fail(format!("valid spec refused: {e}")))?;
    let mut sim = Simulation::new(scene, kind, Box::new(Cpu::serial()), Some(dt))
        .map_err(|e| TestCaseError::fail(format!("valid dt refused: {e}")))?;
    let frame = sim.steps_per_check();
    match sim.run(frame) {
        Ok(()) => prop_assert!(sim.state().is_finite(), "Ok but not finite"),
        Err(SimError::Unstable { suggested_dt, step, .. }) => {
            prop_assert!(suggested_dt.is_finite() && suggested_dt > 0.0, "suggested dt {suggested_dt}");
            // The suggestion is a step that was not just tried.
            prop_assert!(suggested_dt < 0.95 * sim.dt(), "suggested dt {suggested_dt} at dt {}", sim.dt());
            prop_assert!(step <= frame, "caught at step {step}, after the frame of {frame} steps");
        }
        Err(e) => prop_assert!(false, "unexpected {e}"),
    }
    Ok(())
}

proptest! {
    #![proptest_config(config(cases()))]

    #[test]
    fn random_scenes_one_frame_finite_or_typed_unstable(
        spec in spec(),
        kind in integrator(),
        dt in log_uniform(1e-6, 1.0),
        f64_run in any::<bool>(),
    ) {
        if f64_run { one_frame::<f64>(&spec, kind, dt)? } else { one_frame::<f32>(&spec, kind, dt)? }
    }

    #[test]
    fn random_scenes_at_the_auto_step_run_a_frame(spec in spec(), kind in integrator()) {
        let scene = spec.build::<f64>().unwrap();
        let mut sim = Simulation::with_time_step(scene, kind, Box::new(Cpu::serial()), TimeStep::Auto)
            .map_err(|e| TestCaseError::fail(format!("auto step refused: {e}")))?;
        let dt = sim.dt();
        prop_assert!(dt > 0.0 && dt <= hooke::study::AUTO_MAX_DT, "dt {dt}");
        let frame = sim.steps_per_check();
        if let Err(e) = sim.run(frame) {
            prop_assert!(false, "dt {dt:.3e}: {e}");
        }
    }
}

/// Which parameter of a valid spec is made invalid.
#[derive(Clone, Copy, Debug)]
enum Field {
    Structural,
    Shear,
    Bending,
    Damping,
    Density,
    Drag,
}

proptest! {
    #![proptest_config(config(4 * cases()))]

    #[test]
    fn invalid_parameters_are_typed_errors(
        mut spec in spec(),
        field in prop::sample::select(vec![
            Field::Structural, Field::Shear, Field::Bending, Field::Damping, Field::Density, Field::Drag,
        ]),
        bad in prop::sample::select(vec![f64::NAN, -1.0, f64::INFINITY, -1e-9]),
        bad_dt in prop::sample::select(vec![0.0, -1e-3, f64::NAN, f64::INFINITY, 1e39, f64::MAX, 1e-46]),
        kind in integrator(),
    ) {
        match field {
            Field::Structural => spec.structural_k = bad,
            Field::Shear => spec.shear_k = bad,
            Field::Bending => spec.bending_k = bad,
            Field::Damping => spec.damping = bad,
            Field::Density => spec.areal_density = bad,
            Field::Drag => spec.drag = bad,
        }
        prop_assert!(spec.build::<f32>().is_err(), "accepted {spec:?}");
        // Bad time steps are typed too, including those f32 cannot hold (0 or infinite there).
        let good = ClothSpec::new(3, 3).build::<f32>().unwrap();
        let r = Simulation::new(good, kind, Box::new(Cpu::serial()), Some(bad_dt));
        prop_assert!(matches!(r, Err(SimError::InvalidDt(_))), "dt {bad_dt}");
    }
}
