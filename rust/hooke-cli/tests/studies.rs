//! End-to-end tests of `hooke accuracy` and `hooke stability`: the `--json`
//! contracts, the files they write, and bad options (exit 2).

mod common;

use common::{hooke, json_lines};

fn out_dir(name: &str) -> String {
    let d = std::env::temp_dir().join(format!("hooke-studies-{name}-{}", std::process::id()));
    d.display().to_string()
}

#[test]
fn accuracy_json_has_one_object_per_integrator_with_order_and_points() {
    let dir = out_dir("accuracy");
    let out = hooke(&[
        "accuracy", "--scene", "cloth", "--size", "5x5", "--t-end", "0.02", "--levels", "4", "--json", "--out", &dir,
    ]);
    let objs = json_lines(&out);
    let names: Vec<&str> = objs.iter().map(|o| o["integrator"].as_str().unwrap()).collect();
    assert_eq!(names, ["euler", "midpoint", "rk4", "verlet", "implicit", "projective"]);
    for o in &objs {
        assert!(o["order"].is_f64() || o["order"].is_null());
        let points = o["points"].as_array().unwrap();
        assert!(points.len() >= 4);
        for p in points {
            for key in ["dt", "wall_ms", "force_evals", "rms_error"] {
                assert!(p.get(key).is_some(), "point lacks {key}: {p}");
            }
        }
        assert_eq!(o["points_f32"].as_array().unwrap().len(), points.len());
    }
    let euler = objs[0]["order"].as_f64().unwrap();
    assert!((euler - 1.0).abs() < 0.15, "euler order {euler}");
    for f in ["accuracy.csv", "accuracy.json", "accuracy.svg"] {
        let path = std::path::Path::new(&dir).join(f);
        let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        assert!(!text.is_empty());
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn one_second_study_names_methods_and_writes_the_table() {
    let dir = out_dir("second");
    let table = std::path::Path::new(&dir).join("methods.json");
    let table = table.display().to_string();
    let out = hooke(&[
        "accuracy",
        "--size",
        "6x6",
        "--t-end",
        "0.25",
        "--frame-ladder",
        "--precision",
        "f32",
        "--integrator",
        "euler,implicit,projective",
        "--scheme",
        "backward-euler,bdf2",
        "--iterations",
        "2,8",
        "--json",
        "--out",
        &dir,
        "--methods-table",
        &table,
    ]);
    let objs = json_lines(&out);
    let labels: Vec<&str> = objs.iter().map(|o| o["label"].as_str().unwrap()).collect();
    assert_eq!(
        labels,
        [
            "euler",
            "implicit",
            "projective backward-euler direct x2",
            "projective backward-euler direct x8",
            "projective bdf2 direct x2",
            "projective bdf2 direct x8"
        ]
    );
    // Explicit integrators run at their auto step only; the others on 1/30 s halved down to the explicit limit.
    assert_eq!(objs[0]["points_f32"].as_array().unwrap().len(), 1);
    let frames: Vec<f64> =
        objs[2]["points_f32"].as_array().unwrap().iter().map(|p| p["dt"].as_f64().unwrap()).collect();
    assert!((frames[0] - 0.25 / 8.0).abs() < 1e-12, "coarsest step {} (1/30 s rounded to 0.25/8)", frames[0]);
    for w in frames.windows(2) {
        assert!(w[1] < w[0] && w[1] >= w[0] / 2.5);
    }
    for o in &objs {
        for p in o["points_f32"].as_array().unwrap() {
            for key in ["realtime_factor", "com_error", "energy", "max_strain", "iterations", "stable", "skipped"] {
                assert!(p.get(key).is_some(), "point lacks {key}: {p}");
            }
            assert!(p["realtime_factor"].as_f64().unwrap() > 0.0);
        }
    }
    // The JSON file names the methods; the table holds the same, and `hooke methods` rebuilds it.
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(std::path::Path::new(&dir).join("accuracy.json")).unwrap())
            .unwrap();
    let methods = &json["methods"];
    assert_eq!(methods["baseline"]["integrator"], "euler");
    let base_rms = methods["baseline"]["rms_error_m"].as_f64().unwrap();
    if let Some(acc) = methods["accurate"].as_object() {
        assert!(acc["rms_error_m"].as_f64().unwrap() <= 1.5 * base_rms + 1e-15);
    }
    if let Some(rt) = methods["realtime"].as_object() {
        assert!(rt["realtime_factor"].as_f64().unwrap() >= 1.0);
    }
    let written: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&table).unwrap()).unwrap();
    assert_eq!(written["scenes"][0]["model"], "cloth");
    assert_eq!(written["scenes"][0]["resolution"], "6x6");
    assert_eq!(written["scenes"][0]["baseline"], methods["baseline"]);
    let rebuilt = hooke(&["methods", &format!("{dir}/accuracy.json")]);
    assert!(rebuilt.status.success(), "{}", String::from_utf8_lossy(&rebuilt.stderr));
    let rebuilt: serde_json::Value = serde_json::from_str(&String::from_utf8_lossy(&rebuilt.stdout)).unwrap();
    assert_eq!(rebuilt["scenes"], written["scenes"]);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_one_second_study_options_exit_2_naming_the_option() {
    for (args, option) in [
        (vec!["accuracy", "--size", "5x5", "--precision", "f16"], "--precision"),
        (vec!["accuracy", "--size", "5x5", "--reference-dt", "-1"], "--reference-dt"),
        (vec!["accuracy", "--size", "5x5", "--max-run-seconds", "0"], "--max-run-seconds"),
        (vec!["accuracy", "--size", "5x5", "--frame-ladder", "--dt", "0.001"], "--frame-ladder"),
        (vec!["accuracy", "--size", "5x5", "--scheme", "rk9"], "--scheme"),
        (vec!["accuracy", "--size", "5x5", "--iterations", "0"], "--iterations"),
        (vec!["accuracy", "--scene", "box", "--global-solve", "multigrid"], "--global-solve"),
        (vec!["methods", "/nonexistent/accuracy.json"], "/nonexistent/accuracy.json"),
    ] {
        common::fails_with(&args, &[option]);
    }
}

