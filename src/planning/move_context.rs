//! The moves eq. (2) allows the flying UAVs of one step (MODEL.md sections 2 and 6): what the
//! core checks every move against, and what it hands every planner. It belongs to the core: a
//! planner asks it, and the core asks it again when it applies the move.

use crate::agents::{Uav, others_of};
use crate::mission::Mission;
use crate::planning::constraints::{CandidateSet, ConstraintInput, allowed, candidate_set};
use crate::planning::forces::{ForceInput, total_force};
use crate::planning::moves::centre;
use crate::planning::viable::ViableSet;
use crate::scenario::Params;
use crate::world::Obstacle;
use glam::{DVec2, IVec2};

/// The candidate sets of eq. (2) for the flying UAVs of one step: S_p (turn limit), the map,
/// S_o (R_safe from obstacle boundaries) and S_u (R_safe from the other flying UAVs' cells at
/// the start of the decision: MODEL.md section 6's shared snapshot).
pub struct MoveContext<'a> {
    p: &'a Params,
    obstacles: &'a [Obstacle],
    viable: Option<&'a ViableSet>,
    flying: Vec<(u32, DVec2)>,
    others: Vec<DVec2>,
}

impl<'a> MoveContext<'a> {
    /// The context of a step: `flying` holds (index, cell centre) of every flying UAV.
    pub fn new(p: &'a Params, mission: &'a Mission, flying: Vec<(u32, DVec2)>) -> Self {
        Self {
            p,
            obstacles: &mission.prepared.world.obstacles,
            viable: mission.prepared.viable.as_ref(),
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
        candidate_set(uav.cell, uav.heading, &self.input(uav))
    }

    /// Whether UAV `id` may make the move `d` ([`allowed`]: a member of its candidate set's
    /// options).
    pub fn allows(&mut self, id: u32, uav: &Uav, d: IVec2) -> bool {
        others_of(&self.flying, id, &mut self.others);
        allowed(uav.cell, uav.heading, d, &self.input(uav))
    }

    /// UAV `id` no longer flies (it was lost): the UAVs asked about after it do not see it.
    pub fn remove(&mut self, id: u32) {
        self.flying.retain(|(j, _)| *j != id);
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

    fn input(&self, uav: &Uav) -> ConstraintInput<'_> {
        ConstraintInput {
            width: self.p.width,
            height: self.p.height,
            phi_max: self.p.phi_max,
            r_safe: self.p.r_safe,
            obstacles: self.obstacles,
            others: &self.others,
            hard: self.p.switches.hard_constraints,
            viable: self.viable,
            returning: uav.mode == crate::agents::UavMode::Returning,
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
