//! Long runs keep memory flat: `hooke bench` reports its resident memory after the check
//! steps (`rss_after_check_mb`) and at the end (`rss_end_mb`); over a long `--settle` the
//! two stay within 1 MB, and the run ends finite (a blow-up would exit 2).
//!
//! By default the 50x50 cloth runs 100,000 steps and the drop scene 30,000 (until both its
//! bodies sleep); `HOOKE_LONG_RUN_STEPS=1000000` runs the cloth for a million steps and the
//! drop scene for a tenth of that.

mod common;

use common::{hooke, json_lines};

fn long_run_steps() -> u64 {
    std::env::var("HOOKE_LONG_RUN_STEPS").ok().and_then(|s| s.parse().ok()).unwrap_or(100_000)
}

/// Runs `scene` for `total` steps: 1,000 check steps, then the rest as `--settle`, of which
/// the last 1,000 are timed. Returns the record.
fn long_run(scene: &[&str], total: u64) -> serde_json::Value {
    let probe = json_lines(&hooke(&[&["bench"], scene, &["--steps", "1", "--check-steps", "1", "--json"]].concat()));
    let dt = probe[0]["dt"].as_f64().unwrap();
    let settle = format!("{:e}", (total - 2000) as f64 * dt);
    let args =
        [&["bench"], scene, &["--check-steps", "1000", "--settle", &settle, "--steps", "1000", "--json"]].concat();
    let rec = json_lines(&hooke(&args)).remove(0);
    let after_check = rec["rss_after_check_mb"].as_f64().expect("rss after the check steps");
    let end = rec["rss_end_mb"].as_f64().expect("rss at the end");
    assert!(after_check > 1.0, "{rec}");
    assert!(
        end - after_check <= 1.0,
        "{scene:?}, {total} steps: {after_check:.2} MB after 1,000 steps, {end:.2} MB at the end"
    );
    rec
}

#[test]
fn a_long_cloth_run_keeps_memory_flat() {
    let rec = long_run(&["--scene", "cloth", "--size", "50x50"], long_run_steps());
    assert_eq!(rec["nodes_integrated"], 2498, "{rec}");
}

#[test]
fn a_long_drop_run_sleeping_keeps_memory_flat() {
    let steps = (long_run_steps() / 10).max(45_000);
    let rec = long_run(&["--scene", "drop", "--size", "3858"], steps);
    assert_eq!(rec["sleeping_bodies"], rec["bodies"], "{rec}");
    assert_eq!(rec["springs_evaluated"], 0, "{rec}");
}
