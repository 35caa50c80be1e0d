//! `tour`, this project's planner: it uses what the swarm knows (the prior sightings and what it
//! senses) to fly straight to the targets instead of searching for them.
//!
//! 1. Each target's motion is fitted to its sightings (`orbit_fit.rs`, `predict.rs`): the orbit
//!    of eq. (1) (with the paper's four noiseless sightings, exactly), or straight-line motion
//!    when that fits better (a drifting target); a target whose sightings determine neither is
//!    predicted to stay at their mean.
//! 2. The Searching UAVs are routed through the targets' predicted positions (`routing.rs`): each
//!    leg aims at where its target will be when the UAV gets there, the routes keep every UAV's
//!    resource for the way home, and the plan captures as many targets as the resources allow,
//!    the last of them as early as possible. Contacts the swarm holds that match no prediction
//!    (a target never sighted, or a false alarm) are routed too: a UAV goes to look again, which
//!    confirms or drops them.
//! 3. Each UAV flies its next leg along the shortest way round the obstacles
//!    (`navigate.rs`), aiming at the predicted interception point, then at the contact itself
//!    once the swarm holds one near it.
//! 4. A UAV that reaches a predicted target (within R_uav / 2 of the prediction) and detects
//!    nothing there looks again as long as the assumed sensor needs to be 95% sure it is not
//!    there (one step with a certain sensor, five with pd = 0.5), then gives the target up.
//! 5. The plan is made anew whenever a capture is heard of, a Searching UAV turns home, a
//!    contact appears or is dropped, a target is given up, or a detected target is far from
//!    where it was predicted.
//! 6. A UAV with no target left spends its resource on the probability mass that is left in its
//!    map (the `greedy` look-ahead, `lookahead.rs`) until the return rule sends it home.
//!
//! Steps 4 and 5 are one holder's plan (`plan.rs`); `decide` below runs them for every holder
//! (`plan_holders`), then moves each UAV (`aim`, `towards_goal`, `search_left`).
//!
//! Under limited communication (`comms.range`) each UAV plans on its own knowledge: its contacts,
//! the captures it has heard of, and where it last heard the others were; it routes them all and
//! flies its own route.

mod orbit_fit;
mod plan;
mod predict;
pub mod routing;

pub use orbit_fit::{FittedOrbit, LinearFit, fit, fit_linear};
pub use plan::{Goal, HolderPlan, Stop, TargetPlan};
pub use predict::{Model, Prediction};

use super::common::{contact_positions, towards};
use super::distance::{home_distance, steps_between};
use super::lookahead::best_move;
use super::navigate::{Course, Navigator};
use super::{MoveContext, PluginPlanner, Sightings};
use crate::agents::{Steering, Uav, UavId, UavMode, flying_in_order};
use crate::knowledge::Known;
use crate::maps::{Crescents, ProbabilityMap};
use crate::mission::Mission;
use crate::planning::constraints::CandidateSet;
use crate::planning::decision::{DecisionKind, apf_choice};
use crate::planning::forces::FORCE_EPS;
use crate::planning::moves::centre;
use crate::scenario::Params;
use crate::schedule::{SwarmStep, SwarmSystems};
use crate::systems::order::InIdOrder;
use bevy_app::{App, Plugin};
use bevy_ecs::prelude::*;
use glam::{DVec2, IVec2};
use plan::{
    BUDGET_SHARE, Flier, HomeCost, Legs, Picture, believed_fliers, look_again, solve, update_plan,
};
use predict::{Routed, Seen, Tracked};
use routing::UavStart;

