//! SAREnv (the open UAV search-and-rescue benchmark of lost-person heatmaps, `bullox/SAREnv`):
//! its datasets as environments, its scores computed natively, its five baseline planners, and
//! a lane-sweep planner built for its problem. `docs/SARENV.md` says what was measured and
//! every difference from SAREnv's rules.

pub mod baselines;
pub mod environment;
pub mod geojson;
pub mod lanes;
pub mod metrics;
pub mod npy;
pub mod path;
pub mod planners;
pub mod published;
pub mod table;
pub mod victims;
