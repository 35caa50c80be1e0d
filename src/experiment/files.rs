//! A batch directory: `runs.csv`, `summary.json`, `manifest.json`, `timings.csv`, optionally
//! `steps.csv` and `example/<method>/`. The directory is built under a temporary name beside its
//! destination and renamed into place, so it appears whole or not at all.

use super::aggregate::{BatchSummary, summarise};
use super::batch::{BatchSpec, RunResult, RunRow, Shard};
use crate::output::{OutputError, csv_bytes, json_bytes, write_atomic, write_prior, write_run_dir};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// `manifest.json`: what identifies a batch, so shards can be checked to belong together.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Manifest {
    /// Program version.
    pub version: String,
    /// The command line.
    pub command: Vec<String>,
    /// The scenario as run (its seed field is not used: see `seed`).
    pub scenario: crate::scenario::Scenario,
    /// Methods in order.
    pub methods: Vec<String>,
    /// Baseline method.
    pub baseline: String,
    /// Worlds in the whole batch (of every base seed).
    pub runs: u32,
    /// Base seed (the first, of a batch pooling several).
    pub seed: u64,
    /// Every base seed of a batch pooling several (`batch --seed 11,4242`), `runs / seeds.len()`
    /// worlds each; empty (and not written) for a batch of one base seed, `seed`.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub seeds: Vec<u64>,
    /// This directory's shard, if any.
    pub shard: Option<Shard>,
    /// Worlds in this directory.
    pub worlds: Vec<u32>,
    /// Their seeds.
    pub world_seeds: Vec<u64>,
}

impl Manifest {
    /// The manifest of `spec`'s batch (this process's shard of it), compared with `baseline`,
    /// run by this program with this command line.
    pub fn new(spec: &BatchSpec, baseline: String) -> Self {
        let worlds: Vec<u32> = spec.worlds().collect();
        Self {
            version: env!("CARGO_PKG_VERSION").into(),
            command: std::env::args().collect(),
            scenario: spec.scenario.clone(),
            methods: spec.methods.iter().map(|m| m.name().to_string()).collect(),
            baseline,
            runs: spec.world_count(),
            seed: spec.seeds.first().copied().unwrap_or_default(),
            seeds: if spec.seeds.len() > 1 {
                spec.seeds.clone()
            } else {
                Vec::new()
            },
            shard: spec.shard,
            world_seeds: worlds.iter().map(|w| spec.world_seed(*w)).collect(),
            worlds,
        }
    }

    /// The base seeds: `seeds`, or `[seed]` for a batch of one.
    pub fn base_seeds(&self) -> Vec<u64> {
        if self.seeds.is_empty() {
            vec![self.seed]
        } else {
            self.seeds.clone()
        }
    }

    /// Worlds per base seed.
    pub fn runs_per_seed(&self) -> u32 {
        self.runs / self.base_seeds().len() as u32
    }

    /// The seed of world `w` of the whole batch.
    pub fn world_seed(&self, w: u32) -> u64 {
        crate::seeds::batch_world_seed(&self.base_seeds(), self.runs_per_seed(), w)
    }
}

#[derive(Serialize)]
struct TimingRow<'a> {
    world: u32,
    method: &'a str,
    wall_ms: f64,
}

/// One row of a batch's `steps.csv`. (Fields spelt out: the csv crate cannot write a
/// `#[serde(flatten)]`ed struct, which made `batch --steps` panic.)
#[derive(Serialize)]
struct LongStepRow<'a> {
    world: u32,
    method: &'a str,
    k: u32,
    coverage: f64,
    tpm_search_rate: f64,
    captured: u32,
    min_obstacle_distance: Option<f64>,
    min_uav_distance: Option<f64>,
    flying: u32,
}

impl<'a> LongStepRow<'a> {
    fn new(world: u32, method: &'a str, s: &crate::metrics::StepMetrics) -> Self {
        Self {
            world,
            method,
            k: s.k,
            coverage: s.coverage,
            tpm_search_rate: s.tpm_search_rate,
            captured: s.captured,
            min_obstacle_distance: s.min_obstacle_distance,
            min_uav_distance: s.min_uav_distance,
            flying: s.flying,
        }
    }
}

pub use crate::output::{publish, staging};

