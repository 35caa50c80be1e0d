//! `lawnmower`: prior-free boustrophedon coverage. The map is split between the airports (each
//! cell to its nearest airport, and an airport's share between its UAVs in bands of lanes);
//! each UAV sweeps lanes `planners.lane_spacing` apart (2 R_uav by default: the sensor's swath),
//! nearest its airport first, alternating direction, for as long as its resource pays for the
//! lanes and the way home (its sector is sized to its resource). Obstacles are flown round
//! (`navigate.rs`); a detected target within R_uav is chased with the APF (eqs. 10-13); once its
//! lanes are done the UAV is sent home.
//!
//! Source: the boustrophedon ("lawnmower", parallel-track) coverage pattern of search theory and
//! coverage path planning (Choset, "Coverage of known spaces: the boustrophedon cellular
//! decomposition", Autonomous Robots 2000; the parallel sweep of the IAMSAR manual).

use super::distance::{home_distance, octile};
use super::navigate::{Course, NavGrid, Navigator};
use super::{MoveContext, PluginPlanner};
use crate::agents::{Steering, Uav, UavId, UavMode, flying_in_order};
use crate::knowledge::Known;
use crate::mission::Mission;
use crate::planning::constraints::CandidateSet;
use crate::planning::decision::{DecisionKind, apf_choice};
use crate::planning::forces::FORCE_EPS;
use crate::planning::moves::centre;
use crate::prepared::PreparedWorld;
use crate::scenario::Params;
use crate::schedule::{SwarmStep, SwarmSystems};
use crate::systems::order::InIdOrder;
use bevy_app::{App, Plugin};
use bevy_ecs::prelude::*;
use glam::DVec2;

/// A waypoint counts as reached within this many cells.
const REACHED: f64 = 3.0;

/// The lawnmower planner.
#[derive(Debug, Clone, Copy, Default)]
pub struct Lawnmower;

impl PluginPlanner for Lawnmower {
    const NAME: &'static str = "lawnmower";
    const DESCRIBE: &'static str = "prior-free boustrophedon lanes 2 R_uav apart, a sector per UAV sized to its resource, with the APF chase";
}

impl Plugin for Lawnmower {
    fn build(&self, app: &mut App) {
        let mission = app.world().resource::<Mission>();
        let state = LawnmowerState::new(&mission.prepared);
        app.world_mut().insert_resource(state);
        app.add_systems(SwarmStep, decide.in_set(SwarmSystems::Decision));
    }
}

/// Each UAV's lanes as waypoints, its progress, and its way round obstacles.
#[derive(Debug, Clone, Resource)]
pub struct LawnmowerState {
    /// Waypoints of UAV i's lanes, in order.
    pub routes: Vec<Vec<DVec2>>,
    next: Vec<usize>,
    /// The step each UAV's current waypoint became current, and the step it is given up.
    deadline: Vec<u32>,
    courses: Vec<Course>,
    nav: Navigator,
}

/// The x-runs of the lane at height `y` whose cells are nearest to airport `a`.
fn runs(w: &PreparedWorld, a: usize, y: f64) -> Vec<(f64, f64)> {
    let airports = &w.world.airports;
    let nearest = |x: f64| {
        let q = DVec2::new(x, y);
        (0..airports.len())
            .min_by(|&i, &j| airports[i].distance(q).total_cmp(&airports[j].distance(q)))
            .unwrap_or(0)
    };
    let mut out = Vec::new();
    let mut start = None;
    for x in 0..w.world.width {
        let cx = f64::from(x) + 0.5;
        let mine = nearest(cx) == a;
        match (mine, start) {
            (true, None) => start = Some(cx),
            (false, Some(s)) => {
                out.push((s, cx - 1.0));
                start = None;
            }
            _ => {}
        }
    }
    if let Some(s) = start {
        out.push((s, f64::from(w.world.width) - 0.5));
    }
    out
}

