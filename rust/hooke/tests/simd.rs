//! SIMD variants of the kernels. Alone in this binary: the level is process-wide, so the
//! tests take turns on `LEVEL`.
//!
//! On aarch64 (the phones) the NEON baseline is the only compiled variant, and the forced
//! NEON level adds the hand-written NEON stencil; `make test` runs this file there under
//! qemu, where the recorded digest below checks both against x86-64.

use std::sync::Mutex;

use hooke::{Backend, ClothSpec, Cpu, IntegratorKind, Scene, SimdLevel, Simulation, State};

static LEVEL: Mutex<()> = Mutex::new(());

fn run_scene(level: SimdLevel, scene: &Scene<f32>, backend: Box<dyn Backend<f32>>, steps: u64) -> State<f32> {
    SimdLevel::force(Some(level));
    let mut sim = Simulation::new(scene.clone(), IntegratorKind::Midpoint, backend, None).unwrap();
    sim.run(steps).unwrap();
    sim.state().clone()
}

fn run(level: SimdLevel) -> State<f32> {
    run_scene(level, &ClothSpec::new(37, 23).build().unwrap(), Box::new(Cpu::serial()), 100)
}

/// Whether this CPU runs `level` itself (not a lower one in its place).
fn runs(level: SimdLevel) -> bool {
    SimdLevel::force(Some(level));
    let yes = SimdLevel::current() == level;
    SimdLevel::force(None);
    yes
}

fn bits(s: &State<f32>) -> Vec<u32> {
    [&s.pos.x, &s.pos.y, &s.pos.z, &s.vel.x, &s.vel.y, &s.vel.z]
        .iter()
        .flat_map(|c| c.iter().map(|v| v.to_bits()))
        .collect()
}

/// The largest difference between two states' positions, relative to the cloth's size (1 m).
fn max_deviation(a: &State<f32>, b: &State<f32>) -> f64 {
    let (a, b) = (a.pos.components(), b.pos.components());
    (0..3).flat_map(|c| a[c].iter().zip(b[c]).map(|(p, q)| (f64::from(*p) - f64::from(*q)).abs())).fold(0.0, f64::max)
}

#[test]
fn simd_levels_agree() {
    let _turn = LEVEL.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
    let base = run(SimdLevel::Baseline);
    let avx2 = run(SimdLevel::Avx2);
    let best = run(SimdLevel::Avx512);
    let neon = run(SimdLevel::Neon);
    SimdLevel::force(None);
    // The compiled variants never contract a*b+c, so they match bit for bit.
    assert_eq!(bits(&base), bits(&avx2));
    // The hand-written AVX-512 stencil uses FMA: equal to f32 round-off.
    let (a, b) = (base.pos.sum_f64(), best.pos.sum_f64());
    for c in 0..3 {
        assert!((a[c] - b[c]).abs() <= 1e-6 * a[c].abs().max(1.0), "component {c}: {} vs {}", a[c], b[c]);
    }
    // The hand-written NEON stencil does the portable operations in their order: the same bits.
    // (Where NEON is not run, `neon` is the best x86-64 level and only close.)
    if runs(SimdLevel::Neon) {
        assert_eq!(bits(&base), bits(&neon), "NEON pass, max deviation {:e} m", max_deviation(&base, &neon));
    } else {
        assert!(max_deviation(&base, &neon) < 1e-5, "best level, max deviation {:e} m", max_deviation(&base, &neon));
    }
}

