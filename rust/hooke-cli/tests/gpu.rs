//! The GPU backends through the `hooke` command: records with the
//! adapter's name, sums that match serial, unsupported pairs, a missing
//! adapter. Skips with a message where no adapter exists, except under `CI=true`.

mod common;

use common::{hooke, hooke_env, json_lines};

/// Whether an adapter exists (probed through the command itself).
fn have_gpu() -> bool {
    common::gpu_present(
        &["bench", "--backend", "gpu", "--size", "5x5", "--steps", "1", "--check-steps", "1", "--json"],
        "GPU CLI",
    )
}

#[test]
fn gpu_records_name_the_adapter_and_match_serial() {
    if !have_gpu() {
        return;
    }
    let base = ["bench", "--size", "50x50", "--integrator", "all", "--steps", "3", "--json"];
    let serial = json_lines(&hooke(&[&base[..], &["--backend", "serial"]].concat()));
    for backend in ["gpu", "gpu-hybrid"] {
        let recs = json_lines(&hooke(&[&base[..], &["--backend", backend]].concat()));
        // `all` skips the pairs a backend cannot run (implicit on gpu, and projective
        // with its default direct solve; projective on gpu-hybrid, whose device work
        // is a force evaluation projective never makes).
        let want = if backend == "gpu" { serial.len() - 2 } else { serial.len() - 1 };
        assert_eq!(recs.len(), want, "{backend}");
        for r in &recs {
            let adapter = r["adapter"].as_str().unwrap_or_default();
            assert!(!adapter.is_empty(), "{backend}: adapter missing: {r}");
            let s = serial.iter().find(|s| s["integrator"] == r["integrator"]).expect("serial record");
            let (got, want) = (r["sum_y"].as_f64().unwrap(), s["sum_y"].as_f64().unwrap());
            assert!(((got - want) / want).abs() <= 1e-5, "{backend} {}: {got} vs {want}", r["integrator"]);
            assert_eq!(r["backend"], backend);
        }
    }
    let out = hooke(&[
        "paper",
        "--table",
        "1",
        "--sizes",
        "50x50",
        "--backends",
        "gpu,gpu-hybrid",
        "--budget",
        "0",
        "--json",
    ]);
    // (The large-step rows, projective on `threads`, come after the table's rows.)
    let rows = json_lines(&out);
    let table: Vec<_> = rows.iter().filter(|r| r["integrator"] != "projective").collect();
    assert_eq!(table.len(), 3, "euler, midpoint, rk4: {rows:?}");
    for row in table {
        assert!(row["adapter"].as_str().is_some_and(|a| !a.is_empty()), "{row}");
        assert!(row["ours"]["gpu"].as_f64().is_some_and(|ms| ms > 0.0), "{row}");
        assert!(row["ours"]["gpu-hybrid"].as_f64().is_some_and(|ms| ms > 0.0), "{row}");
    }
}

/// Projective dynamics with the `chebyshev` solve runs on the device, every
/// scheme, and its sums match serial over a few steps at the scene's step.
#[test]
fn projective_chebyshev_runs_on_gpu_and_matches_serial() {
    if !have_gpu() {
        return;
    }
    for scheme in ["backward-euler", "bdf2", "midpoint"] {
        let base = [
            "bench",
            "--size",
            "20x20",
            "--integrator",
            "projective",
            "--global-solve",
            "chebyshev",
            "--scheme",
            scheme,
            "--iterations",
            "12",
            "--steps",
            "3",
            "--check-steps",
            "20",
            "--json",
        ];
        let serial = json_lines(&hooke(&[&base[..], &["--backend", "serial"]].concat()));
        let gpu = json_lines(&hooke(&[&base[..], &["--backend", "gpu"]].concat()));
        assert_eq!((serial.len(), gpu.len()), (1, 1), "{scheme}");
        let (s, g) = (&serial[0], &gpu[0]);
        assert_eq!(g["backend"], "gpu");
        assert_eq!(g["global_solve"], "chebyshev");
        assert_eq!(g["scheme"], scheme);
        assert_eq!(g["force_evals_per_step"], s["force_evals_per_step"], "{g}");
        let (got, want) = (g["sum_y"].as_f64().unwrap(), s["sum_y"].as_f64().unwrap());
        assert!(((got - want) / want).abs() <= 1e-5, "{scheme}: {got} vs {want}");
    }
}

#[test]
fn unsupported_gpu_pairs_exit_2_when_named() {
    if !have_gpu() {
        return;
    }
    for (args, needle) in [
        (&["bench", "--backend", "gpu", "--integrator", "implicit"][..], "does not run on the gpu backend"),
        (
            &["bench", "--backend", "gpu", "--integrator", "projective"][..],
            "the projective (direct solve) integrator does not run on the gpu backend",
        ),
        (
            &["bench", "--backend", "gpu", "--integrator", "projective", "--global-solve", "multigrid"][..],
            "the projective (multigrid solve) integrator does not run on the gpu backend",
        ),
        (&["bench", "--backend", "gpu", "--precision", "f64"][..], "--precision"),
        (&["bench", "--backend", "gpu-hybrid", "--precision", "f64"][..], "--precision"),
        (&["bench", "--backend", "gpu", "--layout", "colored"][..], "--layout"),
        (&["bench", "--backend", "gpu", "--scene", "box", "--layout", "stencil"][..], "--layout"),
    ] {
        let out = hooke(args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(needle), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
    }
}

#[test]
fn a_missing_adapter_is_a_clear_message_not_a_panic() {
    // No Vulkan driver at all: a path that does not exist, on the Vulkan backend only.
    let env = [
        ("WGPU_BACKEND", "vulkan"),
        ("VK_ICD_FILENAMES", "/nonexistent/icd.json"),
        ("VK_DRIVER_FILES", "/nonexistent/icd.json"),
    ];
    for backend in ["gpu", "gpu-hybrid"] {
        let out = hooke_env(&["bench", "--backend", backend, "--size", "5x5", "--steps", "1"], &env);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{err}");
        assert!(err.contains(&format!("{backend}: no GPU adapter available")), "{err}");
        assert!(!err.contains("panicked"), "{err}");
    }
    // `all` then means the CPU backends.
    let out = hooke_env(&["bench", "--backend", "all", "--size", "5x5", "--steps", "1", "--json"], &env);
    let backends: Vec<String> =
        json_lines(&out).iter().map(|r| r["backend"].as_str().unwrap_or_default().to_string()).collect();
    assert_eq!(backends, ["serial", "threads", "paper-mutex"]);
}
