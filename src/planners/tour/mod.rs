//! `tour`, this project's planner: it uses what the paper's UAVs know (the prior sightings and
//! what the swarm senses) to fly straight to the targets instead of searching for them.
//!
//! 1. Each target's orbit is fitted to its sightings (`orbit_fit.rs`): with the paper's four
//!    noiseless sightings, exactly; a target whose sightings do not determine an orbit is
//!    predicted to stay at their mean.
//! 2. The Searching UAVs are routed through the targets' predicted positions (`routing.rs`): each
//!    leg aims at where its target will be when the UAV gets there, the routes keep every UAV's
//!    resource for the way home, and the plan captures as many targets as the resources allow,
//!    the last of them as early as possible.
//! 3. Each UAV flies its next leg along the shortest way round the obstacles
//!    (`navigate.rs`), aiming at the predicted interception point, then at the target itself
//!    once the swarm has detected it (its position is then shared, the paper's assumption (i)).
//! 4. The plan is made anew whenever a target is captured, a Searching UAV turns home, or a
//!    detected target is far from where it was predicted.
//! 5. A UAV with no target left spends its resource on the probability mass that is left (the
//!    `greedy` look-ahead) until the return rule sends it home.

mod orbit_fit;
pub mod routing;

pub use orbit_fit::{FittedOrbit, fit};

use super::navigate::{Course, Navigator};
use super::{MoveContext, PluginPlanner, Sightings};
use crate::agents::{Steering, Target, TargetId, Uav, UavId, UavMode, flying_positions};
use crate::maps::{Crescents, ProbabilityMap};
use crate::metrics::Recorder;
use crate::mission::Mission;
use crate::planning::constraints::CandidateSet;
use crate::planning::decision::{DecisionKind, apf_choice};
use crate::planning::moves::centre;
use crate::scenario::Params;
use crate::schedule::{SwarmStep, SwarmSystems};
use crate::systems::order::InIdOrder;
use crate::world::Orbit;
use bevy_app::{App, Plugin};
use bevy_ecs::prelude::*;
use glam::DVec2;
use routing::{Plan, Predict, Problem, UavStart};

/// Points of an orbit's position table (interpolated between).
const TABLE: usize = 256;
/// A detected target this far from its prediction, cells, makes the planner plan again.
const SURPRISE: f64 = 8.0;
/// A capture this many steps off its planned step makes the planner plan again.
const LATE: f64 = 40.0;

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

/// Where the planner expects a target: on its fitted orbit, or, without a fit, at the mean of
/// its sightings.
#[derive(Debug, Clone)]
pub struct Prediction {
    /// The fitted orbit, if the sightings determine one.
    pub fit: Option<FittedOrbit>,
    /// Whether the target was sighted at all (false under the `uniform` prior).
    pub sighted: bool,
    anchor: DVec2,
    /// Positions at TABLE equal steps of phase (the orbit's shape), for fast evaluation.
    table: Vec<DVec2>,
}

impl Prediction {
    fn new(sightings: &[crate::methods::Observation], tau: f64) -> Self {
        let fit = fit(sightings, tau);
        let anchor = match fit {
            Some(f) => f.orbit.centre,
            None if sightings.is_empty() => DVec2::ZERO,
            None => sightings.iter().map(|o| o.pos).sum::<DVec2>() / sightings.len() as f64,
        };
        let table = fit.map_or_else(Vec::new, |f| {
            let o = &f.orbit;
            (0..TABLE)
                .map(|i| {
                    let a = std::f64::consts::TAU * i as f64 / TABLE as f64;
                    DVec2::new(o.rx * libm::cos(a), o.ry * libm::sin(a)) + o.centre
                })
                .collect()
        });
        Self {
            fit,
            sighted: !sightings.is_empty(),
            anchor,
            table,
        }
    }

    fn orbit(&self) -> Option<&Orbit> {
        self.fit.as_ref().map(|f| &f.orbit)
    }
}

