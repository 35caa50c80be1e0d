//! The benchmark suite's report: `report.html` of a suite directory (`bench --out`), with the
//! leaderboard and, scenario by scenario, the methods' means with their 95% CIs and the mean
//! captures over time, over every world of every base seed tabulated. Self-contained as the
//! batch report is; the figures are written to `figures/<scenario>-<figure>.{svg,png}`.

use std::fmt::Write;
use std::path::Path;

use rayon::prelude::*;

use super::figures::{Figure, vector_figure};
use super::html::{CSS, escape, figure};
use super::load::{BatchData, BatchRow};
use super::{ReportError, ReportSummary, captures_fig, methods_fig, output, palette};
use crate::bench::{self, Asked, Leaderboard, SuiteRow};
use crate::experiment::RunRow;

/// Whether `dir` is a suite directory: no `summary.json` of its own, and a leaderboard
/// (`bench.json`) or a suite batch (`<scenario>/seed<S>/runs.csv`) in it.
pub fn is_suite_dir(dir: &Path) -> bool {
    if dir.join("summary.json").exists() {
        return false;
    }
    dir.join("bench.json").is_file() || bench::read_rows(dir).is_ok()
}

/// What the leaderboard at `dir/bench.json` was made of (its scenarios, seeds and methods), so
/// that the report shows the table's runs; everything found when there is none.
pub fn asked_of(dir: &Path) -> Result<Asked, ReportError> {
    let file = dir.join("bench.json");
    if !file.is_file() {
        return Ok(Asked::default());
    }
    let text = std::fs::read_to_string(&file).map_err(|e| ReportError::io(&file, e))?;
    let lb: Leaderboard = serde_json::from_str(&text).map_err(|e| ReportError::Parse {
        file: file.clone(),
        line: Some(e.line()),
        message: e.to_string(),
    })?;
    let mut scenarios: Vec<String> = Vec::new();
    let mut methods: Vec<String> = Vec::new();
    for e in &lb.entries {
        if !scenarios.contains(&e.scenario) {
            scenarios.push(e.scenario.clone());
        }
        if !methods.contains(&e.method) {
            methods.push(e.method.clone());
        }
    }
    Ok(Asked {
        scenarios: Some(scenarios),
        seeds: Some(lb.seeds),
        methods: Some(methods),
    })
}

/// Writes the suite's figures and `dir/report.html` from the runs of `asked` under `dir`.
pub fn write_suite_report(dir: &Path, asked: &Asked) -> Result<ReportSummary, ReportError> {
    palette::ensure_font();
    let rows = bench::read_rows(dir).map_err(|e| ReportError::Missing {
        dir: dir.to_path_buf(),
        what: format!("the suite's batches ({e}; written by `swarmsearch bench`)"),
    })?;
    let rows = asked.select(rows);
    if rows.is_empty() {
        return Err(ReportError::Missing {
            dir: dir.to_path_buf(),
            what: format!(
                "runs of {} (written by `swarmsearch bench`)",
                asked.describe()
            ),
        });
    }
    let lb = bench::leaderboard(&rows);
    let fig_dir = dir.join("figures");
    std::fs::create_dir_all(&fig_dir).map_err(|e| ReportError::io(&fig_dir, e))?;
    let scenarios: Vec<BatchData> = bench::SCENARIOS
        .iter()
        .map(|s| s.trim_start_matches("bench/"))
        .filter_map(|s| pooled(dir, s, &rows))
        .collect();
    let figs: Vec<Result<Vec<Figure>, ReportError>> = scenarios
        .par_iter()
        .map(|b| scenario_figures(b, &fig_dir))
        .collect();
    let figs: Vec<Vec<Figure>> = figs.into_iter().collect::<Result<_, _>>()?;
    let files: Vec<(&Path, &[u8])> = figs
        .iter()
        .flatten()
        .flat_map(|f| &f.files)
        .map(|f| (f.path.as_path(), f.bytes.as_slice()))
        .collect();
    output::write_all_atomic(&files)?;
    let html = dir.join("report.html");
    output::write_atomic(&html, page(&lb, &scenarios, &figs).as_bytes())?;
    Ok(ReportSummary {
        figures: files.iter().map(|(p, _)| p.to_path_buf()).collect(),
        html,
    })
}

