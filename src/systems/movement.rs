//! Stage 5: eq. (15): position, resource and heading of every flying UAV, each move checked by
//! the core as it is applied ([`crate::systems::safety::checked_move`]).

use crate::agents::{Steering, Uav, UavId, UavMode, flying_in_order};
use crate::metrics::Recorder;
use crate::mission::{Mission, UavLost};
use crate::planning::move_context::MoveContext;
use crate::planning::moves::{centre, move_angle, move_length};
use crate::scenario::Params;
use crate::systems::order::InIdOrder;
use crate::systems::safety::{MoveOverridden, checked_move};
use bevy_ecs::prelude::*;

/// Resource below this after a move counts as 0 (rounding of repeated sqrt 2 steps).
pub const RESOURCE_EPS: f64 = 1e-9;

/// Move every flying UAV, in index order, by the move the core's check lets it make (its
/// planner's, a host system's edit, the built-in return's, or the core's replacement), counted
/// in the decision shares by the rule that chose it. Each UAV is checked against the cells the
/// UAVs before it have just moved to, so no two moves made at once break S_u. A UAV whose
/// resource cannot pay for the move is Lost where it is, its resource 0.
#[allow(clippy::too_many_arguments)]
pub fn fly(
    mut mission: ResMut<Mission>,
    p: Res<Params>,
    mut rec: ResMut<Recorder>,
    mut lost: MessageWriter<UavLost>,
    mut overridden: MessageWriter<MoveOverridden>,
    mut order: InIdOrder<UavId>,
    mut uavs: Query<(&UavId, &mut Uav, &mut Steering)>,
) {
    let order = order.entities();
    let flying = flying_in_order(order, |e| uavs.get(e).ok().map(|(id, u, _)| (id, u)));
    if flying.is_empty() {
        return;
    }
    let mut moves = MoveContext::new(&p, &mission, flying);
    let mut in_the_way = Vec::new();
    for &(_, e) in order {
        let Ok((id, mut uav, mut steer)) = uavs.get_mut(e) else {
            continue;
        };
        if !uav.mode.flying() {
            continue;
        }
        if moves.in_the_way(id.0, &uav) {
            in_the_way.push(id.0);
        }
        let (d, kind, rejected) = checked_move(&mission, &p, &mut moves, id.0, &uav, &steer);
        if let Some(reason) = rejected {
            overridden.write(MoveOverridden {
                uav: id.0,
                step: mission.step,
                wanted: steer.next,
                applied: d,
                reason,
            });
        }
        rec.decision(kind);
        steer.next = Some(d);
        steer.kind = kind;
        let len = move_length(d);
        if uav.resource + RESOURCE_EPS < len {
            uav.resource = 0.0;
            uav.mode = UavMode::Lost;
            moves.remove(id.0);
            let pos = centre(uav.cell);
            rec.lost
                .push(Recorder::event(mission.step, id.0, None, pos));
            lost.write(UavLost {
                uav: id.0,
                step: mission.step,
                pos,
            });
            continue;
        }
        moves.commit_move(id.0, &uav, d);
        if d != glam::IVec2::ZERO {
            uav.cell += d;
            uav.heading = move_angle(d);
        }
        uav.resource = (uav.resource - len).max(0.0);
        if uav.resource < RESOURCE_EPS {
            uav.resource = 0.0;
        }
        uav.flown += len;
    }
    let plans = moves.plans();
    drop(moves);
    mission.plans = plans;
    mission.in_the_way = in_the_way;
}