impl Predict for Prediction {
    fn at(&self, t: f64) -> DVec2 {
        let Some(o) = self.orbit() else {
            return self.anchor;
        };
        let a = (o.phase + o.omega * t).rem_euclid(std::f64::consts::TAU);
        let x = a / std::f64::consts::TAU * TABLE as f64;
        let i = (x.floor() as usize) % TABLE;
        let f = x - x.floor();
        self.table[i].lerp(self.table[(i + 1) % TABLE], f)
    }

    fn anchor(&self) -> DVec2 {
        self.anchor
    }
}

/// A target as the plan sees it: its prediction, or, once detected, its shared position and
/// velocity.
#[derive(Debug, Clone)]
struct Known<'a> {
    prediction: &'a Prediction,
    /// (position, velocity, step) when detected.
    seen: Option<(DVec2, DVec2, f64)>,
}

impl Predict for Known<'_> {
    fn at(&self, t: f64) -> DVec2 {
        match self.seen {
            // The fitted orbit when it matches what is seen; else straight on from the last
            // shared position (a short horizon: a UAV is near).
            Some((pos, vel, k)) if self.prediction.at(k).distance(pos) > SURPRISE => {
                pos + vel * (t - k).max(0.0)
            }
            _ => self.prediction.at(t),
        }
    }
    fn anchor(&self) -> DVec2 {
        self.prediction.anchor
    }
}

/// The planner's state: predictions, the current plan, each UAV's way round the obstacles.
#[derive(Debug, Clone, Resource)]
pub struct TourState {
    /// One per target.
    pub predictions: Vec<Prediction>,
    /// Each UAV's remaining targets, in order.
    pub routes: Vec<Vec<usize>>,
    /// Their planned capture steps.
    pub planned: Vec<Vec<f64>>,
    /// Plans made so far.
    pub plans: u32,
    courses: Vec<Course>,
    nav: Navigator,
    /// What the last plan saw: the captured targets and the Searching UAVs.
    captured_then: Vec<bool>,
    searching_then: Vec<bool>,
    /// Last shared position of each detected target, for its velocity.
    last_seen: Vec<Option<(DVec2, u32)>>,
    velocity: Vec<DVec2>,
}

impl TourState {
    fn new(w: &crate::prepared::PreparedWorld, sightings: &Sightings, p: &Params) -> Self {
        let predictions: Vec<Prediction> = sightings
            .0
            .iter()
            .map(|s| Prediction::new(s, p.tau_scan))
            .collect();
        let n_uav = p.uav_count as usize;
        let n_t = predictions.len();
        Self {
            predictions,
            routes: vec![Vec::new(); n_uav],
            planned: vec![Vec::new(); n_uav],
            plans: 0,
            courses: vec![Course::default(); n_uav],
            nav: Navigator::new(&w.world, p.r_safe, p.clearance),
            captured_then: vec![false; n_t],
            searching_then: Vec::new(),
            last_seen: vec![None; n_t],
            velocity: vec![DVec2::ZERO; n_t],
        }
    }
}

