//! Reading run and batch directories written by the simulator.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use rayon::prelude::*;
use serde::Deserialize;
use serde_json::Value;

use super::ReportError;

/// What writes a run directory (named in `Missing` errors).
const RUN_PRODUCER: &str = "written by `swarmsearch run`";
/// What writes a batch directory (named in `Missing` errors).
const BATCH_PRODUCER: &str = "written by `swarmsearch batch` or `swarmsearch merge`";

/// One row of `steps.csv`: the simulator's own per-step record.
pub use crate::metrics::StepMetrics as StepRow;

/// The flight mode of a UAV in `tracks.csv`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Mode {
    /// Searching for targets.
    Searching,
    /// Flying back to an airport.
    Returning,
    /// Landed.
    Landed,
    /// Out of resource before landing.
    Lost,
    /// Not yet started.
    Waiting,
}

impl Mode {
    /// Whether the UAV senses in this mode.
    pub fn flying(self) -> bool {
        matches!(self, Mode::Searching | Mode::Returning)
    }
}

/// One row of `tracks.csv`.
#[derive(Debug, Clone, Deserialize)]
pub struct TrackRow {
    /// Step, from 0 (start positions).
    pub k: u32,
    /// UAV index.
    pub uav: usize,
    /// Cell-centre x (cells).
    pub x: f64,
    /// Cell-centre y (cells).
    pub y: f64,
    /// Mode at this step.
    pub mode: Mode,
}

/// A circular no-fly zone.
#[derive(Debug, Clone, Deserialize)]
pub struct Obstacle {
    /// Centre x (cells).
    pub x: f64,
    /// Centre y (cells).
    pub y: f64,
    /// Radius (cells).
    pub r: f64,
}

/// A target on an elliptic orbit.
#[derive(Debug, Clone, Deserialize)]
pub struct Target {
    /// Orbit centre x.
    pub cx: f64,
    /// Orbit centre y.
    pub cy: f64,
    /// Semi-axis along x.
    pub rx: f64,
    /// Semi-axis along y.
    pub ry: f64,
    /// Angular speed (rad/step), negative = clockwise.
    pub omega: f64,
    /// Phase at mission time 0 (rad).
    pub phase: f64,
}

impl Target {
    /// Position at mission time `t` (steps).
    pub fn at(&self, t: f64) -> (f64, f64) {
        let a = self.phase + self.omega * t;
        (self.rx * a.cos() + self.cx, self.ry * a.sin() + self.cy)
    }
}

/// A capture, landing or loss event.
#[derive(Debug, Clone, Deserialize)]
pub struct Event {
    /// Captured target (captures only).
    #[serde(default)]
    pub target: Option<usize>,
    /// UAV involved.
    pub uav: usize,
    /// Step of the event.
    pub k: u32,
    /// Where it happened (cells).
    pub x: f64,
    /// Where it happened (cells).
    pub y: f64,
}

/// The contents of `world.json`.
#[derive(Debug, Clone, Deserialize)]
pub struct World {
    /// Map width (cells).
    pub width: usize,
    /// Map height (cells).
    pub height: usize,
    /// Cell size (km).
    pub cell_km: f64,
    /// Step duration (s).
    pub step_s: f64,
    /// Detection radius (cells).
    pub r_uav: f64,
    /// Attack radius (cells).
    pub r_atk: f64,
    /// Safety distance (cells).
    pub r_safe: f64,
    /// Repulsion range (cells).
    pub r_rep: f64,
    /// Probability decay factor of sensing.
    pub lambda_p: f64,
    /// Airports (cells).
    pub airports: Vec<[f64; 2]>,
    /// Obstacles.
    #[serde(default)]
    pub obstacles: Vec<Obstacle>,
    /// Targets.
    #[serde(default)]
    pub targets: Vec<Target>,
    /// Captures.
    #[serde(default)]
    pub captures: Vec<Event>,
    /// Landings.
    #[serde(default)]
    pub landings: Vec<Event>,
    /// UAVs lost.
    #[serde(default)]
    pub lost: Vec<Event>,
}

/// An initial log-probability map of one method.
#[derive(Debug, Clone)]
pub struct Prior {
    /// Method name (file stem).
    pub method: String,
    /// `ln P`, row-major `y * width + x`.
    pub logp: Vec<f32>,
}

