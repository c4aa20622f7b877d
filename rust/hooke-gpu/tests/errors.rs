//! Failures are typed errors, never panics.

mod common;

use hooke::IntegratorKind;
use hooke_gpu::{Gpu, GpuError, GpuOptions, GpuSimulation, SimOptions};

#[test]
fn an_adapter_name_that_matches_nothing_is_gpu_unavailable() {
    let options = GpuOptions { adapter: Some("no such adapter, surely".into()), ..GpuOptions::default() };
    match Gpu::new(&options) {
        Err(GpuError::GpuUnavailable(msg)) => eprintln!("as expected: {msg}"),
        other => panic!("expected GpuUnavailable, got {other:?}"),
    }
}

#[test]
fn implicit_on_gpu_is_unsupported_and_bad_dt_is_refused() {
    let Some(gpu) = common::gpu() else { return };
    let scene = common::cloth(10, 10);
    let err = GpuSimulation::new(&gpu, &scene, IntegratorKind::Implicit, SimOptions::default()).unwrap_err();
    assert!(matches!(err, GpuError::Unsupported { integrator: IntegratorKind::Implicit, backend: "gpu", .. }), "{err}");
    let message = err.to_string();
    assert!(message.starts_with("the implicit integrator does not run on the gpu backend: "), "{message}");
    for dt in [0.0, -1.0, f64::NAN, f64::INFINITY, 1e-60] {
        let options = SimOptions { dt: Some(dt), ..SimOptions::default() };
        let err = GpuSimulation::new(&gpu, &scene, IntegratorKind::Euler, options).unwrap_err();
        assert!(matches!(err, GpuError::InvalidDt(_)), "{dt}: {err}");
    }
}

#[test]
fn a_state_of_the_wrong_size_is_refused() {
    let Some(gpu) = common::gpu() else { return };
    let mut sim =
        GpuSimulation::new(&gpu, &common::cloth(10, 10), IntegratorKind::Euler, SimOptions::default()).expect("sim");
    let other = common::cloth(11, 10).initial;
    assert!(matches!(sim.set_state(&other), Err(GpuError::StateShape { got: 110, want: 100 })));
}