/// One scenario's runs of every base seed as one batch: worlds numbered seed after seed, the
/// methods in suite order, the first the baseline (as each suite batch's is).
fn pooled(dir: &Path, scenario: &str, rows: &[SuiteRow]) -> Option<BatchData> {
    let mine: Vec<&SuiteRow> = rows.iter().filter(|r| r.scenario == scenario).collect();
    if mine.is_empty() {
        return None;
    }
    let mut seeds: Vec<u64> = mine.iter().map(|r| r.seed).collect();
    seeds.sort_unstable();
    seeds.dedup();
    let per_seed = mine.iter().map(|r| r.row.world + 1).max().unwrap_or(1);
    let mut methods: Vec<String> = bench::METHODS
        .iter()
        .filter(|m| mine.iter().any(|r| r.row.method == **m))
        .map(|m| m.to_string())
        .collect();
    for r in &mine {
        if !methods.contains(&r.row.method) {
            methods.push(r.row.method.clone());
        }
    }
    let run_rows: Vec<RunRow> = mine
        .iter()
        .map(|r| {
            let at = seeds.iter().position(|s| *s == r.seed).unwrap_or(0) as u32;
            RunRow {
                world: at * per_seed + r.row.world,
                ..r.row.clone()
            }
        })
        .collect();
    let worlds = {
        let mut w: Vec<u32> = run_rows.iter().map(|r| r.world).collect();
        w.sort_unstable();
        w.dedup();
        w.len() as u32
    };
    let baseline = methods[0].clone();
    let summary = crate::experiment::summarise(&run_rows, &methods, &baseline, worlds, &seeds);
    let rows = run_rows
        .iter()
        .map(|r| BatchRow {
            world: r.world as usize,
            method: r.method.clone(),
            world_seed: r.world_seed.to_string(),
            captured: f64::from(r.captured),
            coverage: r.coverage,
            tpm_search_rate: r.tpm_search_rate,
            steps: f64::from(r.steps),
            capture_steps: Some(r.capture_steps.clone()),
        })
        .collect();
    Some(BatchData {
        dir: dir.join(scenario),
        summary: serde_json::to_value(&summary).expect("plain data"),
        methods,
        baseline,
        rows,
        has_capture_steps: true,
        examples: Vec::new(),
    })
}

/// The scenario's name, from its batch directory.
fn name(b: &BatchData) -> String {
    b.dir
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default()
}

fn scenario_figures(b: &BatchData, dir: &Path) -> Result<Vec<Figure>, ReportError> {
    let s = name(b);
    let worlds = b.summary.get("runs").and_then(|v| v.as_u64()).unwrap_or(0);
    let mut figs = vec![vector_figure(
        dir,
        &format!("{s}-methods"),
        format!(
            "{s}: every method over its {worlds} worlds: the mean (dot) and its 95% CI (whiskers) \
             of targets captured, coverage r_cov and the step of the last capture (over the \
             worlds with a capture); {} shaded, its mean dashed.",
            b.baseline
        ),
        methods_fig::size(b.methods.len()),
        |r| methods_fig::draw(r, b),
    )?];
    if b.capture_steps().is_some() {
        figs.push(vector_figure(
            dir,
            &format!("{s}-captures_over_time"),
            format!(
                "{s}: mean number of targets captured by step k over the {worlds} worlds, from \
                 each run's capture steps."
            ),
            captures_fig::size(&b.methods),
            |r| captures_fig::draw(r, b),
        )?);
    }
    Ok(figs)
}