/// A fully loaded run directory.
#[derive(Debug, Clone)]
pub struct RunData {
    /// The directory.
    pub dir: PathBuf,
    /// `summary.json` as written.
    pub summary: Value,
    /// Method of the run.
    pub method: String,
    /// Its prior (the file stem of its map under `priors/`).
    pub prior: String,
    /// Per-step metrics.
    pub steps: Vec<StepRow>,
    /// Tracks, one entry per UAV, indexed by k.
    pub tracks: Vec<Vec<TrackRow>>,
    /// The world.
    pub world: World,
    /// Priors present, sorted by method.
    pub priors: Vec<Prior>,
}

/// One row of `runs.csv`.
#[derive(Debug, Clone, Deserialize)]
pub struct BatchRow {
    /// World index.
    pub world: usize,
    /// Method.
    pub method: String,
    /// Seed of the world (kept as text: it may exceed 53 bits).
    #[serde(default)]
    pub world_seed: String,
    /// Targets captured.
    pub captured: f64,
    /// Coverage fraction.
    pub coverage: f64,
    /// r_TPM fraction.
    pub tpm_search_rate: f64,
    /// Steps of the mission.
    pub steps: f64,
    /// Steps of the captures, increasing (`None` when the field is empty, or the column absent:
    /// see [`BatchData::has_capture_steps`]).
    #[serde(default)]
    pub capture_steps: Option<crate::experiment::batch::CaptureSteps>,
}

/// A fully loaded batch directory.
#[derive(Debug, Clone)]
pub struct BatchData {
    /// The directory.
    pub dir: PathBuf,
    /// `summary.json` as written.
    pub summary: Value,
    /// Methods, in the order of `summary.methods`.
    pub methods: Vec<String>,
    /// Baseline method.
    pub baseline: String,
    /// Rows of `runs.csv`.
    pub rows: Vec<BatchRow>,
    /// Whether `runs.csv` has the `capture_steps` column (batches written before it existed
    /// do not).
    pub has_capture_steps: bool,
    /// Example run of world 0 for each method (same order as `methods`); none for a batch
    /// that kept none (a suite batch).
    pub examples: Vec<RunData>,
}

/// The kind of a report directory.
#[derive(Debug)]
pub enum Input {
    /// A single run.
    Run(Box<RunData>),
    /// A batch of runs.
    Batch(Box<BatchData>),
}

/// Detects and loads a run or batch directory.
pub fn load(dir: &Path) -> Result<Input, ReportError> {
    let summary_path = dir.join("summary.json");
    if !summary_path.is_file() {
        return Err(missing(
            dir,
            &["summary.json"],
            "written by `swarmsearch run` or `swarmsearch batch`",
        ));
    }
    let summary = read_json(&summary_path)?;
    match summary.get("kind").and_then(Value::as_str) {
        Some("run") => Ok(Input::Run(Box::new(load_run_with(dir, summary)?))),
        Some("batch") => Ok(Input::Batch(Box::new(load_batch(dir, summary)?))),
        other => Err(ReportError::Parse {
            file: summary_path,
            line: None,
            message: format!("\"kind\" must be \"run\" or \"batch\", found {other:?}"),
        }),
    }
}

/// Loads a run directory.
pub fn load_run(dir: &Path) -> Result<RunData, ReportError> {
    let summary_path = dir.join("summary.json");
    if !summary_path.is_file() {
        return Err(missing(dir, &["summary.json"], RUN_PRODUCER));
    }
    let summary = read_json(&summary_path)?;
    load_run_with(dir, summary)
}

