//! The methods table: per scene and size, today's default and the methods a
//! one-second study names for the apps ("accurate": the fastest as accurate
//! as the default; "real time": the most accurate at 1x real time or more).
//!
//! `hooke accuracy --methods-table FILE` merges one study's entry into FILE;
//! `hooke methods DIR/accuracy.json ...` writes the whole table from the
//! studies' JSON files, so the table the FFI embeds can be checked against
//! the published studies.

use std::path::{Path, PathBuf};

use clap::Args;
use serde::{Deserialize, Serialize};

use crate::accuracy::MethodsOut;
use crate::error::CliError;
use crate::scenes::SceneLabel;

/// One scene of the table.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Entry {
    /// cloth | box | sphere | torus | drop (the FFI's ModelKind).
    pub model: String,
    pub resolution: String,
    pub nodes: usize,
    #[serde(flatten)]
    pub methods: MethodsOut,
}

/// The whole table.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Table {
    pub generated_by: String,
    pub machine: String,
    pub threads: usize,
    pub t_end: f64,
    pub scenes: Vec<Entry>,
}

#[derive(Args, Clone, Debug)]
pub struct MethodsArgs {
    /// accuracy.json files written by `hooke accuracy` (one-second studies)
    #[arg(required = true)]
    pub studies: Vec<PathBuf>,
    /// Write the table here instead of printing it
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// The machine the studies ran on (default: the one their JSON names, else this one)
    #[arg(long)]
    pub machine: Option<String>,
}

/// This machine, as the table names it.
pub fn this_machine() -> String {
    let cpu = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("model name"))
                .and_then(|l| l.split(':').nth(1))
                .map(|s| s.trim().to_string())
        })
        .unwrap_or_else(|| std::env::consts::ARCH.to_string());
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    format!("{cpu}, {cores} cores")
}

fn io(path: &Path, source: std::io::Error) -> CliError {
    CliError::Io { path: path.display().to_string(), source }
}

fn parse_error(path: &Path, e: serde_json::Error) -> CliError {
    CliError::Io { path: path.display().to_string(), source: std::io::Error::new(std::io::ErrorKind::InvalidData, e) }
}

/// Sorts scenes by model (in the FFI's order) and node count, so the table reads and diffs well.
fn sort(scenes: &mut [Entry]) {
    let rank = |m: &str| ["cloth", "box", "sphere", "torus", "drop"].iter().position(|x| *x == m).unwrap_or(9);
    scenes.sort_by(|a, b| (rank(&a.model), a.nodes, &a.resolution).cmp(&(rank(&b.model), b.nodes, &b.resolution)));
}

/// The table as written: pretty JSON, one trailing newline.
pub fn to_json(table: &Table) -> String {
    let mut s = serde_json::to_string_pretty(table).unwrap_or_default();
    s.push('\n');
    s
}

/// Merges one study's entry into the table at `path` (created if missing).
pub fn merge(
    path: &Path,
    label: &SceneLabel,
    nodes: usize,
    threads: usize,
    t_end: f64,
    m: &MethodsOut,
) -> Result<(), CliError> {
    let mut table = match std::fs::read_to_string(path) {
        Ok(s) => serde_json::from_str::<Table>(&s).map_err(|e| parse_error(path, e))?,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Table {
            generated_by: "hooke accuracy --methods-table".into(),
            machine: this_machine(),
            threads,
            t_end,
            scenes: Vec::new(),
        },
        Err(e) => return Err(io(path, e)),
    };
    table.scenes.retain(|e| !(e.model == label.scene && e.resolution == label.size));
    table.scenes.push(Entry { model: label.scene.clone(), resolution: label.size.clone(), nodes, methods: m.clone() });
    sort(&mut table.scenes);
    std::fs::write(path, to_json(&table)).map_err(|e| io(path, e))
}

/// What `hooke methods` reads of a study's accuracy.json.
#[derive(Deserialize)]
struct Study {
    scene: String,
    size: String,
    nodes: usize,
    t_end: f64,
    threads: Option<usize>,
    machine: Option<String>,
    methods: MethodsOut,
}

/// The table of the given studies.
pub fn table(studies: &[PathBuf], machine: Option<&str>) -> Result<Table, CliError> {
    let mut scenes = Vec::new();
    let (mut t_end, mut threads, mut ran_on) = (None, None, None);
    for path in studies {
        let text = std::fs::read_to_string(path).map_err(|e| io(path, e))?;
        let s: Study = serde_json::from_str(&text).map_err(|e| parse_error(path, e))?;
        if s.scene == "mesh" {
            return Err(CliError::option("studies", format!("{}: a TetGen mesh has no app model", path.display())));
        }
        if t_end.is_some_and(|t| t != s.t_end) {
            return Err(CliError::option(
                "studies",
                format!("{}: t_end {} differs from the others'", path.display(), s.t_end),
            ));
        }
        t_end = Some(s.t_end);
        threads = threads.or(s.threads);
        ran_on = ran_on.or(s.machine);
        scenes.retain(|e: &Entry| !(e.model == s.scene && e.resolution == s.size));
        scenes.push(Entry { model: s.scene, resolution: s.size, nodes: s.nodes, methods: s.methods });
    }
    sort(&mut scenes);
    Ok(Table {
        generated_by: "hooke methods".into(),
        machine: machine.map(str::to_string).or(ran_on).unwrap_or_else(this_machine),
        threads: threads.unwrap_or(1),
        t_end: t_end.unwrap_or(1.0),
        scenes,
    })
}

/// Runs `hooke methods`.
pub fn run(args: &MethodsArgs) -> Result<(), CliError> {
    let t = table(&args.studies, args.machine.as_deref())?;
    let json = to_json(&t);
    match &args.out {
        Some(path) => std::fs::write(path, json).map_err(|e| io(path, e)),
        None => {
            print!("{json}");
            Ok(())
        }
    }
}
