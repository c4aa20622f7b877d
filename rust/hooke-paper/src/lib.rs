//! The paper's timing tables (Hong, Jeon, Yum and Lee 2016; a Nexus 7 (2013),
//! ms per step), parsed and checked once: `hooke paper` compares with them and
//! the FFI exports them to the apps, so both read this crate and nothing else.

use std::collections::BTreeMap;
use std::sync::OnceLock;

use serde::Deserialize;

/// The tables' one copy (the app scripts copy it from here for their tests).
const PAPER_JSON: &str = include_str!("../hong2016-tables.json");

/// The JSON as written: the citation and Tables 1 and 3.
#[derive(Debug, Deserialize)]
pub struct PaperData {
    pub source: String,
    pub table1_cloth: RawTable,
    pub table3_mass_spring: RawTable,
}

/// One table as written: sizes (Table 1's grids), node and spring counts, ms per step.
#[derive(Debug, Deserialize)]
pub struct RawTable {
    /// "WxH" cloth sizes; absent for Table 3, whose sizes are its node counts.
    #[serde(default)]
    pub grid: Vec<String>,
    pub nodes: Vec<usize>,
    /// Springs as the paper counts them (each at both ends).
    pub springs_paper: Vec<usize>,
    /// Paper integrator ("semi_euler", ...) -> column ("cpu", ...) -> ms per size.
    pub ms: BTreeMap<String, BTreeMap<String, Vec<f64>>>,
}

/// The columns' order in the paper (the JSON's objects are unordered).
const COLUMN_ORDER: [&str; 4] = ["cpu", "threads", "gpu", "gpu_threads"];

impl RawTable {
    /// The sizes as the `hooke` command and `SceneConfig.resolution` spell them.
    pub fn sizes(&self) -> Vec<String> {
        if self.grid.is_empty() { self.nodes.iter().map(|n| n.to_string()).collect() } else { self.grid.clone() }
    }

    /// The columns present, in the paper's order (unknown ones last, as found).
    pub fn columns(&self) -> Vec<String> {
        let present: Vec<&String> = self.ms.values().flat_map(|c| c.keys()).collect();
        let mut columns: Vec<String> =
            COLUMN_ORDER.iter().filter(|c| present.iter().any(|p| p == *c)).map(|c| c.to_string()).collect();
        for p in present {
            if !columns.contains(p) {
                columns.push(p.clone());
            }
        }
        columns
    }

    fn check(&self, name: &str) -> Result<(), String> {
        let n = self.sizes().len();
        if self.nodes.len() != n || self.springs_paper.len() != n {
            return Err(format!("{name}: sizes, nodes and springs_paper differ in length"));
        }
        for (integ, cols) in &self.ms {
            for (col, v) in cols {
                if v.len() != n {
                    return Err(format!("{name}.ms.{integ}.{col} has {} values for {n} sizes", v.len()));
                }
            }
        }
        Ok(())
    }
}

impl PaperData {
    /// Table 1 or 3; None for any other number.
    pub fn table(&self, number: u32) -> Option<&RawTable> {
        match number {
            1 => Some(&self.table1_cloth),
            3 => Some(&self.table3_mass_spring),
            _ => None,
        }
    }
}

/// The built-in tables, parsed and checked once (a malformed file is a message, not a panic).
pub fn built_in() -> Result<&'static PaperData, String> {
    static DATA: OnceLock<Result<PaperData, String>> = OnceLock::new();
    DATA.get_or_init(|| {
        let data: PaperData = serde_json::from_str(PAPER_JSON).map_err(|e| e.to_string())?;
        data.table1_cloth.check("table1_cloth")?;
        data.table3_mass_spring.check("table3_mass_spring")?;
        Ok(data)
    })
    .as_ref()
    .map_err(Clone::clone)
}

/// The paper's column that a backend (by its `hooke` name) is compared with: serial with cpu,
/// threads and paper-mutex with threads, the GPU ones with gpu (Table 1) or gpu_threads (Table 3).
pub fn column_for(table: u32, backend: &str) -> &'static str {
    match (table, backend) {
        (_, "serial") => "cpu",
        (_, "threads" | "paper-mutex") => "threads",
        (1, _) => "gpu",
        _ => "gpu_threads",
    }
}

/// The paper's name of an integrator (by its `hooke` name) in its tables; None for ours that it
/// did not time.
pub fn integrator_key(integrator: &str) -> Option<&'static str> {
    match integrator {
        "euler" => Some("semi_euler"),
        "midpoint" => Some("midpoint"),
        "rk4" => Some("rk4"),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_built_in_tables_parse_in_the_papers_order() {
        let d = built_in().unwrap();
        assert_eq!(d.table1_cloth.sizes()[0], "50x50");
        assert_eq!(d.table1_cloth.columns(), ["cpu", "threads", "gpu"]);
        assert_eq!(d.table3_mass_spring.sizes()[5], "38233");
        assert_eq!(d.table3_mass_spring.columns(), ["cpu", "threads", "gpu_threads"]);
        assert_eq!(d.table1_cloth.ms["semi_euler"]["cpu"][0], 19.475);
        assert!(d.table(2).is_none());
        assert_eq!((integrator_key("euler"), integrator_key("verlet")), (Some("semi_euler"), None));
        assert_eq!((column_for(3, "gpu"), column_for(1, "paper-mutex")), ("gpu_threads", "threads"));
    }

    #[test]
    fn a_mis_sized_table_is_refused() {
        let bad = RawTable { grid: vec!["1x1".into()], nodes: vec![1, 2], springs_paper: vec![1], ms: BTreeMap::new() };
        assert!(bad.check("t").is_err());
    }
}