fn load_run_with(dir: &Path, summary: Value) -> Result<RunData, ReportError> {
    let mut absent: Vec<&str> = ["steps.csv", "tracks.csv", "world.json"]
        .into_iter()
        .filter(|f| !dir.join(f).is_file())
        .collect();
    let prior_files = list_priors(&dir.join("priors"));
    // A run on a map above 4 M cells writes no prior unless asked: it is computed again from
    // the scenario its summary holds (a summary without one cannot have it computed).
    if prior_files.is_empty() && summary.get("scenario").is_none_or(Value::is_null) {
        absent.push("priors/<method>.f32");
    }
    if !absent.is_empty() {
        return Err(missing(dir, &absent, RUN_PRODUCER));
    }
    let world_path = dir.join("world.json");
    let world: World = serde_json::from_value(read_json(&world_path)?)
        .map_err(|e| parse_err(&world_path, None, e))?;
    let steps: Vec<StepRow> = read_csv(&dir.join("steps.csv"))?;
    let rows: Vec<TrackRow> = read_csv(&dir.join("tracks.csv"))?;
    let mut tracks: Vec<Vec<TrackRow>> = Vec::new();
    for row in rows {
        if tracks.len() <= row.uav {
            tracks.resize(row.uav + 1, Vec::new());
        }
        tracks[row.uav].push(row);
    }
    for t in &mut tracks {
        t.sort_by_key(|r| r.k);
    }
    let cells = world.width * world.height;
    let mut priors = Vec::new();
    for (method, path) in prior_files {
        let bytes = std::fs::read(&path).map_err(|e| ReportError::io(&path, e))?;
        if bytes.len() != cells * 4 {
            return Err(parse_err(
                &path,
                None,
                format!(
                    "expected {cells} f32 values ({}x{}), found {} bytes",
                    world.width,
                    world.height,
                    bytes.len()
                ),
            ));
        }
        let logp = bytes
            .chunks_exact(4)
            .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
            .collect();
        priors.push(Prior { method, logp });
    }
    let method = summary
        .get("method")
        .and_then(Value::as_str)
        .unwrap_or("run")
        .to_string();
    let prior = summary
        .get("prior")
        .and_then(Value::as_str)
        .filter(|p| !p.is_empty())
        .unwrap_or(&method)
        .to_string();
    if priors.is_empty() {
        priors.push(computed_prior(dir, &summary, &prior)?);
    }
    Ok(RunData {
        dir: dir.to_path_buf(),
        summary,
        method,
        prior,
        steps,
        tracks,
        world,
        priors,
    })
}

fn load_batch(dir: &Path, summary: Value) -> Result<BatchData, ReportError> {
    let methods: Vec<String> = summary
        .get("methods")
        .and_then(Value::as_object)
        .map(|m| m.keys().cloned().collect())
        .unwrap_or_default();
    if methods.is_empty() {
        return Err(parse_err(
            &dir.join("summary.json"),
            None,
            "batch summary has no \"methods\"",
        ));
    }
    let mut absent: Vec<String> = Vec::new();
    if !dir.join("runs.csv").is_file() {
        absent.push("runs.csv".into());
    }
    // A suite batch (`bench`) keeps no example run: its report has the figures of all its
    // worlds alone. A batch that kept some keeps one of every method.
    let with_examples = dir.join("example").is_dir();
    for m in methods.iter().filter(|_| with_examples) {
        if !dir.join("example").join(m).join("summary.json").is_file() {
            absent.push(format!("example/{m}/"));
        }
    }
    if !absent.is_empty() {
        let names: Vec<&str> = absent.iter().map(String::as_str).collect();
        return Err(missing(dir, &names, BATCH_PRODUCER));
    }
    let runs_csv = dir.join("runs.csv");
    let rows: Vec<BatchRow> = read_csv(&runs_csv)?;
    let has_capture_steps = csv::Reader::from_path(&runs_csv)
        .and_then(|mut r| Ok(r.headers()?.iter().any(|h| h == "capture_steps")))
        .map_err(|e| csv_err(&runs_csv, e))?;
    // Loaded in parallel; the first failure in method order is reported.
    let examples: Vec<Result<RunData, ReportError>> = methods
        .par_iter()
        .filter(|_| with_examples)
        .map(|m| load_run(&dir.join("example").join(m)))
        .collect();
    let examples = examples.into_iter().collect::<Result<Vec<_>, _>>()?;
    let baseline = summary
        .get("baseline")
        .and_then(Value::as_str)
        .map(str::to_string)
        .unwrap_or_else(|| methods.last().cloned().unwrap_or_default());
    Ok(BatchData {
        dir: dir.to_path_buf(),
        summary,
        methods,
        baseline,
        rows,
        has_capture_steps,
        examples,
    })
}

impl BatchRow {
    /// The steps of this run's captures (empty when none, or unknown).
    pub fn capture_steps(&self) -> &[u32] {
        self.capture_steps.as_ref().map_or(&[], |c| &c.0)
    }
}