#[test]
fn stability_json_has_one_object_per_integrator_and_damping() {
    let dir = out_dir("stability");
    let out = hooke(&[
        "stability",
        "--scene",
        "cloth",
        "--size",
        "5x5",
        "--integrator",
        "euler,midpoint,implicit",
        "--horizon",
        "200",
        "--rtf-seconds",
        "0.02",
        "--json",
        "--out",
        &dir,
    ]);
    let objs = json_lines(&out);
    assert_eq!(objs.len(), 6);
    for o in &objs {
        assert!(o["damped"].is_boolean());
        for key in ["integrator", "dt_stable", "dt_bound", "w_max"] {
            assert!(o.get(key).is_some(), "lacks {key}: {o}");
        }
    }
    let find = |name: &str, damped: bool| {
        objs.iter()
            .find(|o| o["integrator"] == name && o["damped"] == damped)
            .unwrap_or_else(|| panic!("{name} {damped}"))
    };
    // Undamped midpoint has no stable dt and no bound.
    let mid = find("midpoint", false);
    assert!(mid["dt_stable"].is_null() && mid["dt_bound"].is_null());
    assert_eq!(mid["bound_kind"], "never");
    // Symplectic Euler is stable to 2/w_max.
    let euler = find("euler", false);
    let ratio = euler["dt_stable"].as_f64().unwrap() * euler["w_max"].as_f64().unwrap() / 2.0;
    assert!((ratio - 1.0).abs() < 0.1, "euler at {ratio} x 2/w_max");
    assert_eq!(find("implicit", true)["bound_kind"], "always");
    assert!(std::path::Path::new(&dir).join("stability.svg").exists());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_study_options_exit_2_naming_the_option() {
    for (args, needle) in [
        (&["accuracy", "--integrator", "bogus"][..], "--integrator"),
        (&["accuracy", "--dt", "0"][..], "--dt"),
        (&["accuracy", "--t-end", "nan"][..], "--t-end"),
        (&["accuracy", "--levels", "0"][..], "--levels"),
        (&["accuracy", "--precision", "f16"][..], "--precision"),
        (&["stability", "--damped", "maybe"][..], "--damped"),
        (&["stability", "--horizon", "1"][..], "--horizon"),
        (&["stability", "--size", "1x1"][..], "--size"),
    ] {
        let out = hooke(args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(needle), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
    }
}

/// The method table the FFI builds in is what `hooke methods` makes of the
/// published studies (docs/study/*/accuracy.json), byte for byte.
#[test]
fn built_in_method_table_matches_the_published_studies() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let mut studies: Vec<String> = std::fs::read_dir(root.join("docs/study"))
        .expect("docs/study holds the published studies")
        .filter_map(|e| {
            let p = e.ok()?.path().join("accuracy.json");
            p.is_file().then(|| p.display().to_string())
        })
        .collect();
    studies.sort();
    assert!(studies.len() >= 3, "published studies: {studies:?}");
    let mut args = vec!["methods"];
    args.extend(studies.iter().map(String::as_str));
    let out = hooke(&args);
    assert!(out.status.success(), "hooke methods: {}", String::from_utf8_lossy(&out.stderr));
    let regenerated = String::from_utf8_lossy(&out.stdout);
    let table = root.join("rust/hooke-ffi/methods.json");
    let built_in = std::fs::read_to_string(&table).unwrap_or_else(|e| panic!("{}: {e}", table.display()));
    assert!(
        regenerated == built_in,
        "rust/hooke-ffi/methods.json is stale: regenerate it with `hooke methods docs/study/*/accuracy.json --out rust/hooke-ffi/methods.json`"
    );
}
