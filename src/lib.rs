//! # swarmsearch
//!
//! Cooperative search of moving targets by a swarm of fixed-wing UAVs with the modified target
//! probability map (MTPM) of *Cooperative Search Optimization of an Unknown Dynamic Target Based
//! on the Modified TPM*, as a headless Bevy plugin and a scenario runner. `MODEL.md` in the
//! project's shared folder fixes what the paper leaves open; `docs/MODEL-NOTES.md` records the
//! decisions made beyond it. Doc comments cite the paper's equation numbers.
//!
//! Data flows scenario -> world -> maps -> forces -> decision -> movement -> metrics -> outputs,
//! and so do the modules.

pub mod agents;
pub mod experiment;
pub mod maps;
pub mod methods;
pub mod metrics;
pub mod output;
pub mod planning;
pub mod plugin;
pub mod prepared;
pub mod report;
pub mod runner;
pub mod scenario;
pub mod seeds;
pub mod systems;
pub mod world;

/// The main types, for `use swarmsearch::prelude::*`.
pub mod prelude {
    pub use crate::agents::{Target, TargetId, Uav, UavId, UavMode};
    pub use crate::maps::{CoverageMap, PheromoneMap, ProbabilityMap};
    pub use crate::methods::{METHODS, PriorMethod};
    pub use crate::metrics::{Recorder, Recording, StepMetrics};
    pub use crate::plugin::{
        Mission, MissionEnded, SimTime, SwarmSearchPlugin, SwarmStep, SwarmSystems, TargetCaptured,
        UavLanded, UavLost, UavReturning,
    };
    pub use crate::prepared::PreparedWorld;
    pub use crate::runner::{MissionOutput, RunSummary, run_mission};
    pub use crate::scenario::{Params, Profile, Scenario, ScenarioError, load_scenario};
    pub use crate::world::{Airport, Obstacle, WorldSpec};
}