/// A scene change, by name.
type Variant = (&'static str, fn(&mut ClothSpec));

/// The hand-written stencil of this CPU (NEON, or AVX-512) against the portable one on
/// cloths whose widths end every way a 4- or 16-column chunk can (and rows shorter than
/// one chunk), with each force term left out in turn, serial and in bands of 3 threads
/// (bands recompute the rows above them).
#[test]
fn the_hand_written_stencil_matches_the_portable_one_on_every_shape() {
    let _turn = LEVEL.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
    let level = [SimdLevel::Neon, SimdLevel::Avx512].into_iter().find(|l| runs(*l));
    let Some(level) = level else {
        eprintln!("no hand-written stencil on this CPU ({:?}): nothing to compare", SimdLevel::detected());
        return;
    };
    let variants: [Variant; 5] = [
        ("all terms", |_| {}),
        ("no damping", |s| s.damping = 0.0),
        ("no bending", |s| s.bending_k = 0.0),
        ("no gravity", |s| s.gravity = [0.0; 3]),
        ("springs only", |s| {
            s.damping = 0.0;
            s.bending_k = 0.0;
            s.gravity = [0.0; 3];
        }),
    ];
    let mut worst: f64 = 0.0;
    let widths = (2..=11).chain([17, 18, 19, 33]);
    for w in widths {
        for h in [2, 3, 7] {
            for (name, change) in variants {
                let mut spec = ClothSpec::new(w, h);
                change(&mut spec);
                let scene = shaken(spec.build().unwrap());
                for threads in [1, 3] {
                    let cpu = || -> Box<dyn Backend<f32>> {
                        if threads == 1 {
                            Box::new(Cpu::serial())
                        } else {
                            Box::new(Cpu::threads(threads).unwrap().with_min_parallel(0))
                        }
                    };
                    let base = run_scene(SimdLevel::Baseline, &scene, cpu(), 40);
                    let hand = run_scene(level, &scene, cpu(), 40);
                    let dev = max_deviation(&base, &hand);
                    worst = worst.max(dev);
                    let case = format!("{w}x{h}, {name}, {threads} thread(s), {level:?}");
                    assert!(hand.pos.all_finite() && hand.vel.all_finite(), "{case}: not finite");
                    assert!(max_deviation(&scene.initial, &base) > 1e-4, "{case}: the cloth should move");
                    if level == SimdLevel::Neon {
                        assert_eq!(bits(&base), bits(&hand), "{case}: max deviation {dev:e} m");
                    } else {
                        // FMA rounds once where the portable code rounds twice.
                        assert!(dev <= 1e-6, "{case}: max deviation {dev:e} m");
                    }
                }
            }
        }
    }
    SimdLevel::force(None);
    eprintln!("{level:?} against the portable stencil: max deviation {worst:e} m");
}

/// `scene` with every node moved and set moving a little (so every spring is off its rest
/// length, and dashpots work without gravity), and node 1 on node 0 (a zero-length spring).
fn shaken(mut scene: Scene<f32>) -> Scene<f32> {
    let mut seed = 0x2545_f491_4f6c_dd1du64;
    let mut rnd = move || {
        seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (seed >> 40) as f32 / (1u64 << 24) as f32 - 0.5
    };
    let s = &mut scene.initial;
    for c in 0..3 {
        for (p, v) in s.pos.components_mut()[c].iter_mut().zip(s.vel.components_mut()[c].iter_mut()) {
            *p += 0.02 * rnd();
            *v = 0.5 * rnd();
        }
    }
    for c in s.pos.components_mut() {
        c[1] = c[0];
    }
    scene
}

/// FNV-1a over the state's bits: one number that changes with any bit.
fn digest(s: &State<f32>) -> u64 {
    bits(s).iter().fold(0xcbf2_9ce4_8422_2325, |h, b| (h ^ u64::from(*b)).wrapping_mul(0x0000_0100_0000_01b3))
}

#[test]
fn the_portable_variant_gives_the_recorded_bits_on_every_instruction_set() {
    // Recorded from the x86-64 baseline (SSE2) build. The compiled variants use only
    // correctly rounded operations (+, -, *, /, sqrt) and never contract them into FMAs,
    // so every instruction set must reproduce it: SSE2, AVX2 and aarch64's NEON alike.
    const RECORDED: u64 = 16027821915853474111;
    let _turn = LEVEL.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
    let base = run(SimdLevel::Baseline);
    let avx2 = run(SimdLevel::Avx2);
    let neon = runs(SimdLevel::Neon).then(|| run(SimdLevel::Neon));
    SimdLevel::force(None);
    assert_eq!(digest(&base), RECORDED, "baseline ({})", std::env::consts::ARCH);
    assert_eq!(digest(&avx2), RECORDED, "avx2 where the CPU has it, else baseline again");
    // The hand-written NEON stencil keeps the portable operations and their order.
    if let Some(neon) = neon {
        assert_eq!(digest(&neon), RECORDED, "the NEON stencil");
    }
}