/// Write the rows and their summary (shared by batch and merge).
pub fn write_rows(
    stage: &Path,
    rows: &[RunRow],
    manifest: &Manifest,
) -> Result<BatchSummary, OutputError> {
    let mut summary = summarise(
        rows,
        &manifest.methods,
        &manifest.baseline,
        manifest.worlds.len() as u32,
        &manifest.base_seeds(),
    );
    summary.shard = manifest.shard;
    summary.batch_runs = manifest.runs;
    summary.explicit_world =
        super::variation::explicit_world(&manifest.scenario, rows, &manifest.methods);
    let summary = summary.with_paper(&manifest.scenario);
    let mut value = serde_json::to_value(&summary).expect("plain data");
    value["scenario"] = serde_json::to_value(&manifest.scenario).expect("plain data");
    write_atomic(&stage.join("runs.csv"), &csv_bytes(rows))?;
    write_atomic(&stage.join("summary.json"), &json_bytes(&value))?;
    write_atomic(&stage.join("manifest.json"), &json_bytes(manifest))?;
    Ok(summary)
}

/// What a batch is, for `--resume`: everything that decides its rows.
#[derive(Debug, Clone, Serialize)]
struct Identity<'a> {
    version: &'a str,
    scenario: &'a crate::scenario::Scenario,
    methods: &'a [String],
    baseline: &'a str,
    runs: u32,
    seed: u64,
    #[serde(skip_serializing_if = "<[u64]>::is_empty")]
    seeds: &'a [u64],
    shard: Option<Shard>,
    steps: bool,
}

fn identity<'a>(manifest: &'a Manifest, steps: bool) -> Identity<'a> {
    Identity {
        version: &manifest.version,
        scenario: &manifest.scenario,
        methods: &manifest.methods,
        baseline: &manifest.baseline,
        runs: manifest.runs,
        seed: manifest.seed,
        seeds: &manifest.seeds,
        shard: manifest.shard,
        steps,
    }
}

/// Files of an interrupted batch inside its staging directory (removed once it is finished).
const RESUME: &str = "resume.json";
const ROWS: &str = "runs.partial.csv";
const TIMES: &str = "timings.partial.csv";
const STEPS: &str = "steps.partial";

/// The staging directory of the batch at `dir`: `.NAME.partial` beside it. Finished runs are
/// appended to it as they complete, so that `batch --resume` can finish an interrupted batch.
pub fn partial_dir(dir: &Path) -> PathBuf {
    let name = dir
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "batch".into());
    dir.with_file_name(format!(".{name}.partial"))
}

/// Why an interrupted batch cannot be resumed.
#[derive(Debug, thiserror::Error)]
pub enum ResumeError {
    /// It is not the same batch.
    #[error(
        "{}: the interrupted batch differs from this command, so it cannot be resumed: {}; \
         rerun with the same arguments, or use --force to start over",
        dir.display(),
        differences.join("; ")
    )]
    Differs {
        /// The staging or output directory.
        dir: PathBuf,
        /// What differs, one entry per field.
        differences: Vec<String>,
    },
    /// A file of the interrupted batch is unreadable or malformed.
    #[error("{}: {message}", file.display())]
    Bad {
        /// The file.
        file: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// Writing.
    #[error(transparent)]
    Output(#[from] OutputError),
}

fn io_err(path: &Path) -> impl Fn(std::io::Error) -> OutputError + '_ {
    move |source| OutputError {
        path: path.to_path_buf(),
        source,
    }
}

/// Every field path where two JSON values differ, as `path: old vs new`.
fn differences(
    path: &str,
    old: &serde_json::Value,
    new: &serde_json::Value,
    out: &mut Vec<String>,
) {
    use serde_json::Value;
    match (old, new) {
        (Value::Object(a), Value::Object(b)) => {
            let mut keys: Vec<&String> = a.keys().chain(b.keys()).collect();
            keys.sort();
            keys.dedup();
            for k in keys {
                let p = if path.is_empty() {
                    k.clone()
                } else {
                    format!("{path}.{k}")
                };
                match (a.get(k), b.get(k)) {
                    (Some(x), Some(y)) => differences(&p, x, y, out),
                    (x, y) => out.push(format!(
                        "{p} is {} there but {} here",
                        x.map_or("absent".into(), Value::to_string),
                        y.map_or("absent".into(), Value::to_string)
                    )),
                }
            }
        }
        (a, b) if a != b => out.push(format!("{path} is {a} there but {b} here")),
        _ => {}
    }
}

