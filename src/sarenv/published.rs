//! SAREnv's published result tables (`comparative_metrics_results_n{N}_budget{B}.csv`), read
//! to set our scores beside them.

use std::collections::BTreeMap;
use std::path::Path;

/// One published row's scores.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Published {
    /// Likelihood Score.
    pub likelihood: f64,
    /// Time-Discounted Score.
    pub time_discounted: f64,
    /// Victims Found (%).
    pub victims_found_pct: f64,
    /// Area Covered (km²).
    pub area_km2: f64,
    /// Total Path Length (km).
    pub path_km: f64,
}

/// Key: (dataset, algorithm, size).
pub type Table = BTreeMap<(String, String, String), Published>;

/// The published file name for `n` UAVs and a budget in metres.
pub fn file_name(n: usize, budget: f64) -> String {
    format!(
        "comparative_metrics_results_n{n}_budget{}.csv",
        budget.round() as i64
    )
}

/// Read `dir`'s table for `n` and `budget`, if it is there. The first row of a repeated key
/// wins (SAREnv's files repeat some). Errors say which file and what is wrong.
pub fn read(dir: &Path, n: usize, budget: f64) -> Result<Option<Table>, String> {
    let path = dir.join(file_name(n, budget));
    if !path.is_file() {
        return Ok(None);
    }
    let mut r = csv::Reader::from_path(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    let headers = r
        .headers()
        .map_err(|e| format!("{}: {e}", path.display()))?
        .clone();
    let col = |name: &str| {
        headers
            .iter()
            .position(|h| h == name)
            .ok_or_else(|| format!("{}: no column {name:?}", path.display()))
    };
    let ix = [
        col("Dataset")?,
        col("Algorithm")?,
        col("Environment Size")?,
        col("Likelihood Score")?,
        col("Time-Discounted Score")?,
        col("Victims Found (%)")?,
        col("Area Covered (km²)")?,
        col("Total Path Length (km)")?,
    ];
    let mut t = Table::new();
    for (line, rec) in r.records().enumerate() {
        let rec = rec.map_err(|e| format!("{}: {e}", path.display()))?;
        let num = |k: usize| -> Result<f64, String> {
            rec.get(ix[k])
                .and_then(|s| s.trim().parse().ok())
                .ok_or_else(|| format!("{}: row {}: bad number", path.display(), line + 2))
        };
        let key = (
            rec.get(ix[0]).unwrap_or("").to_string(),
            rec.get(ix[1]).unwrap_or("").to_string(),
            rec.get(ix[2]).unwrap_or("").to_string(),
        );
        let p = Published {
            likelihood: num(3)?,
            time_discounted: num(4)?,
            victims_found_pct: num(5)?,
            area_km2: num(6)?,
            path_km: num(7)?,
        };
        t.entry(key).or_insert(p);
    }
    Ok(Some(t))
}
