//! End-to-end tests of the `hooke` command: the JSON contract and every bad input.

use std::path::{Path, PathBuf};

mod common;

use common::{fails_with, hooke, json_lines};

#[test]
fn bench_json_has_the_contract_fields_and_the_reference_sum() {
    let out = hooke(&[
        "bench",
        "--scene",
        "cloth",
        "--size",
        "50x50",
        "--integrator",
        "euler",
        "--backend",
        "serial",
        "--json",
    ]);
    let rec = &json_lines(&out)[0];
    for field in [
        "scene",
        "size",
        "nodes",
        "springs",
        "springs_paper",
        "integrator",
        "backend",
        "threads",
        "steps",
        "ms_per_step",
        "force_ms",
        "integrate_ms",
        "sum_xyz",
        "sum_y",
        "peak_rss_mb",
        "adapter",
    ] {
        assert!(rec.get(field).is_some(), "missing {field}");
    }
    assert_eq!(rec["size"], "50x50");
    assert_eq!(rec["nodes"], 2500);
    assert_eq!(rec["springs"], 14502);
    assert_eq!(rec["springs_paper"], 29004);
    assert!(rec["adapter"].is_null());
    let sum_y = rec["sum_y"].as_f64().unwrap();
    assert!(((sum_y + 0.117140816) / 0.117140816).abs() < 1e-6, "sum_y {sum_y}");
    let sum_xyz = rec["sum_xyz"].as_f64().unwrap();
    assert!((sum_xyz - 2499.882870866783).abs() < 1e-6, "sum_xyz {sum_xyz}");
}

#[test]
fn bench_f64_matches_the_f64_column() {
    let out = hooke(&["bench", "--precision", "f64", "--json", "--steps", "3"]);
    let sum_y = json_lines(&out)[0]["sum_y"].as_f64().unwrap();
    assert!(((sum_y + 0.117140745) / 0.117140745).abs() < 1e-7, "sum_y {sum_y}");
}

#[test]
fn bench_all_runs_every_supported_pair() {
    let out = hooke(&[
        "bench",
        "--size",
        "20x20",
        "--integrator",
        "all",
        "--backend",
        "all",
        "--steps",
        "3",
        "--check-steps",
        "5",
        "--threads",
        "2",
        "--json",
    ]);
    let recs = json_lines(&out);
    let pairs: std::collections::BTreeSet<(String, String)> =
        recs.iter().map(|r| (r["integrator"].to_string(), r["backend"].to_string())).collect();
    assert_eq!(pairs.len(), recs.len(), "each pair once");
    let integrators: std::collections::BTreeSet<String> = recs.iter().map(|r| r["integrator"].to_string()).collect();
    for k in ["euler", "midpoint", "rk4", "verlet"] {
        assert!(integrators.contains(&format!("\"{k}\"")), "{k} missing");
    }
    // Every integrator on serial, threads and paper-mutex (GPU backends only where an adapter exists).
    let cpu =
        recs.iter().filter(|r| ["serial", "threads", "paper-mutex"].contains(&r["backend"].as_str().unwrap())).count();
    assert_eq!(cpu, integrators.len() * 3);
    // Same state after the check steps on every backend (paper-mutex to round-off).
    let base = recs[0]["sum_y"].as_f64().unwrap();
    for r in recs.iter().filter(|r| r["integrator"] == "euler") {
        assert!((r["sum_y"].as_f64().unwrap() - base).abs() < 1e-6 * base.abs());
    }
}

#[test]
fn tet_scenes_run_and_report_counts() {
    for scene in ["box", "sphere", "torus"] {
        let out =
            hooke(&["bench", "--scene", scene, "--size", "small", "--steps", "3", "--check-steps", "50", "--json"]);
        let rec = &json_lines(&out)[0];
        let nodes = rec["nodes"].as_u64().unwrap() as f64;
        let target = match scene {
            "box" => 700.0,
            "sphere" => 726.0,
            _ => 620.0,
        };
        assert!((nodes / target - 1.0).abs() <= 0.15, "{scene}: {nodes} nodes");
        assert!(rec["sum_y"].as_f64().unwrap() > 0.0, "{scene} starts above the floor");
    }
}

