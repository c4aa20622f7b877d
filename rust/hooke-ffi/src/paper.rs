//! The paper's timing tables (the `hooke-paper` crate) as the apps read them.

use std::collections::HashMap;

use hooke_paper::{RawTable, column_for};

use crate::error::guarded;
use crate::{Backend, HookeError, Integrator, ModelKind, Result};

/// The paper's name of an integrator in its tables; None for ours that it did not time.
pub fn integrator_key(integrator: Integrator) -> Option<&'static str> {
    hooke_paper::integrator_key(integrator.name())
}

/// One of the paper's timing tables, as the apps show it.
#[derive(Clone, Debug, PartialEq, uniffi::Record)]
pub struct PaperTable {
    /// 1 (cloth) or 3 (multi-body drops).
    pub number: u32,
    /// The model its scenes use.
    pub model: ModelKind,
    /// "Table 1: cloth", "Table 3: multi-body drop".
    pub title: String,
    /// `SceneConfig.resolution` strings: "50x50" (cloth), "3858" (drop node counts).
    pub sizes: Vec<String>,
    pub nodes: Vec<u32>,
    /// The paper's spring counts (each spring counted at both ends).
    pub springs_paper: Vec<u64>,
    /// The paper's columns in its order: cpu, threads, then gpu (Table 1) or gpu_threads (Table 3).
    pub columns: Vec<String>,
    /// Our backends that match those columns, in the same order.
    pub backends: Vec<Backend>,
    /// The paper's integrators, in its order.
    pub integrators: Vec<Integrator>,
    /// Paper integrator key -> column -> ms per step, one value per size.
    pub ms: HashMap<String, HashMap<String, Vec<f64>>>,
}

fn exported(number: u32, raw: &RawTable) -> PaperTable {
    PaperTable {
        number,
        model: if number == 1 { ModelKind::Cloth } else { ModelKind::Drop },
        title: if number == 1 { "Table 1: cloth".into() } else { "Table 3: multi-body drop".into() },
        sizes: raw.sizes(),
        nodes: raw.nodes.iter().map(|&n| n as u32).collect(),
        springs_paper: raw.springs_paper.iter().map(|&n| n as u64).collect(),
        columns: raw.columns(),
        backends: vec![Backend::Serial, Backend::Threads, if number == 1 { Backend::Gpu } else { Backend::GpuHybrid }],
        integrators: vec![Integrator::Euler, Integrator::Midpoint, Integrator::Rk4],
        ms: raw.ms.iter().map(|(k, cols)| (k.clone(), cols.clone().into_iter().collect())).collect(),
    }
}

fn data() -> Result<&'static hooke_paper::PaperData> {
    hooke_paper::built_in().map_err(|e| HookeError::Internal { reason: format!("the built-in paper tables: {e}") })
}

/// The paper's citation (where the tables come from).
#[uniffi::export]
pub fn paper_source() -> Result<String> {
    guarded("paper_source", || Ok(data()?.source.clone()))
}

/// The paper's Tables 1 and 3.
#[uniffi::export]
pub fn paper_tables() -> Result<Vec<PaperTable>> {
    guarded("paper_tables", || {
        let d = data()?;
        Ok(vec![exported(1, &d.table1_cloth), exported(3, &d.table3_mass_spring)])
    })
}

/// Table `number` (1 or 3).
///
/// # Errors
/// `InvalidConfig` for any other number.
#[uniffi::export]
pub fn paper_table(number: u32) -> Result<PaperTable> {
    guarded("paper_table", || {
        let raw = data()?
            .table(number)
            .ok_or_else(|| HookeError::invalid(format!("table {number}: the paper's timing tables are 1 and 3")))?;
        Ok(exported(number, raw))
    })
}

/// The paper's ms per step for a size, an integrator and a column; None where it has no such
/// cell (an integrator or column it did not time).
///
/// # Errors
/// `InvalidConfig` for a table other than 1 and 3, or a size not in it.
#[uniffi::export]
pub fn paper_ms(table: u32, size: String, integrator: Integrator, column: String) -> Result<Option<f64>> {
    guarded("paper_ms", || {
        let raw = data()?
            .table(table)
            .ok_or_else(|| HookeError::invalid(format!("table {table}: the paper's timing tables are 1 and 3")))?;
        let sizes = raw.sizes();
        let i = sizes.iter().position(|s| *s == size).ok_or_else(|| {
            HookeError::invalid(format!("size {size}: the paper's sizes in table {table} are {}", sizes.join(", ")))
        })?;
        Ok(integrator_key(integrator).and_then(|k| raw.ms.get(k)).and_then(|c| c.get(&column)).map(|v| v[i]))
    })
}

/// The paper's column that `backend` is compared with in table `table` (see [`column_for`]).
#[uniffi::export]
pub fn paper_column(table: u32, backend: Backend) -> String {
    column_for(table, backend.name()).to_string()
}

/// The paper's name of `integrator` ("semi_euler", "midpoint", "rk4"); None for ours alone.
#[uniffi::export]
pub fn paper_integrator_key(integrator: Integrator) -> Option<String> {
    integrator_key(integrator).map(str::to_string)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_built_in_tables_parse_with_every_size_filled() {
        let t1 = paper_table(1).unwrap();
        assert_eq!(t1.sizes, ["50x50", "70x70", "100x100", "200x200", "500x400", "700x500"]);
        assert_eq!(t1.columns, ["cpu", "threads", "gpu"]);
        assert_eq!(t1.nodes[0], 2500);
        assert_eq!(t1.springs_paper[5], 4_188_004);
        let t3 = paper_table(3).unwrap();
        assert_eq!(t3.sizes[0], "3858");
        assert_eq!(t3.columns, ["cpu", "threads", "gpu_threads"]);
        assert_eq!(t3.backends[2], Backend::GpuHybrid);
        assert!(paper_source().unwrap().contains("Nexus 7"));
    }

    #[test]
    fn cells_and_columns_are_looked_up() {
        assert_eq!(paper_ms(1, "50x50".into(), Integrator::Euler, "cpu".into()).unwrap(), Some(19.475));
        assert_eq!(paper_ms(3, "38233".into(), Integrator::Rk4, "gpu_threads".into()).unwrap(), Some(138.98));
        assert_eq!(paper_ms(1, "50x50".into(), Integrator::Verlet, "cpu".into()).unwrap(), None);
        assert_eq!(paper_ms(1, "50x50".into(), Integrator::Euler, "gpu_threads".into()).unwrap(), None);
        assert!(matches!(
            paper_ms(1, "51x51".into(), Integrator::Euler, "cpu".into()),
            Err(HookeError::InvalidConfig { .. })
        ));
        assert!(matches!(paper_table(2), Err(HookeError::InvalidConfig { .. })));
        assert_eq!(paper_column(1, Backend::Gpu), "gpu");
        assert_eq!(paper_column(3, Backend::Gpu), "gpu_threads");
        assert_eq!(paper_column(3, Backend::PaperMutex), "threads");
        assert_eq!(paper_integrator_key(Integrator::Euler).as_deref(), Some("semi_euler"));
    }
}
