//! # swarmsearch
//!
//! Cooperative search of moving targets by a swarm of fixed-wing UAVs with the modified target
//! probability map (MTPM) of *Cooperative Search Optimization of an Unknown Dynamic Target Based
//! on the Modified TPM*, as a headless Bevy plugin and a scenario runner. `docs/MODEL.md` is the
//! model as implemented, equation by equation; `docs/MODEL-NOTES.md` records the decisions made
//! beyond the paper. Doc comments cite the paper's equation numbers.
//!
//! Data flows scenario -> world -> maps -> forces -> decision -> movement -> metrics -> outputs,
//! and so do the modules.

pub mod agents;
pub mod bench;
pub mod driver;
pub mod experiment;
pub mod fast;
pub mod knowledge;
pub mod maps;
pub mod methods;
pub mod metrics;
pub mod mission;
pub mod output;
pub mod paper;
pub mod planners;
pub mod planning;
pub mod plugin;
pub mod prepared;
pub mod report;
pub mod runner;
pub mod sarenv;
pub mod scenario;
pub mod schedule;
pub mod seeds;
pub mod systems;
pub mod world;

/// The main types, for `use swarmsearch::prelude::*`: what a host app and a planner of your
/// own touch.
pub mod prelude {
    pub use crate::agents::{Steering, Target, TargetId, Uav, UavId, UavMode, UavRng};
    pub use crate::maps::{CoverageMap, Maps, PheromoneMap, ProbabilityMap, cell_index};
    pub use crate::methods::{METHODS, Method, PRIORS, PriorMethod};
    pub use crate::metrics::{Recorder, Recording, StepMetrics};
    pub use crate::mission::{
        Mission, MissionEnded, ReturnReason, SimTime, TargetCaptured, UavLanded, UavLost,
        UavReturning,
    };
    pub use crate::planners::{
        MoveContext, Planner, PlannerPlugin, PlannerRef, PluginPlanner, ReturnHandling, Sightings,
    };
    pub use crate::planning::constraints::CandidateSet;
    pub use crate::planning::decision::DecisionKind;
    pub use crate::planning::moves::NEIGHBOURS;
    pub use crate::plugin::{PluginError, SwarmCorePlugin, SwarmSearchPlugins};
    pub use crate::prepared::PreparedWorld;
    pub use crate::prepared::SetupError;
    pub use crate::runner::{MissionOutput, RunSummary, run_mission};
    pub use crate::scenario::{Params, Profile, Scenario, ScenarioError, load_scenario};
    pub use crate::schedule::{
        SimulationControl, SwarmStep, SwarmStepSystems, SwarmSystems, run_step,
    };
    pub use crate::systems::safety::{MoveOverridden, Rejection};
    pub use crate::world::{Airport, Obstacle, WorldSpec};
    pub use bevy_app::PluginGroup;
    pub use glam::{DVec2, IVec2, Vec2};
}
