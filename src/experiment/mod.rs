//! Experiments over many worlds: statistics (batch, sweep and merge come with them).

pub mod stats;