/// Cells of slack the routes add to the way home the return rule reckons with (the distance
/// home times lambda_E plus e_reserve), so that a route ends while the UAV can still turn home
/// with something to spare. The value is the first commit's (9c676a3), which does not record
/// why 20 (`lawnmower` sizes its lanes with 10).
const HOME_SLACK: f64 = 20.0;
/// A UAV's path round the obstacles is planned anew when its goal has moved more than this
/// many cells ([`Course::direction`]): the tour's goals are moving interception points, and
/// an A* path every step they move would cost more than it gains. The value is the first
/// commit's (9c676a3), which does not record why 10 (`lawnmower`, whose waypoints stay put,
/// passes 2).
const COURSE_REPLAN: f64 = 10.0;

/// The tour planner.
#[derive(Debug, Clone, Copy, Default)]
pub struct Tour;

impl PluginPlanner for Tour {
    const NAME: &'static str = "tour";
    const DESCRIBE: &'static str = "orbits fitted from the sightings, targets routed to UAVs under their resources, flown along shortest paths, re-planned on every capture";
    /// The tour flies its Returning UAVs itself: the core's return, each UAV seeing where the
    /// UAVs before it will be, so UAVs home at once (every target captured) keep R_safe apart.
    const TAKES_RETURNING: bool = true;
}

impl Plugin for Tour {
    fn build(&self, app: &mut App) {
        let world = app.world();
        let p = world.resource::<Params>().clone();
        let sightings = world.resource::<Sightings>().clone();
        let mission = world.resource::<Mission>();
        let state = TourState::new(&mission.prepared, &sightings, &p);
        if !app.world().contains_resource::<Crescents>() {
            app.world_mut().insert_resource(Crescents::new(p.r_uav));
        }
        app.world_mut().insert_resource(state);
        app.add_systems(SwarmStep, decide.in_set(SwarmSystems::Decision));
    }
}

/// The planner's state: predictions, each holder's plan, each UAV's way round the obstacles.
#[derive(Debug, Clone, Resource)]
pub struct TourState {
    /// One per target.
    pub predictions: Vec<Prediction>,
    /// One plan per holder of knowledge (one under global sharing, one per UAV under limited
    /// communication).
    pub holders: Vec<HolderPlan>,
    courses: Vec<Course>,
    nav: Navigator,
    /// Looks needed near a prediction to give a target up.
    looks: u32,
}

impl TourState {
    fn new(w: &crate::prepared::PreparedWorld, sightings: &Sightings, p: &Params) -> Self {
        let bounds = DVec2::new(f64::from(p.width), f64::from(p.height));
        let predictions: Vec<Prediction> = sightings
            .0
            .iter()
            .map(|s| Prediction::new(s, bounds))
            .collect();
        let n_uav = p.uav_count as usize;
        let n_t = predictions.len();
        let n_holders = if p.per_uav_knowledge() { n_uav } else { 1 };
        Self {
            predictions,
            holders: vec![HolderPlan::new(n_uav, n_t); n_holders],
            courses: vec![Course::default(); n_uav],
            nav: Navigator::new(&w.world, p.r_safe, p.clearance),
            looks: looks_needed(p),
        }
    }
}

/// Looks a UAV takes near a prediction before it is 95% sure the target is not within R_uav / 2
/// of it, under the assumed sensor: ln 0.05 / ln (1 - pd(R_uav / 2)), at least 1, at most 60.
pub fn looks_needed(p: &Params) -> u32 {
    let pd = p.assumed_detection.pd(p.r_uav / 2.0, p.r_uav);
    if pd >= 1.0 {
        return 1;
    }
    if pd <= 0.0 {
        return 60;
    }
    (libm::log(0.05) / libm::log(1.0 - pd))
        .ceil()
        .clamp(1.0, 60.0) as u32
}

/// The UAVs as they are at step `k`: which are Searching, and those as the plans start them
/// (under global sharing the swarm knows them all).
struct Fleet {
    searching: Vec<bool>,
    fliers: Vec<Flier>,
}

