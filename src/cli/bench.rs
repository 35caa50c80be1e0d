//! `swarmsearch bench`: the benchmark suite (`docs/BENCHMARK.md`) in one command.

use super::batch::{Bar, methods, shard};
use super::{Failure, load};
use clap::Args;
use std::path::{Path, PathBuf};
use std::time::Instant;
use swarmsearch::bench::{self, Leaderboard};
use swarmsearch::experiment::batch::run_batch_with;
use swarmsearch::experiment::files::{Manifest, PartialBatch};
use swarmsearch::experiment::{BatchSpec, Shard};
use swarmsearch::scenario::Override;

/// Arguments of `bench`.
#[derive(Args, Debug)]
pub struct BenchArgs {
    /// Worlds per base seed.
    #[arg(long, default_value_t = bench::RUNS_PER_SEED)]
    pub runs: u32,
    /// Base seeds, comma separated (default: the suite's reporting seeds, 101,202,303,404,505).
    #[arg(long, value_delimiter = ',')]
    pub seeds: Vec<u64>,
    /// Scenarios of the suite to run, comma separated (default: all), e.g. pd50,short.
    #[arg(long, value_delimiter = ',')]
    pub scenarios: Vec<String>,
    /// Methods, comma separated (default: every built-in planner with its prior).
    #[arg(long, value_delimiter = ',')]
    pub methods: Vec<String>,
    /// Worker threads (default: the number of cores).
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Run only worlds i with i mod N == I-1 of every batch (default: SLURM_ARRAY_TASK_ID /
    /// SLURM_ARRAY_TASK_COUNT); then `bench --table-only` over the same --out.
    #[arg(long, value_name = "I/N")]
    pub shard: Option<String>,
    /// Override a field of every scenario: PATH=VALUE (repeatable).
    #[arg(long = "set", value_name = "PATH=VALUE")]
    pub sets: Vec<String>,
    /// Output directory: one batch directory per scenario and seed, and the table
    /// (bench.md, bench.csv, bench.json).
    #[arg(long, default_value = "results/bench")]
    pub out: PathBuf,
    /// Run again the batches whose directories exist (by default they are kept and reused).
    #[arg(long)]
    pub force: bool,
    /// Only make the table from the batch directories under --out (after sharded runs).
    #[arg(long)]
    pub table_only: bool,
}

/// `bench`.
pub fn bench(a: BenchArgs) -> Result<(), Failure> {
    if a.table_only {
        return table(&a.out);
    }
    let start = Instant::now();
    let seeds = if a.seeds.is_empty() {
        bench::REPORT_SEEDS.to_vec()
    } else {
        a.seeds.clone()
    };
    let scenarios: Vec<String> = if a.scenarios.is_empty() {
        bench::SCENARIOS.iter().map(|s| s.to_string()).collect()
    } else {
        a.scenarios
            .iter()
            .map(|s| {
                let full = if s.starts_with("bench/") {
                    s.clone()
                } else {
                    format!("bench/{s}")
                };
                if bench::SCENARIOS.contains(&full.as_str()) {
                    Ok(full)
                } else {
                    Err(Failure::Input(format!(
                        "--scenarios: {s:?} is not a suite scenario; the suite's are {}",
                        bench::SCENARIOS
                            .iter()
                            .map(|n| n.trim_start_matches("bench/"))
                            .collect::<Vec<_>>()
                            .join(", ")
                    )))
                }
            })
            .collect::<Result<_, _>>()?
    };
    let method_names: Vec<String> = if a.methods.is_empty() {
        bench::METHODS.iter().map(|s| s.to_string()).collect()
    } else {
        a.methods.clone()
    };
    if a.runs == 0 {
        return Err(Failure::Input("--runs must be at least 1".into()));
    }
    let jobs = a
        .jobs
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    if jobs == 0 {
        return Err(Failure::Input("--jobs must be at least 1".into()));
    }
    let shard: Option<Shard> = shard(&a.shard)?;
    // Every scenario is loaded and checked before anything runs.
    let mut loaded = Vec::new();
    for name in &scenarios {
        let s = load(Path::new(name), &Override::sets(&a.sets)?)?;
        let ms = methods(&method_names, &method_names[0], &s.planner)?;
        loaded.push((name.clone(), s, ms));
    }
    let batches = loaded.len() * seeds.len();
    let mut done = 0;
    for (name, scenario, ms) in &loaded {
        for &seed in &seeds {
            done += 1;
            let dir = bench::batch_dir(&a.out, name, seed, shard.map(|s| (s.index, s.count)));
            if dir.join("runs.csv").exists() && !a.force {
                eprintln!(
                    "[{done}/{batches}] {name} seed {seed}: {} exists, kept (--force runs it again)",
                    dir.display()
                );
                continue;
            }
            let spec = BatchSpec {
                scenario: scenario.clone(),
                methods: ms.clone(),
                runs: a.runs,
                seeds: vec![seed],
                shard,
                jobs,
                steps: false,
                example: false,
            };
            let manifest = Manifest::new(&spec, ms[0].name().to_string());
            let t = Instant::now();
            let partial = PartialBatch::create(&dir, &spec, &manifest)?;
            let bar = Bar::new((manifest.worlds.len() * ms.len()) as u64, &manifest.methods);
            let results = run_batch_with(&spec, &bar, &|w, m| partial.is_done(w, m), &partial)
                .map_err(|e| Failure::Input(format!("{name} seed {seed}: {e}")))?;
            bar.finish();
            let n = results.len();
            partial.finish(&dir, results, &manifest, true)?;
            eprintln!(
                "[{done}/{batches}] {name} seed {seed}: {n} runs in {:.1} s, {}",
                t.elapsed().as_secs_f64(),
                dir.display()
            );
        }
    }
    eprintln!(
        "suite v{}: {batches} batches in {:.1} s on {jobs} threads",
        bench::SUITE_VERSION,
        start.elapsed().as_secs_f64()
    );
    if shard.is_some() {
        println!(
            "shard done; once every shard is, make the table with `swarmsearch bench --table-only --out {}`",
            a.out.display()
        );
        return Ok(());
    }
    table(&a.out)
}

/// The leaderboard of every batch under `out`, printed and written.
fn table(out: &Path) -> Result<(), Failure> {
    let rows = bench::read_rows(out).map_err(|e| Failure::Input(e.to_string()))?;
    let lb: Leaderboard = bench::leaderboard(&rows);
    let md = lb.markdown();
    swarmsearch::output::write_atomic(&out.join("bench.md"), md.as_bytes())?;
    swarmsearch::output::write_atomic(&out.join("bench.csv"), &lb.csv())?;
    swarmsearch::output::write_atomic(
        &out.join("bench.json"),
        &swarmsearch::output::json_bytes(&lb),
    )?;
    print!("{md}");
    println!(
        "wrote {}, bench.csv and bench.json",
        out.join("bench.md").display()
    );
    Ok(())
}
