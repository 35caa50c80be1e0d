//! `swarmsearch batch`, `sweep`, `merge` and the default paper command.

use super::{Failure, load};
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::Instant;
use swarmsearch::experiment::aggregate::table;
use swarmsearch::experiment::batch::run_batch_with;
use swarmsearch::experiment::files::{
    Manifest, PartialBatch, ResumeError, check_finished, partial_dir, remove_partial_files,
};
use swarmsearch::experiment::sweep::{Vary, run_sweep, sweep_csv};
use swarmsearch::experiment::{BatchError, BatchSpec, Progress, RunRow, Shard};
use swarmsearch::methods::Method;
use swarmsearch::scenario::Override;

/// Arguments of `batch` (and, filled in from theirs, of `sweep` and the default command).
#[derive(Args, Debug, Clone)]
pub struct BatchArgs {
    /// Scenario file (RON), or the name of an embedded one: paper, small, swarm8, large, swarm64,
    /// or the benchmark suite's bench/pd50, bench/stale, bench/noprior, bench/drift, bench/evasive,
    /// bench/comm100, bench/short, bench/crowd, bench/narrow, bench/combined.
    pub scenario: PathBuf,
    /// Worlds per base seed of --seed (with one seed, the number of worlds).
    #[arg(long, default_value_t = 30)]
    pub runs: u32,
    /// Methods, comma separated; each is compared with --baseline. A method is a prior
    /// (mtpm, tpm, mtpm_axis, uniform), flown by the scenario's planner (--planner), or
    /// prior+planner (uniform+lawnmower, mtpm+tour; planners: aco_apf, random, lawnmower,
    /// greedy, tour).
    #[arg(long, value_delimiter = ',', default_value = "mtpm,tpm")]
    pub methods: Vec<String>,
    /// The method the others are compared with: one of --methods, named as there (default:
    /// tpm when listed, else the last of --methods).
    #[arg(long)]
    pub baseline: Option<String>,
    /// The planner of the methods named by their prior alone: aco_apf, random, lawnmower,
    /// greedy or tour (default: the scenario's `planner`, aco_apf unless it says otherwise;
    /// `external`, a host app's own planner, is not flown here).
    #[arg(long)]
    pub planner: Option<String>,
    /// Base seed, or several comma separated (11,4242,31337) pooled into one paired batch of
    /// --runs worlds each: world i is world i mod runs of seed number i / runs, its seed derived
    /// from (that seed, i mod runs) alone, so each seed's worlds are those of a batch of it
    /// alone (default: the scenario's seed).
    #[arg(long, value_name = "SEED[,SEED...]", allow_hyphen_values = true)]
    pub seed: Option<String>,
    /// Worker threads (default: the number of cores).
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Run only worlds i with i mod N == I-1 (default: SLURM_ARRAY_TASK_ID / SLURM_ARRAY_TASK_COUNT).
    #[arg(long, value_name = "I/N")]
    pub shard: Option<String>,
    /// Override a field: PATH=VALUE (repeatable).
    #[arg(long = "set", value_name = "PATH=VALUE")]
    pub sets: Vec<String>,
    /// Output directory, new or empty (default: results/<scenario>-batch/; a shard adds
    /// -shardIofN).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Also write every run's per-step series (steps.csv, long format).
    #[arg(long)]
    pub steps: bool,
    /// Replace an earlier swarmsearch output at --out (and discard an interrupted batch's runs).
    #[arg(long)]
    pub force: bool,
    /// Finish an interrupted batch: run only the runs it lacks (same arguments required).
    #[arg(long, conflicts_with = "force")]
    pub resume: bool,
    /// Do not draw the figures and report.html.
    #[arg(long)]
    pub no_report: bool,
    /// Ignore SLURM_ARRAY_TASK_ID (a sweep and the default command are never sharded).
    #[arg(skip)]
    pub unsharded: bool,
}