impl Fleet {
    /// From the flying UAVs `(index, state)` in index order, of `n_uav`.
    fn now(uavs: &[(usize, &Uav)], n_uav: usize, k: u32) -> Self {
        let mut searching = vec![false; n_uav];
        let mut fliers = Vec::new();
        for &(i, u) in uavs {
            if u.mode != UavMode::Searching {
                continue;
            }
            if let Some(x) = searching.get_mut(i) {
                *x = true;
            }
            fliers.push(Flier {
                index: i,
                start: UavStart {
                    pos: centre(u.cell),
                    time: f64::from(k),
                    budget: u.resource * BUDGET_SHARE,
                },
            });
        }
        Self { searching, fliers }
    }
}

/// Plan, follow the plan, or search what is left, for every Searching UAV in index order; fly
/// the Returning ones home.
pub fn decide(
    mission: Res<Mission>,
    p: Res<Params>,
    known: Known,
    crescents: Res<Crescents>,
    mut state: ResMut<TourState>,
    mut order: InIdOrder<UavId>,
    mut uavs: Query<(&UavId, &Uav, &mut Steering)>,
) {
    let k = mission.step;
    let state = &mut *state;
    let order = order.entities();
    let flying = flying_in_order(order, |e| uavs.get(e).ok().map(|(id, u, _)| (id, u)));
    let now: Vec<(usize, &Uav)> = order
        .iter()
        .filter_map(|&(_, e)| uavs.get(e).ok())
        .map(|(id, u, _)| (id.0 as usize, u))
        .collect();
    let fleet = Fleet::now(&now, p.uav_count as usize, k);
    let home_cost = |q: DVec2| {
        home_distance(&mission.prepared, q) * p.lambda_e + p.switches.e_reserve + HOME_SLACK
    };
    let goals = plan_holders(state, &known, &mission, &p, &fleet, &home_cost, k);
    let mut moves = MoveContext::new(&p, &mission, flying);
    let mut free_targets = Vec::new();
    for &(_, e) in order {
        let Ok((id, uav, mut steer)) = uavs.get_mut(e) else {
            continue;
        };
        let i = id.0 as usize;
        let (next, kind) = match uav.mode {
            UavMode::Returning => {
                // Attracted by the contacts it knows of: under the paper's sensor, every
                // uncaptured target within R_uav of a flying UAV, as the core's return sees them.
                contact_positions(known.contacts(id.0), k, &mut free_targets);
                // The core's return, but seeing where the UAVs before it will be.
                crate::systems::return_home::return_move(
                    &mission,
                    &p,
                    &mut moves,
                    id.0,
                    uav,
                    &mut steer,
                    &free_targets,
                )
            }
            UavMode::Searching => match (moves.candidates(id.0, uav), goals[i]) {
                (CandidateSet::Fallback(d), _) => (d, DecisionKind::Fallback),
                (CandidateSet::Options(opts), Some(g)) => {
                    let course = &mut state.courses[i];
                    (
                        towards_goal(course, &state.nav, uav, g, &opts, k),
                        DecisionKind::Planned,
                    )
                }
                (CandidateSet::Options(opts), None) => {
                    steer.force = moves.chase_force(uav.cell, &[]);
                    search_left(steer.force, &opts, uav, known.prob(id.0), &crescents, &p)
                }
            },
            _ => continue,
        };
        moves.commit(id.0, uav.cell + next);
        steer.next = Some(next);
        steer.kind = kind;
    }
}

