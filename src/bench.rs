//! The benchmark suite (`docs/BENCHMARK.md`): named, versioned scenarios under
//! `scenarios/bench/` that relax the paper's assumptions one (or several) at a time, every
//! built-in planner flown on each, and the leaderboard table of them all.
//!
//! A suite run is one batch per (scenario, base seed): `runs` worlds from each of the base seeds,
//! pooled per scenario (150 worlds by default: 5 seeds of 30). Each batch is an ordinary batch
//! directory (`runs.csv`, `summary.json`, ...), sharded like any batch; the table is computed
//! from every `runs.csv` under the suite's directory, so the shards of a cluster run give the same
//! table as one machine.

use crate::experiment::aggregate::format_p;
use crate::experiment::batch::RunRow;
use crate::experiment::stats::{describe, paired};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The suite's version: bumped whenever a scenario, a method or a seed of the suite changes, so
/// that results of different versions are never compared.
pub const SUITE_VERSION: u32 = 1;

/// The suite's scenarios (embedded names), in table order: listed once, with the embedded
/// scenarios ([`crate::scenario::SUITE`]).
pub const SCENARIOS: &[&str] = crate::scenario::SUITE;

/// Every built-in planner, each with the prior it is meant for: the paper's ACO-APF on the MTPM,
/// the prior-free random walk and lawnmower on the uniform prior, the greedy look-ahead and the
/// tour on the MTPM.
pub const METHODS: &[&str] = &[
    "mtpm",
    "uniform+random",
    "uniform+lawnmower",
    "mtpm+greedy",
    "mtpm+tour",
];

/// The base seeds the leaderboard is reported on (none was used to develop the suite or the
/// planners' adaptations).
pub const REPORT_SEEDS: &[u64] = &[101, 202, 303, 404, 505];

/// The base seeds the suite and the planners were developed on (the project's usual 7 and 1234).
pub const DEVELOPMENT_SEEDS: &[u64] = &[7, 1234];

/// Worlds per base seed.
pub const RUNS_PER_SEED: u32 = 30;

/// The directory of one (scenario, seed) batch under the suite's directory `out` (and the
/// suffix of its shard, if any).
pub fn batch_dir(out: &Path, scenario: &str, seed: u64, shard: Option<(u32, u32)>) -> PathBuf {
    let name = scenario.trim_start_matches("bench/");
    let leaf = match shard {
        Some((i, n)) => format!("seed{seed}-shard{i}of{n}"),
        None => format!("seed{seed}"),
    };
    out.join(name).join(leaf)
}

/// One method on one scenario, over every world of the suite run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Entry {
    /// Scenario name (`pd50`).
    pub scenario: String,
    /// Method name.
    pub method: String,
    /// Worlds.
    pub worlds: usize,
    /// Mean share of the targets captured.
    pub captured_share: f64,
    /// Its 95% t confidence interval, low end.
    pub captured_ci_low: f64,
    /// Its 95% t confidence interval, high end.
    pub captured_ci_high: f64,
    /// Mean number captured.
    pub captured: f64,
    /// Mean coverage (r_cov, eq. 16).
    pub coverage: f64,
    /// Rank by mean captured share (1 = best).
    pub rank: usize,
}

/// The paired comparison of a scenario's two best methods.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TopTwo {
    /// Scenario name.
    pub scenario: String,
    /// The leader.
    pub first: String,
    /// The runner-up.
    pub second: String,
    /// Paired worlds.
    pub worlds: usize,
    /// Mean difference of the captured share, first minus second.
    pub diff: f64,
    /// Its 95% t confidence interval.
    pub diff_ci95: [f64; 2],
    /// Two-sided Wilcoxon signed-rank p-value of the per-world differences.
    pub p_value: f64,
}

/// The leaderboard: every method on every scenario, and each scenario's top two compared.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct Leaderboard {
    /// The suite's version.
    pub version: u32,
    /// The base seeds found.
    pub seeds: Vec<u64>,
    /// Entries, scenario by scenario in suite order, best first.
    pub entries: Vec<Entry>,
    /// Per scenario.
    pub top_two: Vec<TopTwo>,
}

/// A `runs.csv` row with the (scenario, seed) of its batch.
#[derive(Debug, Clone)]
pub struct SuiteRow {
    /// Scenario name.
    pub scenario: String,
    /// Base seed.
    pub seed: u64,
    /// The row.
    pub row: RunRow,
}