/// Arguments of `sweep`: a batch's, less those that do not apply to it (a sweep is run whole,
/// writes sweep.csv and draws no report).
#[derive(Args, Debug)]
pub struct SweepArgs {
    /// Scenario file (RON), or the name of an embedded one (paper, small, swarm8).
    pub scenario: PathBuf,
    /// Worlds of each combination per base seed of --seed (with one seed, the number of
    /// worlds).
    #[arg(long, default_value_t = 30)]
    pub runs: u32,
    /// Methods, comma separated, as `batch --methods` takes them; each is compared with
    /// --baseline.
    #[arg(long, value_delimiter = ',', default_value = "mtpm,tpm")]
    pub methods: Vec<String>,
    /// The method the others are compared with: one of --methods, named as there (default:
    /// tpm when listed, else the last of --methods).
    #[arg(long)]
    pub baseline: Option<String>,
    /// The planner of the methods named by their prior alone (default: the scenario's).
    #[arg(long)]
    pub planner: Option<String>,
    /// Base seed, or several comma separated, pooled as `batch --seed` pools them (default: the
    /// scenario's); every combination flies the same worlds.
    #[arg(long, value_name = "SEED[,SEED...]", allow_hyphen_values = true)]
    pub seed: Option<String>,
    /// Worker threads (default: the number of cores).
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Override a field of every combination: PATH=VALUE (repeatable).
    #[arg(long = "set", value_name = "PATH=VALUE")]
    pub sets: Vec<String>,
    /// PATH=V1,V2,... (repeatable): every combination is run.
    #[arg(long, required = true)]
    pub vary: Vec<String>,
    /// Output directory, new or empty (default: results/<scenario>-sweep/).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Replace an earlier swarmsearch output at --out.
    #[arg(long)]
    pub force: bool,
}

impl SweepArgs {
    /// The batch each combination runs.
    fn batch(&self) -> BatchArgs {
        BatchArgs {
            scenario: self.scenario.clone(),
            runs: self.runs,
            methods: self.methods.clone(),
            baseline: self.baseline.clone(),
            planner: self.planner.clone(),
            seed: self.seed.clone(),
            jobs: self.jobs,
            shard: None,
            sets: self.sets.clone(),
            out: self.out.clone(),
            steps: false,
            force: self.force,
            resume: false,
            no_report: true,
            unsharded: true,
        }
    }
}

/// Arguments of `merge`.
#[derive(Args, Debug)]
pub struct MergeArgs {
    /// Output directory, new or empty.
    #[arg(long)]
    pub out: PathBuf,
    /// Replace an earlier swarmsearch output at --out.
    #[arg(long)]
    pub force: bool,
    /// Shard directories written by `batch --shard`.
    #[arg(required = true)]
    pub shards: Vec<PathBuf>,
}

/// The batch's progress: runs done, and each method's running means.
pub(super) struct Bar {
    bar: Option<ProgressBar>,
    total: u64,
    state: Mutex<BarState>,
}

struct BarState {
    done: u64,
    /// Per method, in the order of the method list: (name, runs, captured, coverage).
    methods: Vec<(String, u64, f64, f64)>,
    start: Instant,
}

impl BarState {
    /// "mtpm captured 4.30, coverage 25.5%; tpm captured 5.13, coverage 30.4%".
    fn message(&self) -> String {
        self.methods
            .iter()
            .filter(|m| m.1 > 0)
            .map(|(name, n, cap, cov)| {
                let n = *n as f64;
                format!(
                    "{name} captured {:.2}, coverage {:.1}%",
                    cap / n,
                    100.0 * cov / n
                )
            })
            .collect::<Vec<_>>()
            .join("; ")
    }
}

impl Bar {
    pub(super) fn new(total: u64, methods: &[String]) -> Self {
        let bar = std::io::stderr().is_terminal().then(|| {
            let b = ProgressBar::new(total);
            b.set_style(
                ProgressStyle::with_template(
                    "{bar:30} {pos}/{len} runs, {elapsed} elapsed, ETA {eta} {msg}",
                )
                .expect("valid template"),
            );
            b
        });
        Self {
            bar,
            total,
            state: Mutex::new(BarState {
                done: 0,
                methods: methods.iter().map(|m| (m.clone(), 0, 0.0, 0.0)).collect(),
                start: Instant::now(),
            }),
        }
    }
    pub(super) fn finish(&self) {
        if let Some(b) = &self.bar {
            b.finish_and_clear();
        }
    }
}

