//! A batch's `summary.json`: per method and metric the mean, std, median and 95% CI, and the
//! paired comparison of each method against the baseline (mean improvement, paired mean
//! difference with its 95% t CI, and the two-sided Wilcoxon signed-rank test).

use super::batch::{RunRow, Shard};
use super::stats::{describe, paired};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// The metrics summarised, in output order.
pub const METRICS: &[&str] = &[
    "captured",
    "coverage",
    "tpm_search_rate",
    "steps",
    "min_obstacle_distance",
    "incursions",
    "separation_violations",
    "last_capture_step",
    "landed",
    "lost",
];

/// The paper's Monte Carlo means (section 5): (method, metric, value).
pub use crate::paper::MONTE_CARLO as PAPER;

/// One metric's description over the worlds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MetricStats {
    /// Worlds.
    pub n: usize,
    /// Mean.
    pub mean: f64,
    /// Sample standard deviation.
    pub std: f64,
    /// Median.
    pub median: f64,
    /// 95% t confidence interval of the mean, clipped to the metric's range ([`range`]); null
    /// (NaN) with fewer than 2 worlds.
    pub ci95: [f64; 2],
}

/// One metric's paired comparison against the baseline.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Comparison {
    /// 100 (mean - mean_baseline) / |mean_baseline|.
    pub improvement_pct: f64,
    /// Mean of the per-world differences.
    pub mean_diff: f64,
    /// Its 95% t confidence interval, clipped to the range a difference can have; null (NaN)
    /// with fewer than 2 worlds.
    pub ci95: [f64; 2],
    /// Two-sided p-value of the Wilcoxon signed-rank test on the differences.
    pub p_value: f64,
    /// Which test and which form of it.
    pub test: String,
    /// Worlds where the method is ahead, tied, behind.
    pub wins_ties_losses: [usize; 3],
}

/// `summary.json` of a batch.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BatchSummary {
    /// Always "batch".
    pub kind: String,
    /// Worlds summarised here (a shard's own, not the whole batch's).
    pub runs: u32,
    /// The shard of the batch these worlds are, if any.
    #[serde(default)]
    pub shard: Option<Shard>,
    /// Worlds in the whole batch (`runs`, unless this is a shard).
    #[serde(default)]
    pub batch_runs: u32,
    /// Base seed (the first, of a batch pooling several).
    pub seed: u64,
    /// Every base seed of a batch pooling several, `batch_runs / seeds.len()` worlds each;
    /// empty (and not written) for a batch of one base seed, `seed`.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub seeds: Vec<u64>,
    /// The method compared against.
    pub baseline: String,
    /// `methods.<name>.<metric>`.
    pub methods: BTreeMap<String, BTreeMap<String, MetricStats>>,
    /// `comparisons.<name>.<metric>` for every method but the baseline.
    pub comparisons: BTreeMap<String, BTreeMap<String, Comparison>>,
    /// The paper's figures, `paper.<method>.<metric>`: only for the paper's own setup
    /// ([`crate::paper::is_paper_setup`]), else empty.
    pub paper: BTreeMap<String, BTreeMap<String, f64>>,
    /// How the intervals are computed.
    #[serde(default)]
    pub intervals: String,
    /// Timeouts per method.
    pub timeouts: BTreeMap<String, u32>,
    /// For a scenario that lists its world: that every run flies it, and what the runs'
    /// seeds still vary (absent for generated worlds).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub explicit_world: Option<super::variation::ExplicitWorld>,
}

/// Per-world values of `metric` for `method`, in world order; worlds where the metric is
/// undefined (`last_capture_step` of a mission that captured nothing: NaN) are left out.
fn column(rows: &[RunRow], method: &str, metric: &str) -> Vec<(u32, f64)> {
    let mut v: Vec<(u32, f64)> = rows
        .iter()
        .filter(|r| r.method == method)
        .map(|r| (r.world, r.metric(metric)))
        .filter(|(_, x)| !x.is_nan())
        .collect();
    v.sort_by_key(|(w, _)| *w);
    v
}

/// How `ci95` is computed, as `summary.json` says it.
pub const INTERVALS: &str = "95% Student t interval of the mean (for comparisons, of the paired \
differences), clipped to the metric's range: coverage and tpm_search_rate [0, 1], captured \
[0, targets], landed and lost [0, UAVs], steps and the other counts >= 0 (a difference to the range's \
width either way); null with fewer than 2 worlds";

