//! `hooke render`: steps a scene on any backend, then draws one frame
//! offscreen with the renderer of `hooke-gpu` and writes it as a PNG.
//!
//! On `gpu` the frame is drawn from the device simulation's own buffer; on
//! the other backends the positions are uploaded once. Drawing needs a GPU
//! adapter whatever the backend (lavapipe will do).

use std::path::PathBuf;
use std::time::Instant;

use clap::Args;
use hooke::{IntegratorKind, Simulation};
use hooke_gpu::{OrbitCamera, Positions, Renderer};
use serde::Serialize;

use crate::error::CliError;
use crate::scenes::{self, SceneArgs};

#[derive(Args, Clone, Debug)]
pub struct RenderArgs {
    #[command(flatten)]
    pub scene: SceneArgs,
    /// Steps from the initial state before the frame is drawn
    #[arg(long, default_value_t = 0)]
    pub steps: u64,
    /// The PNG to write
    #[arg(long)]
    pub out: PathBuf,
    /// Frame width, pixels (1 to 8192)
    #[arg(long, default_value_t = 800)]
    pub width: u32,
    /// Frame height, pixels (1 to 8192)
    #[arg(long, default_value_t = 600)]
    pub height: u32,
    /// euler | midpoint | rk4 | verlet | implicit
    #[arg(long, default_value = "euler")]
    pub integrator: String,
    /// serial | threads | paper-mutex | gpu | gpu-hybrid
    #[arg(long, default_value = "serial")]
    pub backend: String,
    /// Worker threads for threads, paper-mutex and gpu-hybrid (default: every core)
    #[arg(long)]
    pub threads: Option<usize>,
    /// Time step in seconds (default: the scene's)
    #[arg(long, allow_negative_numbers = true)]
    pub dt: Option<f64>,
    /// Camera yaw about the vertical, degrees; 0 looks from +z (default 28.6)
    #[arg(long, allow_negative_numbers = true)]
    pub yaw: Option<f64>,
    /// Camera pitch above the horizon, degrees, within ±85 (default 20.1)
    #[arg(long, allow_negative_numbers = true)]
    pub pitch: Option<f64>,
    /// Camera distance from the target, m (default: fitted so the scene's motion fills the frame)
    #[arg(long, allow_negative_numbers = true)]
    pub distance: Option<f64>,
    /// Print one JSON object describing the frame instead of a line of text
    #[arg(long)]
    pub json: bool,
}

/// What `hooke render --json` prints.
#[derive(Serialize)]
struct Summary {
    out: String,
    width: u32,
    height: u32,
    scene: String,
    size: String,
    nodes: usize,
    triangles: usize,
    integrator: &'static str,
    backend: String,
    steps: u64,
    sim_time: f64,
    /// Wall time of drawing and reading back the frame, ms (PNG encoding excluded).
    render_ms: f64,
    adapter: String,
    yaw_deg: f64,
    pitch_deg: f64,
    distance: f64,
}

/// Most pitch the command accepts, degrees (the camera clamps at about 86°).
const MAX_PITCH_DEG: f64 = 85.0;

/// The camera the options ask for, fitted to `scene` first.
fn camera(args: &RenderArgs, renderer: &mut Renderer, scene: &hooke::Scene<f32>) -> Result<OrbitCamera, CliError> {
    renderer.reset_camera(scene);
    let mut cam = renderer.camera;
    if let Some(yaw) = args.yaw {
        if !yaw.is_finite() {
            return Err(CliError::option("--yaw", format!("{yaw}: must be a finite number of degrees")));
        }
        cam.yaw = yaw.to_radians();
    }
    if let Some(pitch) = args.pitch {
        if !(pitch.is_finite() && pitch.abs() <= MAX_PITCH_DEG) {
            return Err(CliError::option("--pitch", format!("{pitch}: must be within ±{MAX_PITCH_DEG} degrees")));
        }
        cam.pitch = pitch.to_radians();
    }
    if let Some(d) = args.distance {
        if !(d.is_finite() && d > 0.0) {
            return Err(CliError::option("--distance", format!("{d}: must be a finite number of metres > 0")));
        }
        cam.distance = d;
    }
    Ok(cam)
}

