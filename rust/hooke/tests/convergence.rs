//! Observed orders of convergence on a small cloth in f64: the study that
//! `hooke accuracy --scene cloth --size 10x10 --t-end 0.05` runs and reports.

use hooke::study::accuracy::{self, AccuracyConfig, slope};
use hooke::{ClothSpec, IntegratorKind};

#[test]
fn least_squares_slope_of_a_power_law() {
    let pts: Vec<(f64, f64)> = [1e-3, 5e-4, 2.5e-4].iter().map(|&h: &f64| (h, 3.0 * h.powi(2))).collect();
    assert!((slope(&pts) - 2.0).abs() < 1e-12);
}

#[test]
#[cfg_attr(debug_assertions, ignore = "release only (about 0.5 s there)")]
fn orders_of_convergence_on_a_10x10_cloth_in_f64() {
    let scene = ClothSpec::new(10, 10).build::<f64>().unwrap();
    let config = AccuracyConfig { t_end: 0.05, f32: false, ..AccuracyConfig::default() };
    let report = accuracy::study(&scene, &config, &mut |_| {}).unwrap();
    // The reference has converged: its own error estimate is far below every error used.
    let r = &report.reference;
    println!("reference: rk4 dt {:.3e} s, error estimate {:.2e} m", r.dt, r.error_estimate);
    assert!(r.error_estimate < 1e-13, "reference error estimate {:e}", r.error_estimate);
    for (kind, want, tol) in [
        (IntegratorKind::Euler, 1.0, 0.15),
        (IntegratorKind::Midpoint, 2.0, 0.2),
        (IntegratorKind::Rk4, 4.0, 0.3),
        (IntegratorKind::Verlet, 2.0, 0.2),
        (IntegratorKind::Implicit, 1.0, 0.15),
    ] {
        let curve = report.curve(kind, "f64").unwrap();
        let order = curve.order.unwrap_or_else(|| panic!("{}: no order", kind.name()));
        println!("{:>9}: order {order:.3} over dt {:?}", kind.name(), curve.fit_dts);
        assert!((order - want).abs() <= tol, "{}: order {order}, want {want} ± {tol}", kind.name());
        assert!(curve.fit_dts.len() >= 3, "{}: fitted over {} points", kind.name(), curve.fit_dts.len());
        for p in &curve.points {
            assert!(p.force_evals >= p.steps && p.wall_ms >= 0.0);
        }
    }
    // The Pareto front is not empty and every recommendation names a stable run.
    assert!(report.curves.iter().flat_map(|c| &c.points).any(|p| p.pareto_wall));
    for rec in &report.recommendations {
        if let Some((_, _, p)) = rec.choice {
            assert!(p.stable && p.rms_error <= rec.tolerance);
        }
    }
}