impl Progress for Bar {
    fn done(&self, row: &RunRow) {
        let mut s = self.state.lock().unwrap_or_else(|e| e.into_inner());
        s.done += 1;
        let at = match s.methods.iter().position(|m| m.0 == row.method) {
            Some(i) => i,
            None => {
                s.methods.push((row.method.clone(), 0, 0.0, 0.0));
                s.methods.len() - 1
            }
        };
        let m = &mut s.methods[at];
        m.1 += 1;
        m.2 += f64::from(row.captured);
        m.3 += row.coverage;
        let msg = s.message();
        match &self.bar {
            Some(b) => {
                b.set_position(s.done);
                b.set_message(msg);
            }
            None => {
                let step = (self.total / 10).max(1);
                if s.done.is_multiple_of(step) || s.done == self.total {
                    eprintln!(
                        "[{:>6.1}s] {}/{} runs done, {msg}",
                        s.start.elapsed().as_secs_f64(),
                        s.done,
                        self.total
                    );
                }
            }
        }
    }
}

/// The methods of `--methods`: each `prior` (flown by the scenario's planner, `--planner`) or
/// `prior+planner`, duplicates dropped; the baseline must name a method the same way.
pub(super) fn methods(
    names: &[String],
    baseline: &str,
    planner: &str,
) -> Result<Vec<Method>, Failure> {
    let mut out: Vec<Method> = Vec::new();
    for n in names {
        super::names::check_method("--methods", n)?;
        let m = Method::parse(n, planner).map_err(|e| Failure::Input(format!("--methods: {e}")))?;
        check_runnable(&m, "--methods")?;
        if !out.iter().any(|x| x.name() == m.name()) {
            out.push(m);
        }
    }
    if out.is_empty() {
        return Err(Failure::Input("--methods: give at least one method".into()));
    }
    Method::parse(baseline, planner).map_err(|e| Failure::Input(format!("--baseline: {e}")))?;
    Ok(out)
}

/// The command line has no planner of its own to bring: `external` is for host apps.
pub fn check_runnable(m: &Method, what: &str) -> Result<(), Failure> {
    if m.planner().name() == swarmsearch::planners::EXTERNAL {
        return Err(Failure::Input(format!(
            "{what}: method {:?}: planner \"external\" means the host app adds its own planner \
             (see docs/EMBEDDING.md); the command line flies the built-in ones: {}",
            m.name(),
            swarmsearch::planners::PLANNERS
                .iter()
                .map(|p| p.name())
                .collect::<Vec<_>>()
                .join(", ")
        )));
    }
    Ok(())
}

/// The baseline: the one given, which must be among the methods run (a comparison with a
/// method not run cannot be made, and was silently left out), or tpm when it is run, else the
/// last method. The baseline is named as in --methods (`tpm`, `uniform+lawnmower`) and compared
/// by the method's name.
fn baseline(given: Option<&str>, methods: &[String], planner: &str) -> Result<String, Failure> {
    let name = |b: &str| Method::parse(b, planner).map(|m| m.name().to_string());
    match given.map(str::trim) {
        Some(b) if name(b).is_ok_and(|n| methods.contains(&n)) => {
            Ok(name(b).expect("parsed above"))
        }
        Some(b) => Err(Failure::Input(format!(
            "--baseline {b}: not among --methods ({}); add it to --methods, or compare with one \
             of them",
            methods.join(", ")
        ))),
        None if methods.iter().any(|m| m == "tpm") => Ok("tpm".into()),
        None => Ok(methods.last().cloned().unwrap_or_default()),
    }
}

