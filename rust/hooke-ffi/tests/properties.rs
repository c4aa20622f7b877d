//! The exported API under random use: random `SceneConfig`s, valid and hostile, then random
//! call sequences (stepping, every setter, pokes, backend and integrator swaps, reset, the
//! reads, and close), half of them from two threads at once on one simulation.
//!
//! Whatever the draw: no panic anywhere (a panic hook counts them, caught or not), every
//! error is a typed, explained `InvalidConfig`, `Unstable` or `GpuUnavailable` (never
//! `Internal`, the case a caught panic becomes), a refused change leaves the config as it
//! was, and `reset()` returns the nodes to where they started.
//!
//! `proptest` draws the cases from a fixed seed and shrinks a failure to a minimal config
//! and sequence. `HOOKE_PROPERTY_CASES` sets the number of cases (default 64 in release,
//! 8 in debug builds); `PROPTEST_RNG_SEED` draws other cases.

use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};

use hooke_ffi::{Backend, HookeError, Integrator, ModelKind, SceneConfig, Simulation, StepReport, Vector3};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed};

fn cases() -> u32 {
    let default = if cfg!(debug_assertions) { 8 } else { 64 };
    std::env::var("HOOKE_PROPERTY_CASES").ok().and_then(|s| s.parse().ok()).unwrap_or(default)
}

fn config(cases: u32) -> Config {
    let mut config = Config { cases, failure_persistence: None, ..Config::default() };
    if std::env::var_os("PROPTEST_RNG_SEED").is_none() {
        config.rng_seed = RngSeed::Fixed(0x0048_6F6F_6B65);
    }
    config
}

/// Panics anywhere in the process, counted by a hook installed once (caught ones included:
/// the FFI catches them and would otherwise only return `Internal`).
static PANICS: AtomicUsize = AtomicUsize::new(0);

fn count_panics() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        let previous = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            PANICS.fetch_add(1, Ordering::SeqCst);
            previous(info);
        }));
    });
}

/// Values that must be refused wherever a finite (usually positive) number is expected.
fn hostile() -> impl Strategy<Value = f64> {
    prop::sample::select(vec![
        f64::NAN,
        f64::INFINITY,
        f64::NEG_INFINITY,
        -1.0,
        0.0,
        -0.0,
        f64::MIN_POSITIVE,
        1e-300,
        f64::MAX,
        1e300,
    ])
}

fn log_uniform(lo: f64, hi: f64) -> impl Strategy<Value = f64> {
    (lo.ln()..=hi.ln()).prop_map(f64::exp)
}

/// A parameter: left out (the default), a plausible value (a tenth to ten times the
/// model's default, which keeps a frame to a few hundred steps), or a hostile one.
fn parameter(default: f64) -> impl Strategy<Value = Option<f64>> {
    prop_oneof![
        12 => Just(None),
        12 => log_uniform(default / 10.0, default * 10.0).prop_map(Some),
        1 => hostile().prop_map(Some),
    ]
}

/// Stiffness, damping, density and drag of the model (`SceneConfig` units), each a [`parameter`].
type Parameters = (Option<f64>, Option<f64>, Option<f64>, Option<f64>);

fn parameters(model: ModelKind) -> impl Strategy<Value = Parameters> {
    let (stiffness, damping, density) = match model {
        ModelKind::Cloth => (50.0, 0.002, 0.1),
        _ => (2e4, 1e-3, 200.0),
    };
    (parameter(stiffness), parameter(damping), parameter(density), parameter(0.5))
}

fn model() -> impl Strategy<Value = ModelKind> {
    // Mostly cloth: the tet bodies and drops cost a mesh build per case.
    prop_oneof![
        12 => Just(ModelKind::Cloth),
        1 => Just(ModelKind::Box),
        1 => Just(ModelKind::Sphere),
        1 => Just(ModelKind::Torus),
        2 => Just(ModelKind::Drop),
    ]
}