fn check_identity(dir: &Path, file: &Path, new: &[u8]) -> Result<(), ResumeError> {
    let old = std::fs::read(file).map_err(|e| ResumeError::Bad {
        file: file.to_path_buf(),
        message: e.to_string(),
    })?;
    if old == new {
        return Ok(());
    }
    let parse = |b: &[u8]| serde_json::from_slice::<serde_json::Value>(b);
    let mut diffs = Vec::new();
    match (parse(&old), parse(new)) {
        (Ok(a), Ok(b)) => differences("", &a, &b, &mut diffs),
        (Err(e), _) | (_, Err(e)) => {
            return Err(ResumeError::Bad {
                file: file.to_path_buf(),
                message: e.to_string(),
            });
        }
    }
    if diffs.is_empty() {
        diffs.push("the recorded batch is written differently".into());
    }
    Err(ResumeError::Differs {
        dir: dir.to_path_buf(),
        differences: diffs,
    })
}

/// Whether a finished batch directory at `dir` is the batch of `manifest` (for `--resume` of a
/// batch that completed).
pub fn check_finished(dir: &Path, manifest: &Manifest, steps: bool) -> Result<(), ResumeError> {
    let file = dir.join("manifest.json");
    let text = std::fs::read(&file).map_err(|e| ResumeError::Bad {
        file: file.clone(),
        message: e.to_string(),
    })?;
    let old: Manifest = serde_json::from_slice(&text).map_err(|e| ResumeError::Bad {
        file: file.clone(),
        message: e.to_string(),
    })?;
    let old_steps = dir.join("steps.csv").exists();
    let a = json_bytes(&identity(&old, old_steps));
    let b = json_bytes(&identity(manifest, steps));
    let mut diffs = Vec::new();
    let va: serde_json::Value = serde_json::from_slice(&a).expect("just written");
    let vb: serde_json::Value = serde_json::from_slice(&b).expect("just written");
    differences("", &va, &vb, &mut diffs);
    if diffs.is_empty() {
        Ok(())
    } else {
        Err(ResumeError::Differs {
            dir: dir.to_path_buf(),
            differences: diffs,
        })
    }
}

/// A batch being written run by run into its staging directory.
pub struct PartialBatch {
    stage: PathBuf,
    rows: std::sync::Mutex<std::fs::File>,
    times: std::sync::Mutex<std::fs::File>,
    steps: bool,
    example: bool,
    methods: Vec<crate::methods::Method>,
    /// Rows found from an earlier, interrupted invocation, with their wall times.
    pub done: Vec<(RunRow, f64)>,
}

fn append_file(path: &Path) -> Result<std::fs::File, OutputError> {
    std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(path)
        .map_err(io_err(path))
}

/// The complete lines of a file (a torn last line, from a kill during its write, is cut off).
fn complete_lines(path: &Path) -> Result<Vec<u8>, ResumeError> {
    let mut bytes = match std::fs::read(path) {
        Ok(b) => b,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Vec::new(),
        Err(e) => {
            return Err(ResumeError::Bad {
                file: path.to_path_buf(),
                message: e.to_string(),
            });
        }
    };
    let keep = bytes.iter().rposition(|b| *b == b'\n').map_or(0, |i| i + 1);
    if keep < bytes.len() {
        bytes.truncate(keep);
        let f = std::fs::OpenOptions::new()
            .write(true)
            .open(path)
            .map_err(io_err(path))?;
        f.set_len(keep as u64).map_err(io_err(path))?;
    }
    Ok(bytes)
}

/// A row of `timings.csv` (and of an interrupted batch's `timings.partial.csv`).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub(crate) struct TimeRow {
    pub(crate) world: u32,
    pub(crate) method: String,
    pub(crate) wall_ms: f64,
}

