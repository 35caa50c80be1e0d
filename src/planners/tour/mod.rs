//! `tour`, this project's planner: it uses what the swarm knows (the prior sightings and what it
//! senses) to fly straight to the targets instead of searching for them.
//!
//! 1. Each target's motion is fitted to its sightings (`orbit_fit.rs`): the orbit of eq. (1)
//!    (with the paper's four noiseless sightings, exactly), or straight-line motion when that
//!    fits better (a drifting target); a target whose sightings determine neither is predicted
//!    to stay at their mean.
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
//!    map (the `greedy` look-ahead) until the return rule sends it home.
//!
//! Under limited communication (`comms.range`) each UAV plans on its own knowledge: its contacts,
//! the captures it has heard of, and where it last heard the others were; it routes them all and
//! flies its own route.

mod orbit_fit;
pub mod routing;

pub use orbit_fit::{FittedOrbit, LinearFit, fit, fit_linear};

use super::navigate::{Course, Navigator};
use super::{MoveContext, PluginPlanner, Sightings};
use crate::agents::{Steering, Uav, UavId, UavMode, flying_in_order};
use crate::knowledge::{Contact, Knowledge, Known};
use crate::maps::Crescents;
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
/// A contact associates with a target's prediction within this many of the fit's residuals
/// (and at least R_uav).
const GATE_RESIDUALS: f64 = 4.0;
/// After a plan made for a new or dropped contact, the next such plan waits this many steps.
const CONTACT_REPLAN: u32 = 10;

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

/// How a target is predicted to move.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Model {
    /// On its fitted orbit.
    Orbit,
    /// Straight on at its fitted velocity.
    Linear,
    /// At the mean of its sightings (or at the origin without any).
    Still,
}

/// Where the planner expects a target: on its fitted orbit, on its fitted line, or at the mean
/// of its sightings.
#[derive(Debug, Clone)]
pub struct Prediction {
    /// The fitted orbit, if the sightings determine one.
    pub fit: Option<FittedOrbit>,
    /// The fitted straight-line motion, if the sightings determine one.
    pub line: Option<LinearFit>,
    /// The model used.
    pub model: Model,
    /// Whether the target was sighted at all (false under the `uniform` prior).
    pub sighted: bool,
    anchor: DVec2,
    /// Map size, to keep straight-line predictions on the map.
    bounds: DVec2,
    /// Positions at TABLE equal steps of phase (the orbit's shape), for fast evaluation.
    table: Vec<DVec2>,
}

impl Prediction {
    fn new(sightings: &[crate::methods::Observation], bounds: DVec2) -> Self {
        let fit = fit(sightings);
        let line = fit_linear(sightings);
        let model = match (fit, line) {
            (Some(f), Some(l)) if l.residual < f.residual => Model::Linear,
            (Some(_), _) => Model::Orbit,
            (None, Some(_)) => Model::Linear,
            (None, None) => Model::Still,
        };
        let anchor = match (model, fit, line) {
            (Model::Orbit, Some(f), _) => f.orbit.centre,
            (Model::Linear, _, Some(l)) => l.pos.clamp(DVec2::ZERO, bounds),
            _ if sightings.is_empty() => DVec2::ZERO,
            _ => sightings.iter().map(|o| o.pos).sum::<DVec2>() / sightings.len() as f64,
        };
        let table = match (model, fit) {
            (Model::Orbit, Some(f)) => {
                let o = &f.orbit;
                (0..TABLE)
                    .map(|i| {
                        let a = std::f64::consts::TAU * i as f64 / TABLE as f64;
                        DVec2::new(o.rx * libm::cos(a), o.ry * libm::sin(a)) + o.centre
                    })
                    .collect()
            }
            _ => Vec::new(),
        };
        Self {
            fit,
            line,
            model,
            sighted: !sightings.is_empty(),
            anchor,
            bounds,
            table,
        }
    }

    fn orbit(&self) -> Option<&Orbit> {
        match self.model {
            Model::Orbit => self.fit.as_ref().map(|f| &f.orbit),
            _ => None,
        }
    }

