//! The core's check of every move a planner of your own chose (MODEL.md section 2): eq. (2)'s
//! hard constraints hold whatever the planner. A move that is not a neighbour offset is an error
//! naming the UAV; a forbidden move, or none, is replaced by an allowed one and counted as
//! overridden; with no allowed move the fallback flies, as for every planner.

use crate::agents::{Steering, Uav, UavId, flying_in_order};
use crate::metrics::Recorder;
use crate::mission::Mission;
use crate::planners::MoveContext;
use crate::planning::constraints::CandidateSet;
use crate::planning::decision::{DecisionKind, apf_choice, straightest};
use crate::planning::moves::NEIGHBOURS;
use crate::scenario::Params;
use crate::systems::order::InIdOrder;
use bevy_ecs::error::BevyError;
use bevy_ecs::prelude::*;
use glam::IVec2;

/// A planner set a move that is not one of the eight neighbour offsets.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error(
    "step {step}: UAV {uav}'s Steering::next is ({}, {}), not a neighbour offset \
     (x and y each in -1..=1, not both 0); it was replaced by an allowed move",
    next.x, next.y
)]
pub struct BadMove {
    /// The UAV's index.
    pub uav: u32,
    /// The step.
    pub step: u32,
    /// What the planner wrote.
    pub next: IVec2,
}

/// Check the moves of every flying UAV whose move no built-in rule chose, in index order.
///
/// Returns the first [`BadMove`] (after replacing every bad move), which Bevy's error handler
/// reports (it panics by default; an app may set another handler).
pub fn enforce_constraints(
    mission: Res<Mission>,
    p: Res<Params>,
    mut rec: ResMut<Recorder>,
    mut order: InIdOrder<UavId>,
    mut uavs: Query<(&UavId, &Uav, &mut Steering)>,
) -> Result<(), BevyError> {
    let order = order.entities();
    let unchecked = |(_, u, s): (&UavId, &Uav, &Steering)| u.mode.flying() && !s.kind.trusted();
    if !order.iter().any(|&(_, e)| uavs.get(e).is_ok_and(unchecked)) {
        return Ok(());
    }
    let flying = flying_in_order(order, |e| uavs.get(e).ok().map(|(id, u, _)| (id, u)));
    let mut moves = MoveContext::new(&p, &mission, flying);
    let mut first_error = None;
    for &(_, e) in order {
        let Ok((id, uav, mut steer)) = uavs.get_mut(e) else {
            continue;
        };
        if !uav.mode.flying() || steer.kind.trusted() {
            continue;
        }
        let wanted = steer.next;
        if let Some(d) = wanted
            && !NEIGHBOURS.contains(&d)
            && first_error.is_none()
        {
            first_error = Some(BadMove {
                uav: id.0,
                step: mission.step,
                next: d,
            });
        }
        let (next, kind) = match moves.candidates(id.0, uav) {
            CandidateSet::Fallback(d) => (d, DecisionKind::Fallback),
            CandidateSet::Options(opts) => match wanted {
                Some(d) if opts.contains(&d) => (d, DecisionKind::Custom),
                Some(d) if d != IVec2::ZERO => (
                    apf_choice(&opts, d.as_dvec2(), uav.heading),
                    DecisionKind::Overridden,
                ),
                _ => (straightest(&opts, uav.heading), DecisionKind::Overridden),
            },
        };
        rec.decision(kind);
        steer.next = Some(next);
        steer.kind = kind;
    }
    match first_error {
        Some(e) => Err(e.into()),
        None => Ok(()),
    }
}
