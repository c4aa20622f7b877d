//! Shared by the `hooke` command's end-to-end tests: running it, reading its
//! JSON lines, expecting exit 2, and probing for a GPU adapter.

#![allow(dead_code)]

use std::process::{Command, Output};

/// Runs `hooke args` with extra environment variables.
pub fn hooke_env(args: &[&str], env: &[(&str, &str)]) -> Output {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_hooke"));
    cmd.args(args).env("RUST_BACKTRACE", "0");
    for (k, v) in env {
        cmd.env(k, v);
    }
    cmd.output().expect("run hooke")
}

pub fn hooke(args: &[&str]) -> Output {
    hooke_env(args, &[])
}

/// The `--json` lines of a successful run.
pub fn json_lines(out: &Output) -> Vec<serde_json::Value> {
    assert!(out.status.success(), "failed: {}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8_lossy(&out.stdout)
        .lines()
        .map(|l| serde_json::from_str(l).expect("one JSON object a line"))
        .collect()
}

/// Asserts exit status 2 and a message containing every `needle`.
pub fn fails_with(args: &[&str], needles: &[&str]) {
    let out = hooke(args);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{args:?}: expected exit 2, got {:?}; stderr: {err}", out.status.code());
    for n in needles {
        assert!(err.contains(n), "{args:?}: stderr lacks {n:?}: {err}");
    }
    assert!(!err.contains("panicked"), "{args:?} panicked: {err}");
}

/// Whether a GPU adapter exists, probed by running `probe`: a failure must
/// say "no GPU adapter"; under `CI=true` a missing adapter fails the test.
pub fn gpu_present(probe: &[&str], what: &str) -> bool {
    let out = hooke(probe);
    if out.status.success() {
        return true;
    }
    let err = String::from_utf8_lossy(&out.stderr).to_string();
    assert!(err.contains("no GPU adapter"), "{what} failed for another reason: {err}");
    if std::env::var("CI").is_ok_and(|v| v == "true") {
        panic!("CI=true and no GPU adapter: {err}");
    }
    eprintln!("skipping {what} test: {err}");
    false
}