    /// How far from the prediction a contact may be and still be this target, cells.
    fn gate(&self, r_uav: f64) -> f64 {
        let residual = match self.model {
            Model::Orbit => self.fit.map_or(0.0, |f| f.residual),
            Model::Linear => self.line.map_or(0.0, |l| l.residual),
            Model::Still => 0.0,
        };
        (GATE_RESIDUALS * residual).max(r_uav)
    }
}

impl Predict for Prediction {
    fn at(&self, t: f64) -> DVec2 {
        if self.model == Model::Linear
            && let Some(l) = &self.line
        {
            return (l.pos + l.vel * t).clamp(DVec2::ZERO, self.bounds);
        }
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

/// A target as the plan sees it: its prediction, or, once detected, its contact's position and
/// velocity.
#[derive(Debug, Clone)]
struct Tracked<'a> {
    prediction: &'a Prediction,
    /// (position, velocity, step) when detected.
    seen: Option<(DVec2, DVec2, f64)>,
}

impl Predict for Tracked<'_> {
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

/// What a plan routes: a sighted target (its index) or a contact matching none (its id).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Goal {
    /// Target `j` of the sightings.
    Target(usize),
    /// A contact no prediction explains.
    Contact(u32),
}

/// A goal with its motion, for the routing.
#[derive(Debug, Clone)]
enum Routed<'a> {
    Target(Tracked<'a>),
    Contact { pos: DVec2, vel: DVec2, seen: f64 },
}

impl Predict for Routed<'_> {
    fn at(&self, t: f64) -> DVec2 {
        match self {
            Self::Target(k) => k.at(t),
            Self::Contact { pos, vel, seen } => *pos + *vel * (t - *seen).max(0.0),
        }
    }
    fn anchor(&self) -> DVec2 {
        match self {
            Self::Target(k) => k.anchor(),
            Self::Contact { pos, .. } => *pos,
        }
    }
}

/// One holder's plan: the whole swarm's under global sharing, one UAV's view of it under limited
/// communication.
#[derive(Debug, Clone)]
pub struct HolderPlan {
    /// Each UAV's remaining goals, in order (under limited communication, as this UAV thinks).
    pub routes: Vec<Vec<Goal>>,
    /// Their planned capture steps.
    pub planned: Vec<Vec<f64>>,
    /// Plans made so far.
    pub plans: u32,
    /// What the last plan saw: the captured targets and the Searching UAVs.
    captured_then: Vec<bool>,
    searching_then: Vec<bool>,
    /// Last position of each detected target, for its velocity.
    last_seen: Vec<Option<(DVec2, u32)>>,
    velocity: Vec<DVec2>,
    /// Targets looked for where predicted and not found.
    pub given_up: Vec<bool>,
    /// Steps a UAV has spent near each target's prediction without detecting it.
    near: Vec<u32>,
    /// Contacts looked at again and not found there, and steps spent near each routed one.
    ignored: Vec<u32>,
    near_contact: Vec<(u32, u32)>,
    /// The contacts routed by the last plan, and its step.
    extras_then: Vec<u32>,
    contact_plan: u32,
}

