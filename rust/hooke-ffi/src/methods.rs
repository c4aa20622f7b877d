// Long: the table's file format, its checks and its lookup are one thing; a third of the file is their tests.
//! The method table: for each model and size, the methods a one-second
//! work-precision study named, so that a new scene opens with one of them.
//!
//! The table is one JSON file written by the study (its schema: [`TableFile`]).
//! Per scene it names a `baseline` (today's default, euler at its auto step),
//! an `accurate` method (the fastest whose RMS error at t = 1 s is at most
//! 1.5 times the baseline's) and a `realtime` one (the most accurate that runs
//! at 1x real time or faster on the machine named), each with its step, its
//! errors against a reference and its real-time factor.

use std::sync::{Arc, OnceLock};

use serde::Deserialize;

use crate::config::{GlobalSolve, Integrator, MAX_ITERATIONS, ModelKind, SceneConfig, Scheme, size};
use crate::error::{HookeError, Result, guarded};

/// The table built into the library: `methods.json` beside this crate's
/// Cargo.toml, written by `hooke methods` from the published one-second
/// studies (a test in hooke-cli checks it against them).
const BUILT_IN: &str = include_str!("../methods.json");

/// What a new scene is opened for.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, uniffi::Enum)]
pub enum MethodGoal {
    /// The fastest method about as accurate as the baseline (RMS error at most 1.5x its).
    Accurate,
    /// The most accurate method that keeps up with real time.
    RealTime,
}

/// A method the study measured, and what it measured.
#[derive(Clone, Debug, PartialEq, uniffi::Record)]
pub struct MethodChoice {
    pub integrator: Integrator,
    /// Projective only (null otherwise, and where the table leaves the default).
    pub scheme: Option<Scheme>,
    pub global_solve: Option<GlobalSolve>,
    pub iterations: Option<u32>,
    pub anderson: Option<bool>,
    /// The time step the errors were measured at, s.
    pub dt: f64,
    /// RMS over nodes of the position error at the study's end time, m.
    pub rms_error_m: f64,
    /// Largest node position error there, m.
    pub max_error_m: f64,
    /// Error of the centre of mass there, m.
    pub com_error_m: f64,
    /// Simulated seconds per wall second on the study's machine.
    pub realtime_factor: f64,
    /// The machine the study ran on (null when the table does not say).
    pub machine: Option<String>,
    /// The simulated time the errors are measured at, s (null when the table does not say).
    pub t_end: Option<f64>,
    /// The table's size the method was measured at (canonical: `50x50`, `small`, `3858`).
    pub resolution: String,
    /// That size's node count.
    pub nodes: u64,
    /// Whether the size asked for is in the table; false when the nearest
    /// size of the model by node count was used.
    pub exact_size: bool,
    /// Whether the table names a method for the goal at that size. False
    /// when it does not (nothing ran in real time there, say): the method is
    /// then the fastest of the others for `RealTime`, the baseline for `Accurate`.
    pub goal_met: bool,
}

/// The method table, parsed and checked.
#[derive(Debug, uniffi::Object)]
pub struct MethodTable {
    table: Table,
}

#[uniffi::export]
impl MethodTable {
    /// The table in `json` (the study's format; unknown fields are ignored).
    ///
    /// # Errors
    /// `InvalidConfig` naming the field for malformed JSON, an unknown name,
    /// a size the model cannot have, a negative error or a non-positive step.
    #[uniffi::constructor]
    pub fn from_json(json: String) -> Result<Arc<Self>> {
        guarded("MethodTable.from_json", || Ok(Arc::new(Self { table: Table::parse(&json)? })))
    }

    /// The table built into this library.
    ///
    /// # Errors
    /// `Internal` when it does not parse (a build bug).
    #[uniffi::constructor]
    pub fn built_in() -> Result<Arc<Self>> {
        guarded("MethodTable.built_in", || Ok(Arc::new(Self { table: built_in_table()?.clone() })))
    }

    /// The method for `model` at `resolution` (empty: the model's default
    /// size) for `goal`; a size not in the table takes the nearest of that
    /// model by node count (`exact_size` false).
    ///
    /// # Errors
    /// `InvalidConfig` for a resolution the model cannot have; `NoMethod`
    /// when the table has no scene of the model.
    pub fn recommended(&self, model: ModelKind, resolution: String, goal: MethodGoal) -> Result<MethodChoice> {
        guarded("MethodTable.recommended", || self.table.recommended(model, &resolution, goal))
    }