impl LawnmowerState {
    /// Plan every UAV's lanes on `w`.
    pub fn new(w: &PreparedWorld) -> Self {
        let p = &w.params;
        let nav = Navigator::new(&w.world, p.r_safe, p.clearance);
        let grid = &nav.wide;
        let spacing = p.lane_spacing;
        let n_airports = w.world.airports.len();
        let lanes_y: Vec<f64> = (0..)
            .map(|j| spacing / 2.0 + f64::from(j) * spacing)
            .take_while(|y| *y < f64::from(p.height))
            .collect();
        let home_cost = |q: DVec2| home_distance(w, q) * p.lambda_e + p.switches.e_reserve + 10.0;
        let mut routes = vec![Vec::new(); p.uav_count as usize];
        for a in 0..n_airports {
            let home = w.world.airports[a];
            let sharing: Vec<usize> = (0..p.uav_count as usize)
                .filter(|i| i % n_airports == a)
                .collect();
            if sharing.is_empty() {
                continue;
            }
            // This airport's lanes, nearest first; a band of them per UAV sharing it.
            let mut lanes: Vec<(f64, Vec<(f64, f64)>)> = lanes_y
                .iter()
                .map(|&y| (y, runs(w, a, y)))
                .filter(|(_, r)| !r.is_empty())
                .collect();
            lanes.sort_by(|l, m| (l.0 - home.y).abs().total_cmp(&(m.0 - home.y).abs()));
            let per = lanes.len().div_ceil(sharing.len()).max(1);
            for (band, &uav) in sharing.iter().enumerate() {
                let mine = lanes.iter().skip(band * per).take(per);
                let mut pos = home;
                let mut used = 0.0;
                let mut route = Vec::new();
                'lanes: for (y, segs) in mine {
                    for &(x0, x1) in segs {
                        let inset = (spacing / 4.0).min((x1 - x0) / 2.0);
                        let (a0, a1) = (DVec2::new(x0 + inset, *y), DVec2::new(x1 - inset, *y));
                        // Enter the lane at its end nearer the UAV.
                        let (from, to) = if a0.distance(pos) <= a1.distance(pos) {
                            (a0, a1)
                        } else {
                            (a1, a0)
                        };
                        let (from, to) = (clear_along(grid, from, to), clear_along(grid, to, from));
                        let reach = octile(pos, from);
                        let lane = octile(from, to);
                        if used + reach + lane + home_cost(to) > p.resource {
                            // The part of the lane the resource still pays for, if any.
                            let mut end = from;
                            let step = (to - from).normalize_or_zero() * 10.0;
                            while used + reach + octile(from, end + step) + home_cost(end + step)
                                <= p.resource
                                && end.distance(from) + 10.0 <= to.distance(from)
                            {
                                end += step;
                            }
                            if end != from {
                                route.push(from);
                                route.push(end);
                            }
                            break 'lanes;
                        }
                        used += reach + lane;
                        route.push(from);
                        route.push(to);
                        pos = to;
                    }
                }
                routes[uav] = route;
            }
        }
        let n = routes.len();
        Self {
            routes,
            next: vec![0; n],
            deadline: vec![0; n],
            courses: vec![Course::default(); n],
            nav,
        }
    }
}

/// The first point from `from` towards `to` (in 2-cell steps) that keeps the grid's margin.
fn clear_along(grid: &NavGrid, from: DVec2, to: DVec2) -> DVec2 {
    let step = (to - from).normalize_or_zero() * 2.0;
    let mut p = from;
    while !grid.point_clear(p) && p.distance(from) < to.distance(from) {
        p += step;
    }
    p
}

