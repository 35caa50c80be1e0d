//! Experiments over many worlds: the paired Monte Carlo batch, its statistics, sweeps, shards
//! and merging.

pub mod aggregate;
pub mod batch;
pub mod files;
pub mod merge;
pub mod stats;
pub mod sweep;
pub mod variation;

pub use aggregate::{BatchSummary, PAPER, summarise};
pub use batch::{BatchError, BatchSpec, Progress, RunRow, Shard, run_batch};
