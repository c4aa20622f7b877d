//! Shared by the GPU tests: the device (once per test binary), the scenes and
//! the CPU serial reference.

#![allow(dead_code)]

use std::sync::OnceLock;

use hooke::{ClothSpec, Cpu, IntegratorKind, Scene, Simulation};
use hooke_gpu::{Gpu, GpuError, GpuHybrid, GpuOptions, GpuSimulation, SimOptions};

/// Steps before the sums are compared.
pub const STEPS: u64 = 100;

/// Largest relative deviation of sum_y from the CPU serial reference.
pub const TOLERANCE: f64 = 1e-5;

/// The GPU, or `None` with a message when there is none; under `CI=true` a
/// missing adapter fails the test instead.
pub fn gpu() -> Option<Gpu> {
    static GPU: OnceLock<Result<Gpu, String>> = OnceLock::new();
    match GPU.get_or_init(|| Gpu::new(&GpuOptions::from_env()).map_err(|e| e.to_string())) {
        Ok(g) => Some(g.clone()),
        Err(e) => {
            if std::env::var("CI").is_ok_and(|v| v == "true") {
                panic!(
                    "CI=true and no GPU adapter ({e}); install lavapipe: apt-get install -y mesa-vulkan-drivers libvulkan1"
                );
            }
            eprintln!("skipping GPU test: {e}");
            None
        }
    }
}

pub fn cloth(w: usize, h: usize) -> Scene<f32> {
    ClothSpec::new(w, h).build::<f32>().expect("cloth builds")
}

/// sum_y after `steps` steps on the CPU serial backend.
pub fn serial_sum_y(scene: &Scene<f32>, kind: IntegratorKind, steps: u64) -> f64 {
    let mut sim = Simulation::new(scene.clone(), kind, Box::new(Cpu::serial()), None).expect("simulation");
    for _ in 0..steps {
        sim.step();
    }
    sim.state().pos.sum_f64()[1]
}

/// sum_y after `steps` steps on `gpu`.
pub fn gpu_sum_y(gpu: &Gpu, scene: &Scene<f32>, kind: IntegratorKind, steps: u64, options: SimOptions) -> f64 {
    let mut sim = GpuSimulation::new(gpu, scene, kind, options).expect("gpu simulation");
    sim.run(steps).expect("gpu run");
    sim.positions().expect("readback").sum_f64()[1]
}

/// sum_y after `steps` steps on `gpu-hybrid`.
pub fn hybrid_sum_y(gpu: &Gpu, scene: &Scene<f32>, kind: IntegratorKind, steps: u64) -> f64 {
    let backend = GpuHybrid::new(gpu, Cpu::threads(2).expect("threads"));
    let errors = backend.errors();
    let mut sim = Simulation::new(scene.clone(), kind, Box::new(backend), None).expect("simulation");
    for _ in 0..steps {
        sim.step();
    }
    if let Some(e) = errors.take() {
        panic!("gpu-hybrid failed: {e}");
    }
    sim.state().pos.sum_f64()[1]
}

pub fn relative(got: f64, want: f64) -> f64 {
    (got - want).abs() / want.abs().max(f64::MIN_POSITIVE)
}

/// Whether `gpu` has a device program for `kind`: every integrator but
/// implicit Euler and projective dynamics with a factorising solve (`direct`,
/// `multigrid`); its `chebyshev` solve runs.
pub fn on_device(kind: IntegratorKind) -> bool {
    match kind {
        IntegratorKind::Implicit => false,
        IntegratorKind::Projective(p) => p.solve == hooke::GlobalSolve::Chebyshev,
        _ => true,
    }
}

/// Runs every integrator on both GPU backends and checks sum_y against serial.
///
/// Implicit Euler and projective dynamics with its default (direct) solve
/// have no device program: `gpu` must refuse them with a typed `Unsupported`
/// error, and `gpu-hybrid` (a core backend) must run them.
pub fn check_scene(name: &str, scene: &Scene<f32>) {
    let Some(gpu) = gpu() else { return };
    let mut worst = 0.0f64;
    let mut failures = Vec::new();
    for kind in IntegratorKind::ALL {
        let want = serial_sum_y(scene, kind, STEPS);
        let mut results = Vec::new();
        match GpuSimulation::new(&gpu, scene, kind, SimOptions::default()) {
            Ok(mut sim) => {
                sim.run(STEPS).expect("gpu run");
                results.push(("gpu", sim.positions().expect("readback").sum_f64()[1]));
            }
            Err(GpuError::Unsupported { integrator, backend: "gpu", .. }) if integrator == kind && !on_device(kind) => {
                eprintln!(
                    "[{}] {name:<14} {:<9} gpu         unsupported (typed error)",
                    gpu.adapter_name(),
                    kind.name()
                );
            }
            Err(e) => panic!("{name} {}: gpu failed: {e}", kind.name()),
        }
        results.push(("gpu-hybrid", hybrid_sum_y(&gpu, scene, kind, STEPS)));
        for (backend, got) in results {
            let rel = relative(got, want);
            worst = worst.max(rel);
            eprintln!(
                "[{}] {name:<14} {:<9} {backend:<11} serial {want:+.12e} got {got:+.12e} rel {rel:.2e}",
                gpu.adapter_name(),
                kind.name()
            );
            if rel.is_nan() || rel > TOLERANCE {
                failures.push(format!("{name} {} {backend}: {got} vs {want} (rel {rel:.2e})", kind.name()));
            }
        }
    }
    assert!(failures.is_empty(), "sum_y beyond {TOLERANCE:e} relative: {failures:#?}");
    eprintln!("{name}: worst relative deviation {worst:.2e}");
}

/// Final state on the CPU serial backend.
pub fn serial_state(scene: &Scene<f32>, kind: IntegratorKind, steps: u64) -> hooke::State<f32> {
    let mut sim = Simulation::new(scene.clone(), kind, Box::new(Cpu::serial()), None).expect("simulation");
    for _ in 0..steps {
        sim.step();
    }
    sim.state().clone()
}

/// Largest per-node position difference, metres.
pub fn max_diff(a: &hooke::Vec3s<f32>, b: &hooke::Vec3s<f32>) -> f64 {
    let mut worst = 0.0f64;
    for c in 0..3 {
        let (p, q) = (a.components()[c], b.components()[c]);
        for i in 0..p.len() {
            worst = worst.max((p[i] as f64 - q[i] as f64).abs());
        }
    }
    worst
}