/// Every holder's plan kept or made anew at step `k`, and the point each Searching UAV flies to
/// next (`None` with no goal left), from its own holder's plan.
fn plan_holders(
    state: &mut TourState,
    known: &Known,
    mission: &Mission,
    p: &Params,
    fleet: &Fleet,
    home_cost: HomeCost<'_>,
    k: u32,
) -> Vec<Option<DVec2>> {
    let TourState {
        predictions,
        holders,
        courses,
        nav,
        looks,
    } = state;
    let detour = |a: DVec2, b: DVec2| nav.wide.detour_estimate(a, b);
    let legs = Legs::new(p, &detour, home_cost);
    let mut goals = vec![None; p.uav_count as usize];
    for (h, plan) in holders.iter_mut().enumerate() {
        // Under limited communication holder h is UAV h: nothing to plan unless it searches.
        let own = known.per_uav().then_some(h);
        if own.is_some() && !fleet.searching[h] {
            continue;
        }
        let know = known.of(h as u32);
        let picture = Picture::of(predictions, plan, know, p.r_uav, k);
        // Who the plan flies: all the Searching UAVs, or this one and the others as last heard.
        let (fliers, searching) = match own {
            Some(h) => {
                let me = fleet.fliers.iter().find(|f| f.index == h).copied();
                believed_fliers(p, mission, know, me, h, k)
            }
            None => (fleet.fliers.clone(), fleet.searching.clone()),
        };
        let tracked: Vec<Tracked> = predictions
            .iter()
            .zip(&picture.seen)
            .map(|(prediction, &seen)| Tracked { prediction, seen })
            .collect();
        if update_plan(courses, plan, &picture, &searching, own, k) {
            solve(plan, courses, &picture, &tracked, &fliers, &legs, k);
        }
        for f in &fleet.fliers {
            let (i, here) = (f.index, f.start.pos);
            if own.is_some_and(|h| h != i) {
                continue;
            }
            // Goals inside an obstacle's margin are looked at from its edge.
            goals[i] = plan.next(i).map(|g| {
                nav.tight
                    .outside(aim(g, &picture, &tracked, here, &legs, p, k))
            });
            look_again(plan, &picture, (i, here), predictions, (*looks, p.r_uav), k);
        }
    }
    goals
}

/// Where a UAV at `here` flies at step `k` for `goal`: once within R_uav of the contact taken
/// for it, the contact's position led by its motion over the steps it needs to come within
/// R_atk; before that, the interception point of a leg to the goal.
fn aim(
    goal: Goal,
    picture: &Picture,
    tracked: &[Tracked],
    here: DVec2,
    legs: &Legs,
    p: &Params,
    k: u32,
) -> DVec2 {
    let now = f64::from(k);
    let (seen, routed) = match goal {
        Goal::Target(j) => (picture.seen[j], Routed::Target(tracked[j].clone())),
        Goal::Contact(id) => {
            // Where the contact is now; without it (gone this step), where the UAV is.
            let seen = picture.extra(id).map(|c| Seen {
                pos: c.predicted(k),
                vel: c.vel,
                step: now,
            });
            let at = seen.unwrap_or(Seen {
                pos: here,
                vel: DVec2::ZERO,
                step: now,
            });
            (seen, Routed::Contact(at))
        }
    };
    match seen {
        Some(s) if s.pos.distance(here) <= p.r_uav => {
            let lead = (steps_between(here, s.pos) - p.r_atk).max(0.0);
            s.pos + s.vel * lead
        }
        _ => {
            let routed = std::slice::from_ref(&routed);
            legs.problem(routed, &[]).leg(here, now, 0, 0.0).pos
        }
    }
}

/// Towards goal `g` along the UAV's course round the obstacles (straight on at the goal).
fn towards_goal(
    course: &mut Course,
    nav: &Navigator,
    uav: &Uav,
    g: DVec2,
    options: &[IVec2],
    k: u32,
) -> IVec2 {
    let dir = course
        .direction(nav, centre(uav.cell), g, k, COURSE_REPLAN)
        .unwrap_or_else(|| DVec2::from_angle(uav.heading));
    towards(options, dir, uav.heading)
}

/// No target left: the APF when a force acts (keeping the UAV off obstacles and other UAVs),
/// else the greedy look-ahead over the mass that is left.
fn search_left(
    force: DVec2,
    options: &[IVec2],
    uav: &Uav,
    prob: &ProbabilityMap,
    crescents: &Crescents,
    p: &Params,
) -> (IVec2, DecisionKind) {
    if force.length() > FORCE_EPS {
        (apf_choice(options, force, uav.heading), DecisionKind::Apf)
    } else {
        let d = best_move(prob, crescents, p, uav.cell, options, p.horizon);
        (d, DecisionKind::Planned)
    }
}