fn resolution(model: ModelKind) -> BoxedStrategy<String> {
    let junk = prop::sample::select(vec![
        "",
        " ",
        "0",
        "-1",
        "nan",
        "x",
        "4x",
        "x4",
        "4x4x4",
        "1e3",
        "0x0",
        "1x9",
        "huge",
        "18446744073709551616",
        "99999999x99999999",
        "4294967297x2",
        "\u{7f}",
        "١٢x١٢",
    ])
    .prop_map(String::from);
    match model {
        ModelKind::Cloth => prop_oneof![
            18 => (2usize..=12, 2usize..=12).prop_map(|(w, h)| format!("{w}x{h}")),
            1 => junk,
            1 => "[0-9x -]{0,5}",
        ]
        .boxed(),
        ModelKind::Box | ModelKind::Sphere | ModelKind::Torus => prop_oneof![
            12 => Just("small".to_string()),
            2 => prop::sample::select(vec![" Small ", "SMALL", "medium", "large"]).prop_map(String::from),
            1 => junk,
        ]
        .boxed(),
        ModelKind::Drop => prop_oneof![
            12 => (50usize..=500).prop_map(|n| n.to_string()),
            1 => junk,
        ]
        .boxed(),
    }
}

fn integrator() -> impl Strategy<Value = Integrator> {
    prop::sample::select(vec![
        Integrator::Euler,
        Integrator::Midpoint,
        Integrator::Rk4,
        Integrator::Verlet,
        Integrator::Implicit,
    ])
}

fn backend() -> impl Strategy<Value = Backend> {
    // The GPU ones are rare: with an adapter (a CPU rasteriser in `make test`) each costs a
    // device simulation build.
    prop_oneof![
        24 => Just(Backend::Serial),
        12 => Just(Backend::Threads),
        8 => Just(Backend::PaperMutex),
        1 => Just(Backend::Gpu),
        1 => Just(Backend::GpuHybrid),
    ]
}

fn gravity() -> impl Strategy<Value = Option<Vector3>> {
    let component = prop_oneof![30 => -20.0..=20.0, 1 => hostile()];
    prop_oneof![
        2 => Just(None),
        3 => (component.clone(), component.clone(), component).prop_map(|(x, y, z)| Some(Vector3 { x, y, z })),
    ]
}

fn scene_config() -> impl Strategy<Value = SceneConfig> {
    let threads = prop_oneof![
        15 => Just(None),
        4 => (1u32..=4).prop_map(Some),
        1 => prop::sample::select(vec![0, 257, 100_000, u32::MAX]).prop_map(Some),
    ];
    let dt = prop_oneof![8 => Just(None), 7 => log_uniform(1e-4, 1e-2).prop_map(Some), 1 => hostile().prop_map(Some)];
    let frame_time = prop_oneof![
        10 => Just(None),
        5 => log_uniform(1e-3, 0.05).prop_map(Some),
        1 => prop::sample::select(vec![2.0, 1.0 + 1e-9]).prop_map(Some),
        1 => hostile().prop_map(Some),
    ];
    (model(), integrator(), backend(), threads, dt, frame_time, gravity(), any::<bool>()).prop_flat_map(
        |(model, integrator, backend, threads, dt, frame_time, gravity, report_energy)| {
            (resolution(model), parameters(model)).prop_map(move |(resolution, parameters)| {
                let (stiffness, damping, density, drag) = parameters;
                SceneConfig {
                    threads,
                    stiffness,
                    damping,
                    density,
                    drag,
                    gravity,
                    dt,
                    frame_time,
                    report_energy,
                    ..SceneConfig::new(model, &resolution, integrator, backend)
                }
            })
        },
    )
}

/// One call on a simulation.
#[derive(Clone, Debug)]
enum Call {
    Step(u32),
    SetIntegrator(Integrator),
    SetBackend(Backend),
    SetDt(Option<f64>),
    SetStiffnessScale(f64),
    SetDamping(f64),
    SetDrag(f64),
    SetGravity(f64, f64, f64),
    SetReportEnergy(bool),
    Poke {
        at: [f64; 3],
        radius: f64,
        impulse: [f64; 3],
    },
    Reset,
    /// The reads: positions, triangles, counts, dt, config.
    Read,
    /// Drops this thread's handle (Kotlin's `close()`); the thread makes no more calls.
    Close,
}