impl HolderPlan {
    fn new(n_uav: usize, n_t: usize) -> Self {
        Self {
            routes: vec![Vec::new(); n_uav],
            planned: vec![Vec::new(); n_uav],
            plans: 0,
            captured_then: vec![false; n_t],
            searching_then: Vec::new(),
            last_seen: vec![None; n_t],
            velocity: vec![DVec2::ZERO; n_t],
            given_up: vec![false; n_t],
            near: vec![0; n_t],
            ignored: Vec::new(),
            near_contact: Vec::new(),
            extras_then: Vec::new(),
            contact_plan: 0,
        }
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

/// A Searching UAV as a plan sees it.
#[derive(Debug, Clone, Copy)]
struct Flier {
    index: usize,
    start: UavStart,
}

/// What one holder knows of the targets at step `k`: per sighted target whether it is known to
/// be captured and, if a contact is taken for it, where (position, velocity, step); and the
/// contacts no prediction explains.
struct Picture {
    captured: Vec<bool>,
    seen: Vec<Option<(DVec2, DVec2, f64)>>,
    /// The contacts routed as goals of their own, in id order.
    extras: Vec<Contact>,
    surprise: bool,
}

impl Picture {
    fn of(state: &TourState, plan: &mut HolderPlan, know: &Knowledge, p: &Params, k: u32) -> Self {
        let n_t = state.predictions.len();
        let mut captured = vec![false; n_t];
        for c in &know.captures {
            if let Some(x) = captured.get_mut(c.target as usize) {
                *x = true;
            }
        }
        let mut seen: Vec<Option<(DVec2, DVec2, f64)>> = vec![None; n_t];
        let mut surprise = false;
        let mut extras = Vec::new();
        let mut taken = vec![false; n_t];
        for c in &know.contacts {
            // A contact identified as target j (the paper's assumption (i)), else the nearest
            // prediction whose gate holds it.
            let j = match c.target {
                Some(j) => Some(j as usize).filter(|&j| j < n_t),
                None => {
                    let q = c.predicted(k);
                    (0..n_t)
                        .filter(|&j| !captured[j] && !taken[j] && state.predictions[j].sighted)
                        .map(|j| (j, state.predictions[j].at(f64::from(k)).distance(q)))
                        .filter(|&(j, d)| d <= state.predictions[j].gate(p.r_uav))
                        .min_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)))
                        .map(|(j, _)| j)
                }
            };
            let Some(j) = j else {
                if !plan.ignored.contains(&c.id) {
                    extras.push(c.clone());
                }
                continue;
            };
            if captured[j] {
                continue;
            }
            taken[j] = true;
            plan.given_up[j] = false;
            if c.target.is_some() {
                // Tracked every step: the velocity from successive positions.
                if let Some((q, at)) = plan.last_seen[j]
                    && at < k
                {
                    plan.velocity[j] = (c.pos - q) / f64::from(k - at);
                }
                plan.last_seen[j] = Some((c.pos, k));
                seen[j] = Some((c.pos, plan.velocity[j], f64::from(k)));
                if state.predictions[j].at(f64::from(k)).distance(c.pos) > SURPRISE
                    && plan.routes.iter().flatten().any(|&r| r == Goal::Target(j))
                {
                    surprise = plan.velocity[j] != DVec2::ZERO;
                }
            } else {
                let q = c.predicted(k);
                plan.velocity[j] = c.vel;
                seen[j] = Some((q, c.vel, f64::from(k)));
                if state.predictions[j].at(f64::from(k)).distance(q) > SURPRISE
                    && c.seen == k
                    && plan.routes.iter().flatten().any(|&r| r == Goal::Target(j))
                {
                    surprise = c.vel != DVec2::ZERO;
                }
            }
        }
        Self {
            captured,
            seen,
            extras,
            surprise,
        }
    }
}