impl PartialBatch {
    /// Start a batch's staging directory afresh (an earlier one is removed).
    pub fn create(dir: &Path, spec: &BatchSpec, manifest: &Manifest) -> Result<Self, OutputError> {
        let stage = partial_dir(dir);
        if stage.exists() {
            std::fs::remove_dir_all(&stage).map_err(io_err(&stage))?;
        }
        std::fs::create_dir_all(&stage).map_err(io_err(&stage))?;
        write_atomic(
            &stage.join(RESUME),
            &json_bytes(&identity(manifest, spec.steps)),
        )?;
        Self::open_files(stage, spec, Vec::new())
    }

    /// Reopen the staging directory of an interrupted batch, checking that it is the batch of
    /// `manifest`. `Ok(None)` when there is none.
    pub fn resume(
        dir: &Path,
        spec: &BatchSpec,
        manifest: &Manifest,
    ) -> Result<Option<Self>, ResumeError> {
        let stage = partial_dir(dir);
        let file = stage.join(RESUME);
        if !file.exists() {
            return Ok(None);
        }
        check_identity(&stage, &file, &json_bytes(&identity(manifest, spec.steps)))?;
        let bad = |file: &Path, e: csv::Error| ResumeError::Bad {
            file: file.to_path_buf(),
            message: e.to_string(),
        };
        let rows_path = stage.join(ROWS);
        let bytes = complete_lines(&rows_path)?;
        let rows: Vec<RunRow> = csv::ReaderBuilder::new()
            .has_headers(false)
            .from_reader(bytes.as_slice())
            .deserialize()
            .collect::<Result<_, _>>()
            .map_err(|e| bad(&rows_path, e))?;
        let times_path = stage.join(TIMES);
        let bytes = complete_lines(&times_path)?;
        let times: Vec<TimeRow> = csv::ReaderBuilder::new()
            .has_headers(false)
            .from_reader(bytes.as_slice())
            .deserialize()
            .collect::<Result<_, _>>()
            .map_err(|e| bad(&times_path, e))?;
        let mut done: Vec<(RunRow, f64)> = Vec::new();
        for r in rows {
            if done
                .iter()
                .any(|(d, _)| d.world == r.world && d.method == r.method)
            {
                continue;
            }
            let wall = times
                .iter()
                .rev()
                .find(|t| t.world == r.world && t.method == r.method)
                .map_or(f64::NAN, |t| t.wall_ms);
            done.push((r, wall));
        }
        Ok(Some(Self::open_files(stage, spec, done)?))
    }

    fn open_files(
        stage: PathBuf,
        spec: &BatchSpec,
        done: Vec<(RunRow, f64)>,
    ) -> Result<Self, OutputError> {
        Ok(Self {
            rows: std::sync::Mutex::new(append_file(&stage.join(ROWS))?),
            times: std::sync::Mutex::new(append_file(&stage.join(TIMES))?),
            stage,
            steps: spec.steps,
            example: spec.example,
            methods: spec.methods.clone(),
            done,
        })
    }

    /// Whether (world, method) finished in an earlier invocation.
    pub fn is_done(&self, world: u32, method: &str) -> bool {
        self.done
            .iter()
            .any(|(r, _)| r.world == world && r.method == method)
    }

    fn method_index(&self, name: &str) -> usize {
        self.methods
            .iter()
            .position(|m| m.name() == name)
            .unwrap_or(usize::MAX)
    }

    /// Write the final files with every row (earlier and `new`) and move the directory to
    /// `dir`. The result is byte for byte that of an uninterrupted batch.
    pub fn finish(
        self,
        dir: &Path,
        new: Vec<RunResult>,
        manifest: &Manifest,
        replace: bool,
    ) -> Result<BatchSummary, OutputError> {
        let mut all: Vec<(RunRow, f64)> = self.done.clone();
        all.extend(new.into_iter().map(|r| (r.row, r.wall_ms)));
        all.sort_by_key(|(r, _)| (r.world, self.method_index(&r.method)));
        let rows: Vec<RunRow> = all.iter().map(|(r, _)| r.clone()).collect();
        let summary = write_rows(&self.stage, &rows, manifest)?;
        let timings: Vec<TimingRow> = all
            .iter()
            .map(|(r, w)| TimingRow {
                world: r.world,
                method: &r.method,
                wall_ms: *w,
            })
            .collect();
        write_atomic(&self.stage.join("timings.csv"), &csv_bytes(&timings))?;
        if self.steps {
            let mut bytes = Vec::new();
            for (r, _) in &all {
                let p = self.steps_file(r.world, &r.method);
                let part = std::fs::read(&p).map_err(io_err(&p))?;
                let skip = if bytes.is_empty() {
                    0
                } else {
                    part.iter()
                        .position(|b| *b == b'\n')
                        .map_or(part.len(), |i| i + 1)
                };
                bytes.extend_from_slice(&part[skip..]);
            }
            write_atomic(&self.stage.join("steps.csv"), &bytes)?;
        }
        drop(self.rows);
        drop(self.times);
        publish(&self.stage, dir, replace)?;
        remove_partial_files(dir);
        Ok(summary)
    }