fn call() -> impl Strategy<Value = Call> {
    let finite_or_hostile = |lo: f64, hi: f64| prop_oneof![8 => lo..=hi, 1 => hostile()];
    prop_oneof![
        12 => prop_oneof![10 => 0u32..=2, 1 => 3u32..=6, 1 => Just(u32::MAX)].prop_map(Call::Step),
        3 => integrator().prop_map(Call::SetIntegrator),
        3 => backend().prop_map(Call::SetBackend),
        2 => prop_oneof![Just(None), log_uniform(1e-4, 1e-2).prop_map(Some), hostile().prop_map(Some)]
            .prop_map(Call::SetDt),
        2 => finite_or_hostile(0.1, 10.0).prop_map(Call::SetStiffnessScale),
        2 => finite_or_hostile(0.0, 0.1).prop_map(Call::SetDamping),
        2 => finite_or_hostile(0.0, 10.0).prop_map(Call::SetDrag),
        2 => (finite_or_hostile(-20.0, 20.0), finite_or_hostile(-20.0, 20.0), finite_or_hostile(-20.0, 20.0))
            .prop_map(|(x, y, z)| Call::SetGravity(x, y, z)),
        1 => any::<bool>().prop_map(Call::SetReportEnergy),
        3 => (
            [finite_or_hostile(-1.0, 1.0), finite_or_hostile(-1.0, 1.5), finite_or_hostile(-1.0, 1.0)],
            prop_oneof![4 => 1e-3..=1.0, 1 => hostile()],
            [finite_or_hostile(-1e-2, 1e-2), finite_or_hostile(-1e-2, 1e-2), finite_or_hostile(-1e-2, 1e-2)],
        )
            .prop_map(|(at, radius, impulse)| Call::Poke { at, radius, impulse }),
        2 => Just(Call::Reset),
        3 => Just(Call::Read),
        1 => Just(Call::Close),
    ]
}

/// A typed error with its explanation, or a test failure naming what came back.
fn check_error(what: &str, e: &HookeError, gpu_involved: bool) -> Result<(), TestCaseError> {
    match e {
        HookeError::InvalidConfig { reason } => prop_assert!(!reason.is_empty(), "{what}: empty reason"),
        HookeError::Unstable { step, time, suggested_dt } => {
            prop_assert!(*step > 0 && time.is_finite(), "{what}: {e}");
            prop_assert!(suggested_dt.is_finite() && *suggested_dt > 0.0, "{what}: {e}");
        }
        HookeError::GpuUnavailable { reason } => {
            prop_assert!(gpu_involved && !reason.is_empty(), "{what}: {e}")
        }
        // No call here reads the method table, and a panic is a bug.
        HookeError::NoMethod { .. } | HookeError::Internal { .. } => prop_assert!(false, "{what}: {e}"),
    }
    prop_assert!(!e.to_string().is_empty());
    Ok(())
}

fn check_report(r: &StepReport) -> Result<(), TestCaseError> {
    prop_assert!(r.dt.is_finite() && r.dt > 0.0, "{r:?}");
    prop_assert!(r.sim_time.is_finite() && r.sim_time >= 0.0, "{r:?}");
    prop_assert!(r.total_ms.is_finite() && r.total_ms >= 0.0, "{r:?}");
    prop_assert!(r.steps_per_second.is_finite() && r.steps_per_second >= 0.0, "{r:?}");
    prop_assert!(r.sleeping_bodies <= r.bodies, "{r:?}");
    Ok(())
}

