//! `swarmsearch bench`: the benchmark suite (`docs/BENCHMARK.md`) in one command.

use super::batch::{Bar, methods, run_staged, shard};
use super::{Failure, load};
use clap::Args;
use std::path::{Path, PathBuf};
use std::time::Instant;
use swarmsearch::bench::{self, Asked, Leaderboard};
use swarmsearch::experiment::files::{Manifest, PartialBatch, ResumeError, check_finished};
use swarmsearch::experiment::{BatchSpec, Shard};
use swarmsearch::scenario::Override;

/// Arguments of `bench`.
#[derive(Args, Debug)]
pub struct BenchArgs {
    /// Worlds per base seed.
    #[arg(long, default_value_t = bench::RUNS_PER_SEED)]
    pub runs: u32,
    /// Base seeds, comma separated (default: the suite's reporting seeds, 101,202,303,404,505).
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true, value_parser = seed_arg)]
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
    /// Do not draw the suite's figures and report.html.
    #[arg(long)]
    pub no_report: bool,
}

/// A seed of `--seeds`, with the message of `run --seed`.
fn seed_arg(text: &str) -> Result<u64, String> {
    super::names::seed("--seeds", text).map_err(|e| match e {
        Failure::Input(m) | Failure::Internal(m) => m,
    })
}

/// `bench`.
pub fn bench(a: BenchArgs) -> Result<(), Failure> {
    if a.table_only {
        // Only what the flags name (a suite run with other seeds is tabulated whole).
        let short = |s: &String| s.trim_start_matches("bench/").to_string();
        // A method as the batches name it (`mtpm+aco_apf` is `mtpm`).
        let named = |m: &String| {
            swarmsearch::methods::Method::parse(m, "aco_apf")
                .map_or_else(|_| m.clone(), |m| m.name().to_string())
        };
        let asked = Asked {
            scenarios: (!a.scenarios.is_empty()).then(|| a.scenarios.iter().map(short).collect()),
            seeds: (!a.seeds.is_empty()).then(|| a.seeds.clone()),
            methods: (!a.methods.is_empty()).then(|| a.methods.iter().map(named).collect()),
        };
        return table(&a.out, &asked, a.no_report);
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
    // Every batch's manifest, and every stored one checked against it, before anything runs:
    // a batch directory is reused only when it is the batch asked for.
    let mut plan = Vec::new();
    for (name, scenario, ms) in &loaded {
        for &seed in &seeds {
            let dir = bench::batch_dir(&a.out, name, seed, shard.map(|s| (s.index, s.count)));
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
            let stored = dir.join("runs.csv").exists() && !a.force;
            if stored {
                check_finished(&dir, &manifest, false).map_err(|e| mismatch(&dir, e))?;
            }
            plan.push((name, seed, dir, spec, manifest, stored));
        }
    }
    let batches = plan.len();
    super::interrupt::hint_on_interrupt(
        "the finished runs of the batch under way are kept; the same command again finishes \
         it and reuses the batches done"
            .into(),
    );
    for (done, (name, seed, dir, spec, manifest, stored)) in plan.into_iter().enumerate() {
        let done = done + 1;
        if stored {
            eprintln!(
                "[{done}/{batches}] {name} seed {seed}: {} is this batch, kept (--force runs it \
                 again)",
                dir.display()
            );
            continue;
        }
        let t = Instant::now();
        let partial = match PartialBatch::resume(&dir, &spec, &manifest) {
            Ok(Some(p)) if !a.force => {
                eprintln!(
                    "[{done}/{batches}] {name} seed {seed}: resuming, {} run(s) done",
                    p.done.len()
                );
                p
            }
            Ok(_) => PartialBatch::create(&dir, &spec, &manifest)?,
            Err(_) if a.force => PartialBatch::create(&dir, &spec, &manifest)?,
            Err(e) => return Err(mismatch(&dir, e)),
        };
        let left = manifest.worlds.len() * spec.methods.len() - partial.done.len();
        let bar = Bar::new(left as u64, &manifest.methods);
        let what = format!("{name} seed {seed}");
        let again = "the same command again finishes it";
        let (partial, results) = run_staged(&spec, &bar, partial, &what, again)?;
        let n = results.len();
        partial.finish(&dir, results, &manifest, true)?;
        eprintln!(
            "[{done}/{batches}] {name} seed {seed}: {n} runs in {:.1} s, {}",
            t.elapsed().as_secs_f64(),
            dir.display()
        );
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
    let names: Vec<String> = loaded
        .iter()
        .flat_map(|(_, _, ms)| ms.iter().map(|m| m.name().to_string()))
        .collect();
    let asked = Asked {
        scenarios: Some(
            scenarios
                .iter()
                .map(|s| s.trim_start_matches("bench/").to_string())
                .collect(),
        ),
        seeds: Some(seeds),
        methods: Some(names),
    };
    table(&a.out, &asked, a.no_report)
}

/// A stored batch that is not the one asked for: what differs, and what to do.
fn mismatch(dir: &Path, e: ResumeError) -> Failure {
    match e {
        ResumeError::Differs { differences, .. } => Failure::Input(format!(
            "{}: a batch made with other arguments is stored there ({}); bench reuses a batch \
             only when it is the one asked for: give the same --runs, --methods and --set, or \
             --force to run it again, or another --out",
            dir.display(),
            differences.join("; ")
        )),
        other => Failure::Input(format!(
            "{}: the stored batch cannot be checked: {other}; --force runs it again",
            dir.display()
        )),
    }
}

/// The leaderboard of the batches under `out` that were asked for, printed and written.
fn table(out: &Path, asked: &Asked, no_report: bool) -> Result<(), Failure> {
    let rows = bench::read_rows(out).map_err(|e| Failure::Input(e.to_string()))?;
    let rows = asked.select(rows);
    if rows.is_empty() {
        return Err(Failure::Input(format!(
            "{}: no runs of {} under it",
            out.display(),
            asked.describe()
        )));
    }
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
    if !no_report {
        let t = Instant::now();
        let spinner = super::progress::Spinner::new("drawing the suite's report");
        let r = swarmsearch::report::suite::write_suite_report(out, asked)
            .map_err(|e| Failure::Input(e.to_string()));
        spinner.finish();
        let r = r?;
        println!(
            "wrote {} ({} figures, {:.1} s)",
            r.html.display(),
            r.figures.len(),
            t.elapsed().as_secs_f64()
        );
    }
    Ok(())
}
