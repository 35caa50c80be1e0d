//! What planners share: the prior sightings the swarm knows, the moves eq. (2) allows a UAV, and
//! the target chase of eq. (11).

use crate::agents::Target;
use crate::methods::Observation;
use crate::planning::decision::apf_choice;
use crate::planning::moves::centre;
use crate::scenario::Params;
use bevy_ecs::prelude::Resource;
use glam::{DVec2, IVec2};

pub use crate::knowledge::contact_positions;
pub use crate::planning::move_context::MoveContext;

/// What the swarm knows of the targets before the mission: target i's prior sightings
/// (positions, speeds, headings at t <= 0, MODEL.md section 4), the last at t = 0. Empty lists
/// when the prior uses none (`uniform`). The index is the target's; which targets exist, and
/// where they are now, a planner learns only by detecting them (`Target::detected`).
#[derive(Debug, Clone, Default, Resource)]
pub struct Sightings(pub Vec<Vec<Observation>>);

/// The positions of the detected, uncaptured targets, in target index order: the ground truth
/// behind the paper's assumption (i). The built-in planners read the contacts the swarm holds
/// instead ([`contact_positions`], [`crate::knowledge::Known`]), which under the paper's sensor
/// are the same.
pub fn detected_targets<'a>(targets: impl Iterator<Item = &'a Target>) -> Vec<DVec2> {
    targets
        .filter(|t| t.detected && t.captured.is_none())
        .map(|t| t.pos)
        .collect()
}

/// Whether a detected, uncaptured target is within R_uav of `cell`: the chase of eq. (11) acts.
pub fn target_in_range(p: &Params, cell: IVec2, targets: &[DVec2]) -> bool {
    let here = centre(cell);
    targets.iter().any(|t| t.distance(here) <= p.r_uav)
}

/// The allowed move nearest in direction to `dir` (eq. 13's rule with F = `dir`): ties to the
/// move nearest the heading.
pub fn towards(options: &[IVec2], dir: DVec2, heading: f64) -> IVec2 {
    apf_choice(options, dir, heading)
}