    /// The machine the study ran on, as the table names it.
    pub fn machine(&self) -> Option<String> {
        self.table.machine.clone()
    }

    /// What wrote the table, as the table says.
    pub fn generated_by(&self) -> Option<String> {
        self.table.generated_by.clone()
    }

    /// The sizes the table covers for `model`, as (canonical) resolutions, by node count.
    pub fn resolutions(&self, model: ModelKind) -> Vec<String> {
        let mut rows: Vec<&Row> = self.table.rows.iter().filter(|r| r.model == model).collect();
        rows.sort_by_key(|r| r.nodes);
        rows.into_iter().map(|r| r.resolution.clone()).collect()
    }
}

/// The method the built-in table names for `model` at `resolution` and `goal`
/// (see [`MethodTable::recommended`]).
///
/// # Errors
/// `NoMethod` when the table has no scene of the model; `InvalidConfig`
/// for a resolution the model cannot have.
#[uniffi::export]
pub fn recommended_method(model: ModelKind, resolution: String, goal: MethodGoal) -> Result<MethodChoice> {
    guarded("recommended_method", || built_in_table()?.recommended(model, &resolution, goal))
}

/// `config` set to run `choice`: its integrator, projective settings (null
/// where the choice has none, the defaults) and time step.
#[uniffi::export]
pub fn apply_method(config: SceneConfig, choice: MethodChoice) -> SceneConfig {
    config.with_method(&choice)
}

impl SceneConfig {
    /// This config set to run `choice` (see [`apply_method`]).
    pub fn with_method(&self, choice: &MethodChoice) -> SceneConfig {
        SceneConfig {
            integrator: choice.integrator,
            scheme: choice.scheme,
            global_solve: choice.global_solve,
            iterations: choice.iterations,
            anderson: choice.anderson,
            dt: Some(choice.dt),
            ..self.clone()
        }
    }
}

fn built_in_table() -> Result<&'static Table> {
    static TABLE: OnceLock<Result<Table>> = OnceLock::new();
    TABLE
        .get_or_init(|| Table::parse(BUILT_IN).map_err(|e| HookeError::Internal { reason: format!("built-in {e}") }))
        .as_ref()
        .map_err(Clone::clone)
}

/// The file as written (see the module documentation); serde ignores unknown fields.
#[derive(Deserialize)]
struct TableFile {
    generated_by: Option<String>,
    machine: Option<String>,
    t_end: Option<f64>,
    scenes: Vec<SceneFile>,
}

#[derive(Deserialize)]
struct SceneFile {
    model: String,
    resolution: Text,
    nodes: u64,
    baseline: MethodFile,
    accurate: Option<MethodFile>,
    realtime: Option<MethodFile>,
}

/// A resolution as a string ("50x50") or, for a drop, a bare node count (3858).
#[derive(Deserialize)]
#[serde(untagged)]
enum Text {
    String(String),
    Number(u64),
}

#[derive(Deserialize)]
struct MethodFile {
    integrator: String,
    scheme: Option<String>,
    global_solve: Option<String>,
    iterations: Option<u32>,
    anderson: Option<bool>,
    dt: f64,
    rms_error_m: f64,
    max_error_m: f64,
    com_error_m: f64,
    realtime_factor: f64,
}

/// The table, checked.
#[derive(Clone, Debug, PartialEq)]
struct Table {
    generated_by: Option<String>,
    machine: Option<String>,
    t_end: Option<f64>,
    rows: Vec<Row>,
}

#[derive(Clone, Debug, PartialEq)]
struct Row {
    model: ModelKind,
    /// Canonical ([`hooke::Size::canonical`]).
    resolution: String,
    nodes: u64,
    baseline: Method,
    accurate: Option<Method>,
    realtime: Option<Method>,
}

#[derive(Clone, Debug, PartialEq)]
struct Method {
    integrator: Integrator,
    scheme: Option<Scheme>,
    global_solve: Option<GlobalSolve>,
    iterations: Option<u32>,
    anderson: Option<bool>,
    dt: f64,
    rms_error_m: f64,
    max_error_m: f64,
    com_error_m: f64,
    realtime_factor: f64,
}