/// Makes `calls` on `sim`, checking each result. With `alone` (no other thread on `sim`),
/// also that a refused change leaves the config as it was and an accepted one shows in it.
fn run_calls(sim: Arc<Simulation>, calls: &[Call], alone: bool) -> Result<(), TestCaseError> {
    let nodes = sim.node_count() as usize;
    for call in calls {
        let before = sim.config();
        // With another thread on `sim`, its backend may have changed since `before`.
        let gpu_involved = !alone
            || before.backend == Backend::Gpu
            || before.backend == Backend::GpuHybrid
            || matches!(call, Call::SetBackend(Backend::Gpu | Backend::GpuHybrid));
        let result: Result<(), HookeError> = match call {
            Call::Step(frames) => match sim.step(*frames) {
                Ok(report) => check_report(&report).map(|()| Ok(()))?,
                Err(e) => Err(e),
            },
            Call::SetIntegrator(i) => sim.set_integrator(*i),
            Call::SetBackend(b) => sim.set_backend(*b),
            Call::SetDt(dt) => sim.set_dt(*dt),
            Call::SetStiffnessScale(s) => sim.set_stiffness_scale(*s),
            Call::SetDamping(c) => sim.set_damping(*c),
            Call::SetDrag(d) => sim.set_drag(*d),
            Call::SetGravity(x, y, z) => sim.set_gravity(*x, *y, *z),
            Call::SetReportEnergy(on) => {
                sim.set_report_energy(*on);
                Ok(())
            }
            Call::Poke { at, radius, impulse } => {
                match sim.poke(at[0], at[1], at[2], *radius, impulse[0], impulse[1], impulse[2]) {
                    Ok(moved) => {
                        prop_assert!(moved as usize <= nodes, "poke moved {moved} of {nodes} nodes");
                        Ok(())
                    }
                    Err(e) => Err(e),
                }
            }
            Call::Reset => sim.reset(),
            Call::Read => {
                prop_assert_eq!(sim.positions_bytes().len(), 12 * nodes);
                prop_assert_eq!(sim.triangle_indices_bytes().len(), 12 * sim.triangle_count() as usize);
                prop_assert!(sim.spring_count() > 0);
                prop_assert!(sim.dt() > 0.0);
                Ok(())
            }
            Call::Close => return Ok(()),
        };
        TALLY.calls.fetch_add(1, Ordering::Relaxed);
        if let Err(e) = &result {
            tally_error(e);
        }
        prop_assert_eq!(sim.node_count() as usize, nodes, "the node count changed");
        let after = sim.config();
        match &result {
            Err(e) => {
                check_error(&format!("{call:?}"), e, gpu_involved)?;
                if alone && !matches!(call, Call::Step(_) | Call::Poke { .. } | Call::Reset) {
                    prop_assert_eq!(&after, &before, "{:?} was refused but changed the config", call);
                }
            }
            Ok(()) if alone => match call {
                Call::SetIntegrator(i) => prop_assert_eq!(after.integrator, *i),
                Call::SetBackend(b) => prop_assert_eq!(after.backend, *b),
                Call::SetDt(dt) => prop_assert_eq!(after.dt, *dt),
                Call::SetDamping(c) => prop_assert_eq!(after.damping, Some(*c)),
                Call::SetDrag(d) => prop_assert_eq!(after.drag, Some(*d)),
                Call::SetGravity(x, y, z) => prop_assert_eq!(after.gravity, Some(Vector3 { x: *x, y: *y, z: *z })),
                Call::SetReportEnergy(on) => prop_assert_eq!(after.report_energy, *on),
                _ => {}
            },
            Ok(()) => {}
        }
    }
    Ok(())
}

/// What the cases did, printed at the end (`--nocapture`), so a run shows what it covered.
struct Tally {
    built: AtomicUsize,
    refused: AtomicUsize,
    calls: AtomicUsize,
    invalid: AtomicUsize,
    unstable: AtomicUsize,
    gpu_unavailable: AtomicUsize,
    two_threads: AtomicUsize,
    closed_early: AtomicUsize,
}

static TALLY: Tally = Tally {
    built: AtomicUsize::new(0),
    refused: AtomicUsize::new(0),
    calls: AtomicUsize::new(0),
    invalid: AtomicUsize::new(0),
    unstable: AtomicUsize::new(0),
    gpu_unavailable: AtomicUsize::new(0),
    two_threads: AtomicUsize::new(0),
    closed_early: AtomicUsize::new(0),
};

