//! The benchmark screen's rows, built here once for both apps: the paper's Tables 1 and 3
//! rerun through [`Simulation`], one row per size and integrator, ours per backend beside the
//! paper's Nexus 7 columns. The apps keep only the loop's progress and cancel buttons.
//!
//! Each row gets its own simulation at the integrator's automatic time step (as `hooke paper`
//! times it), with a frame time of one step, so that every `step(1)` is one step and the
//! per-step timings are the library's own. Each backend is swapped in, the state reset, a few
//! untimed warm-up steps taken, then the timed steps; a cell's figures are medians.

use std::collections::HashMap;
use std::sync::Arc;
use std::time::Instant;

use crate::error::{guarded, guarded_or};
use crate::paper::integrator_key;
use crate::{Backend, HookeError, Integrator, ModelKind, Result, SceneConfig, Simulation};
use hooke_paper::{built_in, column_for};

/// How long each cell is timed: `warmup_steps` untimed, then at least `min_steps` and at most
/// `max_steps`, stopping once `budget_ms` of wall time is spent after `min_steps`.
#[derive(Clone, Copy, Debug, PartialEq, uniffi::Record)]
pub struct CellLimits {
    pub warmup_steps: u32,
    pub min_steps: u32,
    pub max_steps: u32,
    pub budget_ms: f64,
}

/// `hooke paper`'s limits: 200 steps at most, 5 at least, a 400 ms budget; two warm-up steps
/// (first touch of the buffers, the thread pool's start).
#[uniffi::export]
pub fn default_cell_limits() -> CellLimits {
    CellLimits { warmup_steps: 2, min_steps: 5, max_steps: 200, budget_ms: 400.0 }
}

/// One backend's timing of a row: medians over the timed steps, ms per step.
#[derive(Clone, Copy, Debug, PartialEq, uniffi::Record)]
pub struct CellTiming {
    pub steps: u32,
    pub median_ms: f64,
    pub min_ms: f64,
    pub max_ms: f64,
    pub force_ms: f64,
    pub integrate_ms: f64,
}

/// What one cell came to.
#[derive(Clone, Debug, PartialEq, uniffi::Enum)]
pub enum CellResult {
    Measured {
        timing: CellTiming,
    },
    /// The backend cannot run here (the library's or the app's reason).
    Unavailable {
        reason: String,
    },
    /// It ran and failed (a blow-up, a refused config).
    Failed {
        reason: String,
    },
}

/// A backend and its cell.
#[derive(Clone, Debug, PartialEq, uniffi::Record)]
pub struct BenchmarkCell {
    pub backend: Backend,
    pub result: CellResult,
}

/// The paper's value in one of its columns.
#[derive(Clone, Debug, PartialEq, uniffi::Record)]
pub struct PaperValue {
    pub column: String,
    pub ms: f64,
}

/// A size and an integrator: ours per backend beside the paper's columns.
#[derive(Clone, Debug, PartialEq, uniffi::Record)]
pub struct BenchmarkRow {
    pub table: u32,
    pub size: String,
    pub nodes: u32,
    /// Unique springs (ours).
    pub springs: u64,
    /// Ours counted the paper's way, at both ends: 2 × `springs`.
    pub springs_paper_count: u64,
    pub paper_nodes: u32,
    /// The paper's spring count (at both ends).
    pub paper_springs: u64,
    pub integrator: Integrator,
    /// The time step the row ran at (the integrator's auto step for the scene), s.
    pub dt: f64,
    /// Ours, one per backend, in the order run.
    pub cells: Vec<BenchmarkCell>,
    /// The paper's ms per step in its column order (none for an integrator it did not time).
    pub paper: Vec<PaperValue>,
    /// The paper's ms over our median, per cell (null where either is missing).
    pub speedups: Vec<Option<f64>>,
}

/// The median (the mean of the middle two for an even count), as `hooke paper` takes it.
pub fn median(values: &[f64]) -> Option<f64> {
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    let m = v.len() / 2;
    match v.len() {
        0 => None,
        n if n % 2 == 1 => Some(v[m]),
        _ => Some(0.5 * (v[m - 1] + v[m])),
    }
}

