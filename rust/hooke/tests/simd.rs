//! SIMD variants of the kernels. Alone in this binary: the level is process-wide, so the
//! tests take turns on `LEVEL`.
//!
//! On aarch64 (the phones) the NEON baseline is the only variant; `make test` runs this
//! file there under qemu, where the recorded digest below checks it against x86-64.

use std::sync::Mutex;

use hooke::{ClothSpec, Cpu, IntegratorKind, SimdLevel, Simulation, State};

static LEVEL: Mutex<()> = Mutex::new(());

fn run(level: SimdLevel) -> State<f32> {
    SimdLevel::force(Some(level));
    let scene = ClothSpec::new(37, 23).build::<f32>().unwrap();
    let mut sim = Simulation::new(scene, IntegratorKind::Midpoint, Box::new(Cpu::serial()), None).unwrap();
    sim.run(100).unwrap();
    sim.state().clone()
}

fn bits(s: &State<f32>) -> Vec<u32> {
    [&s.pos.x, &s.pos.y, &s.pos.z, &s.vel.x, &s.vel.y, &s.vel.z]
        .iter()
        .flat_map(|c| c.iter().map(|v| v.to_bits()))
        .collect()
}

#[test]
fn simd_levels_agree() {
    let _turn = LEVEL.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
    let base = run(SimdLevel::Baseline);
    let avx2 = run(SimdLevel::Avx2);
    let best = run(SimdLevel::Avx512);
    SimdLevel::force(None);
    // The compiled variants never contract a*b+c, so they match bit for bit.
    assert_eq!(bits(&base), bits(&avx2));
    // The hand-written AVX-512 stencil uses FMA: equal to f32 round-off.
    let (a, b) = (base.pos.sum_f64(), best.pos.sum_f64());
    for c in 0..3 {
        assert!((a[c] - b[c]).abs() <= 1e-6 * a[c].abs().max(1.0), "component {c}: {} vs {}", a[c], b[c]);
    }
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
    SimdLevel::force(None);
    assert_eq!(digest(&base), RECORDED, "baseline ({})", std::env::consts::ARCH);
    assert_eq!(digest(&avx2), RECORDED, "avx2 where the CPU has it, else baseline again");
}
