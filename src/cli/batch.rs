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
use swarmsearch::experiment::{BatchSpec, Progress, RunRow, Shard};
use swarmsearch::methods::Method;

/// Options shared by `batch` and `sweep`.
#[derive(Args, Debug, Clone)]
pub struct BatchArgs {
    /// Scenario file (RON), or the name of an embedded one (paper, small, swarm8, large,
    /// swarm64).
    pub scenario: PathBuf,
    /// Number of worlds.
    #[arg(long, default_value_t = 30)]
    pub runs: u32,
    /// Methods, comma separated; each is compared with --baseline. A method is a prior
    /// (mtpm, tpm, mtpm_axis, uniform), flown by the scenario's planner (--planner), or
    /// prior+planner (uniform+lawnmower, mtpm+tour; planners: aco_apf, random, lawnmower,
    /// greedy, tour).
    #[arg(long, value_delimiter = ',', default_value = "mtpm,tpm")]
    pub methods: Vec<String>,
    /// The method the others are compared with (named as in --methods).
    #[arg(long, default_value = "tpm")]
    pub baseline: String,
    /// The planner of the methods named by their prior alone (default: the scenario's,
    /// aco_apf unless it says otherwise).
    #[arg(long)]
    pub planner: Option<String>,
    /// Base seed (default: the scenario's); world i's seed derives from (seed, i) alone.
    #[arg(long)]
    pub seed: Option<u64>,
    /// Worker threads (default: the number of cores).
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Run only worlds i with i mod N == I-1 (default: SLURM_ARRAY_TASK_ID / SLURM_ARRAY_TASK_COUNT).
    #[arg(long, value_name = "I/N")]
    pub shard: Option<String>,
    /// Override a field: PATH=VALUE (repeatable).
    #[arg(long = "set", value_name = "PATH=VALUE")]
    pub sets: Vec<String>,
    /// Output directory (default: results/<scenario>-batch/).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Also write every run's per-step series (steps.csv, long format).
    #[arg(long)]
    pub steps: bool,
    /// Replace an existing output directory (and discard an interrupted batch's runs).
    #[arg(long)]
    pub force: bool,
    /// Finish an interrupted batch: run only the runs it lacks (same arguments required).
    #[arg(long, conflicts_with = "force")]
    pub resume: bool,
    /// Do not draw the figures and report.html.
    #[arg(long)]
    pub no_report: bool,
}

/// Arguments of `sweep`.
#[derive(Args, Debug)]
pub struct SweepArgs {
    #[command(flatten)]
    pub batch: BatchArgs,
    /// PATH=V1,V2,... (repeatable): every combination is run.
    #[arg(long, required = true)]
    pub vary: Vec<String>,
}

/// Arguments of `merge`.
#[derive(Args, Debug)]
pub struct MergeArgs {
    /// Output directory.
    #[arg(long)]
    pub out: PathBuf,
    /// Replace an existing output directory.
    #[arg(long)]
    pub force: bool,
    /// Shard directories written by `batch --shard`.
    #[arg(required = true)]
    pub shards: Vec<PathBuf>,
}

pub(super) struct Bar {
    bar: Option<ProgressBar>,
    total: u64,
    state: Mutex<(u64, f64, f64, Instant)>,
}