fn table_error(reason: impl std::fmt::Display) -> HookeError {
    HookeError::invalid(format!("method table: {reason}"))
}

impl Table {
    /// Parses and checks `json`.
    ///
    /// # Errors
    /// `InvalidConfig` ("method table: ...") naming the place of the first problem.
    fn parse(json: &str) -> Result<Self> {
        let file: TableFile = serde_json::from_str(json).map_err(table_error)?;
        if let Some(t) = file.t_end
            && !(t.is_finite() && t > 0.0)
        {
            return Err(table_error(format!("t_end: {t}: must be a number of seconds > 0")));
        }
        let mut rows: Vec<Row> = Vec::with_capacity(file.scenes.len());
        for (i, scene) in file.scenes.iter().enumerate() {
            let at = format!("scenes[{i}]");
            let row = Row::check(scene, &at)?;
            if rows.iter().any(|r| r.model == row.model && r.resolution == row.resolution) {
                return Err(table_error(format!("{at}: {} {} appears twice", row.model.name(), row.resolution)));
            }
            rows.push(row);
        }
        Ok(Table { generated_by: file.generated_by, machine: file.machine, t_end: file.t_end, rows })
    }

    fn recommended(&self, model: ModelKind, resolution: &str, goal: MethodGoal) -> Result<MethodChoice> {
        let asked = resolution.trim();
        let asked = if asked.is_empty() { model.default_resolution() } else { asked };
        let size = size(model, asked)?;
        let nodes = size.nodes();
        if nodes == 0 {
            return Err(HookeError::invalid(format!("resolution {asked:?} for {model:?}: a scene needs nodes")));
        }
        let canonical = size.canonical();
        let row = self
            .rows
            .iter()
            .filter(|r| r.model == model)
            .min_by_key(|r| (r.resolution != canonical, r.nodes.abs_diff(nodes), r.nodes))
            .ok_or_else(|| HookeError::NoMethod {
                reason: format!("the method table has no {} scene", model.name()),
            })?;
        let (method, goal_met) = match goal {
            MethodGoal::Accurate => row.accurate.as_ref().map_or((&row.baseline, false), |m| (m, true)),
            MethodGoal::RealTime => match &row.realtime {
                Some(m) => (m, true),
                None => {
                    let fastest = [Some(&row.baseline), row.accurate.as_ref()]
                        .into_iter()
                        .flatten()
                        .max_by(|a, b| a.realtime_factor.total_cmp(&b.realtime_factor))
                        .unwrap_or(&row.baseline);
                    (fastest, false)
                }
            },
        };
        Ok(MethodChoice {
            integrator: method.integrator,
            scheme: method.scheme,
            global_solve: method.global_solve,
            iterations: method.iterations,
            anderson: method.anderson,
            dt: method.dt,
            rms_error_m: method.rms_error_m,
            max_error_m: method.max_error_m,
            com_error_m: method.com_error_m,
            realtime_factor: method.realtime_factor,
            machine: self.machine.clone(),
            t_end: self.t_end,
            resolution: row.resolution.clone(),
            nodes: row.nodes,
            exact_size: row.resolution == canonical,
            goal_met,
        })
    }
}

impl Row {
    fn check(scene: &SceneFile, at: &str) -> Result<Self> {
        let model = ModelKind::ALL
            .into_iter()
            .find(|m| m.name() == scene.model)
            .ok_or_else(|| table_error(format!("{at}.model: unknown model {:?}", scene.model)))?;
        let resolution = match &scene.resolution {
            Text::String(s) => s.trim().to_string(),
            Text::Number(n) => n.to_string(),
        };
        let size = size(model, &resolution).map_err(|e| table_error(format!("{at}.resolution: {e}")))?;
        if scene.nodes == 0 {
            return Err(table_error(format!("{at}.nodes: must be > 0")));
        }
        let method = |m: &MethodFile, name: &str| Method::check(m, model, &format!("{at}.{name}"));
        Ok(Row {
            model,
            resolution: size.canonical(),
            nodes: scene.nodes,
            baseline: method(&scene.baseline, "baseline")?,
            accurate: scene.accurate.as_ref().map(|m| method(m, "accurate")).transpose()?,
            realtime: scene.realtime.as_ref().map(|m| method(m, "realtime")).transpose()?,
        })
    }
}