impl BatchData {
    /// Each method's capture steps per world (in the order of `methods`), when `runs.csv` has
    /// them for every row: the column is present and on every row lists as many steps as
    /// `captured` (a batch merged from shards written before the column existed has it empty).
    pub fn capture_steps(&self) -> Option<Vec<Vec<&[u32]>>> {
        if !self.has_capture_steps {
            return None;
        }
        let steps = BatchRow::capture_steps;
        if self
            .rows
            .iter()
            .any(|r| steps(r).len() as f64 != r.captured)
        {
            return None;
        }
        Some(
            self.methods
                .iter()
                .map(|m| {
                    self.rows
                        .iter()
                        .filter(|r| r.method == *m)
                        .map(steps)
                        .collect()
                })
                .collect(),
        )
    }
}

/// Per-method map of world index to a value, from batch rows.
pub fn per_world(
    rows: &[BatchRow],
    method: &str,
    f: impl Fn(&BatchRow) -> f64,
) -> BTreeMap<usize, f64> {
    rows.iter()
        .filter(|r| r.method == method)
        .map(|r| (r.world, f(r)))
        .collect()
}

/// The initial map of prior `name` on the world of the run whose summary is `summary`,
/// computed from the scenario it was run with (its `seed` the world's): what the run would
/// have written to `priors/`.
fn computed_prior(dir: &Path, summary: &Value, name: &str) -> Result<Prior, ReportError> {
    let file = dir.join("summary.json");
    let scenario: crate::scenario::Scenario =
        serde_json::from_value(summary.get("scenario").cloned().unwrap_or(Value::Null))
            .map_err(|e| parse_err(&file, None, format!("\"scenario\": {e}")))?;
    let method = crate::methods::PRIORS
        .iter()
        .find(|m| m.name() == name)
        .ok_or_else(|| parse_err(&file, None, format!("unknown prior {name:?}")))?;
    let world = crate::world::build_world(&scenario, scenario.seed)
        .map_err(|e| parse_err(&file, None, format!("its world cannot be built again: {e}")))?;
    let params = crate::scenario::Params::from_scenario(&scenario);
    let history = crate::world::sightings::prehistory(&world, &params, scenario.seed);
    let logp = crate::maps::probability::initial_log_map_from(
        &world,
        &history.sightings,
        *method,
        &params,
    );
    Ok(Prior {
        method: name.to_string(),
        logp,
    })
}

fn list_priors(dir: &Path) -> Vec<(String, PathBuf)> {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return Vec::new();
    };
    let mut out: Vec<(String, PathBuf)> = entries
        .filter_map(Result::ok)
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|x| x == "f32"))
        .filter_map(|p| Some((p.file_stem()?.to_str()?.to_string(), p)))
        .collect();
    out.sort();
    out
}

fn missing(dir: &Path, what: &[&str], producer: &str) -> ReportError {
    ReportError::Missing {
        dir: dir.to_path_buf(),
        what: format!("{} ({producer})", what.join(", ")),
    }
}

fn parse_err(file: &Path, line: Option<usize>, message: impl std::fmt::Display) -> ReportError {
    ReportError::Parse {
        file: file.to_path_buf(),
        line,
        message: message.to_string(),
    }
}

fn read_json(path: &Path) -> Result<Value, ReportError> {
    let text = std::fs::read_to_string(path).map_err(|e| ReportError::io(path, e))?;
    serde_json::from_str(&text).map_err(|e| parse_err(path, Some(e.line()), e))
}

fn read_csv<T: serde::de::DeserializeOwned>(path: &Path) -> Result<Vec<T>, ReportError> {
    let mut reader = csv::Reader::from_path(path).map_err(|e| csv_err(path, e))?;
    reader
        .deserialize()
        .collect::<Result<Vec<T>, _>>()
        .map_err(|e| csv_err(path, e))
}

fn csv_err(path: &Path, e: csv::Error) -> ReportError {
    let line = e.position().map(|p| p.line() as usize);
    let message = e.to_string();
    match e.into_kind() {
        csv::ErrorKind::Io(io) => ReportError::io(path, io),
        _ => parse_err(path, line, message),
    }
}