/// The range a metric's values can take (from the rows for the counts bounded by the world):
/// the intervals are clipped to it. Unbounded for a metric not listed.
pub fn range(metric: &str, rows: &[RunRow]) -> (f64, f64) {
    let most = |f: fn(&RunRow) -> u32| rows.iter().map(f).max().map_or(f64::INFINITY, f64::from);
    match metric {
        "coverage" | "tpm_search_rate" => (0.0, 1.0),
        "captured" => (0.0, most(|r| r.targets)),
        "landed" | "lost" => (0.0, most(|r| r.uavs)),
        "steps" | "incursions" | "separation_violations" | "last_capture_step" => {
            (0.0, f64::INFINITY)
        }
        _ => (f64::NEG_INFINITY, f64::INFINITY),
    }
}

/// `ci` clipped to `[lo, hi]`, or NaN with fewer than 2 values behind it.
fn interval(ci: (f64, f64), n: usize, (lo, hi): (f64, f64)) -> [f64; 2] {
    if n < 2 || ci.0.is_nan() || ci.1.is_nan() {
        return [f64::NAN; 2];
    }
    [ci.0.clamp(lo, hi), ci.1.clamp(lo, hi)]
}

/// Summarise rows (of any order) into `summary.json`: `runs` worlds of the batch of base
/// seeds `seeds`.
pub fn summarise(
    rows: &[RunRow],
    methods: &[String],
    baseline: &str,
    runs: u32,
    seeds: &[u64],
) -> BatchSummary {
    let mut out = BatchSummary {
        kind: "batch".into(),
        runs,
        shard: None,
        batch_runs: runs,
        seed: seeds.first().copied().unwrap_or_default(),
        seeds: if seeds.len() > 1 {
            seeds.to_vec()
        } else {
            Vec::new()
        },
        baseline: baseline.into(),
        methods: BTreeMap::new(),
        comparisons: BTreeMap::new(),
        paper: BTreeMap::new(),
        intervals: INTERVALS.into(),
        timeouts: BTreeMap::new(),
        explicit_world: None,
    };
    for m in methods {
        let mut per = BTreeMap::new();
        for metric in METRICS {
            let xs: Vec<f64> = column(rows, m, metric)
                .into_iter()
                .map(|(_, x)| x)
                .collect();
            let d = describe(&xs);
            per.insert(
                metric.to_string(),
                MetricStats {
                    n: d.n,
                    mean: d.mean,
                    std: d.std,
                    median: d.median,
                    ci95: interval(d.ci95, d.n, range(metric, rows)),
                },
            );
        }
        out.methods.insert(m.clone(), per);
        out.timeouts.insert(
            m.clone(),
            rows.iter()
                .filter(|r| &r.method == m && r.timed_out)
                .count() as u32,
        );
        if m != baseline && methods.iter().any(|b| b == baseline) {
            let mut cmp = BTreeMap::new();
            for metric in METRICS {
                let a = column(rows, m, metric);
                let b = column(rows, baseline, metric);
                // Pair by world: keep the worlds both ran.
                let pairs: Vec<(f64, f64)> = a
                    .iter()
                    .filter_map(|(w, x)| b.iter().find(|(v, _)| v == w).map(|(_, y)| (*x, *y)))
                    .collect();
                let (xa, xb): (Vec<f64>, Vec<f64>) = pairs.iter().copied().unzip();
                let Ok(p) = paired(&xa, &xb) else { continue };
                let (lo, hi) = range(metric, rows);
                let wins = pairs.iter().filter(|(x, y)| x > y).count();
                let ties = pairs.iter().filter(|(x, y)| x == y).count();
                cmp.insert(
                    metric.to_string(),
                    Comparison {
                        improvement_pct: p.improvement_pct,
                        mean_diff: p.mean_diff,
                        ci95: interval(p.diff_ci95, p.n, (lo - hi, hi - lo)),
                        p_value: p.wilcoxon.p_value,
                        test: format!("wilcoxon signed-rank, two-sided ({})", p.wilcoxon.method),
                        wins_ties_losses: [wins, ties, pairs.len() - wins - ties],
                    },
                );
            }
            out.comparisons.insert(m.clone(), cmp);
        }
    }
    out
}