/// Why the suite's table could not be made.
#[derive(Debug, thiserror::Error)]
pub enum TableError {
    /// A file could not be read or parsed.
    #[error("{path}: {message}")]
    Read {
        /// The file.
        path: PathBuf,
        /// What went wrong.
        message: String,
    },
    /// No runs were found.
    #[error("{0}: no runs.csv of a suite batch under it (expected <scenario>/seed<S>/runs.csv)")]
    Empty(PathBuf),
}

/// Every `runs.csv` under `out/<scenario>/seed<S>[-shard..]/`, rows deduplicated by (scenario,
/// seed, world, method) (a shard directory and the merged one may both be there).
pub fn read_rows(out: &Path) -> Result<Vec<SuiteRow>, TableError> {
    let err = |path: &Path, message: String| TableError::Read {
        path: path.to_path_buf(),
        message,
    };
    let mut rows: Vec<SuiteRow> = Vec::new();
    let mut seen: std::collections::BTreeSet<(String, u64, u32, String)> = Default::default();
    for scenario in SCENARIOS {
        let name = scenario.trim_start_matches("bench/");
        let dir = out.join(name);
        let Ok(entries) = std::fs::read_dir(&dir) else {
            continue;
        };
        let mut leaves: Vec<PathBuf> = entries.filter_map(|e| e.ok().map(|e| e.path())).collect();
        leaves.sort();
        for leaf in leaves {
            let Some(seed) = leaf
                .file_name()
                .and_then(|n| n.to_str())
                .and_then(|n| n.strip_prefix("seed"))
                .and_then(|n| n.split('-').next())
                .and_then(|n| n.parse::<u64>().ok())
            else {
                continue;
            };
            let file = leaf.join("runs.csv");
            if !file.exists() {
                continue;
            }
            let mut reader =
                csv::Reader::from_path(&file).map_err(|e| err(&file, e.to_string()))?;
            for r in reader.deserialize::<RunRow>() {
                let row = r.map_err(|e| err(&file, e.to_string()))?;
                let key = (name.to_string(), seed, row.world, row.method.clone());
                if seen.insert(key) {
                    rows.push(SuiteRow {
                        scenario: name.to_string(),
                        seed,
                        row,
                    });
                }
            }
        }
    }
    if rows.is_empty() {
        return Err(TableError::Empty(out.to_path_buf()));
    }
    Ok(rows)
}

/// What a table is made of: the scenarios (short names, `pd50`), base seeds and methods asked
/// for; `None` takes every one found.
#[derive(Debug, Clone, Default)]
pub struct Asked {
    /// Scenarios, without `bench/`.
    pub scenarios: Option<Vec<String>>,
    /// Base seeds.
    pub seeds: Option<Vec<u64>>,
    /// Methods, as the batches name them.
    pub methods: Option<Vec<String>>,
}

impl Asked {
    /// The rows of what was asked for (a suite directory may hold batches of other seeds,
    /// scenarios or methods, from earlier runs).
    pub fn select(&self, rows: Vec<SuiteRow>) -> Vec<SuiteRow> {
        rows.into_iter()
            .filter(|r| {
                self.scenarios
                    .as_ref()
                    .is_none_or(|s| s.contains(&r.scenario))
                    && self.seeds.as_ref().is_none_or(|s| s.contains(&r.seed))
                    && self
                        .methods
                        .as_ref()
                        .is_none_or(|m| m.contains(&r.row.method))
            })
            .collect()
    }

    /// "scenarios pd50, short, seeds 9, methods mtpm, mtpm+tour", of what is restricted.
    pub fn describe(&self) -> String {
        let mut parts = Vec::new();
        if let Some(s) = &self.scenarios {
            parts.push(format!("scenarios {}", s.join(", ")));
        }
        if let Some(s) = &self.seeds {
            let s: Vec<String> = s.iter().map(u64::to_string).collect();
            parts.push(format!("seeds {}", s.join(", ")));
        }
        if let Some(m) = &self.methods {
            parts.push(format!("methods {}", m.join(", ")));
        }
        if parts.is_empty() {
            "the suite".into()
        } else {
            parts.join("; ")
        }
    }
}

/// One world's score of a method: (share of targets captured, captured, coverage).
type WorldScore = (f64, f64, f64);

