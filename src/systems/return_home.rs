//! The core's built-in return (MODEL.md section 2): every Returning UAV feels the obstacle and
//! UAV repulsions plus the unit return attraction (down the geodesic field, or straight to the
//! nearest airport), eq. (12) without the map edges, and takes the allowed move nearest the
//! force, eq. (13). It runs after the planner, for every planner, unless the planner takes the
//! Returning UAVs itself ([`ReturnHandling::Planner`]).

use crate::agents::{Steering, Uav, UavId, UavMode, flying_in_order};
use crate::knowledge::Known;
use crate::mission::Mission;
use crate::mission::ReturnHandling;
use crate::planning::constraints::CandidateSet;
use crate::planning::decision::{DecisionKind, apf_choice, straightest};
use crate::planning::forces::{ForceInput, total_force};
use crate::planning::move_context::MoveContext;
use crate::planning::moves::{centre, move_length};
use crate::scenario::{Params, ReturnPath};
use crate::systems::order::InIdOrder;
use bevy_ecs::prelude::*;
use glam::{DVec2, IVec2};

/// |F| at or below this counts as no force (as the paper's planner counts it).
const FORCE_EPS: f64 = crate::planning::forces::FORCE_EPS;

/// The unit return attraction of a UAV at `cell`: down the geodesic field, or straight to the
/// nearest airport.
pub fn home_direction(mission: &Mission, p: &Params, cell: IVec2) -> DVec2 {
    let here = centre(cell);
    let world = &mission.prepared.world;
    if p.switches.return_path == ReturnPath::Geodesic
        && let Some(g) = &mission.prepared.geodesic
        && let Some(d) = g.descent(cell)
    {
        return (d.as_dvec2() / move_length(d)).normalize_or_zero();
    }
    let nearest = world
        .airports
        .iter()
        .copied()
        .min_by(|a, b| a.distance(here).total_cmp(&b.distance(here)))
        .unwrap_or(here);
    (nearest - here).normalize_or_zero()
}

/// The built-in return's move for Returning UAV `id`: eq. (12)'s repulsions (from the others as
/// `moves` holds them) plus the unit return attraction and the strongest target attraction of
/// `free_targets`, APF hysteresis applied (its force kept in `steer`), then eq. (13) over the
/// allowed moves, or the fallback.
pub fn return_move(
    mission: &Mission,
    p: &Params,
    moves: &mut MoveContext,
    id: u32,
    uav: &Uav,
    steer: &mut Steering,
    free_targets: &[DVec2],
) -> (IVec2, DecisionKind) {
    let candidates = moves.candidates(id, uav);
    steer.force = total_force(&ForceInput {
        pos: centre(uav.cell),
        r_safe: p.r_safe,
        r_rep: p.r_rep,
        r_atk: p.r_atk,
        r_uav: p.r_uav,
        obstacles: &mission.prepared.world.obstacles,
        others: moves.others(),
        targets: free_targets,
        edges: None,
        home: Some(home_direction(mission, p, uav.cell)),
    });
    steer.apply_hold(p.apf_hold, FORCE_EPS);
    match candidates {
        CandidateSet::Fallback(d) => (d, DecisionKind::Fallback),
        CandidateSet::Options(opts) if steer.force.length() > FORCE_EPS => (
            apf_choice(&opts, steer.force, uav.heading),
            DecisionKind::Apf,
        ),
        // The unit attraction cancelled exactly: straight on (eq. 13 along the heading).
        CandidateSet::Options(opts) => (straightest(&opts, uav.heading), DecisionKind::Apf),
    }
}

/// Steer every Returning UAV home, in UAV index order.
#[allow(clippy::too_many_arguments)]
pub fn steer_home(
    mission: Res<Mission>,
    p: Res<Params>,
    handling: Res<ReturnHandling>,
    known: Known,
    mut uav_order: InIdOrder<UavId>,
    mut uavs: Query<(&UavId, &Uav, &mut Steering)>,
) {
    if *handling != ReturnHandling::BuiltIn {
        return;
    }
    let order = uav_order.entities();
    let flying = flying_in_order(order, |e| uavs.get(e).ok().map(|(id, u, _)| (id, u)));
    if !order.iter().any(|&(_, e)| {
        uavs.get(e)
            .is_ok_and(|(_, u, _)| u.mode == UavMode::Returning)
    }) {
        return;
    }
    // The contacts each UAV knows of attract it (within R_uav): under the paper's sensor every
    // uncaptured target within R_uav of a flying UAV is one.
    let mut contacts: Vec<DVec2> = Vec::new();
    let mut moves = MoveContext::new(&p, &mission, flying);
    for &(_, e) in order {
        let Ok((id, uav, mut steer)) = uavs.get_mut(e) else {
            continue;
        };
        if uav.mode != UavMode::Returning {
            continue;
        }
        let known_here = known.contacts(id.0);
        crate::knowledge::contact_positions(known_here, mission.step, &mut contacts);
        let (next, kind) = return_move(&mission, &p, &mut moves, id.0, uav, &mut steer, &contacts);
        steer.next = Some(next);
        steer.kind = kind;
    }
}