impl BatchSummary {
    /// Add the paper's Monte Carlo means, for a batch of the paper's own setup.
    pub fn with_paper(mut self, scenario: &crate::scenario::Scenario) -> Self {
        if crate::paper::is_paper_setup(scenario) {
            for (m, metric, v) in PAPER {
                self.paper
                    .entry(m.to_string())
                    .or_default()
                    .insert(metric.to_string(), *v);
            }
        }
        self
    }
}

/// "30 worlds", or for a shard "2 worlds (shard 1/3 of a batch of 6)"; "30 runs of the
/// scenario's one world" when it lists its world.
pub fn worlds_phrase(s: &BatchSummary) -> String {
    let n = |k: u32| {
        if s.explicit_world.is_some() {
            format!(
                "{k} run{} of the scenario's one world",
                if k == 1 { "" } else { "s" }
            )
        } else {
            format!("{k} world{}", if k == 1 { "" } else { "s" })
        }
    };
    match s.shard {
        Some(sh) => format!(
            "{} (shard {}/{} of a batch of {})",
            n(s.runs),
            sh.index,
            sh.count,
            s.batch_runs
        ),
        None => n(s.runs),
    }
}

/// "seed 7", or for a batch pooling several base seeds "base seeds 11, 4242, 31337 (30 worlds
/// each)".
pub fn seeds_phrase(s: &BatchSummary) -> String {
    if s.seeds.len() > 1 {
        let list: Vec<String> = s.seeds.iter().map(u64::to_string).collect();
        format!(
            "base seeds {} ({} {} each)",
            list.join(", "),
            s.batch_runs / s.seeds.len() as u32,
            if s.explicit_world.is_some() {
                "runs"
            } else {
                "worlds"
            }
        )
    } else {
        format!("seed {}", s.seed)
    }
}

/// A p-value as printed: `< 0.001` below that, else three decimals.
pub fn format_p(p: f64) -> String {
    if p.is_nan() {
        "n/a".into()
    } else if p < 0.001 {
        "< 0.001".into()
    } else {
        format!("{p:.3}")
    }
}

/// A mean with its interval, `4.30 [3.51, 5.09]`, or `3.00 (n = 1)` without one.
fn mean_ci(st: &MetricStats, f: f64) -> String {
    if st.n < 2 || st.ci95[0].is_nan() {
        return format!("{:.2} (n = {})", st.mean * f, st.n);
    }
    format!(
        "{:.2} [{:.2}, {:.2}]",
        st.mean * f,
        st.ci95[0] * f,
        st.ci95[1] * f
    )
}

/// Rows of cells as aligned text: the first column left-aligned, the others right-aligned,
/// two spaces between columns whatever the cells hold.
fn columns(rows: &[Vec<String>], indent: &str) -> String {
    let n = rows.iter().map(Vec::len).max().unwrap_or(0);
    let width: Vec<usize> = (0..n)
        .map(|c| {
            rows.iter()
                .filter_map(|r| r.get(c))
                .map(|x| x.chars().count())
                .max()
                .unwrap_or(0)
        })
        .collect();
    let mut t = String::new();
    for r in rows {
        let mut line = indent.to_string();
        for (c, cell) in r.iter().enumerate() {
            if c == 0 {
                line.push_str(&format!("{cell:<w$}", w = width[0]));
            } else {
                line.push_str(&format!("  {cell:>w$}", w = width[c]));
            }
        }
        t.push_str(line.trim_end());
        t.push('\n');
    }
    t
}