/// Every Searching UAV's move, in index order.
#[allow(clippy::too_many_arguments)]
pub fn decide(
    mission: Res<Mission>,
    p: Res<Params>,
    mut state: ResMut<LawnmowerState>,
    known: Known,
    mut order: InIdOrder<UavId>,
    mut uavs: Query<(&UavId, &Uav, &mut Steering)>,
) {
    let k = mission.step;
    let order = order.entities();
    let flying = flying_in_order(order, |e| uavs.get(e).ok().map(|(id, u, _)| (id, u)));
    let mut detected = Vec::new();
    let mut moves = MoveContext::new(&p, &mission, flying);
    let state = &mut *state;
    for &(_, e) in order {
        let Ok((id, uav, mut steer)) = uavs.get_mut(e) else {
            continue;
        };
        if uav.mode != UavMode::Searching {
            continue;
        }
        let i = id.0 as usize;
        let here = centre(uav.cell);
        let candidates = moves.candidates(id.0, uav);
        super::common::contact_positions(known.contacts(id.0), k, &mut detected);
        let chasing = super::common::target_in_range(&p, uav.cell, &detected);
        steer.force = if chasing {
            moves.chase_force(uav.cell, &detected)
        } else {
            DVec2::ZERO
        };
        // The current waypoint: reached, or given up after its deadline.
        let route = &state.routes[i];
        while state.next[i] < route.len()
            && (route[state.next[i]].distance(here) <= REACHED
                || (state.deadline[i] > 0 && k > state.deadline[i]))
        {
            state.next[i] += 1;
            state.courses[i].reset();
            state.deadline[i] = 0;
        }
        let goal = route.get(state.next[i]).copied();
        if let Some(g) = goal
            && state.deadline[i] == 0
        {
            state.deadline[i] = k + (1.5 * octile(here, g)) as u32 + 60;
        }
        let (next, kind) = match candidates {
            CandidateSet::Fallback(d) => (d, DecisionKind::Fallback),
            CandidateSet::Options(opts) if chasing && steer.force.length() > FORCE_EPS => (
                apf_choice(&opts, steer.force, uav.heading),
                DecisionKind::Apf,
            ),
            CandidateSet::Options(opts) => {
                let dir =
                    goal.and_then(|g| state.courses[i].direction(&state.nav, here, g, k, 2.0));
                let dir = dir.unwrap_or_else(|| DVec2::from_angle(uav.heading));
                (
                    super::common::towards(&opts, dir, uav.heading),
                    DecisionKind::Planned,
                )
            }
        };
        if goal.is_none() && !chasing {
            steer.request_return = true;
        }
        moves.commit(id.0, uav.cell + next);
        steer.next = Some(next);
        steer.kind = kind;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lanes_are_a_swath_apart_in_each_uavs_own_share_and_fit_its_resource() {
        let s = crate::scenario::Scenario::builtin("paper").unwrap();
        for seed in [7, 8] {
            let w = PreparedWorld::new(&s, seed).unwrap();
            let p = &w.params;
            let plan = LawnmowerState::new(&w);
            let airports = &w.world.airports;
            for (i, route) in plan.routes.iter().enumerate() {
                assert!(route.len() >= 4, "UAV {i}: at least two lanes");
                let home = airports[i % airports.len()];
                let mut used = 0.0;
                let mut pos = home;
                for (j, q) in route.iter().enumerate() {
                    // On a lane: y = spacing/2 + n spacing.
                    let n = (q.y - p.lane_spacing / 2.0) / p.lane_spacing;
                    assert!(
                        (n - n.round()).abs() < 1e-9,
                        "UAV {i} waypoint {j} off a lane: {q}"
                    );
                    // In its airport's share.
                    let nearest = (0..airports.len())
                        .min_by(|&a, &b| {
                            airports[a]
                                .distance(*q)
                                .total_cmp(&airports[b].distance(*q))
                        })
                        .unwrap();
                    assert_eq!(
                        nearest,
                        i % airports.len(),
                        "UAV {i} waypoint {j} in another share"
                    );
                    // Both ends of a lane on the same line.
                    if j % 2 == 1 {
                        assert_eq!(route[j - 1].y, q.y);
                    }
                    used += octile(pos, *q);
                    pos = *q;
                }
                // The resource pays for the lanes and the way home (the S_e rule's threshold).
                let back = home_distance(&w, pos) * p.lambda_e + p.switches.e_reserve;
                assert!(
                    used + back <= p.resource,
                    "UAV {i}: {used} + {back} > {}",
                    p.resource
                );
            }
        }
    }
}