impl Method {
    fn check(m: &MethodFile, model: ModelKind, at: &str) -> Result<Self> {
        let bad = |field: &str, why: String| table_error(format!("{at}.{field}: {why}"));
        let integrator = Integrator::ALL
            .into_iter()
            .find(|i| i.name() == m.integrator)
            .ok_or_else(|| bad("integrator", format!("unknown integrator {:?}", m.integrator)))?;
        let mut method = Method {
            integrator,
            scheme: None,
            global_solve: None,
            iterations: None,
            anderson: None,
            dt: m.dt,
            rms_error_m: m.rms_error_m,
            max_error_m: m.max_error_m,
            com_error_m: m.com_error_m,
            realtime_factor: m.realtime_factor,
        };
        // The projective settings mean nothing to the other integrators: left out there.
        if integrator == Integrator::Projective {
            method.scheme = m
                .scheme
                .as_deref()
                .map(|s| {
                    hooke::Scheme::parse(s)
                        .map(Scheme::from)
                        .ok_or_else(|| bad("scheme", format!("unknown scheme {s:?}")))
                })
                .transpose()?;
            method.global_solve = m
                .global_solve
                .as_deref()
                .map(|s| {
                    hooke::GlobalSolve::parse(s)
                        .map(GlobalSolve::from)
                        .ok_or_else(|| bad("global_solve", format!("unknown global solve {s:?}")))
                })
                .transpose()?;
            if method.global_solve == Some(GlobalSolve::Multigrid) && model != ModelKind::Cloth {
                return Err(bad("global_solve", "multigrid needs the cloth's regular grid".into()));
            }
            if let Some(n) = m.iterations
                && !(1..=MAX_ITERATIONS).contains(&n)
            {
                return Err(bad("iterations", format!("{n}: must be between 1 and {MAX_ITERATIONS}")));
            }
            method.iterations = m.iterations;
            method.anderson = m.anderson;
        }
        if !(m.dt.is_finite() && m.dt > 0.0) {
            return Err(bad("dt", format!("{}: must be a number of seconds > 0", m.dt)));
        }
        for (field, v) in [
            ("rms_error_m", m.rms_error_m),
            ("max_error_m", m.max_error_m),
            ("com_error_m", m.com_error_m),
            ("realtime_factor", m.realtime_factor),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(bad(field, format!("{v}: must be a finite number >= 0")));
            }
        }
        Ok(method)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::backend::Backend;