    /// Remove the staging directory: for a batch that failed in a way another try would
    /// repeat (a world the generator cannot make), whose runs no `--resume` could finish.
    pub fn discard(self) {
        drop(self.rows);
        drop(self.times);
        let _ = std::fs::remove_dir_all(&self.stage);
    }

    /// The staging directory (`.NAME.partial` beside the batch's).
    pub fn stage(&self) -> &Path {
        &self.stage
    }

    fn steps_file(&self, world: u32, method: &str) -> PathBuf {
        self.stage
            .join(STEPS)
            .join(format!("{world:08}-{}.csv", self.method_index(method)))
    }
}

/// Remove what a finished batch directory no longer needs of its staging.
pub fn remove_partial_files(dir: &Path) {
    for f in [RESUME, ROWS, TIMES] {
        let _ = std::fs::remove_file(dir.join(f));
    }
    let _ = std::fs::remove_dir_all(dir.join(STEPS));
}

fn append_synced(
    file: &std::sync::Mutex<std::fs::File>,
    path: &Path,
    bytes: &[u8],
) -> Result<(), OutputError> {
    use std::io::Write;
    let mut f = file.lock().unwrap_or_else(|e| e.into_inner());
    f.write_all(bytes).map_err(io_err(path))?;
    f.sync_data().map_err(io_err(path))
}

fn record_bytes<T: Serialize>(row: &T) -> Vec<u8> {
    let mut w = csv::WriterBuilder::new()
        .has_headers(false)
        .from_writer(Vec::new());
    w.serialize(row)
        .expect("rows of plain fields always serialise");
    w.into_inner().expect("writing to memory cannot fail")
}

impl super::batch::Sink for PartialBatch {
    fn finished(&self, r: &RunResult) -> Result<(), OutputError> {
        // Everything a run contributes is on disk before its row is: the row is the commit.
        if let Some(out) = &r.output {
            if self.steps {
                let long: Vec<LongStepRow> = out
                    .record
                    .steps
                    .iter()
                    .map(|s| LongStepRow::new(r.row.world, &r.row.method, s))
                    .collect();
                write_atomic(
                    &self.steps_file(r.row.world, &r.row.method),
                    &csv_bytes(&long),
                )?;
            }
            // Only the example world's result carries its prepared world and initial map: the
            // method's own (the report puts the example runs' maps side by side).
            if let (true, Some(prepared)) = (self.example, &r.prepared) {
                let ex = self.stage.join("example").join(&r.row.method);
                write_run_dir(&ex, prepared, out)?;
                // The method's own prior, under the prior's name (the report puts the example
                // runs' maps side by side; methods sharing a prior share its file name).
                let method = self.methods.iter().find(|m| m.name() == r.row.method);
                let prior = r.prior.clone();
                // Above 4 M cells not at all (the report computes it again).
                let small =
                    crate::output::writes_prior(prepared.world.width, prepared.world.height);
                if let (true, Some(prior), Some(m)) = (small, prior, method) {
                    write_prior(&ex, m.prior().name(), &prior)?;
                }
            }
        }
        let time = TimeRow {
            world: r.row.world,
            method: r.row.method.clone(),
            wall_ms: r.wall_ms,
        };
        append_synced(&self.times, &self.stage.join(TIMES), &record_bytes(&time))?;
        append_synced(&self.rows, &self.stage.join(ROWS), &record_bytes(&r.row))
    }

    fn consumes(&self) -> bool {
        true
    }
}
