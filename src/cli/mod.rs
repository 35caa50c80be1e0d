//! Command-line parsing and the commands.

mod batch;
mod bench;
mod interrupt;
mod names;
mod progress;
mod run;
mod sarenv;

use clap::{Parser, Subcommand};
use std::path::{Path, PathBuf};
use swarmsearch::scenario::{
    Override, Scenario, ScenarioError, parse_with_overrides, read_scenario_text,
};

/// Exit status for bad input (usage, unreadable or invalid scenario, unwritable output).
pub const EXIT_INPUT: i32 = 2;

/// Multi-UAV cooperative search with the modified target probability map (MTPM).
#[derive(Parser, Debug)]
#[command(
    name = "swarmsearch",
    version,
    about,
    long_about = None,
    after_help = "With no command, `swarmsearch` runs the paper's experiment (30 worlds, mtpm vs \
                  tpm, on the embedded scenarios/paper.ron) into ./results/paper/ with its \
                  report.html, replacing an earlier run of it there (it says so first)."
)]
pub struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Run one mission and write summary.json, steps.csv, tracks.csv and world.json.
    Run(run::RunArgs),
    /// Run N paired worlds for each method and compare them with the baseline.
    Batch(batch::BatchArgs),
    /// Run the batch for every combination of --vary values; writes sweep.csv.
    Sweep(batch::SweepArgs),
    /// Run the benchmark suite (docs/BENCHMARK.md): every suite scenario, every built-in
    /// planner, 5 seeds of 30 worlds; writes one batch per scenario and seed and the table.
    Bench(bench::BenchArgs),
    /// Merge the directories of `batch --shard` runs into one batch.
    Merge(batch::MergeArgs),
    /// Draw the figures and the self-contained report.html of a run, batch or suite directory.
    Report {
        /// A directory written by `run`, `batch`, `merge` or `bench` (a suite directory, or
        /// one of its batches).
        dir: PathBuf,
    },
    /// Run SAREnv's baselines and our planners on SAREnv datasets, scored by SAREnv's rules
    /// (docs/SARENV.md); writes sarenv.csv, sarenv.md and each plan as GeoJSON.
    Sarenv(sarenv::SarenvArgs),
    /// Check a scenario file without running it.
    Validate {
        /// Scenario file (RON), or the name of an embedded one: paper, small, swarm8, large, swarm64,
        /// or the benchmark suite's bench/pd50, bench/stale, bench/noprior, bench/drift, bench/evasive,
        /// bench/comm100, bench/short, bench/crowd, bench/narrow, bench/combined.
        scenario: PathBuf,
        /// Override a field: PATH=VALUE (repeatable), e.g. uavs.count=8.
        #[arg(long = "set", value_name = "PATH=VALUE")]
        sets: Vec<String>,
    },
}

/// Read a scenario from a file, or from the library's embedded copies by name
/// ([`swarmsearch::scenario::BUILTIN`]), and apply the overrides.
pub fn load(path: &Path, overrides: &[Override]) -> Result<Scenario, ScenarioError> {
    parse_with_overrides(&read_scenario_text(path)?, path, overrides)
}

/// `validate`: the file's values, then its world: a generator whose constraints cannot be met
/// for the scenario's seed is reported at `world`, over its source line.
fn validate(path: &Path, sets: &[String]) -> Result<(), Failure> {
    let s = load(path, &Override::sets(sets)?)?;
    if let Err(e) = swarmsearch::world::build_world(&s, s.seed) {
        let text = read_scenario_text(path).ok();
        let problem = swarmsearch::scenario::Problem {
            path: "world".into(),
            message: format!("{e} (seed {})", s.seed),
            position: text
                .as_deref()
                .and_then(|t| swarmsearch::scenario::locate(t, "world")),
        };
        return Err(ScenarioError::Invalid {
            path: path.to_path_buf(),
            problems: vec![problem],
            text,
        }
        .into());
    }
    println!(
        "{}: valid scenario {:?} (method {}, {} UAVs, {} x {} map)",
        path.display(),
        s.name,
        s.method,
        s.uavs.count,
        s.map.width,
        s.map.height
    );
    Ok(())
}

/// Parse the command line and run; returns the exit status.
pub fn main() -> i32 {
    let cli = Cli::parse();
    let result = match cli.command {
        Some(Command::Run(args)) => run::run(args),
        Some(Command::Validate { scenario, sets }) => validate(&scenario, &sets),
        Some(Command::Report { dir }) => report(&dir),
        Some(Command::Batch(a)) => batch::batch(a),
        Some(Command::Sweep(a)) => batch::sweep(a),
        Some(Command::Merge(a)) => batch::merge(a),
        Some(Command::Bench(a)) => bench::bench(a),
        Some(Command::Sarenv(a)) => sarenv::sarenv(a),
        None => batch::paper(),
    };
    match result {
        Ok(()) => 0,
        Err(Failure::Input(msg)) => {
            eprintln!("error: {msg}");
            EXIT_INPUT
        }
        Err(Failure::Internal(msg)) => {
            eprintln!("error: {msg}");
            1
        }
    }
}

/// `report DIR`: figures and report.html.
pub fn report(dir: &Path) -> Result<(), Failure> {
    let start = std::time::Instant::now();
    let spinner = progress::Spinner::new(&format!("drawing the report of {}", dir.display()));
    let r = swarmsearch::report::write_report(dir).map_err(|e| Failure::Input(e.to_string()));
    spinner.finish();
    let r = r?;
    println!(
        "wrote {} ({} figures, {:.1} s)",
        r.html.display(),
        r.figures.len(),
        start.elapsed().as_secs_f64()
    );
    Ok(())
}

/// Check that a command may write `dir`: absent or empty, or written by swarmsearch and
/// `force` given. Says what a replacement replaces.
pub fn claim_out(dir: &Path, force: bool) -> Result<(), Failure> {
    use swarmsearch::output::OutDir;
    if let OutDir::Ours(n) = OutDir::claim(dir, force).map_err(Failure::Input)? {
        eprintln!("replacing {}: {}", dir.display(), describe_dir(dir, n));
    }
    Ok(())
}

/// What an output directory holds, in a few words: its kind and its first entries.
fn describe_dir(dir: &Path, entries: usize) -> String {
    let kind = std::fs::read_to_string(dir.join("summary.json"))
        .ok()
        .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
        .and_then(|v| v.get("kind").and_then(|k| k.as_str()).map(str::to_string));
    let kind = match kind.as_deref() {
        Some("run") => "a run",
        Some("batch") => "a batch",
        _ if dir.join("sweep.csv").exists() => "a sweep",
        _ => "an earlier output",
    };
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .map(|d| {
            d.filter_map(Result::ok)
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .filter(|n| !n.starts_with('.'))
                .collect()
        })
        .unwrap_or_default();
    names.sort();
    let shown = if names.len() <= 8 { names.len() } else { 6 };
    let more = entries.saturating_sub(shown);
    format!(
        "{kind} ({}{})",
        names[..shown].join(", "),
        if more > 0 {
            format!(" and {more} more")
        } else {
            String::new()
        }
    )
}

/// Why a command failed.
#[derive(Debug)]
pub enum Failure {
    /// Bad input: exit 2.
    Input(String),
    /// Something else: exit 1.
    Internal(String),
}

impl From<ScenarioError> for Failure {
    fn from(e: ScenarioError) -> Self {
        Self::Input(e.to_string())
    }
}

impl From<swarmsearch::output::OutputError> for Failure {
    fn from(e: swarmsearch::output::OutputError) -> Self {
        Self::Input(e.to_string())
    }
}
