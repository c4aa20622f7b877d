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
    assert_eq!(names, ["euler", "midpoint", "rk4", "verlet", "implicit"]);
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
