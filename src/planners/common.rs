//! What planners share: the prior sightings the swarm knows, the moves eq. (2) allows a UAV, and
//! the target chase of eq. (11).

use crate::agents::{Target, Uav, others_of};
use crate::methods::Observation;
use crate::mission::Mission;
use crate::planning::constraints::{CandidateSet, ConstraintInput, candidate_set};
use crate::planning::decision::apf_choice;
use crate::planning::forces::{ForceInput, total_force};
use crate::planning::moves::centre;
use crate::scenario::Params;
use crate::world::Obstacle;
use bevy_ecs::prelude::Resource;
use glam::{DVec2, IVec2};

/// What the swarm knows of the targets before the mission: target i's prior sightings
/// (positions, speeds, headings at t <= 0, MODEL.md section 4), the last at t = 0. Empty lists
/// when the prior uses none (`uniform`). The index is the target's; which targets exist, and
/// where they are now, a planner learns only by detecting them (`Target::detected`).
#[derive(Debug, Clone, Default, Resource)]
pub struct Sightings(pub Vec<Vec<Observation>>);

/// The candidate sets of eq. (2) for the flying UAVs of one step: S_p (turn limit), the map,
/// S_o (R_safe from obstacle boundaries) and S_u (R_safe from the other flying UAVs' cells at
/// the start of the decision: MODEL.md section 6's shared snapshot).
pub struct MoveContext<'a> {
    p: &'a Params,
    obstacles: &'a [Obstacle],
    flying: Vec<(u32, DVec2)>,
    others: Vec<DVec2>,
}

impl<'a> MoveContext<'a> {
    /// The context of a step: `flying` holds (index, cell centre) of every flying UAV.
    pub fn new(p: &'a Params, mission: &'a Mission, flying: Vec<(u32, DVec2)>) -> Self {
        Self {
            p,
            obstacles: &mission.prepared.world.obstacles,
            others: Vec::with_capacity(flying.len()),
            flying,
        }
    }

    /// The flying UAVs, (index, cell centre), in index order.
    pub fn flying(&self) -> &[(u32, DVec2)] {
        &self.flying
    }

    /// The moves UAV `id` may make: S_op, or the one forced move when no move satisfies every
    /// constraint (MODEL.md section 2's fallback).
    pub fn candidates(&mut self, id: u32, uav: &Uav) -> CandidateSet {
        others_of(&self.flying, id, &mut self.others);
        candidate_set(uav.cell, uav.heading, &self.input())
    }

    /// UAV `id` has chosen its move to `cell`: the UAVs asked about after it see its next
    /// position rather than its current one, so two UAVs moving at once cannot break S_u
    /// (each later one keeps R_safe from where the earlier ones will be). The paper's planner
    /// checks every UAV against the snapshot instead (MODEL.md section 6).
    pub fn commit(&mut self, id: u32, cell: IVec2) {
        if let Some(f) = self.flying.iter_mut().find(|(j, _)| *j == id) {
            f.1 = crate::planning::moves::centre(cell);
        }
    }

    /// The positions of the flying UAVs other than the one last asked about.
    pub fn others(&self) -> &[DVec2] {
        &self.others
    }

    fn input(&self) -> ConstraintInput<'_> {
        ConstraintInput {
            width: self.p.width,
            height: self.p.height,
            phi_max: self.p.phi_max,
            r_safe: self.p.r_safe,
            obstacles: self.obstacles,
            others: &self.others,
            hard: self.p.switches.hard_constraints,
        }
    }

    /// The APF force on a Searching UAV at `cell` (eq. 12 without the return), as the paper's
    /// planner feels it: obstacle, UAV and (with `apf.edge_repulsion`) map-edge repulsions plus
    /// the strongest attraction of a target of `targets` within R_uav (eq. 11). Zero when
    /// nothing acts. Call after [`Self::candidates`] for the same UAV (it uses the same others).
    pub fn chase_force(&self, cell: IVec2, targets: &[DVec2]) -> DVec2 {
        let p = self.p;
        total_force(&ForceInput {
            pos: centre(cell),
            r_safe: p.r_safe,
            r_rep: p.r_rep,
            r_atk: p.r_atk,
            r_uav: p.r_uav,
            obstacles: self.obstacles,
            others: &self.others,
            targets,
            edges: p
                .switches
                .edge_repulsion
                .then(|| (f64::from(p.width), f64::from(p.height))),
            home: None,
        })
    }
}

/// Where the contacts of `contacts` (a UAV's, in id order) are expected at step `k`, into `out`.
pub fn contact_positions(contacts: &[crate::knowledge::Contact], k: u32, out: &mut Vec<DVec2>) {
    out.clear();
    out.extend(contacts.iter().map(|c| c.predicted(k)));
}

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
