//! The reference sums for the benchmark cloth.

use hooke::{Backend, ClothSpec, Cpu, IntegratorKind, Real, Simulation};

fn sums<T: Real>(w: usize, h: usize, backend: Box<dyn Backend<T>>) -> [f64; 3] {
    let scene = ClothSpec::new(w, h).build::<T>().unwrap();
    let mut sim = Simulation::new(scene, IntegratorKind::Euler, backend, None).unwrap();
    sim.run(100).unwrap();
    sim.state().pos.sum_f64()
}

fn close(got: f64, want: f64, rel: f64) {
    assert!(((got - want) / want).abs() <= rel, "got {got:.12}, want {want:.12}");
}

#[test]
fn cloth_50x50_f32_matches_reference_sums() {
    let s = sums::<f32>(50, 50, Box::new(Cpu::serial()));
    close(s[1], -0.117140816, 1e-6);
    close(s[0] + s[1] + s[2], 2499.882870866783, 1e-9);
}

#[test]
fn cloth_50x50_f64_matches_reference_sums() {
    let s = sums::<f64>(50, 50, Box::new(Cpu::serial()));
    close(s[1], -0.117140745, 1e-7);
}

#[test]
fn cloth_200x200_matches_reference_sums() {
    close(sums::<f32>(200, 200, Box::new(Cpu::serial()))[1], -0.113720760, 1e-6);
    close(sums::<f64>(200, 200, Box::new(Cpu::threads(2).unwrap()))[1], -0.113720781, 1e-7);
}

#[test]
#[cfg_attr(debug_assertions, ignore = "slow unoptimised; run with --release")]
fn cloth_700x500_matches_reference_sums() {
    let s = sums::<f32>(700, 500, Box::new(Cpu::threads(2).unwrap()));
    close(s[1], -0.080652701, 1e-6);
    close(s[0] + s[1] + s[2], 299928.3886053396, 1e-9);
}

#[test]
fn spring_counts_match_the_paper() {
    let count = |w, h| ClothSpec::new(w, h).build::<f32>().unwrap().model.spring_count();
    assert_eq!(count(50, 50), 14_502);
    assert_eq!(count(700, 500), 2_094_002);
    // The paper counts each spring at both ends: 29,004 and 4,188,004.
    assert_eq!(2 * count(50, 50), 29_004);
    // The stencil's count equals the explicit list's.
    let scene = ClothSpec::new(50, 50).build::<f32>().unwrap();
    assert_eq!(scene.model.springs.as_list().len(), 14_502);
}