    /// A table in the study's format: two cloth sizes, a box without a
    /// real-time method, a drop given by a bare node count, and fields this
    /// library does not read.
    const FIXTURE: &str = r#"{
      "generated_by": "hooke methods --t-end 1", "machine": "test machine, 2 threads", "threads": 2, "t_end": 1.0,
      "study_seconds": 812.5,
      "scenes": [
        { "model": "cloth", "resolution": "20x20", "nodes": 400,
          "baseline": { "integrator": "euler", "scheme": null, "global_solve": null, "iterations": null, "anderson": null,
                        "dt": 0.000302, "rms_error_m": 0.01, "max_error_m": 0.03, "com_error_m": 0.004, "realtime_factor": 9.0 },
          "accurate": { "integrator": "verlet", "dt": 0.0006, "rms_error_m": 0.012, "max_error_m": 0.04,
                        "com_error_m": 0.005, "realtime_factor": 14.0 },
          "realtime": { "integrator": "rk4", "dt": 0.001, "rms_error_m": 0.002, "max_error_m": 0.005,
                        "com_error_m": 0.001, "realtime_factor": 3.5, "notes": "ignored" } },
        { "model": "cloth", "resolution": "50x50", "nodes": 2500,
          "baseline": { "integrator": "euler", "dt": 0.000121, "rms_error_m": 0.0365, "max_error_m": 0.11,
                        "com_error_m": 0.0087, "realtime_factor": 0.4 },
          "accurate": { "integrator": "projective", "scheme": "bdf2", "global_solve": "multigrid", "iterations": 20,
                        "anderson": true, "dt": 0.008333, "rms_error_m": 0.05, "max_error_m": 0.2,
                        "com_error_m": 0.01, "realtime_factor": 1.6 },
          "realtime": { "integrator": "projective", "scheme": "backward-euler", "global_solve": "chebyshev",
                        "iterations": 5, "anderson": null, "dt": 0.016667, "rms_error_m": 0.08, "max_error_m": 0.3,
                        "com_error_m": 0.02, "realtime_factor": 4.0 } },
        { "model": "box", "resolution": "small", "nodes": 707,
          "baseline": { "integrator": "euler", "dt": 0.000242, "rms_error_m": 0.02, "max_error_m": 0.05,
                        "com_error_m": 0.01, "realtime_factor": 0.3 },
          "accurate": { "integrator": "implicit", "dt": 0.001, "rms_error_m": 0.025, "max_error_m": 0.06,
                        "com_error_m": 0.012, "realtime_factor": 0.8 },
          "realtime": null },
        { "model": "drop", "resolution": 3858, "nodes": 3858,
          "baseline": { "integrator": "euler", "dt": 0.0002, "rms_error_m": 0.02, "max_error_m": 0.05,
                        "com_error_m": 0.01, "realtime_factor": 0.2 } }
      ]
    }"#;

    fn table() -> Table {
        Table::parse(FIXTURE).unwrap()
    }

    fn reason(e: HookeError) -> String {
        match e {
            HookeError::InvalidConfig { reason } => reason,
            other => panic!("expected InvalidConfig, got {other:?}"),
        }
    }

    #[test]
    fn the_fixture_parses_with_optional_fields_as_null() {
        let t = table();
        assert_eq!(t.machine.as_deref(), Some("test machine, 2 threads"));
        assert_eq!(t.rows.len(), 4);
        let cloth = &t.rows[1];
        assert_eq!((cloth.model, cloth.resolution.as_str(), cloth.nodes), (ModelKind::Cloth, "50x50", 2500));
        let acc = cloth.accurate.as_ref().unwrap();
        assert_eq!(acc.integrator, Integrator::Projective);
        assert_eq!(
            (acc.scheme, acc.global_solve, acc.iterations, acc.anderson),
            (Some(Scheme::Bdf2), Some(GlobalSolve::Multigrid), Some(20), Some(true))
        );
        let rt = cloth.realtime.as_ref().unwrap();
        assert_eq!((rt.scheme, rt.anderson), (Some(Scheme::BackwardEuler), None));
        assert_eq!(t.rows[2].realtime, None);
        assert_eq!(t.rows[3].resolution, "3858", "a bare number is a drop's size");
        assert_eq!((t.rows[3].accurate.as_ref(), t.rows[3].realtime.as_ref()), (None, None));
        let minimal = Table::parse(r#"{"scenes": []}"#).unwrap();
        assert_eq!((minimal.machine, minimal.generated_by, minimal.t_end, minimal.rows.len()), (None, None, None, 0));
    }

    #[test]
    fn an_exact_size_gives_its_methods_for_each_goal() {
        let t = table();
        let acc = t.recommended(ModelKind::Cloth, "50X50", MethodGoal::Accurate).unwrap();
        assert_eq!(acc.integrator, Integrator::Projective);
        assert_eq!((acc.global_solve, acc.iterations, acc.dt), (Some(GlobalSolve::Multigrid), Some(20), 0.008333));
        assert_eq!((acc.rms_error_m, acc.max_error_m, acc.com_error_m, acc.realtime_factor), (0.05, 0.2, 0.01, 1.6));
        assert!(acc.exact_size && acc.goal_met);
        assert_eq!((acc.resolution.as_str(), acc.nodes), ("50x50", 2500));
        assert_eq!((acc.machine.as_deref(), acc.t_end), (Some("test machine, 2 threads"), Some(1.0)));
        let rt = t.recommended(ModelKind::Cloth, " 50x50 ", MethodGoal::RealTime).unwrap();
        assert_eq!(
            (rt.scheme, rt.global_solve, rt.realtime_factor),
            (Some(Scheme::BackwardEuler), Some(GlobalSolve::Chebyshev), 4.0)
        );
        assert!(rt.exact_size && rt.goal_met);
        // An empty resolution is the model's default (cloth 50x50).
        assert_eq!(t.recommended(ModelKind::Cloth, "", MethodGoal::RealTime).unwrap(), rt);
    }

    #[test]
    fn another_size_takes_the_nearest_by_node_count() {
        let t = table();
        // 30x30 = 900 nodes: 20x20 (400) is nearer than 50x50 (2500).
        let near = t.recommended(ModelKind::Cloth, "30x30", MethodGoal::Accurate).unwrap();
        assert_eq!((near.integrator, near.resolution.as_str(), near.exact_size), (Integrator::Verlet, "20x20", false));
        // 40x40 = 1600 nodes: 50x50 is nearer.
        let near = t.recommended(ModelKind::Cloth, "40x40", MethodGoal::RealTime).unwrap();
        assert_eq!(
            (near.integrator, near.resolution.as_str(), near.exact_size),
            (Integrator::Projective, "50x50", false)
        );
        // Box large (about 2941 nodes): the only box row, small.
        let near = t.recommended(ModelKind::Box, "large", MethodGoal::Accurate).unwrap();
        assert_eq!((near.integrator, near.resolution.as_str(), near.nodes), (Integrator::Implicit, "small", 707));
        assert!(!near.exact_size);
        let near = t.recommended(ModelKind::Drop, "10223", MethodGoal::Accurate).unwrap();
        assert_eq!((near.resolution.as_str(), near.exact_size), ("3858", false));
    }

    #[test]
    fn a_goal_the_table_does_not_meet_falls_back_and_says_so() {
        let t = table();
        // No box method runs in real time: the faster of baseline (0.3x) and accurate (0.8x).
        let rt = t.recommended(ModelKind::Box, "small", MethodGoal::RealTime).unwrap();
        assert_eq!((rt.integrator, rt.realtime_factor, rt.goal_met), (Integrator::Implicit, 0.8, false));
        // The drop has only its baseline.
        let acc = t.recommended(ModelKind::Drop, "3858", MethodGoal::Accurate).unwrap();
        assert_eq!((acc.integrator, acc.goal_met, acc.exact_size), (Integrator::Euler, false, true));
        let rt = t.recommended(ModelKind::Drop, "3858", MethodGoal::RealTime).unwrap();
        assert_eq!((rt.integrator, rt.goal_met), (Integrator::Euler, false));
    }

    #[test]
    fn unknown_resolutions_and_missing_models_are_typed_errors() {
        let t = table();
        for (model, res) in [
            (ModelKind::Cloth, "huge"),
            (ModelKind::Cloth, "50"),
            (ModelKind::Cloth, "0x0"),
            (ModelKind::Box, "3858"),
            (ModelKind::Drop, "small"),
            (ModelKind::Drop, "0"),
            (ModelKind::Drop, "-5"),
        ] {
            let r = reason(t.recommended(model, res, MethodGoal::Accurate).unwrap_err());
            assert!(r.contains("resolution") && r.contains(res), "{model:?} {res}: {r}");
        }
        match t.recommended(ModelKind::Torus, "small", MethodGoal::Accurate) {
            Err(HookeError::NoMethod { reason }) => assert!(reason.contains("torus"), "{reason}"),
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn malformed_tables_name_the_field() {
        let method = r#"{"integrator": "euler", "dt": 0.001, "rms_error_m": 0.1, "max_error_m": 0.2, "com_error_m": 0.05, "realtime_factor": 1.0}"#;
        let scene = |model: &str, res: &str, baseline: &str| {
            format!(
                r#"{{"scenes": [{{"model": "{model}", "resolution": "{res}", "nodes": 400, "baseline": {baseline}}}]}}"#
            )
        };
        let with = |field: &str, value: &str| {
            let mut m: serde_json::Value = serde_json::from_str(method).unwrap();
            m[field] = serde_json::from_str(value).unwrap();
            m.to_string()
        };
        let projective = |field: &str, value: &str| {
            let mut m: serde_json::Value = serde_json::from_str(&with("integrator", "\"projective\"")).unwrap();
            m[field] = serde_json::from_str(value).unwrap();
            m.to_string()
        };
        assert!(Table::parse(&scene("cloth", "20x20", method)).is_ok());
        let cases: Vec<(String, &str)> = vec![
            ("not json".into(), "method table"),
            (r#"{"machine": "m"}"#.into(), "scenes"),
            (r#"{"t_end": -1, "scenes": []}"#.into(), "t_end"),
            (scene("curtain", "20x20", method), "scenes[0].model"),
            (scene("cloth", "big", method), "scenes[0].resolution"),
            (scene("box", "20x20", method), "scenes[0].resolution"),
            (scene("cloth", "20x20", &with("integrator", "\"leapfrog\"")), "scenes[0].baseline.integrator"),
            (scene("cloth", "20x20", &with("dt", "0")), "scenes[0].baseline.dt"),
            (scene("cloth", "20x20", &with("dt", "-0.01")), "scenes[0].baseline.dt"),
            (scene("cloth", "20x20", &with("rms_error_m", "-1")), "scenes[0].baseline.rms_error_m"),
            (scene("cloth", "20x20", &with("realtime_factor", "-2")), "scenes[0].baseline.realtime_factor"),
            // serde places a wrong type by line and column, and names a missing field.
            (scene("cloth", "20x20", &with("max_error_m", "\"big\"")), "line 1 column"),
            (scene("cloth", "20x20", &method.replace("\"dt\": 0.001, ", "")), "missing field `dt`"),
            (scene("cloth", "20x20", &projective("scheme", "\"rk2\"")), "scenes[0].baseline.scheme"),
            (scene("cloth", "20x20", &projective("global_solve", "\"lu\"")), "scenes[0].baseline.global_solve"),
            (scene("cloth", "20x20", &projective("iterations", "0")), "scenes[0].baseline.iterations"),
            (scene("cloth", "20x20", &projective("iterations", "100001")), "scenes[0].baseline.iterations"),
            (scene("sphere", "small", &projective("global_solve", "\"multigrid\"")), "scenes[0].baseline.global_solve"),
        ];
        for (json, place) in cases {
            let r = reason(Table::parse(&json).unwrap_err());
            assert!(r.starts_with("method table: ") && r.contains(place), "{json}: {r}");
        }
        let twice = format!(
            r#"{{"scenes": [{{"model": "cloth", "resolution": "20x20", "nodes": 400, "baseline": {method}}},
                           {{"model": "cloth", "resolution": "20X20", "nodes": 400, "baseline": {method}}}]}}"#
        );
        assert!(reason(Table::parse(&twice).unwrap_err()).contains("scenes[1]: cloth 20x20 appears twice"));
        let no_nodes = scene("cloth", "20x20", method).replace("\"nodes\": 400", "\"nodes\": 0");
        assert!(reason(Table::parse(&no_nodes).unwrap_err()).contains("scenes[0].nodes"));
        // Projective settings on another integrator mean nothing and are dropped.
        let euler_with_scheme = scene("cloth", "20x20", &with("scheme", "\"bdf2\""));
        assert_eq!(Table::parse(&euler_with_scheme).unwrap().rows[0].baseline.scheme, None);
    }

    #[test]
    fn the_built_in_table_parses_and_covers_every_model() {
        let t = MethodTable::built_in().expect("the built-in table parses");
        // Every model the apps offer has a row, and each lookup answers.
        for model in ModelKind::ALL {
            let r = recommended_method(model, String::new(), MethodGoal::RealTime);
            assert!(r.is_ok(), "{model:?}: {r:?}");
            assert!(!t.resolutions(model).is_empty(), "{model:?}");
        }
    }

    #[test]
    fn a_choice_applied_to_a_config_runs_it() {
        let t = table();
        let base = SceneConfig {
            global_solve: Some(GlobalSolve::Chebyshev),
            ..SceneConfig::new(ModelKind::Cloth, "20x20", Integrator::Euler, Backend::Serial)
        };
        let acc = t.recommended(ModelKind::Cloth, "50x50", MethodGoal::Accurate).unwrap();
        let c = apply_method(base.clone(), acc.clone());
        assert_eq!(
            (c.integrator, c.scheme, c.global_solve, c.iterations, c.anderson, c.dt),
            (
                Integrator::Projective,
                Some(Scheme::Bdf2),
                Some(GlobalSolve::Multigrid),
                Some(20),
                Some(true),
                Some(0.008333)
            )
        );
        assert_eq!((c.model, c.resolution.as_str(), c.backend), (ModelKind::Cloth, "20x20", Backend::Serial));
        // An explicit method clears the projective settings back to the defaults.
        let verlet = t.recommended(ModelKind::Cloth, "20x20", MethodGoal::Accurate).unwrap();
        let c = apply_method(c, verlet);
        assert_eq!((c.integrator, c.global_solve, c.iterations, c.dt), (Integrator::Verlet, None, None, Some(0.0006)));
        let sim = crate::Simulation::new(apply_method(base, acc)).unwrap();
        let r = sim.step(1).unwrap();
        assert!(r.iterations > 0 && r.steps > 0, "{r:?}");
    }
}