impl Bar {
    pub(super) fn new(total: u64) -> Self {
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
            state: Mutex::new((0, 0.0, 0.0, Instant::now())),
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
        s.0 += 1;
        s.1 += f64::from(row.captured);
        s.2 += row.coverage;
        let msg = format!(
            "mean captured {:.2}, coverage {:.1}%",
            s.1 / s.0 as f64,
            100.0 * s.2 / s.0 as f64
        );
        match &self.bar {
            Some(b) => {
                b.set_position(s.0);
                b.set_message(msg);
            }
            None => {
                let step = (self.total / 10).max(1);
                if s.0.is_multiple_of(step) || s.0 == self.total {
                    eprintln!(
                        "[{:>6.1}s] {}/{} runs done, {msg}",
                        s.3.elapsed().as_secs_f64(),
                        s.0,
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

fn spec(a: &BatchArgs) -> Result<(BatchSpec, Manifest), Failure> {
    let mut sets = a.sets.clone();
    if let Some(p) = &a.planner {
        sets.push(format!("planner={p}"));
    }
    let scenario = load(&a.scenario, &sets)?;
    let methods = methods(&a.methods, &a.baseline, &scenario.planner)?;
    let baseline = Method::parse(&a.baseline, &scenario.planner)
        .map_err(Failure::Input)?
        .name()
        .to_string();
    let seed = a.seed.unwrap_or(scenario.seed);
    let shard = shard(&a.shard)?;
    let jobs = a
        .jobs
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    if jobs == 0 {
        return Err(Failure::Input("--jobs must be at least 1".into()));
    }
    if a.runs == 0 {
        return Err(Failure::Input("--runs must be at least 1".into()));
    }
    let worlds: Vec<u32> = (0..a.runs)
        .filter(|w| shard.is_none_or(|s| s.owns(*w)))
        .collect();
    let manifest = Manifest {
        version: env!("CARGO_PKG_VERSION").into(),
        command: std::env::args().collect(),
        scenario: scenario.clone(),
        methods: methods.iter().map(|m| m.name().to_string()).collect(),
        baseline,
        runs: a.runs,
        seed,
        shard,
        world_seeds: worlds
            .iter()
            .map(|w| swarmsearch::seeds::world_seed(seed, u64::from(*w)))
            .collect(),
        worlds,
    };
    let spec = BatchSpec {
        scenario,
        methods,
        runs: a.runs,
        seed,
        shard,
        jobs,
        steps: a.steps,
        example: true,
    };
    Ok((spec, manifest))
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
    run_and_write(&spec, &manifest, &dir, a.force, a.resume)?;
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
) -> Result<(), Failure> {
    let resume_err = |e: ResumeError| Failure::Input(e.to_string());
    if dir.exists() {
        if resume {
            // Finished already (perhaps killed after its last rename): nothing to run.
            check_finished(dir, manifest, spec.steps).map_err(resume_err)?;
            remove_partial_files(dir);
            println!("{}: the batch is complete already", dir.display());
            return Ok(());
        }
        if !force {
            return Err(Failure::Input(format!(
                "{}: exists already; use --force to replace it, or --out elsewhere",
                dir.display()
            )));
        }
    }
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
    let bar = Bar::new(total.saturating_sub(partial.done.len()) as u64);
    let results = run_batch_with(spec, &bar, &|w, m| partial.is_done(w, m), &partial)
        .map_err(|e| Failure::Input(format!("{}: {e}", manifest.scenario.name)))?;
    bar.finish();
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
        baseline: "tpm".into(),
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
    };
    let (mut spec, manifest) = spec(&a)?;
    spec.shard = None;
    println!(
        "swarmsearch: the paper's comparison (scenarios/paper.ron, {runs} worlds, mtpm vs tpm)"
    );
    run_and_write(&spec, &manifest, Path::new("results/paper"), true, false)?;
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
    if a.batch.resume {
        return Err(Failure::Input(
            "--resume is for `batch`; a sweep is rerun whole".into(),
        ));
    }
    let (spec, manifest) = spec(&a.batch)?;
    let dir = default_out(&a.batch, &spec.scenario.name, "sweep");
    if dir.exists() && !a.batch.force {
        return Err(Failure::Input(format!(
            "{}: exists already; use --force to replace it",
            dir.display()
        )));
    }
    let combos = swarmsearch::experiment::sweep::combinations(&varies).len();
    let bar = Bar::new((combos * manifest.worlds.len() * spec.methods.len()) as u64);
    let points = run_sweep(&spec, &a.batch.scenario, &varies, &manifest.baseline, &bar)
        .map_err(|e| Failure::Input(e.to_string()))?;
    bar.finish();
    swarmsearch::output::write_atomic(&dir.join("sweep.csv"), &sweep_csv(&varies, &points))?;
    swarmsearch::output::write_atomic(
        &dir.join("manifest.json"),
        &swarmsearch::output::json_bytes(&manifest),
    )?;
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
                    "  vs {}: captured {:+.2} (p = {:.3}), coverage {:+.2} pts (p = {:.3})",
                    manifest.baseline,
                    c["captured"].mean_diff,
                    c["captured"].p_value,
                    100.0 * c["coverage"].mean_diff,
                    c["coverage"].p_value
                );
            }
            println!();
        }
    }
    println!("wrote {}", dir.join("sweep.csv").display());
    Ok(())
}

/// `merge`.
pub fn merge(a: MergeArgs) -> Result<(), Failure> {
    if a.out.exists() && !a.force {
        return Err(Failure::Input(format!(
            "{}: exists already; use --force to replace it",
            a.out.display()
        )));
    }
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