/// Plan, follow the plan, or search what is left, for every Searching UAV in index order.
#[allow(clippy::too_many_arguments)]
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
    let n_uav = p.uav_count as usize;
    let searching: Vec<bool> = (0..n_uav)
        .map(|i| {
            order
                .iter()
                .filter_map(|&(_, e)| uavs.get(e).ok())
                .any(|(id, u, _)| id.0 as usize == i && u.mode == UavMode::Searching)
        })
        .collect();
    let home_cost = |q: DVec2| {
        super::lawnmower::home_distance(&mission.prepared, q) * p.lambda_e
            + p.switches.e_reserve
            + 20.0
    };
    // The Searching UAVs as they are (under global sharing the swarm knows them all).
    let truth: Vec<Flier> = order
        .iter()
        .filter_map(|&(_, e)| uavs.get(e).ok())
        .filter(|(_, u, _)| u.mode == UavMode::Searching)
        .map(|(id, u, _)| Flier {
            index: id.0 as usize,
            start: UavStart {
                pos: centre(u.cell),
                time: f64::from(k),
                budget: u.resource * 0.97,
            },
        })
        .collect();
    let per_uav = known.per_uav();
    let mut moves = MoveContext::new(&p, &mission, flying);
    let mut goals: Vec<Option<(DVec2, bool)>> = vec![None; n_uav];
    for h in 0..state.holders.len() {
        // Under limited communication, holder h is UAV h: nothing to plan unless it searches.
        if per_uav && !searching[h] {
            continue;
        }
        let uav = h as u32;
        let know = known.of(uav);
        let mut plan = std::mem::replace(&mut state.holders[h], HolderPlan::new(0, 0));
        let picture = Picture::of(state, &mut plan, know, &p, k);
        // Who the plan flies: all the Searching UAVs, or this one and the others as last heard.
        let (fliers, searching_seen) = if per_uav {
            believed_fliers(&p, &mission, know, &truth, h, k)
        } else {
            (truth.clone(), searching.clone())
        };
        let replan = update_plan(
            &mut state.courses,
            &mut plan,
            &picture,
            &searching_seen,
            (h, per_uav),
            k,
        );
        let tracked: Vec<Tracked> = (0..state.predictions.len())
            .map(|j| Tracked {
                prediction: &state.predictions[j],
                seen: picture.seen[j],
            })
            .collect();
        let nav = &state.nav;
        let detour = |a: DVec2, b: DVec2| nav.wide.detour_estimate(a, b);
        if replan {
            let courses = &mut state.courses;
            solve(
                &mut plan,
                courses,
                &picture,
                &tracked,
                &fliers,
                &p,
                (&detour, &home_cost),
            );
            plan.contact_plan = k;
        }
        // The goal of each UAV this holder flies.
        for f in &truth {
            let i = f.index;
            if per_uav && i != h {
                continue;
            }
            let here = f.start.pos;
            // Goals inside an obstacle's margin are looked at from its edge.
            goals[i] = plan.routes[i]
                .first()
                .map(|&g| {
                    let (seen, routed) = match g {
                        Goal::Target(j) => (picture.seen[j], Routed::Target(tracked[j].clone())),
                        Goal::Contact(id) => {
                            let c = picture.extras.iter().find(|c| c.id == id);
                            let seen = c.map(|c| (c.predicted(k), c.vel, f64::from(k)));
                            let (pos, vel) = seen.map_or((here, DVec2::ZERO), |s| (s.0, s.1));
                            let r = Routed::Contact {
                                pos,
                                vel,
                                seen: f64::from(k),
                            };
                            (seen, r)
                        }
                    };
                    match seen {
                        // Detected within R_uav: the contact's position, led by its motion.
                        Some((pos, vel, _)) if pos.distance(here) <= p.r_uav => {
                            let lead =
                                (super::navigate::steps_between(here, pos) - p.r_atk).max(0.0);
                            (pos + vel * lead, true)
                        }
                        _ => {
                            let problem = Problem {
                                targets: std::slice::from_ref(&routed),
                                uavs: &[],
                                reach: p.r_atk - 1.5,
                                detour: &detour,
                                home_cost: &home_cost,
                            };
                            (problem.leg(here, f64::from(k), 0, 0.0).pos, false)
                        }
                    }
                })
                .map(|(pos, near)| (nav.tight.outside(pos), near));
            look_again(
                &mut plan,
                &picture,
                i,
                here,
                state.looks,
                &state.predictions,
                &p,
                k,
            );
        }
        state.holders[h] = plan;
    }
    let nav = &state.nav;
    let mut free_targets = Vec::new();
    for &(_, e) in order {
        let Ok((id, uav, mut steer)) = uavs.get_mut(e) else {
            continue;
        };
        if uav.mode == UavMode::Returning {
            // Attracted by the contacts it knows of: under the paper's sensor, every uncaptured
            // target within R_uav of a flying UAV, as the core's return sees them.
            super::common::contact_positions(known.contacts(id.0), k, &mut free_targets);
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
        let (next, kind) = match candidates {
            CandidateSet::Fallback(d) => (d, DecisionKind::Fallback),
            CandidateSet::Options(opts) => match goals[i] {
                Some((g, _)) => {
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
                                known.prob(id.0),
                                &crescents,
                                &p,
                                uav.cell,
                                &opts,
                                p.horizon,
                            ),
                            DecisionKind::Planned,
                        )
                    }
                }
            },
        };
        moves.commit(id.0, uav.cell + next);
        steer.next = Some(next);
        steer.kind = kind;
    }
}

