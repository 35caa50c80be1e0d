//! Stage 6: a target is captured when a flying UAV is within R_atk of it (after movement).

use crate::agents::{Target, TargetId, Uav, UavId, flying_in_order};
use crate::knowledge::SwarmKnowledge;
use crate::metrics::Recorder;
use crate::mission::{Mission, TargetCaptured};
use crate::scenario::Params;
use crate::systems::order::InIdOrder;
use bevy_ecs::prelude::*;

/// Capture every target within R_atk of a flying UAV; the lowest UAV index gets the credit, and
/// its holder of knowledge hears of it (the others through it).
#[allow(clippy::too_many_arguments)]
pub fn capture(
    mission: Res<Mission>,
    p: Res<Params>,
    mut rec: ResMut<Recorder>,
    mut know: ResMut<SwarmKnowledge>,
    mut out: MessageWriter<TargetCaptured>,
    mut uav_order: InIdOrder<UavId>,
    mut target_order: InIdOrder<TargetId>,
    uavs: Query<(&UavId, &Uav)>,
    mut targets: Query<(&TargetId, &mut Target)>,
) {
    let flying = flying_in_order(uav_order.entities(), |e| uavs.get(e).ok());
    for &(_, e) in target_order.entities() {
        let Ok((tid, mut t)) = targets.get_mut(e) else {
            continue;
        };
        if t.captured.is_some() {
            continue;
        }
        if let Some((uav, _)) = flying.iter().find(|(_, q)| q.distance(t.pos) <= p.r_atk) {
            t.captured = Some(mission.step);
            // The capturing UAV knows which target it took, and where.
            let h = know.holder_of(*uav);
            know.holders[h].record_capture(tid.0, t.pos, mission.step, 2.0 * p.r_atk);
            rec.captures
                .push(Recorder::event(mission.step, *uav, Some(tid.0), t.pos));
            out.write(TargetCaptured {
                target: tid.0,
                uav: *uav,
                step: mission.step,
                pos: t.pos,
            });
        }
    }
}
