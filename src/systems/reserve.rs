//! The core's reserve rule (MODEL.md section 2, "the return"): no move may leave a flying UAV
//! less resource than the shortest course home the turn limit allows from where the move takes
//! it, plus a margin. It holds whatever the planner and whichever UAV mode: a Searching UAV
//! whose planner would fly it past the point of no return is turned home instead, and S_e
//! (eq. 2) sends it home before that.
//!
//! The course is measured ([`crate::planning::home_course`]) only when the resource left comes
//! within [`WINDOW`] cells of the return field's distance G: farther out the turn limit cannot
//! cost that much except in a corridor more than about [`WINDOW`] / 2 cells deep that a UAV
//! cannot turn in (docs/MODEL-NOTES.md, "The reserve rule").

use crate::agents::{Uav, UavMode};
use crate::mission::Mission;
use crate::planning::home_course::{HomeQuery, course_home};
use crate::planning::moves::{landing_airport, move_angle, move_length};
use crate::scenario::Params;
use crate::systems::mission_state::distance_home;
use glam::IVec2;

/// Cells of resource a UAV keeps beyond the shortest course home from where each move takes it
/// (at least `uavs.e_reserve`): room for what other UAVs close by make it fly beyond that course
/// (S_u), such as waiting a loop or two (8 moves each) behind another before it can turn in to
/// land. On the hostile planners' worlds of `tests/adversarial.rs`, 8, 16, 24 and 32 cells lost
/// 47, 7, 6 and 1 UAVs (docs/MODEL-NOTES.md, "The reserve rule").
pub const RETURN_MARGIN: f64 = 32.0;

/// Cells beyond G within which the course home is measured: the most the turn limit is taken
/// to add to G (a U-turn in the open costs about 4; a U-turn at the end of a corridor of
/// depth n about 2 n).
pub const WINDOW: f64 = 64.0;

/// The margin of the rule: [`RETURN_MARGIN`], at least `uavs.e_reserve`.
pub fn margin(p: &Params) -> f64 {
    RETURN_MARGIN.max(p.switches.e_reserve)
}

/// Whether the rule applies: with hard constraints and the world's viability kernel.
pub fn applies(mission: &Mission, p: &Params) -> bool {
    p.switches.hard_constraints && mission.prepared.viable.is_some()
}

/// Whether `cell` is one a Returning UAV lands in.
fn lands(mission: &Mission, p: &Params, cell: IVec2) -> bool {
    landing_airport(&mission.prepared.world.airports, p.land_radius, cell).is_some()
}

/// The length of the shortest course home, within the turn limit and the Returning kernel, of
/// a UAV at `cell` heading `heading` (`None`: none found). A Returning UAV in a cell it lands
/// in needs nothing more; any other UAV makes at least one move.
pub fn course_length(
    mission: &Mission,
    p: &Params,
    cell: IVec2,
    heading: f64,
    returning: bool,
) -> Option<f64> {
    if returning && lands(mission, p, cell) {
        return Some(0.0);
    }
    first_move_home(mission, p, cell, heading).map(|(_, len)| len)
}

/// The first move and length of the shortest course home from `cell` heading `heading`.
pub fn first_move_home(
    mission: &Mission,
    p: &Params,
    cell: IVec2,
    heading: f64,
) -> Option<(IVec2, f64)> {
    let viable = mission.prepared.viable.as_ref()?;
    let distance = |c: IVec2| distance_home(mission, p, c);
    let q = HomeQuery {
        viable,
        airports: &mission.prepared.world.airports,
        land_radius: p.land_radius,
        phi_max: p.phi_max,
        distance: &distance,
    };
    course_home(&q, cell, heading)
}

/// Whether the move `d` keeps flying UAV `uav` within the rule: the resource it leaves is at
/// least the shortest course home from the state it reaches plus [`margin`] (always, without
/// the rule).
pub fn keeps_reserve(mission: &Mission, p: &Params, uav: &Uav, d: IVec2) -> bool {
    if !applies(mission, p) {
        return true;
    }
    let left = uav.resource - move_length(d);
    let next = uav.cell + d;
    let m = margin(p);
    if left >= distance_home(mission, p, next) + m + WINDOW {
        return true;
    }
    let returning = uav.mode == UavMode::Returning;
    course_length(mission, p, next, move_angle(d), returning).is_some_and(|len| left >= len + m)
}

/// The resource at or below which S_e must send a Searching UAV home for the rule to hold on
/// its next move: the course home from its state plus the margin and one diagonal move (or 0
/// when its resource is far above G, or without the rule).
pub fn switch_threshold(mission: &Mission, p: &Params, uav: &Uav) -> f64 {
    if !applies(mission, p) {
        return 0.0;
    }
    let m = margin(p) + std::f64::consts::SQRT_2;
    if uav.resource >= distance_home(mission, p, uav.cell) + m + WINDOW {
        return 0.0;
    }
    match course_length(mission, p, uav.cell, uav.heading, false) {
        Some(len) => len + m,
        None => f64::INFINITY,
    }
}

/// The move of `opts` (moves the core allows the UAV) of least length plus course home from where
/// it leads (ties to neighbour order); with no course known from any, the nearest by the return
/// field. For a UAV whose own shortest course home begins with a move the core does not allow.
pub fn least_way_home(mission: &Mission, p: &Params, uav: &Uav, opts: &[IVec2]) -> IVec2 {
    let returning = uav.mode == UavMode::Returning;
    let cost = |d: IVec2| {
        course_length(mission, p, uav.cell + d, move_angle(d), returning)
            .map_or(f64::INFINITY, |len| move_length(d) + len)
    };
    let mut best = opts[0];
    let mut key = cost(best);
    for &d in &opts[1..] {
        let k = cost(d);
        if k < key {
            best = d;
            key = k;
        }
    }
    if key.is_finite() {
        return best;
    }
    // No course home is known from any of them: the nearest by the return field.
    let g = |d: IVec2| distance_home(mission, p, uav.cell + d);
    opts[1..]
        .iter()
        .copied()
        .fold(opts[0], |b, d| if g(d) < g(b) { d } else { b })
}
