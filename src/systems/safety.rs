//! The core's check of every move, at the moment it is applied (MODEL.md section 2): eq. (2)'s
//! hard constraints hold whatever the planner, whatever a host system wrote, and whatever the
//! planner claims about its move ([`Steering::kind`] is a label, never a pass).
//!
//! [`checked_move`] is called by the movement stage for each flying UAV in index order, just
//! before the UAV moves, against the cells the UAVs before it have just moved to: a move is
//! applied only when [`allowed`](crate::planning::constraints::allowed) (a neighbour offset
//! within the turn limit, on the map, into the viability kernel of the static constraints and
//! R_safe from every other flying UAV); anything else is replaced by the allowed move nearest in
//! direction (or, with none, the fallback) and reported as a [`MoveOverridden`] message. A
//! move that would leave a UAV (Searching or Returning) less resource than the shortest course
//! home from where it leads, plus a margin, is replaced by the first move of that course
//! ([`crate::systems::reserve`]).

use crate::agents::{Steering, Uav};
use crate::mission::Mission;
use crate::planning::constraints::CandidateSet;
use crate::planning::decision::{DecisionKind, apf_choice, straightest};
use crate::planning::move_context::MoveContext;
use crate::planning::moves::NEIGHBOURS;
use crate::scenario::Params;
use crate::systems::reserve;
use bevy_ecs::prelude::Message;
use glam::IVec2;

/// Why the core replaced a move.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Rejection {
    /// No move was set (`Steering::next` was `None`).
    Missing,
    /// The move was not one of the eight neighbour offsets (x and y each in -1..=1, not both 0).
    NotANeighbour,
    /// The move broke eq. (2): past the turn limit, off the map, into a no-fly zone's margin or
    /// a state from which no allowed move goes on, or within R_safe of another UAV.
    Forbidden,
    /// The move would have left the UAV less resource than the shortest course home from where
    /// it leads, plus the reserve rule's margin ([`crate::systems::reserve`]).
    ReturnReserve,
}

/// The core replaced the move of a UAV (one message a replaced move). Its `Display` says what
/// was written, what flew and why.
#[derive(Message, Debug, Clone, Copy, PartialEq)]
pub struct MoveOverridden {
    /// The UAV's index.
    pub uav: u32,
    /// The step.
    pub step: u32,
    /// What `Steering::next` held.
    pub wanted: Option<IVec2>,
    /// The move applied instead.
    pub applied: IVec2,
    /// Why.
    pub reason: Rejection,
}

impl std::fmt::Display for MoveOverridden {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let why = match self.reason {
            Rejection::Missing => "no move (None)".to_string(),
            Rejection::NotANeighbour => format!(
                "({}, {}), not a neighbour offset (x and y each in -1..=1, not both 0)",
                self.wanted.unwrap_or_default().x,
                self.wanted.unwrap_or_default().y
            ),
            Rejection::Forbidden => format!(
                "({}, {}), a move eq. (2) forbids (turn limit, map, a no-fly zone's margin or a \
                 state with no way on, or R_safe from another UAV)",
                self.wanted.unwrap_or_default().x,
                self.wanted.unwrap_or_default().y
            ),
            Rejection::ReturnReserve => format!(
                "({}, {}), which would leave it short of resource for the way home",
                self.wanted.unwrap_or_default().x,
                self.wanted.unwrap_or_default().y
            ),
        };
        write!(
            f,
            "step {}: UAV {}'s Steering::next was {why}; the core flew ({}, {}) instead",
            self.step, self.uav, self.applied.x, self.applied.y
        )
    }
}

/// The move the core applies for flying UAV `id` (wanted: `steer.next`), the kind it counts,
/// and why it replaced the wanted move, if it did. `moves` holds the other flying UAVs where
/// they are now (those moved earlier this step at their new cells).
pub fn checked_move(
    mission: &Mission,
    p: &Params,
    moves: &mut MoveContext,
    id: u32,
    uav: &Uav,
    steer: &Steering,
) -> (IVec2, DecisionKind, Option<Rejection>) {
    let wanted = steer.next;
    // A planner's own label for an allowed move is kept, but no planner can claim the core's
    // replacement.
    let label = match steer.kind {
        DecisionKind::Overridden => DecisionKind::Custom,
        k => k,
    };
    let valid = wanted.filter(|d| NEIGHBOURS.contains(d));
    if let Some(d) = valid
        && moves.allows(id, uav, d)
        && reserve::keeps_reserve(mission, p, uav, d)
    {
        return (d, label, None);
    }
    let reason = match (wanted, valid) {
        (None, _) => Rejection::Missing,
        (Some(_), None) => Rejection::NotANeighbour,
        (Some(_), Some(d)) if moves.allows(id, uav, d) => Rejection::ReturnReserve,
        _ => Rejection::Forbidden,
    };
    let (next, kind) = match moves.candidates(id, uav) {
        CandidateSet::Fallback(d) => (d, DecisionKind::Fallback),
        CandidateSet::Options(opts) => {
            let mut next = match wanted {
                Some(d) if d != IVec2::ZERO => apf_choice(&opts, d.as_dvec2(), uav.heading),
                _ => straightest(&opts, uav.heading),
            };
            if !reserve::keeps_reserve(mission, p, uav, next) {
                next = homeward(mission, p, moves, id, uav, &opts);
            }
            (next, DecisionKind::Overridden)
        }
    };
    (next, kind, Some(reason))
}

/// The move home for a UAV short of its reserve: the first move of its shortest course home when
/// the core allows it (S_u may keep it off a move [`CandidateSet`] left out for room), else the
/// best of `opts` ([`reserve::least_way_home`]: the first move is then not among them, since `opts`
/// holds only moves the core allows).
fn homeward(
    mission: &Mission,
    p: &Params,
    moves: &mut MoveContext,
    id: u32,
    uav: &Uav,
    opts: &[IVec2],
) -> IVec2 {
    if let Some((d, _)) = reserve::first_move_home(mission, p, uav.cell, uav.heading)
        && moves.allows(id, uav, d)
    {
        return d;
    }
    reserve::least_way_home(mission, p, uav, opts)
}
