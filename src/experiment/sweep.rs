//! `swarmsearch sweep`: the batch for every combination of `--vary PATH=V1,V2,...` values (like
//! NetLogo's BehaviorSpace), one `sweep.csv` row per combination and method.

use super::aggregate::{BatchSummary, summarise};
use super::batch::{BatchError, BatchSpec, Progress, RunRow, run_batch};
use crate::scenario::{Override, Scenario, ScenarioError, apply_overrides};
use std::path::Path;

/// One `--vary PATH=V1,V2,...`.
#[derive(Debug, Clone, PartialEq)]
pub struct Vary {
    /// Field path.
    pub path: String,
    /// Values, as `--set` takes them.
    pub values: Vec<String>,
}

impl Vary {
    /// Parse `PATH=V1,V2,...` (values in parentheses may contain commas: `(20,50),(10,30)`).
    pub fn parse(s: &str) -> Result<Self, String> {
        let (path, vals) = s
            .split_once('=')
            .ok_or_else(|| format!("--vary {s:?}: expected PATH=V1,V2,..."))?;
        let mut values = Vec::new();
        let (mut depth, mut cur) = (0i32, String::new());
        for ch in vals.chars() {
            match ch {
                '(' | '[' => depth += 1,
                ')' | ']' => depth -= 1,
                _ => {}
            }
            if ch == ',' && depth == 0 {
                values.push(std::mem::take(&mut cur));
            } else {
                cur.push(ch);
            }
        }
        values.push(cur);
        let values: Vec<String> = values
            .into_iter()
            .map(|v| v.trim().to_string())
            .filter(|v| !v.is_empty())
            .collect();
        if values.is_empty() {
            return Err(format!("--vary {s:?}: no values"));
        }
        Ok(Self {
            path: path.trim().to_string(),
            values,
        })
    }
}

/// Every combination, as lists of `PATH=VALUE` (the first `--vary` varies slowest).
pub fn combinations(varies: &[Vary]) -> Vec<Vec<String>> {
    combination_overrides(varies)
        .into_iter()
        .map(|c| {
            c.iter()
                .map(|o| format!("{}={}", o.path, o.value))
                .collect()
        })
        .collect()
}

/// Every combination as overrides, each naming the `--vary` it came from.
fn combination_overrides(varies: &[Vary]) -> Vec<Vec<Override>> {
    let mut out = vec![vec![]];
    for v in varies {
        let origin = format!("--vary {}={}", v.path, v.values.join(","));
        out = out
            .into_iter()
            .flat_map(|c| {
                let origin = origin.clone();
                v.values.iter().map(move |x| {
                    let mut c = c.clone();
                    c.push(Override {
                        path: v.path.clone(),
                        value: x.clone(),
                        origin: origin.clone(),
                    });
                    c
                })
            })
            .collect();
    }
    out
}

/// The scenario of every combination, all checked before any is run: a bad `--vary` value is
/// reported at once, not after the combinations before it have run.
pub fn sweep_scenarios(
    base: &Scenario,
    file: &Path,
    varies: &[Vary],
) -> Result<Vec<(Vec<String>, Scenario)>, ScenarioError> {
    let mut out = Vec::new();
    let mut errors = Vec::new();
    for c in combination_overrides(varies) {
        let settings = c
            .iter()
            .map(|o| format!("{}={}", o.path, o.value))
            .collect();
        match apply_overrides(base.clone(), &c, file) {
            Ok(s) => out.push((settings, s)),
            Err(e) => {
                let text = e.to_string();
                if !errors.iter().any(|x: &ScenarioError| x.to_string() == text) {
                    errors.push(e);
                }
            }
        }
    }
    if errors.is_empty() {
        Ok(out)
    } else {
        Err(ScenarioError::several(errors))
    }
}

/// A sweep failed.
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    /// A combination is not a valid scenario.
    #[error("{0}")]
    Scenario(#[from] ScenarioError),
    /// A batch failed.
    #[error("{0}")]
    Batch(#[from] BatchError),
}

/// The result of one combination.
pub struct SweepPoint {
    /// Its `PATH=VALUE` settings.
    pub settings: Vec<String>,
    /// Its batch summary.
    pub summary: BatchSummary,
    /// Its rows.
    pub rows: Vec<RunRow>,
}

/// Run the batch for every combination. Every combination flies the same world seeds; every
/// combination is checked before the first is run.
pub fn run_sweep(
    base: &BatchSpec,
    file: &Path,
    varies: &[Vary],
    baseline: &str,
    progress: &dyn Progress,
) -> Result<Vec<SweepPoint>, SweepError> {
    let methods: Vec<String> = base.methods.iter().map(|m| m.name().to_string()).collect();
    let mut points = Vec::new();
    for (settings, scenario) in sweep_scenarios(&base.scenario, file, varies)? {
        let spec = BatchSpec {
            scenario,
            ..base.clone()
        };
        let rows: Vec<RunRow> = run_batch(&spec, progress)?
            .into_iter()
            .map(|r| r.row)
            .collect();
        let summary = summarise(&rows, &methods, baseline, base.world_count(), &base.seeds);
        points.push(SweepPoint {
            settings,
            summary,
            rows,
        });
    }
    Ok(points)
}

/// A number of `sweep.csv`: empty when undefined (NaN).
fn cell(v: f64) -> String {
    if v.is_nan() {
        String::new()
    } else {
        v.to_string()
    }
}

/// `sweep.csv`: one row per combination and method.
pub fn sweep_csv(varies: &[Vary], points: &[SweepPoint]) -> Vec<u8> {
    let metrics = [
        "captured",
        "coverage",
        "tpm_search_rate",
        "steps",
        "incursions",
        "lost",
    ];
    let mut w = csv::Writer::from_writer(Vec::new());
    let mut header: Vec<String> = varies.iter().map(|v| v.path.clone()).collect();
    header.extend(["method".into(), "runs".into()]);
    for m in metrics {
        header.extend([
            format!("{m}_mean"),
            format!("{m}_ci_low"),
            format!("{m}_ci_high"),
        ]);
    }
    for m in ["captured", "coverage", "tpm_search_rate"] {
        header.extend([
            format!("{m}_improvement_pct"),
            format!("{m}_diff"),
            format!("{m}_diff_ci_low"),
            format!("{m}_diff_ci_high"),
            format!("{m}_p"),
        ]);
    }
    w.write_record(&header).expect("memory");
    for p in points {
        for (method, per) in &p.summary.methods {
            let mut rec: Vec<String> = p
                .settings
                .iter()
                .map(|s| s.split_once('=').map_or("", |x| x.1).to_string())
                .collect();
            rec.extend([method.clone(), p.summary.runs.to_string()]);
            for m in metrics {
                let s = &per[m];
                rec.extend([cell(s.mean), cell(s.ci95[0]), cell(s.ci95[1])]);
            }
            for m in ["captured", "coverage", "tpm_search_rate"] {
                match p.summary.comparisons.get(method).and_then(|c| c.get(m)) {
                    Some(c) => rec.extend([
                        cell(c.improvement_pct),
                        cell(c.mean_diff),
                        cell(c.ci95[0]),
                        cell(c.ci95[1]),
                        cell(c.p_value),
                    ]),
                    None => rec.extend(std::iter::repeat_n(String::new(), 5)),
                }
            }
            w.write_record(&rec).expect("memory");
        }
    }
    w.into_inner().expect("memory")
}