/// Plan, follow the plan, or search what is left, for every Searching UAV in index order.
#[allow(clippy::too_many_arguments)]
pub fn decide(
    mission: Res<Mission>,
    p: Res<Params>,
    prob: Res<ProbabilityMap>,
    crescents: Res<Crescents>,
    mut state: ResMut<TourState>,
    mut rec: ResMut<Recorder>,
    mut order: InIdOrder<UavId>,
    mut target_order: InIdOrder<TargetId>,
    mut uavs: Query<(&UavId, &Uav, &mut Steering)>,
    targets: Query<(&TargetId, &Target)>,
) {
    let k = mission.step;
    let state = &mut *state;
    let order = order.entities();
    let flying = flying_positions(
        order
            .iter()
            .filter_map(|&(_, e)| uavs.get(e).ok())
            .map(|(id, u, _)| (id, u)),
    );
    // What the swarm knows of the targets now: captured, and, once detected, where.
    let n_t = state.predictions.len();
    let mut captured = vec![false; n_t];
    let mut seen: Vec<Option<(DVec2, DVec2, f64)>> = vec![None; n_t];
    let mut surprise = false;
    for &(_, e) in target_order.entities() {
        let Ok((tid, t)) = targets.get(e) else {
            continue;
        };
        let j = tid.0 as usize;
        if j >= n_t {
            continue;
        }
        captured[j] = t.captured.is_some();
        if t.detected && t.captured.is_none() {
            if let Some((q, at)) = state.last_seen[j]
                && at < k
            {
                state.velocity[j] = (t.pos - q) / f64::from(k - at);
            }
            state.last_seen[j] = Some((t.pos, k));
            seen[j] = Some((t.pos, state.velocity[j], f64::from(k)));
            if state.predictions[j].at(f64::from(k)).distance(t.pos) > SURPRISE
                && state.routes.iter().flatten().any(|&r| r == j)
                && state.last_seen[j].is_some_and(|(_, at)| at == k)
            {
                surprise = state.velocity[j] != DVec2::ZERO;
            }
        }
    }
    // Every uncaptured target, for the return's attraction (the core's return sees them so).
    let free_targets: Vec<DVec2> = target_order
        .entities()
        .iter()
        .filter_map(|&(_, e)| targets.get(e).ok())
        .filter(|(_, t)| t.captured.is_none())
        .map(|(_, t)| t.pos)
        .collect();
    let searching: Vec<bool> = (0..p.uav_count as usize)
        .map(|i| {
            order
                .iter()
                .filter_map(|&(_, e)| uavs.get(e).ok())
                .any(|(id, u, _)| id.0 as usize == i && u.mode == UavMode::Searching)
        })
        .collect();
    // A capture the plan expected (the next target of a route, near its planned step) only
    // moves that route on; anything else (a capture by another UAV or far off its time, a UAV
    // with targets left turning home, a detected target far from its prediction) plans anew.
    let mut replan = state.plans == 0 || (surprise && k.is_multiple_of(25));
    for (j, &now) in captured.iter().enumerate() {
        if now && !state.captured_then[j] {
            let expected = (0..state.routes.len()).find(|&i| {
                state.routes[i].first() == Some(&j)
                    && state.planned[i]
                        .first()
                        .is_some_and(|&t| (t - f64::from(k)).abs() <= LATE)
            });
            match expected {
                Some(i) => {
                    state.routes[i].remove(0);
                    state.planned[i].remove(0);
                    state.courses[i].reset();
                }
                None => replan = true,
            }
            state.captured_then[j] = true;
        }
    }
    for (i, &now) in searching.iter().enumerate() {
        if !now
            && state.searching_then.get(i).copied().unwrap_or(false)
            && !state.routes[i].is_empty()
        {
            replan = true;
        }
        if !now {
            state.routes[i].clear();
        }
    }
    state.searching_then = searching.clone();
    let known: Vec<Known> = (0..n_t)
        .map(|j| Known {
            prediction: &state.predictions[j],
            seen: seen[j],
        })
        .collect();
    let home_cost = |q: DVec2| {
        super::lawnmower::home_distance(&mission.prepared, q) * p.lambda_e
            + p.switches.e_reserve
            + 20.0
    };
    let nav = &state.nav;
    let detour = |a: DVec2, b: DVec2| nav.wide.detour_estimate(a, b);
    if replan {
        // The targets to route: uncaptured, and known from a sighting or a detection.
        let open: Vec<usize> = (0..n_t)
            .filter(|&j| !captured[j] && (state.predictions[j].sighted || seen[j].is_some()))
            .collect();
        let fliers: Vec<(usize, UavStart)> = order
            .iter()
            .filter_map(|&(_, e)| uavs.get(e).ok())
            .filter(|(_, u, _)| u.mode == UavMode::Searching)
            .map(|(id, u, _)| {
                (
                    id.0 as usize,
                    UavStart {
                        pos: centre(u.cell),
                        time: f64::from(k),
                        budget: u.resource * 0.97,
                    },
                )
            })
            .collect();
        let sub: Vec<Known> = open.iter().map(|&j| known[j].clone()).collect();
        let starts: Vec<UavStart> = fliers.iter().map(|(_, s)| *s).collect();
        let plan: Plan = Problem {
            targets: &sub,
            uavs: &starts,
            reach: p.r_atk - 1.5,
            detour: &detour,
            home_cost: &home_cost,
        }
        .solve();
        for r in state.routes.iter_mut() {
            r.clear();
        }
        for ((i, _), (route, times)) in fliers.iter().zip(plan.routes.iter().zip(&plan.times)) {
            let new: Vec<usize> = route.iter().map(|&r| open[r]).collect();
            if state.routes[*i].first() != new.first() {
                state.courses[*i].reset();
            }
            state.routes[*i] = new;
            state.planned[*i] = times.clone();
        }
        state.plans += 1;
    }
    let mut moves = MoveContext::new(&p, &mission, flying);
    for &(_, e) in order {
        let Ok((id, uav, mut steer)) = uavs.get_mut(e) else {
            continue;
        };
        if uav.mode == UavMode::Returning {
            // The core's return, but seeing where the UAVs before it will be.
            let (next, kind) = crate::systems::return_home::return_move(
                &mission,
                &p,
                &mut moves,
                id.0,
                uav,
                &mut steer,
                &free_targets,
            );
            rec.decision(kind);
            moves.commit(id.0, uav.cell + next);
            steer.next = Some(next);
            steer.kind = kind;
            continue;
        }
        if uav.mode != UavMode::Searching {
            continue;
        }
        let i = id.0 as usize;
        let here = centre(uav.cell);
        let candidates = moves.candidates(id.0, uav);
        let goal = state.routes[i].first().map(|&j| {
            let target = &known[j];
            match seen[j] {
                // Detected within R_uav: the shared position, led by the target's motion.
                Some((pos, vel, _)) if pos.distance(here) <= p.r_uav => {
                    let lead = (super::navigate::steps_between(here, pos) - p.r_atk).max(0.0);
                    pos + vel * lead
                }
                _ => {
                    let problem = Problem {
                        targets: std::slice::from_ref(target),
                        uavs: &[],
                        reach: p.r_atk - 1.5,
                        detour: &detour,
                        home_cost: &home_cost,
                    };
                    problem.leg(here, f64::from(k), 0, 0.0).pos
                }
            }
        });
        let (next, kind) = match candidates {
            CandidateSet::Fallback(d) => (d, DecisionKind::Fallback),
            CandidateSet::Options(opts) => match goal {
                Some(g) => {
                    let dir = state.courses[i]
                        .direction(nav, here, g, k, 10.0)
                        .unwrap_or_else(|| DVec2::from_angle(uav.heading));
                    (
                        super::common::towards(&opts, dir, uav.heading),
                        DecisionKind::Planned,
                    )
                }
                // No target left: the greedy search of the mass that is left, the APF
                // keeping it off obstacles and other UAVs.
                None => {
                    steer.force = moves.chase_force(uav.cell, &[]);
                    if steer.force.length() > super::aco_apf::FORCE_EPS {
                        (
                            apf_choice(&opts, steer.force, uav.heading),
                            DecisionKind::Apf,
                        )
                    } else {
                        (
                            super::greedy::best_move(
                                &prob, &crescents, &p, uav.cell, &opts, p.horizon,
                            ),
                            DecisionKind::Planned,
                        )
                    }
                }
            },
        };
        rec.decision(kind);
        moves.commit(id.0, uav.cell + next);
        steer.next = Some(next);
        steer.kind = kind;
    }
}