fn tally_error(e: &HookeError) {
    let counter = match e {
        HookeError::InvalidConfig { .. } => &TALLY.invalid,
        HookeError::Unstable { .. } => &TALLY.unstable,
        HookeError::GpuUnavailable { .. } => &TALLY.gpu_unavailable,
        HookeError::NoMethod { .. } | HookeError::Internal { .. } => return,
    };
    counter.fetch_add(1, Ordering::Relaxed);
}

/// One case: build from `config`, make `first` here and `second` (if any) on another thread
/// at the same time; a `Close` in `first` drops this thread's handle while the other may
/// still be calling.
fn one_case(config: SceneConfig, first: Vec<Call>, second: Option<Vec<Call>>) -> Result<(), TestCaseError> {
    count_panics();
    let panics_before = PANICS.load(Ordering::SeqCst);
    let gpu = matches!(config.backend, Backend::Gpu | Backend::GpuHybrid);
    let sim = match Simulation::new(config) {
        Ok(sim) => sim,
        Err(e) => {
            TALLY.refused.fetch_add(1, Ordering::Relaxed);
            tally_error(&e);
            check_error("Simulation::new", &e, gpu)?;
            prop_assert_eq!(PANICS.load(Ordering::SeqCst), panics_before, "a panic inside the constructor");
            return Ok(());
        }
    };
    TALLY.built.fetch_add(1, Ordering::Relaxed);
    let start = sim.positions_bytes();
    let other = second.map(|calls| {
        TALLY.two_threads.fetch_add(1, Ordering::Relaxed);
        let sim = Arc::clone(&sim);
        std::thread::spawn(move || run_calls(sim, &calls, false))
    });
    let close = first.iter().position(|c| matches!(c, Call::Close));
    let mine = &first[..close.unwrap_or(first.len())];
    run_calls(Arc::clone(&sim), mine, other.is_none())?;
    if close.is_some() {
        TALLY.closed_early.fetch_add(1, Ordering::Relaxed);
        drop(sim);
        if let Some(t) = other {
            t.join().map_err(|_| TestCaseError::fail("the second thread panicked"))??;
        }
    } else {
        if let Some(t) = other {
            t.join().map_err(|_| TestCaseError::fail("the second thread panicked"))??;
        }
        // Whatever happened, reset returns the nodes to where they started.
        match sim.reset() {
            Ok(()) => prop_assert!(sim.positions_bytes() == start, "reset did not restore the initial positions"),
            Err(e) => check_error("reset", &e, true)?,
        }
        drop(sim);
    }
    prop_assert_eq!(PANICS.load(Ordering::SeqCst), panics_before, "a call panicked");
    Ok(())
}

#[test]
fn random_configs_and_calls_never_panic_and_fail_typed() {
    let cases = cases();
    let strategy = (
        scene_config(),
        prop::collection::vec(call(), 0..12),
        prop::option::weighted(0.5, prop::collection::vec(call(), 1..8)),
    );
    let mut runner = proptest::test_runner::TestRunner::new(config(cases));
    let result = runner.run(&strategy, |(config, first, second)| one_case(config, first, second));
    let n = |c: &AtomicUsize| c.load(Ordering::Relaxed);
    println!(
        "{cases} cases: {} simulations built, {} configs refused; {} calls, of which refused: {} InvalidConfig, \
         {} Unstable, {} GpuUnavailable; {} cases on two threads, {} closed while the other thread ran; {} panics",
        n(&TALLY.built),
        n(&TALLY.refused),
        n(&TALLY.calls),
        n(&TALLY.invalid),
        n(&TALLY.unstable),
        n(&TALLY.gpu_unavailable),
        n(&TALLY.two_threads),
        n(&TALLY.closed_early),
        n(&PANICS),
    );
    if let Err(e) = result {
        panic!("{e}");
    }
}
