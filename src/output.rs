//! Writing a run's files atomically: `summary.json`, `steps.csv`, `tracks.csv`, `world.json` and
//! `priors/<method>.f32` (on maps up to [`PRIOR_CELLS`] cells, or when asked). Every file goes to a temporary name in the same directory first and is
//! renamed into place, so a crash never leaves a half-written file.

use crate::prepared::PreparedWorld;
use crate::runner::MissionOutput;
use crate::scenario::Switches;
use serde::Serialize;
use std::io;
use std::path::{Path, PathBuf};

/// An output file could not be written.
#[derive(Debug, thiserror::Error)]
#[error("cannot write {}: {source}", path.display())]
pub struct OutputError {
    /// The file or directory.
    pub path: PathBuf,
    /// What the OS said.
    pub source: io::Error,
}

/// Write `bytes` to `path` through a temporary file in the same directory (created if missing),
/// flushed to disk, and a rename: a reader never sees a half-written file, and a crash leaves
/// the old file or the new one. Every file the project writes goes through here.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), OutputError> {
    let err = |source| OutputError {
        path: path.to_path_buf(),
        source,
    };
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(err)?;
    }
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let tmp = path.with_file_name(format!(".{name}.tmp-{}", std::process::id()));
    let written = (|| {
        use std::io::Write;
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    written.map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        err(e)
    })
}

/// What an output directory holds before a command writes it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OutDir {
    /// Nothing there.
    Absent,
    /// An empty directory: used as if absent.
    Empty,
    /// A directory written by swarmsearch (it has a `summary.json`, `manifest.json` or
    /// `sweep.csv`), with this many entries: replaced only when asked (`--force`).
    Ours(usize),
    /// A file, or a directory holding other things: never replaced.
    Foreign,
}

/// Files that mark a directory as one swarmsearch wrote.
const MARKS: [&str; 3] = ["summary.json", "manifest.json", "sweep.csv"];

impl OutDir {
    /// Look at `dir`.
    pub fn of(dir: &Path) -> Self {
        if !dir.exists() && dir.symlink_metadata().is_err() {
            return Self::Absent;
        }
        if !dir.is_dir() {
            return Self::Foreign;
        }
        let Ok(entries) = std::fs::read_dir(dir) else {
            return Self::Foreign;
        };
        let names: Vec<String> = entries
            .filter_map(Result::ok)
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .collect();
        if names.is_empty() {
            Self::Empty
        } else if names.iter().any(|n| MARKS.contains(&n.as_str())) {
            Self::Ours(names.len())
        } else {
            Self::Foreign
        }
    }

    /// Whether a command may write `dir` (replacing what is there when `force`); the error
    /// says why not and what to do.
    pub fn claim(dir: &Path, force: bool) -> Result<Self, String> {
        let at = Self::of(dir);
        match at {
            Self::Absent | Self::Empty => Ok(at),
            Self::Ours(_) if force => Ok(at),
            Self::Ours(_) => Err(format!(
                "{}: exists already and is not empty; use --force to replace it, or --out elsewhere",
                dir.display()
            )),
            Self::Foreign => Err(format!(
                "{}: {} that swarmsearch did not write, so it is not replaced even \
                 with --force; give --out a new or empty directory",
                dir.display(),
                if dir.is_dir() {
                    "holds files"
                } else {
                    "is a file"
                }
            )),
        }
    }
}