/// The leaderboard of `rows`: per scenario and method the mean captured share with its 95% CI,
/// ranked; and the paired test of the two best on the worlds both flew.
pub fn leaderboard(rows: &[SuiteRow]) -> Leaderboard {
    let mut seeds: Vec<u64> = rows.iter().map(|r| r.seed).collect();
    seeds.sort_unstable();
    seeds.dedup();
    let mut out = Leaderboard {
        version: SUITE_VERSION,
        seeds,
        ..Leaderboard::default()
    };
    for scenario in SCENARIOS {
        let name = scenario.trim_start_matches("bench/");
        // (seed, world) -> (share, captured, coverage), per method.
        let mut per: BTreeMap<String, BTreeMap<(u64, u32), WorldScore>> = BTreeMap::new();
        for r in rows.iter().filter(|r| r.scenario == name) {
            let share = if r.row.targets == 0 {
                0.0
            } else {
                f64::from(r.row.captured) / f64::from(r.row.targets)
            };
            per.entry(r.row.method.clone()).or_default().insert(
                (r.seed, r.row.world),
                (share, f64::from(r.row.captured), r.row.coverage),
            );
        }
        if per.is_empty() {
            continue;
        }
        let mut entries: Vec<Entry> = per
            .iter()
            .map(|(m, worlds)| {
                let shares: Vec<f64> = worlds.values().map(|v| v.0).collect();
                let d = describe(&shares);
                let mean = |i: usize| {
                    worlds.values().map(|v| [v.0, v.1, v.2][i]).sum::<f64>() / worlds.len() as f64
                };
                Entry {
                    scenario: name.to_string(),
                    method: m.clone(),
                    worlds: worlds.len(),
                    captured_share: d.mean,
                    // A share's interval clipped to [0, 1], as the batch's are.
                    captured_ci_low: d.ci95.0.clamp(0.0, 1.0),
                    captured_ci_high: d.ci95.1.clamp(0.0, 1.0),
                    captured: mean(1),
                    coverage: mean(2),
                    rank: 0,
                }
            })
            .collect();
        // Best first; ties by suite method order.
        let order = |m: &str| METHODS.iter().position(|x| *x == m).unwrap_or(usize::MAX);
        entries.sort_by(|a, b| {
            b.captured_share
                .total_cmp(&a.captured_share)
                .then(order(&a.method).cmp(&order(&b.method)))
        });
        for (i, e) in entries.iter_mut().enumerate() {
            e.rank = i + 1;
        }
        if entries.len() >= 2 {
            let (a, b) = (&per[&entries[0].method], &per[&entries[1].method]);
            let both: Vec<&(u64, u32)> = a.keys().filter(|k| b.contains_key(k)).collect();
            let xa: Vec<f64> = both.iter().map(|k| a[k].0).collect();
            let xb: Vec<f64> = both.iter().map(|k| b[k].0).collect();
            if let Ok(p) = paired(&xa, &xb) {
                out.top_two.push(TopTwo {
                    scenario: name.to_string(),
                    first: entries[0].method.clone(),
                    second: entries[1].method.clone(),
                    worlds: both.len(),
                    diff: p.mean_diff,
                    diff_ci95: [p.diff_ci95.0, p.diff_ci95.1],
                    p_value: p.wilcoxon.p_value,
                });
            }
        }
        out.entries.extend(entries);
    }
    out
}

