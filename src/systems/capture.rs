//! Stage 6: a target is captured when a flying UAV is within R_atk of it (after movement).

use crate::agents::{Target, TargetId, Uav, UavId, flying_positions};
use crate::metrics::Recorder;
use crate::plugin::{Mission, TargetCaptured};
use crate::scenario::Params;
use bevy_ecs::prelude::*;

/// Capture every target within R_atk of a flying UAV; the lowest UAV index gets the credit.
pub fn capture(
    mission: Res<Mission>,
    p: Res<Params>,
    mut rec: ResMut<Recorder>,
    mut out: MessageWriter<TargetCaptured>,
    uavs: Query<(&UavId, &Uav)>,
    mut targets: Query<(&TargetId, &mut Target)>,
) {
    let flying = flying_positions(uavs.iter().sort::<&UavId>());
    for (tid, mut t) in targets.iter_mut().sort::<&TargetId>() {
        if t.captured.is_some() {
            continue;
        }
        if let Some((uav, _)) = flying.iter().find(|(_, q)| q.distance(t.pos) <= p.r_atk) {
            t.captured = Some(mission.step);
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