/// Remove the staging directories of `dir` ([`staging`]) that processes no longer running
/// left behind (a run interrupted while it wrote one). Those of running processes, and any
/// other file, are left; errors are ignored. Only on Unix, where a process can be asked
/// whether it runs.
fn sweep_stale_stages(dir: &Path) {
    #[cfg(unix)]
    {
        let Some(name) = dir.file_name().map(|n| n.to_string_lossy().into_owned()) else {
            return;
        };
        let parent = match dir.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => PathBuf::from("."),
        };
        let prefix = format!(".{name}.partial-");
        let Ok(entries) = std::fs::read_dir(&parent) else {
            return;
        };
        for e in entries.flatten() {
            let file = e.file_name().to_string_lossy().into_owned();
            let Some(pid) = file
                .strip_prefix(&prefix)
                .and_then(|p| p.parse::<libc::pid_t>().ok())
            else {
                continue;
            };
            if pid as u32 == std::process::id() || pid <= 0 || !e.path().is_dir() {
                continue;
            }
            // SAFETY: signal 0 sends nothing; it only asks whether `pid` exists.
            let gone = unsafe { libc::kill(pid, 0) } != 0
                && io::Error::last_os_error().raw_os_error() == Some(libc::ESRCH);
            if gone {
                let _ = std::fs::remove_dir_all(e.path());
            }
        }
    }
    #[cfg(not(unix))]
    let _ = dir;
}

/// A temporary sibling of `dir`, for building it before it is moved into place; those that
/// interrupted commands left for `dir` are swept away first.
pub fn staging(dir: &Path) -> PathBuf {
    sweep_stale_stages(dir);
    let name = dir
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "out".into());
    dir.with_file_name(format!(".{name}.partial-{}", std::process::id()))
}

/// Move a finished staging directory into place. An empty directory at `dir` is replaced;
/// one with contents only when `replace`.
pub fn publish(stage: &Path, dir: &Path, replace: bool) -> Result<(), OutputError> {
    let err = |source| OutputError {
        path: dir.to_path_buf(),
        source,
    };
    match OutDir::of(dir) {
        OutDir::Absent => {}
        OutDir::Empty => std::fs::remove_dir(dir).map_err(err)?,
        OutDir::Ours(_) if replace => std::fs::remove_dir_all(dir).map_err(err)?,
        _ => {
            return Err(err(io::Error::new(
                io::ErrorKind::AlreadyExists,
                "it exists already and is not empty (use --force to replace it)",
            )));
        }
    }
    std::fs::rename(stage, dir).map_err(err)
}

/// Serialise rows as CSV (header from the row type's field names).
pub fn csv_bytes<T: Serialize>(rows: &[T]) -> Vec<u8> {
    let mut w = csv::Writer::from_writer(Vec::new());
    for r in rows {
        w.serialize(r)
            .expect("rows of plain fields always serialise");
    }
    w.into_inner().expect("writing to memory cannot fail")
}

/// Pretty JSON with a trailing newline.
pub fn json_bytes<T: Serialize>(v: &T) -> Vec<u8> {
    let mut b = serde_json::to_vec_pretty(v).expect("plain data always serialises");
    b.push(b'\n');
    b
}

#[derive(Serialize)]
struct RunSummaryFile<'a> {
    kind: &'static str,
    version: &'static str,
    scenario_name: &'a str,
    #[serde(flatten)]
    summary: &'a crate::runner::RunSummary,
    switches: Switches,
    scenario: &'a crate::scenario::Scenario,
    /// The paper's single run of this method, for the paper's own setup only.
    #[serde(skip_serializing_if = "Option::is_none")]
    paper: Option<crate::paper::SingleRun>,
}

#[derive(Serialize)]
struct WorldFile<'a> {
    width: u32,
    height: u32,
    cell_km: f64,
    step_s: f64,
    r_uav: f64,
    r_atk: f64,
    r_safe: f64,
    r_rep: f64,
    lambda_p: f64,
    airports: Vec<[f64; 2]>,
    obstacles: Vec<ObstacleRow>,
    targets: Vec<TargetRow>,
    captures: &'a [crate::metrics::Event],
    landings: &'a [crate::metrics::Event],
    lost: &'a [crate::metrics::Event],
}

#[derive(Serialize)]
struct ObstacleRow {
    x: f64,
    y: f64,
    r: f64,
}

