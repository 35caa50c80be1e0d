//! `swarmsearch sarenv`: SAREnv's datasets, every planner on each, scored by SAREnv's rules;
//! writes `sarenv.csv` (SAREnv's columns), `sarenv.md` (beside SAREnv's published values when
//! `--published` points at its tables), each plan as GeoJSON and a figure per dataset and team
//! size (the heatmap with every planner's paths, the likelihood over the distance flown).
//! Every input is checked before
//! anything runs; the output is built in a staging directory and moved into place.

use super::{Failure, claim_out};
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;
use std::fmt::Write as _;
use std::io::IsTerminal;
use std::path::PathBuf;
use std::time::Instant;
use swarmsearch::output::{csv_bytes, json_bytes, publish, staging, write_atomic};
use swarmsearch::sarenv::environment::{Environment, MaskRule, Size, crop, load_master};
use swarmsearch::sarenv::geojson::feature_collection;
use swarmsearch::sarenv::planners::Planner;
use swarmsearch::sarenv::published::{self, Table};
use swarmsearch::sarenv::table::{CsvRow, Evaluation, ci95, evaluate, published_for, rel_pct};

/// Arguments of `sarenv`.
#[derive(Args, Debug)]
pub struct SarenvArgs {
    /// SAREnv dataset folders (heatmap.npy, optional features.geojson) or bare heatmap .npy files.
    #[arg(required = true)]
    pub datasets: Vec<PathBuf>,
    /// Environment size: small, medium, large or xlarge.
    #[arg(long, default_value = "medium")]
    pub size: String,
    /// UAVs, comma separated for several team sizes (e.g. 1,2,5).
    #[arg(long, value_delimiter = ',', default_value = "5")]
    pub drones: Vec<usize>,
    /// The team's flight budget in metres, split evenly between the UAVs.
    #[arg(long, default_value_t = 100_000.0)]
    pub budget: f64,
    /// Planners, comma separated (default all): RandomWalk, Greedy, Spiral, Concentric, Pizza,
    /// LaneSweep, LaneSweep60.
    #[arg(long, value_delimiter = ',')]
    pub planners: Vec<String>,
    /// People to find, drawn from the heatmap for each victim seed.
    #[arg(long, default_value_t = 100)]
    pub victims: usize,
    /// Seed of the random choices (RandomWalk, Greedy's ties) and the first victim seed.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Victim seeds (seed, seed+1, ...): victims found is their mean, with a 95% interval in
    /// sarenv.md.
    #[arg(long, default_value_t = 1)]
    pub victim_seeds: u64,
    /// A folder of SAREnv's published tables (comparative_metrics_results_n{N}_budget{B}.csv)
    /// to set beside ours in sarenv.md.
    #[arg(long)]
    pub published: Option<PathBuf>,
    /// Which bins are inside the disc: index (SAREnv's loader) or centre.
    #[arg(long, default_value = "index")]
    pub mask: String,
    /// Output directory.
    #[arg(long, default_value = "results/sarenv")]
    pub out: PathBuf,
    /// Replace an earlier output of swarmsearch at --out.
    #[arg(long)]
    pub force: bool,
    /// Worker threads (default: the number of cores).
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Do not draw the figures (`<dataset>/figure.png`).
    #[arg(long)]
    pub no_figures: bool,
}

