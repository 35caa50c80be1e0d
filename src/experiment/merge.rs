//! `swarmsearch merge`: combine shard directories into the result of an unsharded batch.

use super::batch::RunRow;
use super::files::{Manifest, publish, staging, write_rows};
use crate::output::OutputError;
use std::path::{Path, PathBuf};

/// Why shards cannot be merged.
#[derive(Debug, thiserror::Error)]
pub enum MergeError {
    /// A shard directory lacks a file.
    #[error("{}: missing {what} (is this a finished `swarmsearch batch --shard` directory?)", dir.display())]
    Missing {
        /// The shard directory.
        dir: PathBuf,
        /// The missing file.
        what: &'static str,
    },
    /// A file is unreadable or malformed.
    #[error("{}: {message}", file.display())]
    Bad {
        /// The file.
        file: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// The shards are not of one batch.
    #[error("{}: not from the same batch as {}: {what} differs", dir.display(), first.display())]
    Mismatch {
        /// Offending shard.
        dir: PathBuf,
        /// The first shard.
        first: PathBuf,
        /// Which part of the manifest differs.
        what: &'static str,
    },
    /// Worlds are missing.
    #[error("incomplete: {0}")]
    Incomplete(String),
    /// Output.
    #[error(transparent)]
    Output(#[from] OutputError),
}

fn read_shard(dir: &Path) -> Result<(Manifest, Vec<RunRow>), MergeError> {
    let mpath = dir.join("manifest.json");
    let rpath = dir.join("runs.csv");
    if !mpath.exists() {
        return Err(MergeError::Missing {
            dir: dir.into(),
            what: "manifest.json",
        });
    }
    if !rpath.exists() {
        return Err(MergeError::Missing {
            dir: dir.into(),
            what: "runs.csv",
        });
    }
    let text = std::fs::read_to_string(&mpath).map_err(|e| MergeError::Bad {
        file: mpath.clone(),
        message: e.to_string(),
    })?;
    let manifest: Manifest = serde_json::from_str(&text).map_err(|e| MergeError::Bad {
        file: mpath.clone(),
        message: e.to_string(),
    })?;
    let mut reader = csv::Reader::from_path(&rpath).map_err(|e| MergeError::Bad {
        file: rpath.clone(),
        message: e.to_string(),
    })?;
    let rows = reader
        .deserialize()
        .collect::<Result<Vec<RunRow>, _>>()
        .map_err(|e| MergeError::Bad {
            file: rpath.clone(),
            message: e.to_string(),
        })?;
    Ok((manifest, rows))
}

/// Check that `dirs` are the complete set of shards of one batch and write the merged batch.
pub fn merge(
    dirs: &[PathBuf],
    out: &Path,
    replace: bool,
) -> Result<super::BatchSummary, MergeError> {
    let first_dir = dirs
        .first()
        .ok_or_else(|| MergeError::Incomplete("no shard directories given".into()))?;
    let (first, _) = read_shard(first_dir)?;
    let count = first.shard.map_or(1, |s| s.count);
    let mut seen = vec![None::<PathBuf>; count as usize];
    let mut rows = Vec::new();
    for dir in dirs {
        let (m, r) = read_shard(dir)?;
        let mismatch = |what| MergeError::Mismatch {
            dir: dir.clone(),
            first: first_dir.clone(),
            what,
        };
        if m.scenario != first.scenario {
            return Err(mismatch("the scenario"));
        }
        if m.seed != first.seed {
            return Err(mismatch("the seed"));
        }
        if m.methods != first.methods || m.baseline != first.baseline {
            return Err(mismatch("the method list"));
        }
        if m.runs != first.runs {
            return Err(mismatch("the number of runs"));
        }
        if m.shard.map(|s| s.count) != first.shard.map(|s| s.count) {
            return Err(mismatch("the shard count"));
        }
        let index = m.shard.map_or(1, |s| s.index) as usize;
        if let Some(prev) = &seen[index - 1] {
            return Err(MergeError::Incomplete(format!(
                "shard {index}/{count} given twice: {} and {}",
                prev.display(),
                dir.display()
            )));
        }
        seen[index - 1] = Some(dir.clone());
        let expected = m.worlds.len() * m.methods.len();
        if r.len() != expected {
            return Err(MergeError::Incomplete(format!(
                "{} has {} runs of {expected}",
                dir.display(),
                r.len()
            )));
        }
        rows.extend(r);
    }
    let missing: Vec<String> = seen
        .iter()
        .enumerate()
        .filter(|(_, s)| s.is_none())
        .map(|(i, _)| format!("{}/{count}", i + 1))
        .collect();
    if !missing.is_empty() {
        return Err(MergeError::Incomplete(format!(
            "shard(s) {} missing",
            missing.join(", ")
        )));
    }
    let order = |m: &str| {
        first
            .methods
            .iter()
            .position(|x| x == m)
            .unwrap_or(usize::MAX)
    };
    rows.sort_by(|a, b| {
        a.world
            .cmp(&b.world)
            .then(order(&a.method).cmp(&order(&b.method)))
    });
    let mut manifest = first.clone();
    manifest.shard = None;
    manifest.worlds = (0..first.runs).collect();
    manifest.world_seeds = manifest
        .worlds
        .iter()
        .map(|w| crate::seeds::world_seed(first.seed, u64::from(*w)))
        .collect();
    manifest.command = std::env::args().collect();
    let stage = staging(out);
    let summary = write_rows(&stage, &rows, &manifest)?;
    publish(&stage, out, replace)?;
    Ok(summary)
}
