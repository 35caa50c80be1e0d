//! Stage 7: landing, loss, the return rule S_e (eq. 2), take-off and the end of the mission
//! (MODEL.md section 2).

use crate::agents::{Steering, Target, Uav, UavId, UavMode};
use crate::metrics::Recorder;
use crate::mission::{Mission, MissionEnded, ReturnReason, UavLanded, UavLost, UavReturning};
use crate::planning::moves::centre;
use crate::scenario::{Params, ReturnPath};
use crate::systems::order::InIdOrder;
use bevy_ecs::prelude::*;

/// The distance home used by S_e: G at the cell, or straight to the nearest airport.
pub fn distance_home(mission: &Mission, p: &Params, cell: glam::IVec2) -> f64 {
    if p.switches.return_path == ReturnPath::Geodesic
        && let Some(g) = &mission.prepared.geodesic
    {
        return g.at(cell);
    }
    let here = centre(cell);
    mission
        .prepared
        .world
        .airports
        .iter()
        .map(|a| a.distance(here))
        .fold(f64::INFINITY, f64::min)
}

/// Cells within which of S_e's threshold the turn the way home needs is measured: more than a
/// U-turn under a 45-degree turn limit at a wall costs.
pub const TURN_ALLOWANCE: f64 = 16.0;

/// S_e's threshold for a Searching UAV (eq. 2): lambda_e G + e_reserve, plus, when the UAV heads
/// more than 45 degrees off its way home and its resource is within [`TURN_ALLOWANCE`] of that,
/// the extra length the turn limit forces on the shortest course home from its heading
/// ([`crate::planning::home_course`]; docs/MODEL-NOTES.md, "S_e counts the turn home").
pub fn return_threshold(mission: &Mission, p: &Params, uav: &crate::agents::Uav) -> f64 {
    let g = distance_home(mission, p, uav.cell);
    let base = p.lambda_e * g + p.switches.e_reserve;
    let Some(viable) = mission.prepared.viable.as_ref() else {
        return base;
    };
    if uav.resource > base + TURN_ALLOWANCE {
        return base;
    }
    let home = crate::systems::return_home::home_direction(mission, p, uav.cell);
    let heading = glam::DVec2::new(libm::cos(uav.heading), libm::sin(uav.heading));
    if home == glam::DVec2::ZERO || heading.dot(home) >= std::f64::consts::FRAC_1_SQRT_2 - 1e-9 {
        return base;
    }
    let distance = |c: glam::IVec2| distance_home(mission, p, c);
    let q = crate::planning::home_course::HomeQuery {
        viable,
        airports: &mission.prepared.world.airports,
        land_radius: p.land_radius,
        phi_max: p.phi_max,
        distance: &distance,
    };
    match crate::planning::home_course::course_home(&q, uav.cell, uav.heading) {
        Some((_, len)) => base + (len - g).max(0.0),
        None => base,
    }
}

/// Update every UAV's mode, then end the mission when no UAV is flying or waiting, or at
/// max_steps.
#[allow(clippy::too_many_arguments)]
pub fn update_modes(
    mut mission: ResMut<Mission>,
    p: Res<Params>,
    mut rec: ResMut<Recorder>,
    mut order: InIdOrder<UavId>,
    mut uavs: Query<(&UavId, &mut Uav, &Steering)>,
    targets: Query<&Target>,
    mut returning: MessageWriter<UavReturning>,
    mut landed: MessageWriter<UavLanded>,
    mut lost: MessageWriter<UavLost>,
    mut ended: MessageWriter<MissionEnded>,
) {
    let k = mission.step;
    let all_captured = targets.iter().all(|t| t.captured.is_some());
    let airports = mission.prepared.world.airports.clone();
    for &(_, e) in order.entities() {
        let Ok((id, mut uav, steer)) = uavs.get_mut(e) else {
            continue;
        };
        let here = centre(uav.cell);
        match uav.mode {
            UavMode::Returning => {
                if let Some(a) = airports
                    .iter()
                    .position(|a| a.distance(here) <= p.land_radius)
                {
                    uav.mode = UavMode::Landed;
                    rec.landings.push(Recorder::event(k, id.0, None, here));
                    landed.write(UavLanded {
                        uav: id.0,
                        step: k,
                        airport: a,
                        resource: uav.resource,
                    });
                    continue;
                }
            }
            UavMode::Waiting if k + 1 >= uav.launch_step => uav.mode = UavMode::Searching,
            _ => {}
        }
        if uav.mode.flying() && uav.resource <= 0.0 {
            uav.mode = UavMode::Lost;
            rec.lost.push(Recorder::event(k, id.0, None, here));
            lost.write(UavLost {
                uav: id.0,
                step: k,
                pos: here,
            });
            continue;
        }
        if uav.mode == UavMode::Searching {
            let threshold = return_threshold(&mission, &p, &uav);
            let reason = if all_captured {
                Some(ReturnReason::AllCaptured)
            } else if uav.resource <= threshold {
                Some(ReturnReason::Resource)
            } else if steer.request_return {
                Some(ReturnReason::Planner)
            } else {
                None
            };
            if let Some(reason) = reason {
                uav.mode = UavMode::Returning;
                returning.write(UavReturning {
                    uav: id.0,
                    step: k,
                    reason,
                    resource: uav.resource,
                });
            }
        }
    }
    let done = uavs
        .iter()
        .all(|(_, u, _)| matches!(u.mode, UavMode::Landed | UavMode::Lost));
    if done || k >= p.max_steps {
        let e = MissionEnded {
            step: k,
            timed_out: !done,
        };
        mission.ended = Some(e);
        ended.write(e);
    }
}