#[test]
fn drop_scene_is_near_its_node_count() {
    let out = hooke(&["bench", "--scene", "drop", "--size", "3858", "--steps", "2", "--check-steps", "2", "--json"]);
    let nodes = json_lines(&out)[0]["nodes"].as_u64().unwrap() as f64;
    assert!((nodes / 3858.0 - 1.0).abs() < 0.1, "{nodes}");
}

#[test]
fn paper_table_json_has_both_columns() {
    let out = hooke(&["paper", "--table", "1", "--sizes", "50x50", "--budget", "0", "--steps", "5", "--json"]);
    let all = json_lines(&out);
    let (large, rows): (Vec<_>, Vec<_>) = all.iter().partition(|r| r["integrator"] == "projective");
    assert_eq!(rows.len(), 3, "euler, midpoint, rk4");
    // The large-step rows: the cloth's multigrid at one frame, BDF2 x1 and x3, TR-BDF2 x1, x3 and x10.
    let want = [("bdf2", 1), ("bdf2", 3), ("tr-bdf2", 1), ("tr-bdf2", 3), ("tr-bdf2", 10)];
    assert_eq!(large.len(), want.len(), "{large:?}");
    for (r, (scheme, iterations)) in large.iter().zip(want) {
        assert_eq!((r["scheme"].as_str(), r["global_solve"].as_str()), (Some(scheme), Some("multigrid")));
        assert_eq!(r["iterations"], iterations);
        assert!((r["dt"].as_f64().unwrap() - 1.0 / 60.0).abs() < 1e-12);
        assert_eq!(r["stable"], true, "{r}");
        let (ms, rt) = (r["ms"].as_f64().unwrap(), r["realtime_factor"].as_f64().unwrap());
        assert!((rt * ms / 1e3 - 1.0 / 60.0).abs() < 1e-9, "{r}");
    }
    for r in &rows {
        assert_eq!(r["springs"], 14502);
        assert_eq!(r["paper_springs"], 29004);
        assert!(r["ours"]["serial"].as_f64().unwrap() > 0.0);
        assert!(r["paper"]["cpu"].as_f64().unwrap() > 0.0);
        assert!(r["speedup"]["serial"].as_f64().unwrap() > 0.0);
    }
    let md = hooke(&["paper", "--table", "1", "--sizes", "50x50", "--budget", "0", "--steps", "5"]);
    let text = String::from_utf8_lossy(&md.stdout);
    assert!(text.contains("| 50x50 | 2500 (2500) | 14502 / 29004 (29004) |"), "{text}");
}

#[test]
fn bad_sizes_and_values_exit_2_naming_the_option() {
    fails_with(&["bench", "--size", "0x0"], &["--size", "at least 2"]);
    fails_with(&["bench", "--size", "1x1"], &["--size", "at least 2"]);
    fails_with(&["bench", "--size", "0"], &["--size", "WxH"]);
    fails_with(&["bench", "--size", "axb"], &["--size"]);
    fails_with(&["bench", "--size", "1000000x1000000"], &["--size", "32-bit"]);
    fails_with(&["bench", "--size", "60000x30000"], &["memory"]);
    fails_with(&["bench", "--scene", "box", "--size", "huge"], &["--size", "small, medium or large"]);
    fails_with(&["bench", "--scene", "drop", "--size", "7"], &["--size", "between"]);
    fails_with(&["bench", "--scene", "nothing"], &["--scene"]);
    fails_with(&["bench", "--dt", "nan"], &["--dt"]);
    fails_with(&["bench", "--dt", "-1"], &["--dt"]);
    fails_with(&["bench", "--dt", "0"], &["--dt"]);
    fails_with(&["bench", "--stiffness", "nan"], &["stiffness"]);
    fails_with(&["bench", "--stiffness", "-50"], &["stiffness"]);
    fails_with(&["bench", "--scene", "sphere", "--stiffness", "-1"], &["stiffness"]);
    fails_with(&["bench", "--mass", "-0.1"], &["density"]);
    fails_with(&["bench", "--scene", "torus", "--density", "nan"], &["density"]);
    fails_with(&["bench", "--scene", "torus", "--mass", "1"], &["--mass", "kg/m³"]);
    fails_with(&["bench", "--mass", "0.1", "--density", "0.1"], &["--mass", "not both"]);
    fails_with(&["bench", "--scene", "box", "--bending", "1"], &["--bending", "cloth"]);
    fails_with(&["bench", "--contact", "surface"], &["--contact", "tet bodies"]);
    fails_with(&["bench", "--damping", "-1"], &["damping"]);
    fails_with(&["bench", "--integrator", "leapfrog"], &["--integrator"]);
    fails_with(&["bench", "--backend", "quantum"], &["--backend"]);
    fails_with(&["bench", "--threads", "0"], &["--threads"]);
    fails_with(&["bench", "--precision", "f16"], &["--precision"]);
    fails_with(&["bench", "--layout", "stencil", "--scene", "box"], &["stencil"]);
    fails_with(&["paper", "--table", "2"], &["--table"]);
    fails_with(&["paper", "--table", "1", "--sizes", "3x3"], &["--sizes"]);
}

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