/// The table a person reads at a glance: means with CIs, beside the paper's numbers when the
/// batch is of the paper's setup.
pub fn table(s: &BatchSummary) -> String {
    let pct = |m: &str| m == "coverage" || m == "tpm_search_rate";
    let shown = [
        "captured",
        "coverage",
        "tpm_search_rate",
        "steps",
        "incursions",
        "landed",
        "lost",
    ];
    let paper = !s.paper.is_empty();
    let mut t = format!(
        "{}, {}; means with 95% t intervals clipped to each metric's range{}\n",
        worlds_phrase(s),
        seeds_phrase(s),
        if paper {
            "; the paper's Monte Carlo means beside them"
        } else {
            ""
        }
    );
    let mut rows = vec![vec!["metric".to_string()]];
    for m in s.methods.keys() {
        rows[0].push(m.clone());
        if paper {
            rows[0].push("paper".into());
        }
    }
    for metric in shown {
        let mut row = vec![metric.to_string()];
        for (m, per) in &s.methods {
            let f = if pct(metric) { 100.0 } else { 1.0 };
            row.push(per.get(metric).map_or("n/a".into(), |st| mean_ci(st, f)));
            if paper {
                let v = s.paper.get(m).and_then(|p| p.get(metric));
                row.push(v.map_or("-".to_string(), |v| format!("{:.2}", v * f)));
            }
        }
        rows.push(row);
    }
    t.push_str(&columns(&rows, ""));
    if let Some(e) = &s.explicit_world {
        t.push_str(&format!("note: {}\n", e.note));
    }
    for (m, cmp) in &s.comparisons {
        let reference = match (paper, m.as_str(), s.baseline.as_str()) {
            (true, "mtpm", "tpm") => "; paper: +14.6% captured, +10.7% coverage",
            _ => "",
        };
        t.push_str(&format!(
            "\n{m} vs {} (paired over {}{reference})\n",
            s.baseline,
            if s.explicit_world.is_some() {
                "runs"
            } else {
                "worlds"
            }
        ));
        let mut rows = vec![vec![
            "metric".to_string(),
            "change".into(),
            "mean diff [95% CI]".into(),
            "Wilcoxon p".into(),
            "ahead/tied/behind".into(),
        ]];
        let mut undefined = false;
        for metric in ["captured", "coverage", "tpm_search_rate"] {
            if let Some(c) = cmp.get(metric) {
                let f = if pct(metric) { 100.0 } else { 1.0 };
                let change = if c.improvement_pct.is_finite() {
                    format!("{:+.1}%", c.improvement_pct)
                } else {
                    undefined = true;
                    "n/a".into()
                };
                let diff = if c.ci95[0].is_nan() {
                    format!("{:+.3}", c.mean_diff * f)
                } else {
                    format!(
                        "{:+.3} [{:+.3}, {:+.3}]",
                        c.mean_diff * f,
                        c.ci95[0] * f,
                        c.ci95[1] * f
                    )
                };
                let [a, b, l] = c.wins_ties_losses;
                rows.push(vec![
                    metric.to_string(),
                    change,
                    diff,
                    format_p(c.p_value),
                    format!("{a}/{b}/{l}"),
                ]);
            }
        }
        t.push_str(&columns(&rows, "  "));
        if undefined {
            t.push_str("  (change n/a: the baseline's mean is 0)\n");
        }
    }
    t
}

#[cfg(test)]
mod tests {
    use super::*;

    fn stats(n: usize, mean: f64, ci: [f64; 2]) -> MetricStats {
        MetricStats {
            n,
            mean,
            std: 1.0,
            median: mean,
            ci95: ci,
        }
    }

    /// A summary of two methods, every metric with these stats, paper numbers when `paper`.
    fn summary(st: MetricStats, cmp: Comparison, paper: bool) -> BatchSummary {
        let per: BTreeMap<String, MetricStats> = METRICS
            .iter()
            .map(|m| (m.to_string(), st.clone()))
            .collect();
        let mut s = BatchSummary {
            kind: "batch".into(),
            runs: st.n as u32,
            shard: None,
            batch_runs: st.n as u32,
            seed: 7,
            seeds: Vec::new(),
            baseline: "tpm".into(),
            methods: [("mtpm".into(), per.clone()), ("tpm".into(), per)].into(),
            comparisons: [(
                "mtpm".into(),
                METRICS
                    .iter()
                    .map(|m| (m.to_string(), cmp.clone()))
                    .collect(),
            )]
            .into(),
            paper: BTreeMap::new(),
            intervals: INTERVALS.into(),
            timeouts: BTreeMap::new(),
            explicit_world: None,
        };
        if paper {
            for (m, metric, v) in PAPER {
                s.paper
                    .entry(m.to_string())
                    .or_default()
                    .insert(metric.to_string(), *v);
            }
        }
        s
    }