fn table_model(table: u32) -> Result<ModelKind> {
    match table {
        1 => Ok(ModelKind::Cloth),
        3 => Ok(ModelKind::Drop),
        t => Err(HookeError::invalid(format!("table {t}: the paper's timing tables are 1 and 3"))),
    }
}

/// The simulation of one row: table `table`'s scene at `size`, `integrator` at its auto step,
/// one step a frame, on `serial` (each cell swaps its backend in), energy reporting off.
///
/// # Errors
/// `InvalidConfig` for a table other than 1 and 3 or a size not in it.
#[uniffi::export]
pub fn benchmark_simulation(
    table: u32,
    size: String,
    integrator: Integrator,
    threads: Option<u32>,
) -> Result<Arc<Simulation>> {
    guarded("benchmark_simulation", || {
        let model = table_model(table)?;
        let raw = built_in().map_err(|e| HookeError::Internal { reason: e })?.table(table);
        let sizes = raw.map(|t| t.sizes()).unwrap_or_default();
        if !sizes.contains(&size) {
            return Err(HookeError::invalid(format!("size {size}: the paper's are {}", sizes.join(", "))));
        }
        let mut config = SceneConfig::new(model, &size, integrator, Backend::Serial);
        config.threads = threads;
        config.report_energy = false;
        let dt = Simulation::new(config.clone())?.dt();
        config.dt = Some(dt);
        config.frame_time = Some(dt);
        Simulation::new(config)
    })
}

/// Times one cell: `backend` swapped into `simulation`, the state reset, the warm-up, then the
/// timed steps. `unavailable` (the app's probe's reason) skips it. Never fails: an error is the
/// cell's `Failed` (or `Unavailable`, for a GPU that cannot run).
#[uniffi::export]
pub fn benchmark_cell(
    simulation: Arc<Simulation>,
    backend: Backend,
    unavailable: Option<String>,
    limits: CellLimits,
) -> CellResult {
    let failed = CellResult::Failed { reason: "the cell panicked".into() };
    guarded_or("benchmark_cell", failed, || {
        if let Some(reason) = unavailable {
            return CellResult::Unavailable { reason };
        }
        match time_cell(&simulation, backend, limits) {
            Ok(r) => r,
            Err(HookeError::GpuUnavailable { reason }) => CellResult::Unavailable { reason },
            Err(e) => CellResult::Failed { reason: e.to_string() },
        }
    })
}

fn time_cell(sim: &Simulation, backend: Backend, limits: CellLimits) -> Result<CellResult> {
    sim.set_backend(backend)?;
    sim.reset()?;
    for _ in 0..limits.warmup_steps {
        sim.step(1)?;
    }
    let max = limits.max_steps.max(1) as usize;
    let (mut total, mut force, mut integrate) = (Vec::new(), Vec::new(), Vec::new());
    let start = Instant::now();
    // A call that takes no step (it should not, at one step a frame) is not counted, but
    // the calls are capped so such a scene cannot spin.
    for _ in 0..4 * max {
        let r = sim.step(1)?;
        if r.steps > 0 {
            total.push(r.total_ms);
            force.push(r.force_ms);
            integrate.push(r.integrate_ms);
        }
        let spent = start.elapsed().as_secs_f64() * 1e3;
        if total.len() >= max || (total.len() >= limits.min_steps as usize && spent > limits.budget_ms) {
            break;
        }
    }
    let Some(median_ms) = median(&total) else {
        return Ok(CellResult::Failed { reason: "no step was taken".into() });
    };
    Ok(CellResult::Measured {
        timing: CellTiming {
            steps: total.len() as u32,
            median_ms,
            min_ms: total.iter().copied().fold(f64::INFINITY, f64::min),
            max_ms: total.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            force_ms: median(&force).unwrap_or(f64::NAN),
            integrate_ms: median(&integrate).unwrap_or(f64::NAN),
        },
    })
}