fn page(lb: &Leaderboard, scenarios: &[BatchData], figs: &[Vec<Figure>]) -> String {
    let mut h = String::new();
    let title = format!("swarmsearch benchmark suite v{} report", lb.version);
    let _ = write!(
        h,
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>{title}</title><style>{CSS}</style></head><body>\n<h1>{title}</h1>\n"
    );
    leaderboard(&mut h, lb);
    for (b, figs) in scenarios.iter().zip(figs) {
        let s = name(b);
        let _ = writeln!(
            h,
            "<h2 id=\"scenario-{0}\"><code>{0}</code></h2>",
            escape(&s)
        );
        for f in figs {
            figure(&mut h, f);
        }
    }
    let _ = writeln!(
        h,
        "<h2>Version</h2>\n<ul id=\"provenance\"><li>suite version: {}</li><li>report module version: {}</li></ul>\n</body></html>",
        lb.version,
        env!("CARGO_PKG_VERSION")
    );
    h
}

/// The leaderboard as a table: a row per scenario, a column per method (the captured share's
/// mean and 95% CI, the leader in bold), then the two best's paired comparison.
fn leaderboard(h: &mut String, lb: &Leaderboard) {
    let mut methods: Vec<&str> = bench::METHODS
        .iter()
        .copied()
        .filter(|m| lb.entries.iter().any(|e| e.method == *m))
        .collect();
    for e in &lb.entries {
        if !methods.contains(&e.method.as_str()) {
            methods.push(&e.method);
        }
    }
    let seeds: Vec<String> = lb.seeds.iter().map(u64::to_string).collect();
    let worlds = lb.entries.iter().map(|e| e.worlds).max().unwrap_or(0);
    let _ = writeln!(
        h,
        "<h2>Leaderboard</h2>\n<p>Captured share of the targets, mean with its 95% t interval, over up \
         to {worlds} worlds per scenario (base seeds {}); the leader in bold; the two best \
         methods' paired difference on the same worlds with its interval and the two-sided \
         Wilcoxon signed-rank p.</p>\n<table id=\"leaderboard\"><tr><th>scenario</th>",
        seeds.join(", ")
    );
    for m in &methods {
        let _ = write!(h, "<th>{}</th>", escape(m));
    }
    h.push_str("<th>best two: difference [95% CI], p</th></tr>\n");
    for scenario in bench::SCENARIOS {
        let s = scenario.trim_start_matches("bench/");
        let here: Vec<_> = lb.entries.iter().filter(|e| e.scenario == s).collect();
        if here.is_empty() {
            continue;
        }
        let _ = write!(
            h,
            "<tr><td><a href=\"#scenario-{0}\"><code>{0}</code></a></td>",
            escape(s)
        );
        for m in &methods {
            match here.iter().find(|e| e.method == *m) {
                Some(e) => {
                    let cell = format!(
                        "{:.1}%<br><small class=\"ci\">[{:.1}, {:.1}]</small>",
                        100.0 * e.captured_share,
                        100.0 * e.captured_ci_low,
                        100.0 * e.captured_ci_high
                    );
                    if e.rank == 1 {
                        let _ = write!(h, "<td><strong>{cell}</strong></td>");
                    } else {
                        let _ = write!(h, "<td>{cell}</td>");
                    }
                }
                None => h.push_str("<td>–</td>"),
            }
        }
        match lb.top_two.iter().find(|t| t.scenario == s) {
            Some(t) => {
                let p = crate::experiment::aggregate::format_p(t.p_value);
                let _ = writeln!(
                    h,
                    "<td>{} − {}: {:+.1} [{:+.1}, {:+.1}] pts, p {}</td></tr>",
                    escape(&t.first),
                    escape(&t.second),
                    100.0 * t.diff,
                    100.0 * t.diff_ci95[0],
                    100.0 * t.diff_ci95[1],
                    escape(&if p.starts_with('<') {
                        p
                    } else {
                        format!("= {p}")
                    })
                );
            }
            None => h.push_str("<td>–</td></tr>\n"),
        }
    }
    h.push_str("</table>\n");
}