/// Under limited communication, the Searching UAVs as holder `h` believes them: itself as it is,
/// the others where it last heard they were (or, never heard of, at their airports once launched),
/// their resources less the steps since.
fn believed_fliers(
    p: &Params,
    mission: &Mission,
    know: &Knowledge,
    truth: &[Flier],
    h: usize,
    k: u32,
) -> (Vec<Flier>, Vec<bool>) {
    let n = p.uav_count as usize;
    let airports = &mission.prepared.world.airports;
    let mut out = Vec::with_capacity(n);
    let mut searching = vec![false; n];
    for m in 0..n {
        if m == h {
            if let Some(f) = truth.iter().find(|f| f.index == h) {
                out.push(*f);
                searching[m] = true;
            }
            continue;
        }
        let (pos, budget, on) = match know.peers.get(m).copied().flatten() {
            Some(peer) => (
                peer.pos,
                peer.resource - f64::from(k - peer.step),
                peer.searching,
            ),
            None => {
                let launch = (m / airports.len()) as u32 * p.takeoff_interval;
                (
                    airports[m % airports.len()],
                    p.resource - f64::from(k.saturating_sub(launch)),
                    k >= launch,
                )
            }
        };
        if on && budget > 0.0 {
            searching[m] = true;
            out.push(Flier {
                index: m,
                start: UavStart {
                    pos,
                    time: f64::from(k),
                    budget: budget * 0.97,
                },
            });
        }
    }
    (out, searching)
}

/// Whether holder `h`'s plan must be made anew; moves routes on for the captures it expected.
fn update_plan(
    courses: &mut [Course],
    plan: &mut HolderPlan,
    picture: &Picture,
    searching: &[bool],
    (h, per_uav): (usize, bool),
    k: u32,
) -> bool {
    // A capture the plan expected (the next target of a route, near its planned step) only
    // moves that route on; anything else (a capture by another UAV or far off its time, a UAV
    // with targets left turning home, a detected target far from its prediction) plans anew.
    let mut replan = plan.plans == 0 || (picture.surprise && k.is_multiple_of(25));
    for (j, &now) in picture.captured.iter().enumerate() {
        if now && !plan.captured_then[j] {
            let expected = (0..plan.routes.len()).find(|&i| {
                plan.routes[i].first() == Some(&Goal::Target(j))
                    && plan.planned[i]
                        .first()
                        .is_some_and(|&t| (t - f64::from(k)).abs() <= LATE)
            });
            match expected {
                Some(i) => {
                    plan.routes[i].remove(0);
                    plan.planned[i].remove(0);
                    // Only the UAV's own holder steers it.
                    if !per_uav || i == h {
                        courses[i].reset();
                    }
                }
                None => replan = true,
            }
            plan.captured_then[j] = true;
        }
    }
    for (i, &now) in searching.iter().enumerate() {
        if !now
            && plan.searching_then.get(i).copied().unwrap_or(false)
            && !plan.routes[i].is_empty()
        {
            replan = true;
        }
        if !now {
            plan.routes[i].clear();
        }
    }
    plan.searching_then = searching.to_vec();
    // Contacts: a new one to look at, or a routed one gone (dropped, captured, matched).
    let extras: Vec<u32> = picture.extras.iter().map(|c| c.id).collect();
    if extras != plan.extras_then && k >= plan.contact_plan + CONTACT_REPLAN {
        replan = true;
    }
    let routed_gone = plan.routes.iter().flatten().any(|g| match g {
        Goal::Contact(id) => !extras.contains(id),
        Goal::Target(j) => plan.given_up[*j] || picture.captured[*j],
    });
    replan || routed_gone
}