impl Leaderboard {
    /// The table as Markdown: a row per scenario, a column per method (mean captured share in
    /// percent with its 95% CI, the leader in bold), then the top two's paired test.
    pub fn markdown(&self) -> String {
        use std::fmt::Write;
        // The suite's methods that were run, in suite order, then any other.
        let mut methods: Vec<&str> = METHODS
            .iter()
            .copied()
            .filter(|m| self.entries.iter().any(|e| e.method == *m))
            .collect();
        for e in &self.entries {
            if !methods.contains(&e.method.as_str()) {
                methods.push(&e.method);
            }
        }
        let mut s = String::new();
        let worlds = self.entries.iter().map(|e| e.worlds).max().unwrap_or(0);
        let seeds: Vec<String> = self.seeds.iter().map(u64::to_string).collect();
        let _ = writeln!(
            s,
            "Benchmark suite v{}: captured share of the targets, mean [95% CI], over up to {worlds} \
             worlds per scenario (base seeds {}).\n",
            self.version,
            seeds.join(", ")
        );
        let _ = write!(s, "| scenario |");
        for m in &methods {
            let _ = write!(s, " {m} |");
        }
        let _ = writeln!(s, " best two: diff [95% CI], Wilcoxon p |");
        let _ = write!(s, "|---|");
        for _ in &methods {
            let _ = write!(s, "---|");
        }
        let _ = writeln!(s, "---|");
        for scenario in SCENARIOS {
            let name = scenario.trim_start_matches("bench/");
            let here: Vec<&Entry> = self.entries.iter().filter(|e| e.scenario == name).collect();
            if here.is_empty() {
                continue;
            }
            let _ = write!(s, "| `{name}` |");
            for m in &methods {
                match here.iter().find(|e| e.method == *m) {
                    Some(e) => {
                        let cell = format!(
                            "{:.1} [{:.1}, {:.1}]",
                            100.0 * e.captured_share,
                            100.0 * e.captured_ci_low,
                            100.0 * e.captured_ci_high
                        );
                        if e.rank == 1 {
                            let _ = write!(s, " **{cell}** |");
                        } else {
                            let _ = write!(s, " {cell} |");
                        }
                    }
                    None => {
                        let _ = write!(s, " - |");
                    }
                }
            }
            match self.top_two.iter().find(|t| t.scenario == name) {
                Some(t) => {
                    let _ = writeln!(
                        s,
                        " {} - {}: {:+.1} [{:+.1}, {:+.1}] pts, p {} |",
                        t.first,
                        t.second,
                        100.0 * t.diff,
                        100.0 * t.diff_ci95[0],
                        100.0 * t.diff_ci95[1],
                        p_text(t.p_value)
                    );
                }
                None => {
                    let _ = writeln!(s, " - |");
                }
            }
        }
        s
    }

    /// One row per (scenario, method), for `bench.csv`.
    pub fn csv(&self) -> Vec<u8> {
        crate::output::csv_bytes(&self.entries)
    }
}

/// `= 0.012` or `< 0.001`.
fn p_text(p: f64) -> String {
    let f = format_p(p);
    if f.starts_with('<') {
        f
    } else {
        format!("= {f}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(world: u32, method: &str, captured: u32) -> RunRow {
        RunRow {
            world,
            method: method.into(),
            world_seed: 0,
            steps: 100,
            timed_out: false,
            targets: 10,
            captured,
            coverage: 0.1,
            tpm_search_rate: 0.0,
            min_obstacle_distance: 10.0,
            min_uav_distance: 10.0,
            incursions: 0,
            separation_violations: 0,
            last_capture_step: None,
            capture_steps: Default::default(),
            uavs: 4,
            landed: 4,
            lost: 0,
            apf_share: 0.0,
            roulette_share: 0.0,
            roulette_flat_share: 0.0,
            fallback_share: 0.0,
            planned_share: 0.0,
            custom_share: 0.0,
            overridden_share: 0.0,
            edge_share: 0.0,
        }
    }

    #[test]
    fn the_leaderboard_ranks_and_pairs_by_hand() {
        // Two seeds of three worlds: A captures 8, 9, 7, 8, 9, 7; B two fewer in each world.
        let mut rows = Vec::new();
        for seed in [1, 2] {
            for (w, c) in [8, 9, 7].iter().enumerate() {
                for (m, d) in [("mtpm+tour", 0), ("mtpm", 2)] {
                    rows.push(SuiteRow {
                        scenario: "pd50".into(),
                        seed,
                        row: row(w as u32, m, c - d),
                    });
                }
            }
        }
        let lb = leaderboard(&rows);
        assert_eq!(lb.seeds, vec![1, 2]);
        let tour = &lb.entries[0];
        assert_eq!(
            (tour.method.as_str(), tour.rank, tour.worlds),
            ("mtpm+tour", 1, 6)
        );
        assert!((tour.captured_share - 0.8).abs() < 1e-12);
        // Shares 0.8, 0.9, 0.7 twice: sample sd 0.0894; t(0.975, 5) = 2.5706.
        let half = 2.570_581_836_614_74 * (0.04f64 / 5.0).sqrt() / 6f64.sqrt();
        assert!((tour.captured_ci_high - (0.8 + half)).abs() < 1e-6);
        let t = &lb.top_two[0];
        assert_eq!(
            (t.first.as_str(), t.second.as_str(), t.worlds),
            ("mtpm+tour", "mtpm", 6)
        );
        assert!((t.diff - 0.2).abs() < 1e-12);
        // Six equal positive differences: ties, so the normal approximation; W- = 0.
        assert!(t.p_value < 0.05, "p = {}", t.p_value);
        let md = lb.markdown();
        assert!(md.contains("| `pd50` |"), "{md}");
        assert!(md.contains("**80.0 ["), "{md}");
    }
}
