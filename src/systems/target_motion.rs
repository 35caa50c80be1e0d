//! Stage 1: advance the clock and move every uncaptured target along eq. (1).

use crate::agents::Target;
use crate::plugin::{Mission, SimTime};
use crate::scenario::Params;
use bevy_ecs::prelude::*;
use bevy_time::Time;
use std::time::Duration;

/// k += 1; targets to their eq. (1) position at t = k (a captured target stays where it is).
pub fn advance(
    mut mission: ResMut<Mission>,
    mut time: ResMut<Time<SimTime>>,
    p: Res<Params>,
    mut targets: Query<&mut Target>,
) {
    mission.step += 1;
    time.advance_by(Duration::from_secs_f64(p.step_s));
    let t = f64::from(mission.step);
    for mut target in &mut targets {
        if target.captured.is_none() {
            target.pos = target.orbit.position(t);
        }
    }
}