/// Runs `hooke render`.
pub fn run(args: &RenderArgs) -> Result<(), CliError> {
    for (option, v) in [("--width", args.width), ("--height", args.height)] {
        if !(1..=hooke_gpu::render::MAX_FRAME_SIDE).contains(&v) {
            return Err(CliError::option(
                option,
                format!("{v}: must be 1 to {} pixels", hooke_gpu::render::MAX_FRAME_SIDE),
            ));
        }
    }
    if args.out.as_os_str().is_empty() {
        return Err(CliError::option("--out", "an empty path"));
    }
    let kind = IntegratorKind::parse(&args.integrator).ok_or_else(|| {
        let names: Vec<_> = IntegratorKind::ALL.iter().map(|k| k.name()).collect();
        CliError::option("--integrator", format!("{}: expected one of {}", args.integrator, names.join(", ")))
    })?;
    if !scenes::BACKENDS.contains(&args.backend.as_str()) {
        return Err(CliError::option(
            "--backend",
            format!("{}: expected one of {}", args.backend, scenes::BACKENDS.join(", ")),
        ));
    }
    if let Some(dt) = args.dt.filter(|dt| !(dt.is_finite() && *dt > 0.0)) {
        return Err(CliError::option("--dt", format!("{dt}: must be a finite number > 0")));
    }
    // The adapter before the scene: without one there is nothing to draw with.
    let gpu = crate::gpu::for_render()?;
    let label = args.scene.label();
    let scene = args.scene.build::<f32>()?;
    let mut renderer = Renderer::new(gpu).map_err(|e| crate::gpu::error("render", e))?;
    renderer.camera = camera(args, &mut renderer, &scene)?;
    let (w, h) = (args.width, args.height);
    let render_err = |e| crate::gpu::error("render", e);
    let (png, sim_time, render_ms) = if args.backend == "gpu" {
        let mut sim = crate::gpu::device_sim(&scene, kind, args.dt)?;
        sim.run(args.steps).map_err(|e| crate::gpu::error("gpu", e))?;
        sim.wait().map_err(|e| crate::gpu::error("gpu", e))?;
        let state = sim.state().map_err(|e| crate::gpu::error("gpu", e))?;
        if !state.is_finite() {
            return Err(CliError::Sim(hooke::SimError::Unstable {
                step: state.step,
                time: state.time,
                suggested_dt: sim.dt() / 4.0,
            }));
        }
        let start = Instant::now();
        let rgba =
            renderer.render_to_rgba(&scene, Positions::Device(sim.position_buffer()), w, h).map_err(render_err)?;
        let ms = start.elapsed().as_secs_f64() * 1e3;
        (hooke_gpu::encode_png(&rgba, w, h).map_err(render_err)?, sim.time(), ms)
    } else {
        let threads = scenes::threads(args.threads)?;
        let backend = scenes::make_backend::<f32>(&args.backend, threads, None, None)?;
        let mut sim = Simulation::new(scene.clone(), kind, backend, args.dt)?;
        sim.run(args.steps)?;
        let start = Instant::now();
        let rgba = renderer.render_to_rgba(&scene, Positions::Host(&sim.state().pos), w, h).map_err(render_err)?;
        let ms = start.elapsed().as_secs_f64() * 1e3;
        (hooke_gpu::encode_png(&rgba, w, h).map_err(render_err)?, sim.state().time, ms)
    };
    let path = args.out.display().to_string();
    std::fs::write(&args.out, &png).map_err(|source| CliError::Io { path: path.clone(), source })?;
    let cam = renderer.camera;
    let summary = Summary {
        out: path,
        width: w,
        height: h,
        scene: label.scene,
        size: label.size,
        nodes: scene.model.node_count(),
        triangles: scene.triangles.len(),
        integrator: kind.name(),
        backend: args.backend.clone(),
        steps: args.steps,
        sim_time,
        render_ms,
        adapter: gpu.adapter_name().to_string(),
        yaw_deg: cam.yaw.to_degrees(),
        pitch_deg: cam.pitch.to_degrees(),
        distance: cam.distance,
    };
    if args.json {
        println!("{}", serde_json::to_string(&summary).unwrap_or_default());
    } else {
        println!(
            "{}: {}x{} px, {} {} ({} nodes, {} triangles) after {} {} steps on {} (t = {:.4} s), drawn on {} in {:.1} ms",
            summary.out,
            w,
            h,
            summary.scene,
            summary.size,
            summary.nodes,
            summary.triangles,
            summary.steps,
            summary.integrator,
            summary.backend,
            summary.sim_time,
            summary.adapter,
            summary.render_ms
        );
    }
    Ok(())
}
