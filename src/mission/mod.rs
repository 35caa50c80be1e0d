//! The mission's state and its messages: what every system of the step reads and writes, kept
//! apart from the plugins that compose them, so that the systems depend on this module and the
//! plugins on the systems, never the other way round.

mod messages;

pub use messages::{MissionEnded, ReturnReason, TargetCaptured, UavLanded, UavLost, UavReturning};

use crate::prepared::PreparedWorld;
use bevy_ecs::prelude::Resource;
use std::sync::Arc;

/// Mission time, as a `bevy_time::Time` context: advances tau_k (step_s) per step.
#[derive(Debug, Clone, Copy, Default)]
pub struct SimTime;

/// The mission's progress.
#[derive(Debug, Clone, Resource)]
pub struct Mission {
    /// The world being flown.
    pub(crate) prepared: Arc<PreparedWorld>,
    /// The prior's name (`mtpm`, `tpm`, `mtpm_axis`, `uniform`).
    pub(crate) prior: &'static str,
    /// The planner's name (`aco_apf`, ...; `external` until a planner plugin names itself).
    pub(crate) planner: String,
    /// The step just completed (0 before the first).
    pub(crate) step: u32,
    /// Set when the mission ends.
    pub(crate) ended: Option<MissionEnded>,
    /// The bail-out plan each flying UAV holds ([`crate::planning::bailout`]), by UAV index:
    /// set by the core as it applies each step's moves.
    pub(crate) plans: Vec<(u32, crate::planning::bailout::Plan)>,
    /// The Returning UAVs (by index), as the mission state left them: Searching UAVs keep their
    /// plans clear of the way these are coming home ([`crate::planning::move_context`]).
    pub(crate) homebound: Vec<u32>,
    /// The Searching UAVs (by index) that were in a Returning UAV's way as the last step's moves
    /// were applied, with no move to keep clear ([`MoveContext::in_the_way`]).
    ///
    /// [`MoveContext::in_the_way`]: crate::planning::move_context::MoveContext::in_the_way
    pub(crate) in_the_way: Vec<u32>,
}

/// The mission's state is the core's: a host system reads it through these (a `ResMut<Mission>`
/// gives nothing to write, so no host can end a mission or move its clock behind the metrics).
impl Mission {
    /// The world being flown.
    pub fn prepared(&self) -> &Arc<PreparedWorld> {
        &self.prepared
    }

    /// The prior's name (`mtpm`, `tpm`, `mtpm_axis`, `uniform`).
    pub fn prior(&self) -> &'static str {
        self.prior
    }

    /// The planner's name (`aco_apf`, ...; `external` until a planner plugin names itself).
    pub fn planner(&self) -> &str {
        &self.planner
    }

    /// The step just completed (0 before the first).
    pub fn step(&self) -> u32 {
        self.step
    }

    /// How the mission ended, once it has.
    pub fn ended(&self) -> Option<MissionEnded> {
        self.ended
    }

    /// The method's name as outputs show it: the prior alone with the paper's planner
    /// (`mtpm`), else `prior+planner` (`uniform+lawnmower`).
    pub fn method_name(&self) -> String {
        crate::methods::method_label(self.prior, &self.planner)
    }
}

/// Who decides the moves of Returning UAVs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Resource, Default)]
pub enum ReturnHandling {
    /// The core: repulsions plus the unit return attraction (MODEL.md section 2), eq. (13).
    #[default]
    BuiltIn,
    /// The planner sets `Steering::next` for Returning UAVs too (still checked against eq. 2).
    Planner,
}
