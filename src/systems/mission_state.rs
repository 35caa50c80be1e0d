//! Stage 7: landing, loss, the return rule S_e (eq. 2), take-off and the end of the mission
//! (MODEL.md section 2).

use crate::agents::{Steering, Target, Uav, UavId, UavMode};
use crate::metrics::Recorder;
use crate::mission::{Mission, MissionEnded, ReturnReason, UavLanded, UavLost, UavReturning};
use crate::planning::moves::{centre, landing_airport};
use crate::scenario::{Params, ReturnPath};
use crate::systems::order::InIdOrder;
use bevy_ecs::prelude::*;

/// The return field's distance (cells) within which a Searching UAV in a Returning UAV's way,
/// with no move to keep clear, is sent home ([`ReturnReason::GiveWay`]): about an airport's
/// disc ([`crate::planning::move_context::AIRPORT_CLEARANCE`]) and two loops beyond it, where
/// UAVs circling in front of an airport would hold the Returning ones behind them.
pub const GIVE_WAY_HOME: f64 = 30.0;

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

/// S_e's threshold for a Searching UAV (eq. 2): lambda_e G + e_reserve, or, when it is more,
/// what the core's reserve rule needs: the shortest course home the turn limit allows from the
/// UAV's state plus the rule's margin and a move ([`crate::systems::reserve::switch_threshold`];
/// docs/MODEL-NOTES.md, "The reserve rule").
pub fn return_threshold(mission: &Mission, p: &Params, uav: &crate::agents::Uav) -> f64 {
    let base = p.lambda_e * distance_home(mission, p, uav.cell) + p.switches.e_reserve;
    if uav.resource > base {
        base.max(crate::systems::reserve::switch_threshold(mission, p, uav))
    } else {
        base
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
        let landing = landing_airport(&airports, p.land_radius, uav.cell);
        let mut land = |uav: &mut Uav, a: usize| {
            uav.mode = UavMode::Landed;
            rec.landings.push(Recorder::event(k, id.0, None, here));
            landed.write(UavLanded {
                uav: id.0,
                step: k,
                airport: a,
                resource: uav.resource,
            });
        };
        match uav.mode {
            UavMode::Returning => {
                if let Some(a) = landing {
                    land(&mut uav, a);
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
            } else if mission.in_the_way.binary_search(&id.0).is_ok()
                && distance_home(&mission, &p, uav.cell) <= GIVE_WAY_HOME
            {
                Some(ReturnReason::GiveWay)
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
                // A UAV sent home where it lands lands now (one more move could take it out of
                // the landing radius, with too little resource to turn back); one that has not
                // flown yet takes off first, as it always did.
                if uav.flown > 0.0
                    && let Some(a) = landing
                {
                    land(&mut uav, a);
                }
            }
        }
    }
    mission.homebound = uavs
        .iter()
        .filter(|(_, u, _)| u.mode == UavMode::Returning)
        .map(|(id, _, _)| id.0)
        .collect();
    mission.homebound.sort_unstable();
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
