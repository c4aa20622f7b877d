//! Device memory: 700x500 RK4 within 100 MB, computed from the buffer sizes;
//! and 700x500 runs (dispatches within the default limits).

mod common;

use hooke::IntegratorKind;
use hooke_gpu::{ForceLayout, GpuSimulation, SimOptions};

const MB: f64 = 1e6;

#[test]
fn cloth_700x500_rk4_fits_in_100_mb() {
    let scene = common::cloth(700, 500);
    let fp = GpuSimulation::plan_footprint(&scene.model, IntegratorKind::Rk4, None).expect("plan");
    eprintln!(
        "700x500 rk4 (stencil): fields {:.1} MB, model {:.1} MB, parameters {:.3} MB, readback {:.1} MB, total {:.1} MB",
        fp.fields as f64 / MB,
        fp.model as f64 / MB,
        fp.uniforms as f64 / MB,
        fp.staging as f64 / MB,
        fp.total() as f64 / MB
    );
    assert!(fp.total() as f64 <= 100.0 * MB, "{fp:?}");
    // Nine fields of three f32 components per node, padded to 64 nodes.
    assert_eq!(fp.fields, 9 * 3 * 4 * 350_016);
    for layout in [ForceLayout::Gather, ForceLayout::Pairs] {
        let fp = GpuSimulation::plan_footprint(&scene.model, IntegratorKind::Rk4, Some(layout)).expect("plan");
        eprintln!("700x500 rk4 ({}): total {:.1} MB", layout.name(), fp.total() as f64 / MB);
    }
    for kind in [IntegratorKind::Euler, IntegratorKind::Midpoint, IntegratorKind::Verlet] {
        let fp = GpuSimulation::plan_footprint(&scene.model, kind, None).expect("plan");
        eprintln!("700x500 {} (stencil): total {:.1} MB", kind.name(), fp.total() as f64 / MB);
    }
}

#[test]
fn cloth_700x500_runs_and_allocates_what_was_planned() {
    let Some(gpu) = common::gpu() else { return };
    let scene = common::cloth(700, 500);
    let mut sim = GpuSimulation::new(&gpu, &scene, IntegratorKind::Rk4, SimOptions::default()).expect("700x500 rk4");
    let planned = GpuSimulation::plan_footprint(&scene.model, IntegratorKind::Rk4, None).expect("plan");
    assert_eq!(sim.footprint(), planned);
    let steps = 3;
    sim.run(steps).expect("run");
    let got = sim.state().expect("readback");
    assert!(got.is_finite());
    let want = common::serial_state(&scene, IntegratorKind::Rk4, steps);
    let rel = common::relative(got.pos.sum_f64()[1], want.pos.sum_f64()[1]);
    eprintln!(
        "700x500 rk4 after {steps} steps: sum_y rel {rel:.2e}, max |dx| {:.2e}",
        common::max_diff(&got.pos, &want.pos)
    );
    assert!(rel <= common::TOLERANCE);
}

/// Projective dynamics allocates what was planned in every layout (the
/// iterations' masses, a list's incidence under `pairs`, the control and
/// norm partials after the fields).
#[test]
fn projective_allocates_what_was_planned_in_every_layout() {
    let Some(gpu) = common::gpu() else { return };
    let kind = IntegratorKind::Projective(hooke::ProjectiveSettings {
        solve: hooke::GlobalSolve::Chebyshev,
        scheme: hooke::Scheme::Bdf2,
        ..hooke::ProjectiveSettings::DEFAULT
    });
    let tet = hooke::TetSpec::shape(hooke::hooke_mesh::Shape::Box, hooke::hooke_mesh::Resolution::Small)
        .build::<f32>()
        .expect("box");
    for (scene, layouts) in
        [(common::cloth(30, 30), &ForceLayout::ALL[..]), (tet, &[ForceLayout::Gather, ForceLayout::Pairs][..])]
    {
        for &layout in layouts {
            let options = SimOptions { layout: Some(layout), ..SimOptions::default() };
            let sim = GpuSimulation::new(&gpu, &scene, kind, options).expect("projective");
            let planned = GpuSimulation::plan_footprint(&scene.model, kind, Some(layout)).expect("plan");
            assert_eq!(sim.footprint(), planned, "{}", layout.name());
            eprintln!(
                "projective bdf2 {} nodes ({}): {:.2} MB",
                scene.model.node_count(),
                layout.name(),
                planned.total() as f64 / MB
            );
        }
    }
}