    fn comparison(p: f64, improvement: f64) -> Comparison {
        Comparison {
            improvement_pct: improvement,
            mean_diff: -1933.27,
            ci95: [-2000.0, -1900.0],
            p_value: p,
            test: "wilcoxon".into(),
            wins_ties_losses: [1, 2, 3],
        }
    }

    /// The cells of a table line: runs of text separated by two spaces or more.
    fn cells(line: &str) -> Vec<&str> {
        line.trim()
            .split("  ")
            .map(str::trim)
            .filter(|c| !c.is_empty())
            .collect()
    }

    #[test]
    fn table_columns_never_run_into_each_other() {
        // "steps  1951.33 [1942.99, 1959.68]       -1933.27": the paper column's "-" ran into
        // the next number, which read as negative.
        let s = summary(
            stats(30, 1951.33, [1942.99, 1959.68]),
            comparison(0.5, 1.0),
            true,
        );
        let t = table(&s);
        let lines: Vec<&str> = t.lines().collect();
        let header = cells(lines[1]);
        assert_eq!(header, ["metric", "mtpm", "paper", "tpm", "paper"]);
        for line in &lines[2..9] {
            let c = cells(line);
            assert_eq!(c.len(), header.len(), "{line:?} in\n{t}");
            assert!(!line.contains("-1951"), "{line:?}");
        }
        let steps = lines.iter().find(|l| l.starts_with("steps")).unwrap();
        let ci = "1951.33 [1942.99, 1959.68]";
        assert_eq!(cells(steps), ["steps", ci, "-", ci, "-"], "{t}");
        // Comparison rows too, with their header.
        let cmp: Vec<&str> = lines
            .iter()
            .filter(|l| l.starts_with("  "))
            .copied()
            .collect();
        assert_eq!(cells(cmp[0]).len(), 5, "{t}");
        for l in &cmp[1..] {
            assert_eq!(cells(l).len(), 5, "{l:?}");
        }
    }

    #[test]
    fn paper_columns_only_with_the_papers_numbers() {
        let s = summary(stats(5, 3.0, [2.0, 4.0]), comparison(0.5, 1.0), false);
        let t = table(&s);
        assert!(!t.contains("paper"), "{t}");
        assert!(!t.contains("9.63") && !t.contains("43.30"), "{t}");
        let t = table(&summary(
            stats(5, 3.0, [2.0, 4.0]),
            comparison(0.5, 1.0),
            true,
        ));
        assert!(
            t.contains("9.63") && t.contains("paper: +14.6% captured"),
            "{t}"
        );
    }

    #[test]
    fn statistics_print_as_a_person_reads_them() {
        assert_eq!(format_p(0.0), "< 0.001");
        assert_eq!(format_p(0.000_99), "< 0.001");
        assert_eq!(format_p(0.001), "0.001");
        assert_eq!(format_p(0.0312), "0.031");
        let t = table(&summary(
            stats(30, 3.0, [2.0, 4.0]),
            comparison(0.0, f64::NAN),
            false,
        ));
        assert!(t.contains("< 0.001") && !t.contains("0.000 "), "{t}");
        assert!(!t.contains("NaN"), "{t}");
        assert!(
            t.contains("n/a") && t.contains("the baseline's mean is 0"),
            "{t}"
        );
        // One world: no interval, say n = 1.
        let one = summary(stats(1, 3.0, [f64::NAN; 2]), comparison(1.0, 0.0), false);
        let t = table(&one);
        assert!(
            t.contains("3.00 (n = 1)") && !t.contains("[3.00, 3.00]"),
            "{t}"
        );
    }

    #[test]
    fn intervals_stay_in_the_metrics_range() {
        assert_eq!(interval((0.364, 1.007), 3, (0.0, 1.0)), [0.364, 1.0]);
        assert_eq!(interval((-0.5, 0.2), 3, (0.0, 1.0)), [0.0, 0.2]);
        assert!(interval((3.0, 3.0), 1, (0.0, 1.0))[0].is_nan());
        assert!(interval((f64::NAN, 1.0), 4, (0.0, 1.0))[1].is_nan());
        assert_eq!(range("coverage", &[]), (0.0, 1.0));
        assert_eq!(range("steps", &[]).0, 0.0);
        assert_eq!(
            range("a_new_column", &[]),
            (f64::NEG_INFINITY, f64::INFINITY)
        );
    }
}