#[cfg(test)]
mod tests {
    use super::predict::tests::{circle, sightings};
    use super::*;
    use crate::scenario::{Detection, Scenario};

    fn params() -> Params {
        Params::from_scenario(&Scenario::default())
    }

    #[test]
    fn a_uav_at_an_orbits_centre_aims_where_the_target_will_be_when_it_gets_there() {
        // The target circles (100, 100) at radius 40 and 0.01 rad a step, crossing the x axis
        // at step 40; the UAV waits at the centre at step 0. With R_atk = 5 the legs aim within
        // 3.5 cells: at step 36 the target is 40 cos(0.04) = 39.968 steps away, 36.47 > 36 to
        // come within reach; at step 37, 40 cos(0.03) = 39.982, 36.48 <= 37. So step 37.
        let p = params();
        assert_eq!(p.r_atk, 5.0);
        let o = circle();
        let prediction = Prediction::new(&sightings(&o), DVec2::splat(1000.0));
        let tracked = [Tracked {
            prediction: &prediction,
            seen: None,
        }];
        let (none, home) = (|_: DVec2, _: DVec2| 0.0, |_: DVec2| 0.0);
        let legs = Legs::new(&p, &none, &home);
        let here = o.centre;
        let leg = legs.problem(&tracked, &[]).leg(here, 0.0, 0, 0.0);
        assert_eq!(leg.time, 37.0);
        let picture = Picture {
            captured: vec![false],
            seen: vec![None],
            extras: Vec::new(),
            surprise: false,
        };
        let goal = aim(Goal::Target(0), &picture, &tracked, here, &legs, &p, 0);
        let expect = o.centre + 40.0 * DVec2::new(libm::cos(-0.03), libm::sin(-0.03));
        assert!(goal.distance(expect) < 4e-3, "{goal} vs {expect}");
    }

    #[test]
    fn within_r_uav_of_its_contact_a_uav_aims_at_the_contact_led_by_its_motion() {
        // 30 cells off, moving at (0, 0.5): 25 steps to come within R_atk = 5, so 12.5 ahead.
        let p = params();
        let o = circle();
        let prediction = Prediction::new(&sightings(&o), DVec2::splat(1000.0));
        let seen = Seen {
            pos: DVec2::new(130.0, 100.0),
            vel: DVec2::new(0.0, 0.5),
            step: 0.0,
        };
        let tracked = [Tracked {
            prediction: &prediction,
            seen: Some(seen),
        }];
        let picture = Picture {
            captured: vec![false],
            seen: vec![Some(seen)],
            extras: Vec::new(),
            surprise: false,
        };
        let (none, home) = (|_: DVec2, _: DVec2| 0.0, |_: DVec2| 0.0);
        let legs = Legs::new(&p, &none, &home);
        let here = DVec2::new(100.0, 100.0);
        let goal = aim(Goal::Target(0), &picture, &tracked, here, &legs, &p, 0);
        assert_eq!(goal, DVec2::new(130.0, 112.5));
    }

    #[test]
    fn the_looks_are_what_the_assumed_sensor_needs_to_be_95_percent_sure() {
        let mut p = params();
        p.assumed_detection = Detection::Certain;
        assert_eq!(looks_needed(&p), 1, "a certain sensor looks once");
        // (1 - pd)^n <= 0.05: 0.5^5 = 0.031 (0.5^4 = 0.0625); 0.3^3 = 0.027 (0.3^2 = 0.09).
        for (pd, looks) in [(0.5, 5), (0.7, 3), (0.0, 60), (0.01, 60)] {
            p.assumed_detection = Detection::Constant(pd);
            assert_eq!(looks_needed(&p), looks, "pd = {pd}");
        }
    }
}
