//! Stage 1: advance the clock, move every uncaptured target by its motion model (eq. (1)'s orbit
//! by default, `crate::world::motion`), and clear the last step's decisions for the planner to
//! make anew.

use crate::agents::{Steering, Target, Uav, UavId};
use crate::mission::{Mission, SimTime};
use crate::scenario::Params;
use crate::world::Motion;
use bevy_ecs::prelude::*;
use bevy_time::Time;
use std::time::Duration;

/// k += 1; targets to their position at t = k (a captured target stays where it is). An orbit
/// is eq. (1) at t = k; the other models step from their position, the evasive one away from
/// the UAVs as they were at the end of the last step.
pub fn advance(
    mut mission: ResMut<Mission>,
    mut time: ResMut<Time<SimTime>>,
    p: Res<Params>,
    mut targets: Query<(&mut Target, Option<&mut Motion>)>,
    uavs: Query<(&UavId, &Uav)>,
    mut flying: Local<Vec<(u32, glam::DVec2)>>,
    mut positions: Local<Vec<glam::DVec2>>,
) {
    mission.step += 1;
    time.advance_by(Duration::from_secs_f64(p.step_s));
    let t = f64::from(mission.step);
    let mut gathered = false;
    for (mut target, motion) in &mut targets {
        if target.captured.is_some() {
            continue;
        }
        match motion {
            Some(mut m) if !m.is_orbit() => {
                if !gathered {
                    // In UAV index order: a target runs from the nearest, the first on a tie.
                    flying.clear();
                    flying.extend(
                        uavs.iter()
                            .filter(|(_, u)| u.mode.flying())
                            .map(|(id, u)| (id.0, crate::planning::moves::centre(u.cell))),
                    );
                    flying.sort_unstable_by_key(|(id, _)| *id);
                    positions.clear();
                    positions.extend(flying.iter().map(|(_, q)| *q));
                    gathered = true;
                }
                let area = crate::world::sightings::motion_area(&mission.prepared.world, &p);
                let (orbit, pos) = (target.orbit, target.pos);
                target.pos = m.advance(&orbit, pos, t, &area, &positions);
            }
            _ => target.pos = target.orbit.position(t),
        }
    }
}

/// The start of a step: no UAV has a move yet (`Steering::next` is `None`, its kind
/// `Custom`), so a planner that skips a UAV leaves it to the core's check, never to last step's
/// move. Until then `Steering` shows the decision of the step just completed.
pub fn clear_decisions(mut steering: Query<&mut Steering>) {
    for mut s in &mut steering {
        s.clear();
    }
}
