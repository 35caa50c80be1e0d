//! `swarmsearch merge`: combine shard directories into the result of an unsharded batch.

use super::batch::RunRow;
use super::files::{Manifest, TimeRow, publish, staging, write_rows};
use crate::output::{OutputError, csv_bytes, write_atomic};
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

/// Copy the directory tree `from` to `to`.
fn copy_tree(from: &Path, to: &Path) -> Result<(), OutputError> {
    let err = |path: &Path| {
        let path = path.to_path_buf();
        move |source| OutputError { path, source }
    };
    std::fs::create_dir_all(to).map_err(err(to))?;
    for entry in std::fs::read_dir(from).map_err(err(from))? {
        let entry = entry.map_err(err(from))?;
        let (src, dst) = (entry.path(), to.join(entry.file_name()));
        if entry.file_type().map_err(err(&src))?.is_dir() {
            copy_tree(&src, &dst)?;
        } else {
            std::fs::copy(&src, &dst).map_err(err(&dst))?;
        }
    }
    Ok(())
}

fn bad(file: &Path, message: impl std::fmt::Display) -> MergeError {
    MergeError::Bad {
        file: file.to_path_buf(),
        message: message.to_string(),
    }
}

/// Every shard's `timings.csv`, in (world, method) order; `None` when a shard has none.
fn merged_timings(
    dirs: &[PathBuf],
    order: &dyn Fn(&str) -> usize,
) -> Result<Option<Vec<u8>>, MergeError> {
    let mut all: Vec<TimeRow> = Vec::new();
    for d in dirs {
        let path = d.join("timings.csv");
        if !path.exists() {
            return Ok(None);
        }
        let mut r = csv::Reader::from_path(&path).map_err(|e| bad(&path, e))?;
        for row in r.deserialize() {
            all.push(row.map_err(|e| bad(&path, e))?);
        }
    }
    all.sort_by_key(|t| (t.world, order(&t.method)));
    Ok(Some(csv_bytes(&all)))
}

/// Every shard's long `steps.csv` (`batch --steps`), rows in (world, method) order and each
/// run's rows in step order; `None` unless every shard has one.
fn merged_steps(
    dirs: &[PathBuf],
    order: &dyn Fn(&str) -> usize,
) -> Result<Option<Vec<u8>>, MergeError> {
    let mut header: Option<String> = None;
    let mut lines: Vec<((u32, usize), String)> = Vec::new();
    for d in dirs {
        let path = d.join("steps.csv");
        if !path.exists() {
            return Ok(None);
        }
        let text = std::fs::read_to_string(&path).map_err(|e| bad(&path, e))?;
        let mut it = text.lines();
        let head = it.next().unwrap_or_default().to_string();
        match &header {
            Some(h) if *h != head => return Err(bad(&path, "its columns differ from the others'")),
            _ => header = Some(head),
        }
        for (i, line) in it.enumerate() {
            let mut f = line.splitn(3, ',');
            let world = f.next().and_then(|w| w.parse().ok());
            let Some(world) = world else {
                return Err(bad(&path, format!("line {}: no world index", i + 2)));
            };
            let method = f.next().unwrap_or_default();
            lines.push(((world, order(method)), line.to_string()));
        }
    }
    // A stable sort: each run's rows keep their step order.
    lines.sort_by_key(|(k, _)| *k);
    let mut out = header.unwrap_or_default();
    out.push('\n');
    for (_, l) in lines {
        out.push_str(&l);
        out.push('\n');
    }
    Ok(Some(out.into_bytes()))
}

/// Check that `dirs` are the complete set of shards of one batch and write the merged batch:
/// its rows and summary, `timings.csv`, `steps.csv` when every shard has one, and the first
/// shard's `example/` (world 0), so that `swarmsearch report` draws the merged batch.
pub fn merge(
    dirs: &[PathBuf],
    out: &Path,
    replace: bool,
) -> Result<super::BatchSummary, MergeError> {
    let first_dir = dirs
        .first()
        .ok_or_else(|| MergeError::Incomplete("no shard directories given".into()))?;
    let (first, _) = read_shard(first_dir)?;
    let seeds = first.base_seeds();
    if first.runs == 0 || first.runs % seeds.len() as u32 != 0 {
        return Err(bad(
            &first_dir.join("manifest.json"),
            format!(
                "runs {} is not a positive multiple of the {} base seed(s)",
                first.runs,
                seeds.len()
            ),
        ));
    }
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
        if m.base_seeds() != seeds {
            return Err(mismatch("the base seed(s)"));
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
        .map(|w| first.world_seed(*w))
        .collect();
    manifest.command = std::env::args().collect();
    let by_index: Vec<PathBuf> = seen.into_iter().flatten().collect();
    let stage = staging(out);
    let written = (|| {
        let summary = write_rows(&stage, &rows, &manifest)?;
        if let Some(t) = merged_timings(&by_index, &order)? {
            write_atomic(&stage.join("timings.csv"), &t)?;
        }
        if let Some(t) = merged_steps(&by_index, &order)? {
            write_atomic(&stage.join("steps.csv"), &t)?;
        }
        // World 0 is the first shard's first world: its example is the merged batch's.
        let example = by_index[0].join("example");
        if example.is_dir() {
            copy_tree(&example, &stage.join("example"))?;
        }
        publish(&stage, out, replace)?;
        Ok(summary)
    })();
    if written.is_err() {
        let _ = std::fs::remove_dir_all(&stage);
    }
    written
}