/// The row of `simulation`'s cells: its counts and step beside the paper's numbers for `size`
/// and `integrator`, and the paper's time over ours per cell (against the matching column).
///
/// # Errors
/// `InvalidConfig` for a table other than 1 and 3 or a size not in it.
#[uniffi::export]
pub fn benchmark_row(
    table: u32,
    size: String,
    integrator: Integrator,
    simulation: Arc<Simulation>,
    cells: Vec<BenchmarkCell>,
) -> Result<BenchmarkRow> {
    guarded("benchmark_row", || {
        let paper_table = crate::paper::paper_table(table)?;
        let raw = built_in().map_err(|e| HookeError::Internal { reason: e })?.table(table);
        let i = paper_table.sizes.iter().position(|s| *s == size).ok_or_else(|| {
            HookeError::invalid(format!("size {size}: the paper's are {}", paper_table.sizes.join(", ")))
        })?;
        let by_column: HashMap<&str, f64> = integrator_key(integrator)
            .and_then(|k| raw.and_then(|t| t.ms.get(k)))
            .map(|cols| cols.iter().map(|(c, v)| (c.as_str(), v[i])).collect())
            .unwrap_or_default();
        let paper: Vec<PaperValue> = paper_table
            .columns
            .iter()
            .filter_map(|c| by_column.get(c.as_str()).map(|&ms| PaperValue { column: c.clone(), ms }))
            .collect();
        let speedups = cells
            .iter()
            .map(|cell| match &cell.result {
                CellResult::Measured { timing } if timing.median_ms > 0.0 => {
                    by_column.get(column_for(table, cell.backend.name())).map(|p| p / timing.median_ms)
                }
                _ => None,
            })
            .collect();
        let springs = simulation.spring_count();
        Ok(BenchmarkRow {
            table,
            size,
            nodes: simulation.node_count(),
            springs,
            springs_paper_count: 2 * springs,
            paper_nodes: paper_table.nodes[i],
            paper_springs: paper_table.springs_paper[i],
            integrator,
            dt: simulation.dt(),
            cells,
            paper,
            speedups,
        })
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn medians_take_the_middle() {
        assert_eq!(median(&[3.0, 1.0, 2.0]), Some(2.0));
        assert_eq!(median(&[4.0, 1.0, 2.0, 3.0]), Some(2.5));
        assert_eq!(median(&[]), None);
    }

    #[test]
    fn a_row_times_each_backend_beside_the_paper() {
        let sim = benchmark_simulation(1, "50x50".into(), Integrator::Euler, Some(2)).unwrap();
        assert_eq!(sim.config().frame_time, Some(sim.dt()));
        let limits = CellLimits { warmup_steps: 1, min_steps: 3, max_steps: 4, budget_ms: 0.0 };
        let serial = benchmark_cell(sim.clone(), Backend::Serial, None, limits);
        let CellResult::Measured { timing } = serial.clone() else { panic!("{serial:?}") };
        assert!(timing.steps >= 3 && timing.steps <= 4 && timing.median_ms > 0.0, "{timing:?}");
        assert!(timing.min_ms <= timing.median_ms && timing.median_ms <= timing.max_ms);
        let skipped = benchmark_cell(sim.clone(), Backend::Gpu, Some("no GPU".into()), limits);
        let cells = vec![
            BenchmarkCell { backend: Backend::Serial, result: serial },
            BenchmarkCell { backend: Backend::Gpu, result: skipped },
        ];
        let row = benchmark_row(1, "50x50".into(), Integrator::Euler, sim.clone(), cells).unwrap();
        assert_eq!((row.nodes, row.paper_nodes, row.paper_springs), (2500, 2500, 29004));
        assert_eq!(row.springs_paper_count, 2 * row.springs);
        let columns: Vec<&str> = row.paper.iter().map(|p| p.column.as_str()).collect();
        assert_eq!(columns, ["cpu", "threads", "gpu"]);
        assert_eq!(row.paper[0].ms, 19.475);
        assert!((row.speedups[0].unwrap() - 19.475 / timing.median_ms).abs() < 1e-9);
        assert_eq!(row.speedups[1], None);
        assert_eq!(row.cells[1].result, CellResult::Unavailable { reason: "no GPU".into() });
        let verlet = benchmark_simulation(1, "50x50".into(), Integrator::Verlet, None).unwrap();
        assert!(benchmark_row(1, "50x50".into(), Integrator::Verlet, verlet, vec![]).unwrap().paper.is_empty());
        assert!(matches!(
            benchmark_simulation(1, "51x51".into(), Integrator::Euler, None),
            Err(HookeError::InvalidConfig { .. })
        ));
        assert!(matches!(
            benchmark_simulation(2, "50x50".into(), Integrator::Euler, None),
            Err(HookeError::InvalidConfig { .. })
        ));
    }
}