/// `sarenv`.
pub fn sarenv(a: SarenvArgs) -> Result<(), Failure> {
    let start = Instant::now();
    let size = Size::parse(&a.size).ok_or_else(|| {
        Failure::Input(format!(
            "--size {:?}: expected small, medium, large or xlarge",
            a.size
        ))
    })?;
    let rule = match a.mask.as_str() {
        "index" => MaskRule::BinIndex,
        "centre" | "center" => MaskRule::BinCentre,
        m => {
            return Err(Failure::Input(format!(
                "--mask {m:?}: expected index or centre"
            )));
        }
    };
    if !(a.budget > 0.0 && a.budget.is_finite()) {
        return Err(Failure::Input(format!(
            "--budget {}: expected a positive number of metres",
            a.budget
        )));
    }
    if a.drones.is_empty() || a.drones.contains(&0) || a.drones.iter().any(|&n| n > 1000) {
        return Err(Failure::Input(
            "--drones: expected team sizes from 1 to 1000, e.g. 5 or 1,2,5".into(),
        ));
    }
    if a.victim_seeds == 0 {
        return Err(Failure::Input("--victim-seeds: expected at least 1".into()));
    }
    let planners = if a.planners.is_empty() {
        Planner::ALL.to_vec()
    } else {
        let mut v = Vec::new();
        for name in &a.planners {
            let p = Planner::parse(name).ok_or_else(|| {
                Failure::Input(format!(
                    "--planners: unknown planner {name:?}; expected {}",
                    Planner::ALL.map(Planner::name).join(", ")
                ))
            })?;
            if !v.contains(&p) {
                v.push(p);
            }
        }
        v
    };
    // Every dataset is loaded, and its disc cut, before anything runs.
    let mut envs: Vec<Environment> = Vec::new();
    for d in &a.datasets {
        let master = load_master(d).map_err(|e| Failure::Input(e.to_string()))?;
        let env = crop(&master, size, rule).map_err(|e| Failure::Input(e.to_string()))?;
        if envs.iter().any(|e| e.name == env.name) {
            return Err(Failure::Input(format!(
                "{}: a second dataset named {:?}; give datasets distinct names",
                d.display(),
                env.name
            )));
        }
        envs.push(env);
    }
    let mut tables: Vec<(usize, Option<Table>)> = Vec::new();
    for &n in &a.drones {
        let t = match &a.published {
            Some(dir) => {
                if !dir.is_dir() {
                    return Err(Failure::Input(format!(
                        "--published {}: not a folder (expected SAREnv's results folder)",
                        dir.display()
                    )));
                }
                published::read(dir, n, a.budget).map_err(Failure::Input)?
            }
            None => None,
        };
        tables.push((n, t));
    }
    claim_out(&a.out, a.force)?;

    let jobs: Vec<(usize, usize, Planner)> = (0..envs.len())
        .flat_map(|e| {
            let planners = &planners;
            a.drones
                .iter()
                .flat_map(move |&n| planners.iter().map(move |&p| (e, n, p)))
        })
        .collect();
    let seeds: Vec<u64> = (0..a.victim_seeds).map(|k| a.seed + k).collect();
    let bar = std::io::stderr().is_terminal().then(|| {
        let b = ProgressBar::new(jobs.len() as u64);
        b.set_style(
            ProgressStyle::with_template(
                "{bar:30} {pos}/{len} plans, {elapsed} elapsed, ETA {eta}",
            )
            .expect("valid template"),
        );
        b
    });
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(a.jobs.unwrap_or(0))
        .build()
        .map_err(|e| Failure::Internal(e.to_string()))?;
    let results: Vec<Evaluation> = pool.install(|| {
        jobs.par_iter()
            .map(|&(e, n, p)| {
                let r = evaluate(&envs[e], p, n, a.budget, a.seed, a.victims, &seeds);
                if let Some(b) = &bar {
                    b.inc(1);
                }
                r
            })
            .collect()
    });
    if let Some(b) = &bar {
        b.finish_and_clear();
    }
    let env_of = |name: &str| envs.iter().find(|e| e.name == name).expect("evaluated env");

    // Build everything in a staging directory, then move it into place.
    let stage = staging(&a.out);
    let _ = std::fs::remove_dir_all(&stage);
    let written = (|| -> Result<(), Failure> {
        let rows: Vec<CsvRow> = results
            .iter()
            .map(|r| CsvRow::of(env_of(&r.dataset), r))
            .collect();
        write_atomic(&stage.join("sarenv.csv"), &csv_bytes(&rows))?;
        let md = markdown(&a, size, &results, &tables, &seeds);
        write_atomic(&stage.join("sarenv.md"), md.as_bytes())?;
        for r in &results {
            let dir = stage.join(&r.dataset).join(r.planner.name());
            let file = if a.drones.len() == 1 {
                "paths.geojson".to_string()
            } else {
                format!("paths_n{}.geojson", r.n)
            };
            let fc = feature_collection(&r.paths, &r.dataset, r.planner.name());
            write_atomic(&dir.join(file), &json_bytes(&fc))?;
        }
        if !a.no_figures {
            let figures: Vec<(&Environment, usize)> = envs
                .iter()
                .flat_map(|e| a.drones.iter().map(move |&n| (e, n)))
                .collect();
            let drawn: Vec<Result<(PathBuf, Vec<u8>), Failure>> = pool.install(|| {
                figures
                    .par_iter()
                    .map(|&(env, n)| {
                        let evals: Vec<&Evaluation> = results
                            .iter()
                            .filter(|r| r.dataset == env.name && r.n == n)
                            .collect();
                        let file = if a.drones.len() == 1 {
                            "figure.png".to_string()
                        } else {
                            format!("figure_n{n}.png")
                        };
                        let png = swarmsearch::report::sarenv_fig::figure(env, &evals)
                            .map_err(|e| Failure::Internal(format!("{}: figure: {e}", env.name)))?;
                        Ok((stage.join(&env.name).join(file), png))
                    })
                    .collect()
            });
            for d in drawn {
                let (path, png) = d?;
                write_atomic(&path, &png)?;
            }
        }
        let manifest = serde_json::json!({
            "kind": "sarenv",
            "datasets": envs.iter().map(|e| &e.name).collect::<Vec<_>>(),
            "size": size.name(),
            "drones": a.drones,
            "budget_m": a.budget,
            "planners": planners.iter().map(|p| p.name()).collect::<Vec<_>>(),
            "victims": a.victims,
            "seed": a.seed,
            "victim_seeds": seeds,
            "mask": a.mask,
        });
        write_atomic(&stage.join("manifest.json"), &json_bytes(&manifest))?;
        publish(&stage, &a.out, a.force)?;
        Ok(())
    })();
    if written.is_err() {
        let _ = std::fs::remove_dir_all(&stage);
    }
    written?;
    println!(
        "wrote {} ({} datasets x {} planners x {} team sizes, {:.2} s)",
        a.out.join("sarenv.md").display(),
        envs.len(),
        planners.len(),
        a.drones.len(),
        start.elapsed().as_secs_f64()
    );
    Ok(())
}