#[derive(Serialize)]
struct TargetRow {
    cx: f64,
    cy: f64,
    rx: f64,
    ry: f64,
    omega: f64,
    phase: f64,
}

/// The scenario as it was run: the world seed in `seed`, the prior in `method`, the planner in
/// `planner`.
pub fn resolved_scenario(
    prepared: &PreparedWorld,
    run: &crate::runner::RunSummary,
) -> crate::scenario::Scenario {
    let mut s = prepared.scenario.clone();
    s.seed = prepared.world_seed;
    s.method = if run.prior.is_empty() {
        run.method.clone()
    } else {
        run.prior.clone()
    };
    if !run.planner.is_empty() {
        s.planner = run.planner.clone();
    }
    s
}

/// Write every file of a run into `dir`.
pub fn write_run_dir(
    dir: &Path,
    prepared: &PreparedWorld,
    out: &MissionOutput,
) -> Result<(), OutputError> {
    let scenario = resolved_scenario(prepared, &out.summary);
    let p = &prepared.params;
    let summary = RunSummaryFile {
        kind: "run",
        version: env!("CARGO_PKG_VERSION"),
        scenario_name: &prepared.scenario.name,
        summary: &out.summary,
        switches: p.switches,
        scenario: &scenario,
        paper: crate::paper::is_paper_setup(&scenario)
            .then(|| crate::paper::single_run(&out.summary.method))
            .flatten(),
    };
    write_atomic(&dir.join("summary.json"), &json_bytes(&summary))?;
    write_atomic(&dir.join("steps.csv"), &csv_bytes(&out.record.steps))?;
    write_atomic(&dir.join("tracks.csv"), &csv_bytes(&out.record.tracks))?;
    let w = &prepared.world;
    let world = WorldFile {
        width: w.width,
        height: w.height,
        cell_km: p.cell_km,
        step_s: p.step_s,
        r_uav: p.r_uav,
        r_atk: p.r_atk,
        r_safe: p.r_safe,
        r_rep: p.r_rep,
        lambda_p: p.lambda_p,
        airports: w.airports.iter().map(|a| [a.x, a.y]).collect(),
        obstacles: w
            .obstacles
            .iter()
            .map(|o| ObstacleRow {
                x: o.centre.x,
                y: o.centre.y,
                r: o.radius,
            })
            .collect(),
        targets: w
            .targets
            .iter()
            .map(|t| TargetRow {
                cx: t.centre.x,
                cy: t.centre.y,
                rx: t.rx,
                ry: t.ry,
                omega: t.omega,
                phase: t.phase,
            })
            .collect(),
        captures: &out.record.captures,
        landings: &out.record.landings,
        lost: &out.record.lost,
    };
    write_atomic(&dir.join("world.json"), &json_bytes(&world))?;
    Ok(())
}

/// Maps up to this many cells have their run's initial map written (`priors/<prior>.f32`, 4
/// bytes a cell: 16 MB at most); a larger one's (swarm64's would be 400 MB) only when asked
/// (`run --all-priors`). The report computes a missing one again from the run's scenario.
pub const PRIOR_CELLS: u64 = 4_000_000;

/// Whether a run on a `width` x `height` map writes its initial map by default.
pub fn writes_prior(width: u32, height: u32) -> bool {
    u64::from(width) * u64::from(height) <= PRIOR_CELLS
}

/// Write a method's initial log-probability map as raw little-endian f32 (`y * width + x`).
pub fn write_prior(dir: &Path, method: &str, log_p: &[f32]) -> Result<(), OutputError> {
    // Sized up front (a flat_map's collect grows its buffer step by step: 4 MB on the paper's
    // map).
    let mut bytes = Vec::with_capacity(log_p.len() * 4);
    for v in log_p {
        bytes.extend_from_slice(&v.to_le_bytes());
    }
    write_atomic(&dir.join("priors").join(format!("{method}.f32")), &bytes)
}