pub(super) fn shard(arg: &Option<String>) -> Result<Option<Shard>, Failure> {
    if let Some(s) = arg {
        return Shard::parse(s)
            .map(Some)
            .map_err(|e| Failure::Input(format!("--shard: {e}")));
    }
    match (
        std::env::var("SLURM_ARRAY_TASK_ID"),
        std::env::var("SLURM_ARRAY_TASK_COUNT"),
    ) {
        (Ok(id), Ok(count)) => {
            // SLURM numbers array tasks from --array's first index; ours are 1-based.
            let id: u32 = id.parse().map_err(|_| {
                Failure::Input(format!("SLURM_ARRAY_TASK_ID={id:?} is not an integer"))
            })?;
            let min: u32 = std::env::var("SLURM_ARRAY_TASK_MIN")
                .ok()
                .and_then(|m| m.parse().ok())
                .unwrap_or(1);
            Shard::parse(&format!("{}/{count}", id - min + 1))
                .map(Some)
                .map_err(|e| Failure::Input(format!("from SLURM_ARRAY_TASK_ID/COUNT: {e}")))
        }
        _ => Ok(None),
    }
}

/// The base seeds of `--seed`: comma separated non-negative integers, each given once.
pub(super) fn base_seeds(flag: &str, text: &str) -> Result<Vec<u64>, Failure> {
    let bad = |why: String| {
        Failure::Input(format!(
            "{flag} {text}: {why}; give a seed or several separated by commas, e.g. {flag} \
             11,4242,31337"
        ))
    };
    let mut seeds: Vec<u64> = Vec::new();
    for part in text.split(',') {
        let seed: u64 = part.trim().parse().map_err(|_| {
            bad(if part.trim().is_empty() {
                "an empty seed (two commas, or one at an end)".into()
            } else {
                format!(
                    "{:?} is not a seed (an integer from 0 to {})",
                    part.trim(),
                    u64::MAX
                )
            })
        })?;
        if seeds.contains(&seed) {
            return Err(bad(format!(
                "seed {seed} is given twice (its worlds would be flown twice)"
            )));
        }
        seeds.push(seed);
    }
    Ok(seeds)
}

fn spec(a: &BatchArgs) -> Result<(BatchSpec, Manifest), Failure> {
    let mut overrides = Override::sets(&a.sets)?;
    if let Some(p) = &a.planner {
        super::names::check_planner("--planner", p)?;
        overrides.push(Override::flag("--planner", "planner", p));
    }
    let scenario = load(&a.scenario, &overrides)?;
    let methods = methods(
        &a.methods,
        a.baseline.as_deref().unwrap_or("tpm"),
        &scenario.planner,
    )?;
    let names: Vec<String> = methods.iter().map(|m| m.name().to_string()).collect();
    let baseline = baseline(a.baseline.as_deref(), &names, &scenario.planner)?;
    let seeds = match &a.seed {
        Some(s) => base_seeds("--seed", s)?,
        None => vec![scenario.seed],
    };
    let shard = if a.unsharded { None } else { shard(&a.shard)? };
    let jobs = a
        .jobs
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    if jobs == 0 {
        return Err(Failure::Input("--jobs must be at least 1".into()));
    }
    if a.runs == 0 {
        return Err(Failure::Input("--runs must be at least 1".into()));
    }
    let total = u64::from(a.runs) * seeds.len() as u64;
    if total > u64::from(u32::MAX) {
        return Err(Failure::Input(format!(
            "--runs {} with {} base seeds is {total} worlds: at most {} in one batch",
            a.runs,
            seeds.len(),
            u32::MAX
        )));
    }
    let spec = BatchSpec {
        scenario,
        methods,
        runs: a.runs,
        seeds,
        shard,
        jobs,
        steps: a.steps,
        example: true,
    };
    if let (Some(s), None) = (shard, spec.worlds().next()) {
        return Err(Failure::Input(format!(
            "shard {}/{} has no world of the batch's {total} worlds (shard I runs the worlds i \
             with i mod N = I - 1): use at most {total} shards",
            s.index, s.count
        )));
    }
    let manifest = Manifest::new(&spec, baseline);
    Ok((spec, manifest))
}

/// Run the batch into its staging directory `partial`, the bar showing its progress. A failure
/// another try would repeat (a world the generator cannot make, no worker threads) removes the
/// staging directory, so that a failed batch leaves nothing behind; one writing a run's files
/// (a full disk) keeps it, its finished runs to be finished as `again` says.
pub(super) fn run_staged(
    spec: &BatchSpec,
    bar: &Bar,
    partial: PartialBatch,
    what: &str,
    again: &str,
) -> Result<(PartialBatch, Vec<swarmsearch::experiment::batch::RunResult>), Failure> {
    let result = run_batch_with(spec, bar, &|w, m| partial.is_done(w, m), &partial);
    bar.finish();
    match result {
        Ok(results) => Ok((partial, results)),
        Err(e @ BatchError::Output(_)) => Err(Failure::Input(format!(
            "{what}: {e}; the finished runs are kept in {}: {again}",
            partial.stage().display()
        ))),
        Err(e) => {
            partial.discard();
            Err(Failure::Input(format!("{what}: {e}")))
        }
    }
}