/// The cost of flying between two points (around the obstacles).
type Detour<'a> = &'a dyn Fn(DVec2, DVec2) -> f64;
/// The cost of flying home from a point.
type HomeCost<'a> = &'a dyn Fn(DVec2) -> f64;

/// Route the fliers through the open goals.
fn solve(
    plan: &mut HolderPlan,
    courses: &mut [Course],
    picture: &Picture,
    tracked: &[Tracked],
    fliers: &[Flier],
    p: &Params,
    (detour, home_cost): (Detour<'_>, HomeCost<'_>),
) {
    // The targets to route: uncaptured, not given up, and known from a sighting or a detection;
    // then the contacts no prediction explains.
    let mut open: Vec<Goal> = (0..tracked.len())
        .filter(|&j| {
            !picture.captured[j]
                && !plan.given_up[j]
                && (tracked[j].prediction.sighted || picture.seen[j].is_some())
        })
        .map(Goal::Target)
        .collect();
    open.extend(picture.extras.iter().map(|c| Goal::Contact(c.id)));
    let sub: Vec<Routed> = open
        .iter()
        .map(|g| match *g {
            Goal::Target(j) => Routed::Target(tracked[j].clone()),
            Goal::Contact(id) => {
                let c = picture
                    .extras
                    .iter()
                    .find(|c| c.id == id)
                    .expect("an extra");
                Routed::Contact {
                    pos: c.pos,
                    vel: c.vel,
                    seen: f64::from(c.seen),
                }
            }
        })
        .collect();
    let starts: Vec<UavStart> = fliers.iter().map(|f| f.start).collect();
    let result: Plan = Problem {
        targets: &sub,
        uavs: &starts,
        reach: p.r_atk - 1.5,
        detour,
        home_cost,
    }
    .solve();
    for r in plan.routes.iter_mut() {
        r.clear();
    }
    for (f, (route, times)) in fliers.iter().zip(result.routes.iter().zip(&result.times)) {
        let new: Vec<Goal> = route.iter().map(|&r| open[r]).collect();
        if plan.routes[f.index].first() != new.first() {
            courses[f.index].reset();
        }
        plan.routes[f.index] = new;
        plan.planned[f.index] = times.clone();
    }
    plan.extras_then = picture.extras.iter().map(|c| c.id).collect();
    plan.plans += 1;
}

/// UAV `i` near its next goal's predicted position with nothing detected there: after the looks
/// the assumed sensor needs, the goal is given up (a target) or ignored (a contact).
#[allow(clippy::too_many_arguments)]
fn look_again(
    plan: &mut HolderPlan,
    picture: &Picture,
    i: usize,
    here: DVec2,
    looks: u32,
    predictions: &[Prediction],
    p: &Params,
    k: u32,
) {
    match plan.routes[i].first().copied() {
        Some(Goal::Target(j))
            if picture.seen[j].is_none()
                && predictions[j].at(f64::from(k)).distance(here) <= p.r_uav / 2.0 =>
        {
            plan.near[j] += 1;
            if plan.near[j] >= looks {
                plan.given_up[j] = true;
                plan.near[j] = 0;
            }
        }
        Some(Goal::Contact(id)) => {
            let Some(c) = picture.extras.iter().find(|c| c.id == id) else {
                return;
            };
            if c.seen == k {
                plan.near_contact.retain(|x| x.0 != id);
                return;
            }
            if c.predicted(k).distance(here) <= p.r_uav / 2.0 {
                let n = match plan.near_contact.iter_mut().find(|x| x.0 == id) {
                    Some(x) => {
                        x.1 += 1;
                        x.1
                    }
                    None => {
                        plan.near_contact.push((id, 1));
                        1
                    }
                };
                if n >= looks {
                    plan.ignored.push(id);
                }
            }
        }
        _ => {}
    }
}