/// `sarenv.md`: per team size, every dataset and planner, ours beside the published values.
fn markdown(
    a: &SarenvArgs,
    size: Size,
    results: &[Evaluation],
    tables: &[(usize, Option<Table>)],
    seeds: &[u64],
) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "# SAREnv: {} environments, budget {} m\n\nScored by SAREnv's rules (docs/SARENV.md). \
         Victims: {} people drawn from each heatmap, victim seeds {:?}; found % is their mean \
         ± a 95% interval. Ceiling: the sum of the most probable bins the budget can see. \
         Published: SAREnv's own table{}.\n",
        size.name(),
        a.budget,
        a.victims,
        seeds,
        if a.published.is_some() {
            " (Δ = ours / published - 1)"
        } else {
            " (not given: --published)"
        }
    );
    for (n, table) in tables {
        let _ = writeln!(s, "## {n} UAV{}\n", if *n == 1 { "" } else { "s" });
        let _ = writeln!(
            s,
            "| Dataset | Algorithm | Likelihood | pub. | Δ | Time-disc. | pub. | Δ | Area km² | pub. | Δ | Victims % | Path km | / ceiling |"
        );
        let _ = writeln!(
            s,
            "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"
        );
        for r in results.iter().filter(|r| r.n == *n) {
            let p = table
                .as_ref()
                .and_then(|t| published_for(t, r, size.name()));
            let cell = |ours: f64, theirs: Option<f64>, prec: usize| match theirs {
                Some(t) => format!("{ours:.prec$} | {t:.prec$} | {:+.2}%", rel_pct(ours, t)),
                None => format!("{ours:.prec$} | | "),
            };
            let sc = &r.scores;
            let _ = writeln!(
                s,
                "| {} | {} | {} | {} | {} | {:.1} ± {:.1} | {:.2} | {:.3} |",
                r.dataset,
                r.planner.name(),
                cell(sc.likelihood, p.map(|p| p.likelihood), 4),
                cell(sc.time_discounted, p.map(|p| p.time_discounted), 5),
                cell(sc.area_km2, p.map(|p| p.area_km2), 3),
                sc.victims_found_pct,
                ci95(&r.victims_by_seed),
                sc.path_km,
                if r.ceiling > 0.0 {
                    sc.likelihood / r.ceiling
                } else {
                    0.0
                }
            );
        }
        let _ = writeln!(s);
    }
    s
}
