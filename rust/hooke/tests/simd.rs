//! SIMD variants of the kernels. Alone in this binary: the level is process-wide.

use hooke::{ClothSpec, Cpu, IntegratorKind, SimdLevel, Simulation, State};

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