fn temp_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("hooke-cli-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

const NODE: &str = "# a unit tet and one more\n5 3 0 0\n1 0 0 0\n2 1 0 0\n3 0 1 0\n4 0 0 1\n5 1 1 1\n";
const ELE: &str = "2 4 0\n1 1 2 3 4\n2 2 3 4 5\n";

#[test]
fn tetgen_meshes_run_and_bad_files_name_file_and_line() {
    let d = temp_dir("mesh");
    let node = write(&d, "ok.node", NODE);
    write(&d, "ok.ele", ELE);
    let out = hooke(&["bench", "--mesh", node.to_str().unwrap(), "--steps", "2", "--check-steps", "10", "--json"]);
    let rec = &json_lines(&out)[0];
    assert_eq!(rec["nodes"], 5);
    assert_eq!(rec["springs"], 9);
    assert_eq!(rec["scene"], "mesh");

    let missing = d.join("missing.node");
    fails_with(&["bench", "--mesh", missing.to_str().unwrap()], &["missing.node"]);

    let cases: [(&str, &str, &str, &[&str]); 6] = [
        ("short", "5 3 0 0\n1 0 0 0\n2 1 0 0\n", ELE, &["short.node:"]),
        ("nan", "5 3 0 0\n1 0 0 0\n2 1 0 0\n3 0 nan 0\n4 0 0 1\n5 1 1 1\n", ELE, &["nan.node:4"]),
        ("range", NODE, "2 4 0\n1 1 2 3 4\n2 2 3 4 9\n", &["range.ele:3"]),
        ("flat", NODE, "2 4 0\n1 1 2 3 4\n2 1 2 3 3\n", &["flat.ele:3"]),
        (
            "needle",
            "5 3 0 0\n1 0 0 0\n2 1 0 0\n3 0 1 0\n4 0 0 1\n5 1 1 1e30\n",
            ELE,
            &["needle.ele:3", "badly shaped for its edge lengths"],
        ),
        ("count", NODE, "3 4 0\n1 1 2 3 4\n2 2 3 4 5\n", &["count.ele:"]),
    ];
    for (tag, node_text, ele_text, needles) in cases {
        let node = write(&d, &format!("{tag}.node"), node_text);
        write(&d, &format!("{tag}.ele"), ele_text);
        fails_with(&["bench", "--mesh", node.to_str().unwrap()], needles);
    }
    let lonely = write(&d, "lonely.node", NODE);
    fails_with(&["bench", "--mesh", lonely.to_str().unwrap()], &["lonely.ele"]);
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn bench_reports_the_work_it_skips() {
    let moving = &json_lines(&hooke(&["bench", "--scene", "drop", "--size", "3858", "--steps", "20", "--json"]))[0];
    let nodes = moving["nodes"].as_u64().unwrap();
    assert_eq!(moving["bodies"], 2);
    assert_eq!(moving["sleeping_bodies"], 0);
    assert_eq!(moving["nodes_integrated"].as_u64(), Some(nodes));
    assert_eq!(moving["collision_tests"].as_u64(), Some(nodes));
    assert_eq!(moving["springs_evaluated"], moving["springs"]);
    let args = ["bench", "--scene", "drop", "--size", "3858", "--steps", "20", "--settle", "6", "--json"];
    let rest = &json_lines(&hooke(&args))[0];
    assert_eq!(rest["sleeping_bodies"], 2, "{rest}");
    for k in ["springs_evaluated", "nodes_integrated", "collision_tests"] {
        assert_eq!(rest[k], 0, "{k} at rest");
    }
    // The check sums come before settling, so they are the contract's.
    assert_eq!(rest["sum_y"], moving["sum_y"]);
    let awake = &json_lines(&hooke(&[&args[..], &["--no-sleep"]].concat()))[0];
    assert_eq!(awake["sleeping_bodies"], 0);
    assert_eq!(awake["nodes_integrated"].as_u64(), Some(nodes));
    // A cloth without a floor makes no floor tests and never integrates its two pins;
    // bending 0 removes the 2 (w-2) h bending springs of a square.
    let cloth = &json_lines(&hooke(&["bench", "--size", "30x30", "--steps", "5", "--json"]))[0];
    assert_eq!(cloth["collision_tests"], 0);
    assert_eq!(cloth["nodes_integrated"], 898);
    let flat = &json_lines(&hooke(&["bench", "--size", "30x30", "--steps", "5", "--bending", "0", "--json"]))[0];
    let bending = 2 * 28 * 30;
    assert_eq!(flat["springs_evaluated"].as_u64().unwrap(), cloth["springs_evaluated"].as_u64().unwrap() - bending);
    let surface =
        &json_lines(&hooke(&["bench", "--scene", "sphere", "--steps", "5", "--contact", "surface", "--json"]))[0];
    let tests = surface["collision_tests"].as_u64().unwrap();
    assert!(tests > 0 && tests < surface["nodes"].as_u64().unwrap(), "surface tests {tests}");
}

#[test]
fn bad_skip_options_exit_2_naming_the_option() {
    fails_with(&["bench", "--scene", "box", "--bending", "0"], &["--bending", "cloth"]);
    fails_with(&["bench", "--contact", "surface"], &["--contact", "tet bodies"]);
    fails_with(&["bench", "--scene", "box", "--contact", "maybe"], &["--contact", "all or surface"]);
    fails_with(&["bench", "--settle", "-1"], &["--settle"]);
    fails_with(&["bench", "--settle", "NaN"], &["--settle"]);
    fails_with(&["bench", "--gravity", "inf"], &["--gravity"]);
    fails_with(&["bench", "--drag", "-1"], &["drag"]);
    fails_with(&["bench", "--bending", "-5"], &["bending"]);
}

#[test]
fn bench_without_timed_steps_or_with_an_early_error_prints_no_table() {
    fails_with(&["bench", "--steps", "0"], &["--steps", "at least 1"]);
    for args in [&["bench", "--steps", "0"][..], &["bench", "--scene", "box", "--layout", "stencil"]] {
        let out = hooke(args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        assert_eq!(String::from_utf8_lossy(&out.stdout), "", "{args:?}: the table header came before the error");
    }
    // A run that succeeds prints the header once, above its first row.
    let out = hooke(&["bench", "--size", "8x8", "--integrator", "all", "--steps", "2", "--check-steps", "2"]);
    let text = String::from_utf8_lossy(&out.stdout);
    let lines: Vec<&str> = text.lines().collect();
    assert!(lines[0].starts_with("scene") && lines.len() == 7, "{text}");
    assert_eq!(lines.iter().filter(|l| l.starts_with("scene")).count(), 1, "{text}");
}

#[test]
fn more_threads_than_cores_are_capped_with_a_warning() {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let many = (cores + 998).to_string();
    let out =
        hooke(&["bench", "--size", "10x10", "--backend", "threads", "--threads", &many, "--steps", "2", "--json"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains(&format!("warning: --threads {many}: this machine has {cores} cores; using {cores}")),
        "{err}"
    );
    assert_eq!(json_lines(&out)[0]["threads"], cores);
    let out = hooke(&["bench", "--size", "10x10", "--backend", "threads", "--threads", "1", "--steps", "2", "--json"]);
    assert!(out.stderr.is_empty(), "{}", String::from_utf8_lossy(&out.stderr));
    assert_eq!(json_lines(&out)[0]["threads"], 1);
}