fn default_out(a: &BatchArgs, name: &str, suffix: &str) -> PathBuf {
    a.out
        .clone()
        .unwrap_or_else(|| PathBuf::from("results").join(format!("{name}-{suffix}")))
}

/// `batch`.
pub fn batch(a: BatchArgs) -> Result<(), Failure> {
    let (spec, manifest) = spec(&a)?;
    let mut dir = default_out(&a, &spec.scenario.name, "batch");
    if let (None, Some(s)) = (&a.out, spec.shard) {
        dir = PathBuf::from(format!("{}-shard{}of{}", dir.display(), s.index, s.count));
    }
    run_and_write(&spec, &manifest, &dir, a.force, a.resume, true)?;
    if !a.no_report {
        super::report(&dir)?;
    }
    Ok(())
}

fn run_and_write(
    spec: &BatchSpec,
    manifest: &Manifest,
    dir: &Path,
    force: bool,
    resume: bool,
    interruptible: bool,
) -> Result<(), Failure> {
    let resume_err = |e: ResumeError| Failure::Input(e.to_string());
    let at = swarmsearch::output::OutDir::of(dir);
    if resume && matches!(at, swarmsearch::output::OutDir::Ours(_)) {
        // Finished already (perhaps killed after its last rename): nothing to run.
        check_finished(dir, manifest, spec.steps).map_err(resume_err)?;
        remove_partial_files(dir);
        println!("{}: the batch is complete already", dir.display());
        return Ok(());
    }
    super::claim_out(dir, force)?;
    let stage = partial_dir(dir);
    let partial = if resume {
        match PartialBatch::resume(dir, spec, manifest).map_err(resume_err)? {
            Some(p) => {
                eprintln!(
                    "resuming {}: {} run(s) done, running the rest",
                    dir.display(),
                    p.done.len()
                );
                p
            }
            None => {
                eprintln!(
                    "{}: no interrupted batch to resume; starting it",
                    dir.display()
                );
                PartialBatch::create(dir, spec, manifest)?
            }
        }
    } else {
        if stage.join("resume.json").exists() && !force {
            return Err(Failure::Input(format!(
                "{}: an interrupted batch is there; use --resume to finish it, or --force to \
                 start over",
                stage.display()
            )));
        }
        PartialBatch::create(dir, spec, manifest)?
    };
    let start = Instant::now();
    let total = manifest.worlds.len() * spec.methods.len();
    let bar = Bar::new(
        total.saturating_sub(partial.done.len()) as u64,
        &manifest.methods,
    );
    if interruptible {
        super::interrupt::hint_on_interrupt(format!(
            "the finished runs are kept in {}; `{}` finishes the batch",
            stage.display(),
            super::interrupt::resume_command()
        ));
    }
    let again = format!(
        "`{}` finishes the batch",
        super::interrupt::resume_command()
    );
    let (partial, results) = run_staged(spec, &bar, partial, &manifest.scenario.name, &again)?;
    let ran = results.len();
    let summary = partial.finish(dir, results, manifest, force)?;
    print!("{}", table(&summary));
    println!(
        "wrote {} ({ran} runs in {:.2} s on {} threads)",
        dir.display(),
        start.elapsed().as_secs_f64(),
        spec.jobs
    );
    Ok(())
}

