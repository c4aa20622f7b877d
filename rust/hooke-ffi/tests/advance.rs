//! `Simulation::advance`, the apps' per-frame call: it steps as `step` does, records the
//! call's timings into a `TimingWindow` inside Rust, and returns only the stepping's wall time;
//! `last_report` hands out the report that `step` would have returned.

use hooke_ffi::{
    Backend, FrameTiming, HookeError, Integrator, ModelKind, SceneConfig, Simulation, StepReport, TimingWindow,
};

fn cloth(resolution: &str) -> SceneConfig {
    let mut config = SceneConfig::new(ModelKind::Cloth, resolution, Integrator::Euler, Backend::Serial);
    config.report_energy = false;
    config
}

#[test]
fn the_window_records_exactly_the_frames_advance_stepped() {
    let sim = Simulation::new(cloth("8x8")).unwrap();
    let window = TimingWindow::new(16).unwrap();
    assert_eq!(sim.last_report(), None, "no step yet");
    let mut reports: Vec<StepReport> = Vec::new();
    for (i, frames) in [1, 0, 2, 1, 3].into_iter().enumerate() {
        let step_ms = sim.advance(frames, window.clone(), i as f64 * 0.25).unwrap();
        let report = sim.last_report().unwrap();
        assert_eq!(step_ms, f64::from(report.steps) * report.total_ms);
        assert_eq!(report.steps == 0, frames == 0);
        reports.push(report);
        // A plain step is not a frame of the window (but is the latest report).
        let plain = sim.step(0).unwrap();
        // (Compared by fields: the energy is NaN with reporting off.)
        let latest = sim.last_report().unwrap();
        assert_eq!((latest.steps, latest.sim_time, latest.dt), (plain.steps, plain.sim_time, plain.dt));
    }
    let s = window.snapshot().unwrap();
    assert_eq!(s.frames, 5, "every advance call is a frame, stepping or not");
    let stepped: Vec<&StepReport> = reports.iter().filter(|r| r.steps > 0).collect();
    assert_eq!(s.history, stepped.iter().map(|r| r.total_ms).collect::<Vec<_>>());
    assert_eq!(s.steps, stepped.iter().map(|r| u64::from(r.steps)).sum::<u64>());
    assert_eq!(s.fps, Some(4.0));
    assert_eq!(s.render, None, "advance records no draw");
}

#[test]
fn advance_records_what_the_report_carried() {
    // The same frames recorded two ways: by `advance`, and from each report as the apps did.
    let sim = Simulation::new(cloth("10x10")).unwrap();
    let (inside, outside) = (TimingWindow::new(8).unwrap(), TimingWindow::new(8).unwrap());
    for i in 0..12 {
        let at = f64::from(i) / 60.0;
        sim.advance(1 + i % 3, inside.clone(), at).unwrap();
        let r = sim.last_report().unwrap();
        let frame = FrameTiming {
            steps: u64::from(r.steps),
            force_ms: r.force_ms,
            integrate_ms: r.integrate_ms,
            total_ms: r.total_ms,
            dt: Some(r.dt),
            render_ms: None,
        };
        outside.record(frame, at);
        if i % 4 == 0 {
            inside.record_render(0.5 + f64::from(i));
            outside.record_render(0.5 + f64::from(i));
        }
    }
    let s = inside.snapshot().unwrap();
    assert_eq!(Some(s.clone()), outside.snapshot());
    assert_eq!(s.render.unwrap().count, 3);
    assert!(s.total.mean > 0.0 && s.realtime_factor.unwrap() > 0.0);
}

#[test]
fn a_blow_up_arrives_typed_and_records_nothing() {
    let mut config = cloth("30x30");
    config.dt = Some(0.01);
    let sim = Simulation::new(config).unwrap();
    let window = TimingWindow::new(120).unwrap();
    let mut frames = 0;
    let error = loop {
        match sim.advance(1, window.clone(), f64::from(frames) / 60.0) {
            Ok(_) => frames += 1,
            Err(e) => break e,
        }
        assert!(frames < 200, "no blow-up in 200 frames");
    };
    assert!(matches!(error, HookeError::Unstable { suggested_dt, .. } if suggested_dt > 0.0 && suggested_dt < 0.01));
    let recorded = window.snapshot().map_or(0, |s| s.frames);
    assert_eq!(recorded, frames, "the failed call is not a frame");
    sim.reset().unwrap();
    assert_eq!(sim.last_report(), None, "a reset forgets the report");
}
