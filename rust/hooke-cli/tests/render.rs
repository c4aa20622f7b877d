//! `hooke render`: the PNG it writes has the asked size and shows
//! the mesh where the camera puts it; bad options exit 2 naming the option;
//! no adapter is a clear message. Skips where no adapter exists, except
//! under `CI=true`.

mod common;

use common::{hooke, hooke_env};

fn out_dir() -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("hooke-render-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir
}

/// Whether an adapter exists (probed through the command itself).
fn have_gpu() -> bool {
    let png = out_dir().join("probe.png");
    common::gpu_present(
        &["render", "--size", "4x4", "--width", "8", "--height", "8", "--out", png.to_str().unwrap()],
        "render CLI",
    )
}

/// Decodes a PNG into (width, height, RGBA8 pixels).
fn decode(path: &std::path::Path) -> (u32, u32, Vec<u8>) {
    let bytes = std::fs::read(path).expect("the PNG was written");
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "PNG signature");
    let mut reader = png::Decoder::new(std::io::Cursor::new(bytes)).read_info().expect("PNG header");
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).expect("PNG data");
    assert_eq!((info.color_type, info.bit_depth), (png::ColorType::Rgba, png::BitDepth::Eight));
    buf.truncate(info.buffer_size());
    (info.width, info.height, buf)
}

#[test]
fn a_flat_cloth_seen_from_above_fills_the_middle_of_the_frame_on_every_backend() {
    if !have_gpu() {
        return;
    }
    let dir = out_dir();
    // Straight-on camera: yaw 0, looking down at 60°, at 2.5 m from the
    // framing centre. The 10x10 cloth starts flat, the unit square at y = 0; the
    // hanging envelope puts the target 0.5 m below it, so the square is in the
    // frame's upper half and its middle column is mesh.
    let mut frames = Vec::new();
    for backend in ["serial", "threads", "gpu", "gpu-hybrid"] {
        let png = dir.join(format!("cloth-{backend}.png"));
        let out = hooke(&[
            "render",
            "--scene",
            "cloth",
            "--size",
            "10x10",
            "--steps",
            "0",
            "--backend",
            backend,
            "--width",
            "200",
            "--height",
            "150",
            "--yaw",
            "0",
            "--pitch",
            "60",
            "--distance",
            "2.5",
            "--out",
            png.to_str().unwrap(),
            "--json",
        ]);
        assert!(out.status.success(), "{backend}: {}", String::from_utf8_lossy(&out.stderr));
        let summary: serde_json::Value = serde_json::from_slice(&out.stdout).expect("one JSON object");
        assert_eq!(summary["nodes"], 100);
        assert_eq!(summary["backend"], backend);
        assert!(summary["adapter"].as_str().is_some_and(|a| !a.is_empty()));
        let (w, h, rgba) = decode(&png);
        assert_eq!((w, h), (200, 150));
        let px = |x: u32, y: u32| {
            let i = 4 * (y * w + x) as usize;
            [rgba[i] as i32, rgba[i + 1] as i32, rgba[i + 2] as i32]
        };
        let is_mesh = |p: [i32; 3]| p[0] > 40 && p[0] > p[1] + 20 && p[1] >= p[2];
        let mesh_rows: Vec<u32> = (0..h).filter(|&y| is_mesh(px(w / 2, y))).collect();
        assert!(mesh_rows.len() > 10, "{backend}: mesh rows {mesh_rows:?}");
        let mid = mesh_rows[mesh_rows.len() / 2];
        assert!(mid < h / 2, "{backend}: the cloth is above the framing centre (row {mid})");
        // Corners and the bottom row are background (dark, and no floor in this scene).
        for (x, y) in [(0, 0), (w - 1, 0), (0, h - 1), (w - 1, h - 1), (w / 2, h - 1)] {
            assert!(!is_mesh(px(x, y)) && px(x, y).iter().all(|c| *c < 60), "{backend}: {:?} at ({x}, {y})", px(x, y));
        }
        frames.push(rgba);
    }
    // The same initial state gives the same picture on every backend.
    assert!(frames.windows(2).all(|f| f[0] == f[1]));
}

#[test]
fn bad_options_exit_2_naming_the_option() {
    let png = out_dir().join("bad.png");
    let png = png.to_str().unwrap();
    for (args, needle) in [
        (vec!["render", "--out", png, "--width", "0"], "--width"),
        (vec!["render", "--out", png, "--height", "99999"], "--height"),
        (vec!["render", "--out", png, "--pitch", "90"], "--pitch"),
        (vec!["render", "--out", png, "--distance", "-1"], "--distance"),
        (vec!["render", "--out", png, "--yaw", "NaN"], "--yaw"),
        (vec!["render", "--out", png, "--backend", "cuda"], "--backend"),
        (vec!["render", "--out", png, "--integrator", "leapfrog"], "--integrator"),
        (vec!["render", "--out", png, "--dt", "0"], "--dt"),
        (vec!["render", "--out", png, "--size", "1x1"], "--size"),
        (vec!["render", "--out", png, "--scene", "teapot"], "--scene"),
    ] {
        let out = hooke(&args);
        let err = String::from_utf8_lossy(&out.stderr);
        // --size/--scene need the adapter first; without one the adapter message names render instead.
        let no_gpu = err.contains("render: no GPU adapter");
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(needle) || no_gpu, "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
    }
    if have_gpu() {
        let out = hooke(&["render", "--out", png, "--backend", "gpu", "--integrator", "implicit"]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{err}");
        assert!(err.contains("does not run on the gpu backend"), "{err}");
        let out = hooke(&["render", "--out", "/nonexistent-dir/frame.png", "--size", "4x4"]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{err}");
        assert!(err.contains("/nonexistent-dir/frame.png"), "{err}");
    }
}

#[test]
fn a_missing_adapter_is_a_clear_message_not_a_panic() {
    let env = [
        ("WGPU_BACKEND", "vulkan"),
        ("VK_ICD_FILENAMES", "/nonexistent/icd.json"),
        ("VK_DRIVER_FILES", "/nonexistent/icd.json"),
    ];
    let png = out_dir().join("none.png");
    let out = hooke_env(&["render", "--out", png.to_str().unwrap()], &env);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("render: no GPU adapter available"), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    assert!(!png.exists());
}
