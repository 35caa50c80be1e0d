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
    /// Worlds in the whole batch.
    pub runs: u32,
    /// Base seed.
    pub seed: u64,
    /// This directory's shard, if any.
    pub shard: Option<Shard>,
    /// Worlds in this directory.
    pub worlds: Vec<u32>,
    /// Their seeds.
    pub world_seeds: Vec<u64>,
}

#[derive(Serialize)]
struct TimingRow<'a> {
    world: u32,
    method: &'a str,
    wall_ms: f64,
}

#[derive(Serialize)]
struct LongStepRow<'a> {
    world: u32,
    method: &'a str,
    #[serde(flatten)]
    step: &'a crate::metrics::StepMetrics,
}

/// A temporary sibling of `dir`.
pub fn staging(dir: &Path) -> PathBuf {
    let name = dir
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "batch".into());
    dir.with_file_name(format!(".{name}.partial-{}", std::process::id()))
}

/// Move a finished staging directory into place (replacing `dir` when `replace`).
pub fn publish(stage: &Path, dir: &Path, replace: bool) -> Result<(), OutputError> {
    let err = |source| OutputError {
        path: dir.to_path_buf(),
        source,
    };
    if dir.exists() {
        if !replace {
            return Err(err(std::io::Error::new(
                std::io::ErrorKind::AlreadyExists,
                "it exists already (use --force to replace it)",
            )));
        }
        std::fs::remove_dir_all(dir).map_err(err)?;
    }
    std::fs::rename(stage, dir).map_err(err)
}

/// Write the rows and their summary (shared by batch and merge).
pub fn write_rows(
    stage: &Path,
    rows: &[RunRow],
    manifest: &Manifest,
) -> Result<BatchSummary, OutputError> {
    let summary = summarise(
        rows,
        &manifest.methods,
        &manifest.baseline,
        manifest.runs,
        manifest.seed,
    );
    let mut value = serde_json::to_value(&summary).expect("plain data");
    value["scenario"] = serde_json::to_value(&manifest.scenario).expect("plain data");
    write_atomic(&stage.join("runs.csv"), &csv_bytes(rows))?;
    write_atomic(&stage.join("summary.json"), &json_bytes(&value))?;
    write_atomic(&stage.join("manifest.json"), &json_bytes(manifest))?;
    Ok(summary)
}

/// Write a batch's directory at `dir` (through a staging directory).
pub fn write_batch_dir(
    dir: &Path,
    spec: &BatchSpec,
    results: &[RunResult],
    manifest: &Manifest,
    replace: bool,
) -> Result<BatchSummary, OutputError> {
    let stage = staging(dir);
    if stage.exists() {
        std::fs::remove_dir_all(&stage).map_err(|source| OutputError {
            path: stage.clone(),
            source,
        })?;
    }
    let rows: Vec<RunRow> = results.iter().map(|r| r.row.clone()).collect();
    let summary = write_rows(&stage, &rows, manifest)?;
    let timings: Vec<TimingRow> = results
        .iter()
        .map(|r| TimingRow {
            world: r.row.world,
            method: &r.row.method,
            wall_ms: r.wall_ms,
        })
        .collect();
    write_atomic(&stage.join("timings.csv"), &csv_bytes(&timings))?;
    if spec.steps {
        let long: Vec<LongStepRow> = results
            .iter()
            .filter_map(|r| r.output.as_ref().map(|o| (r, o)))
            .flat_map(|(r, o)| {
                o.record.steps.iter().map(move |s| LongStepRow {
                    world: r.row.world,
                    method: &r.row.method,
                    step: s,
                })
            })
            .collect();
        write_atomic(&stage.join("steps.csv"), &csv_bytes(&long))?;
    }
    for r in results.iter().filter(|r| r.row.world == 0) {
        if let (Some(out), Some(prepared)) = (&r.output, &r.prepared) {
            let ex = stage.join("example").join(&r.row.method);
            write_run_dir(&ex, prepared, out)?;
            // Every example directory holds the priors of every method, for side-by-side figures.
            for m in &spec.methods {
                write_prior(&ex, m.name(), &prepared.prior(*m))?;
            }
        }
    }
    publish(&stage, dir, replace)?;
    Ok(summary)
}