/// The main job: the paper's experiment on the embedded scenario.
pub fn paper() -> Result<(), Failure> {
    // SWARMSEARCH_PAPER_RUNS shortens the main job (the tests use it); the paper's is 30.
    let runs = std::env::var("SWARMSEARCH_PAPER_RUNS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(30);
    let a = BatchArgs {
        scenario: PathBuf::from("paper"),
        runs,
        methods: vec!["mtpm".into(), "tpm".into()],
        baseline: Some("tpm".into()),
        planner: None,
        seed: None,
        jobs: None,
        shard: None,
        sets: vec![],
        out: Some(PathBuf::from("results/paper")),
        steps: false,
        force: true,
        resume: false,
        no_report: false,
        unsharded: true,
    };
    let (spec, manifest) = spec(&a)?;
    // The bare command takes no --out: say what it can do instead.
    let out = Path::new("results/paper");
    if swarmsearch::output::OutDir::of(out) == swarmsearch::output::OutDir::Foreign {
        return Err(Failure::Input(format!(
            "{}: holds files swarmsearch did not write, so the paper's comparison does not \
             replace them; move them away, or write the comparison elsewhere with `swarmsearch \
             batch paper --methods mtpm,tpm --out DIR`",
            out.display()
        )));
    }
    println!(
        "swarmsearch: the paper's comparison (scenarios/paper.ron, {runs} worlds, mtpm vs tpm)"
    );
    run_and_write(
        &spec,
        &manifest,
        Path::new("results/paper"),
        true,
        false,
        false,
    )?;
    super::report(Path::new("results/paper"))
}

/// `sweep`.
pub fn sweep(a: SweepArgs) -> Result<(), Failure> {
    let varies: Vec<Vary> = a
        .vary
        .iter()
        .map(|v| Vary::parse(v))
        .collect::<Result<_, _>>()
        .map_err(Failure::Input)?;
    let batch = a.batch();
    let (spec, manifest) = spec(&batch)?;
    let dir = default_out(&batch, &spec.scenario.name, "sweep");
    super::claim_out(&dir, batch.force)?;
    let combos = swarmsearch::experiment::sweep::combinations(&varies).len();
    let bar = Bar::new(
        (combos * manifest.worlds.len() * spec.methods.len()) as u64,
        &manifest.methods,
    );
    let points = run_sweep(&spec, &batch.scenario, &varies, &manifest.baseline, &bar)
        .map_err(|e| Failure::Input(e.to_string()))?;
    bar.finish();
    let stage = swarmsearch::output::staging(&dir);
    let written = (|| {
        swarmsearch::output::write_atomic(&stage.join("sweep.csv"), &sweep_csv(&varies, &points))?;
        swarmsearch::output::write_atomic(
            &stage.join("manifest.json"),
            &swarmsearch::output::json_bytes(&manifest),
        )?;
        swarmsearch::output::publish(&stage, &dir, batch.force)
    })();
    if written.is_err() {
        let _ = std::fs::remove_dir_all(&stage);
    }
    written?;
    for p in &points {
        println!("{}:", p.settings.join(" "));
        for (m, per) in &p.summary.methods {
            print!(
                "  {m:<10} captured {:.2} coverage {:.1}%",
                per["captured"].mean,
                100.0 * per["coverage"].mean
            );
            if let Some(c) = p.summary.comparisons.get(m) {
                print!(
                    "  vs {}: captured {:+.2} (p {}), coverage {:+.2} pts (p {})",
                    manifest.baseline,
                    c["captured"].mean_diff,
                    p_is(c["captured"].p_value),
                    100.0 * c["coverage"].mean_diff,
                    p_is(c["coverage"].p_value)
                );
            }
            println!();
        }
    }
    println!("wrote {}", dir.join("sweep.csv").display());
    Ok(())
}

/// `= 0.123` or `< 0.001`.
fn p_is(p: f64) -> String {
    let s = swarmsearch::experiment::aggregate::format_p(p);
    if s.starts_with('<') {
        s
    } else {
        format!("= {s}")
    }
}

/// `merge`.
pub fn merge(a: MergeArgs) -> Result<(), Failure> {
    super::claim_out(&a.out, a.force)?;
    let summary = swarmsearch::experiment::merge::merge(&a.shards, &a.out, a.force)
        .map_err(|e| Failure::Input(e.to_string()))?;
    print!("{}", table(&summary));
    println!(
        "merged {} shard(s) into {}",
        a.shards.len(),
        a.out.display()
    );
    Ok(())
}
