//! One holder's plan and how it is kept: what the holder knows of the targets now (`Picture`),
//! whether that breaks the plan (`update_plan`), the plan made anew (`solve`), and the looks
//! that give a goal up (`look_again`).

use super::predict::{Prediction, Routed, SURPRISE, Seen, Tracked};
use super::routing::{Plan, Predict, Problem, UavStart};
use crate::knowledge::{Contact, Knowledge};
use crate::mission::Mission;
use crate::planners::navigate::Course;
use crate::scenario::Params;
use glam::DVec2;

/// A capture this many steps off its planned step makes the planner plan again.
const LATE: f64 = 40.0;
/// After a plan made for a new or dropped contact, the next such plan waits this many steps.
const CONTACT_REPLAN: u32 = 10;
/// A surprise (a routed target detected more than [`SURPRISE`] cells from its prediction)
/// plans anew only on the steps that are multiples of this, not on every step it lasts. The
/// value is the first commit's (9c676a3), which does not record why 25.
const SURPRISE_REPLAN: u32 = 25;
/// The share of its resource a UAV's route may plan to spend (its way home included): the
/// legs are reckoned in open-space octile lengths plus an estimated detour, and the flown path
/// (round obstacles, the turn limit, the other UAVs) costs more. The value is the first
/// commit's (9c676a3), which does not record why 3% of slack.
pub(super) const BUDGET_SHARE: f64 = 0.97;

/// What a plan routes: a sighted target (its index) or a contact matching none (its id).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Goal {
    /// Target `j` of the sightings.
    Target(usize),
    /// A contact no prediction explains.
    Contact(u32),
}

/// One goal of a route, with the step the plan captures (or reaches) it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stop {
    /// The goal.
    pub goal: Goal,
    /// Its planned step.
    pub step: f64,
}

/// What a holder keeps of one sighted target.
#[derive(Debug, Clone, Copy, Default)]
pub struct TargetPlan {
    /// Looked for where predicted and not found.
    pub given_up: bool,
    /// Captured, as the last step knew.
    captured_then: bool,
    /// Its last detected position and step, for its velocity.
    last_seen: Option<(DVec2, u32)>,
    velocity: DVec2,
    /// Steps a UAV has spent near its prediction without detecting it.
    near: u32,
}

/// What a holder keeps of the contacts no prediction explains.
#[derive(Debug, Clone, Default)]
struct ContactPlan {
    /// Looked at again and not found there.
    ignored: Vec<u32>,
    /// Steps spent near each routed one.
    near: Vec<(u32, u32)>,
    /// The ones the last plan routed, and its step.
    routed_then: Vec<u32>,
    planned_at: u32,
}

/// One holder's plan: the whole swarm's under global sharing, one UAV's view of it under limited
/// communication.
#[derive(Debug, Clone)]
pub struct HolderPlan {
    /// Each UAV's remaining stops, in order (under limited communication, as this UAV thinks).
    pub routes: Vec<Vec<Stop>>,
    /// Plans made so far.
    pub plans: u32,
    /// One per sighted target.
    pub targets: Vec<TargetPlan>,
    /// Which UAVs the last step saw Searching.
    searching_then: Vec<bool>,
    contacts: ContactPlan,
}

impl HolderPlan {
    pub(super) fn new(n_uav: usize, n_t: usize) -> Self {
        Self {
            routes: vec![Vec::new(); n_uav],
            plans: 0,
            targets: vec![TargetPlan::default(); n_t],
            searching_then: Vec::new(),
            contacts: ContactPlan::default(),
        }
    }

    /// UAV `i`'s next goal.
    pub(super) fn next(&self, i: usize) -> Option<Goal> {
        self.routes[i].first().map(|s| s.goal)
    }

    fn routes_target(&self, j: usize) -> bool {
        self.routes
            .iter()
            .flatten()
            .any(|s| s.goal == Goal::Target(j))
    }
}

/// A Searching UAV as a plan sees it.
#[derive(Debug, Clone, Copy)]
pub(super) struct Flier {
    pub index: usize,
    pub start: UavStart,
}

/// What one holder knows of the targets at step `k`: per sighted target whether it is known to
/// be captured and the contact taken for it; and the contacts no prediction explains.
pub(super) struct Picture {
    pub captured: Vec<bool>,
    pub seen: Vec<Option<Seen>>,
    /// The contacts routed as goals of their own, in id order.
    pub extras: Vec<Contact>,
    /// A routed target detected far from its prediction.
    pub surprise: bool,
}

impl Picture {
    /// Also keeps each detected target's velocity, and takes back a target given up once a
    /// contact is taken for it.
    pub(super) fn of(
        predictions: &[Prediction],
        plan: &mut HolderPlan,
        know: &Knowledge,
        r_uav: f64,
        k: u32,
    ) -> Self {
        let n_t = predictions.len();
        let mut captured = vec![false; n_t];
        for c in &know.captures {
            if let Some(x) = captured.get_mut(c.target as usize) {
                *x = true;
            }
        }
        let mut seen = vec![None; n_t];
        let mut surprise = false;
        let mut extras = Vec::new();
        let mut taken = vec![false; n_t];
        for c in &know.contacts {
            let free = |j: usize| !captured[j] && !taken[j];
            let Some(j) = target_of(c, predictions, free, r_uav, k) else {
                if !plan.contacts.ignored.contains(&c.id) {
                    extras.push(c.clone());
                }
                continue;
            };
            if captured[j] {
                continue;
            }
            taken[j] = true;
            let at = predictions[j].at(f64::from(k));
            let t = &mut plan.targets[j];
            t.given_up = false;
            let (s, fresh) = if c.target.is_some() {
                // Tracked every step: the velocity from successive positions.
                if let Some((q, then)) = t.last_seen
                    && then < k
                {
                    t.velocity = (c.pos - q) / f64::from(k - then);
                }
                t.last_seen = Some((c.pos, k));
                (c.pos, true)
            } else {
                t.velocity = c.vel;
                (c.predicted(k), c.seen == k)
            };
            let vel = t.velocity;
            seen[j] = Some(Seen {
                pos: s,
                vel,
                step: f64::from(k),
            });
            if at.distance(s) > SURPRISE && fresh && plan.routes_target(j) {
                surprise = vel != DVec2::ZERO;
            }
        }
        Self {
            captured,
            seen,
            extras,
            surprise,
        }
    }

    pub(super) fn extra(&self, id: u32) -> Option<&Contact> {
        self.extras.iter().find(|c| c.id == id)
    }

    /// Goal `g` with its motion, for the routing.
    fn routed<'a>(&self, g: Goal, tracked: &[Tracked<'a>]) -> Routed<'a> {
        match g {
            Goal::Target(j) => Routed::Target(tracked[j].clone()),
            Goal::Contact(id) => {
                let c = self.extra(id).expect("an extra");
                Routed::Contact(Seen {
                    pos: c.pos,
                    vel: c.vel,
                    step: f64::from(c.seen),
                })
            }
        }
    }
}

/// The sighted target contact `c` is taken for: the one it is identified as (the paper's
/// assumption (i)), else the nearest prediction whose gate holds it among the `free` ones.
fn target_of(
    c: &Contact,
    predictions: &[Prediction],
    free: impl Fn(usize) -> bool,
    r_uav: f64,
    k: u32,
) -> Option<usize> {
    let n_t = predictions.len();
    if let Some(j) = c.target {
        return Some(j as usize).filter(|&j| j < n_t);
    }
    let q = c.predicted(k);
    (0..n_t)
        .filter(|&j| free(j) && predictions[j].sighted)
        .map(|j| (j, predictions[j].at(f64::from(k)).distance(q)))
        .filter(|&(j, d)| d <= predictions[j].gate(r_uav))
        .min_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)))
        .map(|(j, _)| j)
}

/// Whether the plan must be made anew; moves routes on for the captures it expected. `own` is
/// the UAV whose holder this is under limited communication (`None` under global sharing): only
/// its own holder resets a UAV's course.
pub(super) fn update_plan(
    courses: &mut [Course],
    plan: &mut HolderPlan,
    picture: &Picture,
    searching: &[bool],
    own: Option<usize>,
    k: u32,
) -> bool {
    // A capture the plan expected (the next target of a route, near its planned step) only
    // moves that route on; anything else (a capture by another UAV or far off its time, a UAV
    // with targets left turning home, a detected target far from its prediction) plans anew.
    let mut replan = plan.plans == 0 || (picture.surprise && k.is_multiple_of(SURPRISE_REPLAN));
    for (j, &now) in picture.captured.iter().enumerate() {
        if !now || plan.targets[j].captured_then {
            continue;
        }
        let expected = plan.routes.iter().position(|r| {
            r.first()
                .is_some_and(|s| s.goal == Goal::Target(j) && (s.step - f64::from(k)).abs() <= LATE)
        });
        match expected {
            Some(i) => {
                plan.routes[i].remove(0);
                if own.is_none_or(|h| h == i) {
                    courses[i].reset();
                }
            }
            None => replan = true,
        }
        plan.targets[j].captured_then = true;
    }
    for (i, &now) in searching.iter().enumerate() {
        if !now {
            // A UAV with goals left turning home.
            let was = plan.searching_then.get(i).copied().unwrap_or(false);
            replan |= was && !plan.routes[i].is_empty();
            plan.routes[i].clear();
        }
    }
    plan.searching_then = searching.to_vec();
    // Contacts: a new one to look at, or a routed one gone (dropped, captured, matched).
    let extras: Vec<u32> = picture.extras.iter().map(|c| c.id).collect();
    if extras != plan.contacts.routed_then && k >= plan.contacts.planned_at + CONTACT_REPLAN {
        replan = true;
    }
    let routed_gone = plan.routes.iter().flatten().any(|s| match s.goal {
        Goal::Contact(id) => !extras.contains(&id),
        Goal::Target(j) => plan.targets[j].given_up || picture.captured[j],
    });
    replan || routed_gone
}

/// The cost of flying between two points (around the obstacles).
pub(super) type Detour<'a> = &'a dyn Fn(DVec2, DVec2) -> f64;
/// The cost of flying home from a point.
pub(super) type HomeCost<'a> = &'a dyn Fn(DVec2) -> f64;

/// The legs aim this many cells inside R_atk: a capture needs the UAV within R_atk of where the
/// target really is, the UAV flies on cell centres and the prediction is not exact. The value is
/// the first commit's (9c676a3), which does not record why 1.5.
const REACH_MARGIN: f64 = 1.5;

/// How the legs are reckoned: how near a target they aim, and what flying costs.
pub(super) struct Legs<'a> {
    /// Capture distance the legs aim for: R_atk less [`REACH_MARGIN`].
    reach: f64,
    detour: Detour<'a>,
    home_cost: HomeCost<'a>,
}

impl<'a> Legs<'a> {
    pub fn new(p: &Params, detour: Detour<'a>, home_cost: HomeCost<'a>) -> Self {
        Self {
            reach: p.r_atk - REACH_MARGIN,
            detour,
            home_cost,
        }
    }

    /// The routing problem of `uavs` through `targets`.
    pub fn problem<'b, P: Predict>(
        &'b self,
        targets: &'b [P],
        uavs: &'b [UavStart],
    ) -> Problem<'b, P> {
        Problem {
            targets,
            uavs,
            reach: self.reach,
            detour: self.detour,
            home_cost: self.home_cost,
        }
    }
}

/// Route the fliers through the open goals at step `k`: the plan made anew.
pub(super) fn solve(
    plan: &mut HolderPlan,
    courses: &mut [Course],
    picture: &Picture,
    tracked: &[Tracked],
    fliers: &[Flier],
    legs: &Legs,
    k: u32,
) {
    // The targets to route: uncaptured, not given up, and known from a sighting or a detection;
    // then the contacts no prediction explains.
    let mut open: Vec<Goal> = (0..tracked.len())
        .filter(|&j| {
            !picture.captured[j]
                && !plan.targets[j].given_up
                && (tracked[j].prediction.sighted || picture.seen[j].is_some())
        })
        .map(Goal::Target)
        .collect();
    open.extend(picture.extras.iter().map(|c| Goal::Contact(c.id)));
    let sub: Vec<Routed> = open.iter().map(|&g| picture.routed(g, tracked)).collect();
    let starts: Vec<UavStart> = fliers.iter().map(|f| f.start).collect();
    let result: Plan = legs.problem(&sub, &starts).solve();
    for r in plan.routes.iter_mut() {
        r.clear();
    }
    for (f, (route, times)) in fliers.iter().zip(result.routes.iter().zip(&result.times)) {
        let new: Vec<Stop> = route
            .iter()
            .zip(times)
            .map(|(&r, &step)| Stop {
                goal: open[r],
                step,
            })
            .collect();
        // Every course given a goal starts afresh. (The routes were cleared just above, so
        // this is what the first commit's comparison of the old and new first goals did.)
        if !new.is_empty() {
            courses[f.index].reset();
        }
        plan.routes[f.index] = new;
    }
    plan.contacts.routed_then = picture.extras.iter().map(|c| c.id).collect();
    plan.contacts.planned_at = k;
    plan.plans += 1;
}

/// UAV `i` at `here` near its next goal's predicted position with nothing detected there: after
/// `looks` such steps (the looks the assumed sensor needs), the goal is given up (a target) or
/// ignored (a contact).
pub(super) fn look_again(
    plan: &mut HolderPlan,
    picture: &Picture,
    (i, here): (usize, DVec2),
    predictions: &[Prediction],
    (looks, r_uav): (u32, f64),
    k: u32,
) {
    match plan.next(i) {
        Some(Goal::Target(j))
            if picture.seen[j].is_none()
                && predictions[j].at(f64::from(k)).distance(here) <= r_uav / 2.0 =>
        {
            let t = &mut plan.targets[j];
            t.near += 1;
            if t.near >= looks {
                t.given_up = true;
                t.near = 0;
            }
        }
        Some(Goal::Contact(id)) => {
            let Some(c) = picture.extra(id) else {
                return;
            };
            let near = &mut plan.contacts.near;
            if c.seen == k {
                near.retain(|x| x.0 != id);
                return;
            }
            if c.predicted(k).distance(here) <= r_uav / 2.0 {
                let n = match near.iter_mut().find(|x| x.0 == id) {
                    Some(x) => {
                        x.1 += 1;
                        x.1
                    }
                    None => {
                        near.push((id, 1));
                        1
                    }
                };
                if n >= looks {
                    plan.contacts.ignored.push(id);
                }
            }
        }
        _ => {}
    }
}

/// Under limited communication, the Searching UAVs as holder `h` believes them: itself as it is
/// (`me`), the others where it last heard they were (or, never heard of, at their airports once
/// launched), their resources less the steps since; and whether it believes each Searching.
pub(super) fn believed_fliers(
    p: &Params,
    mission: &Mission,
    know: &Knowledge,
    me: Option<Flier>,
    h: usize,
    k: u32,
) -> (Vec<Flier>, Vec<bool>) {
    let n = p.uav_count as usize;
    let airports = &mission.prepared.world.airports;
    let mut out = Vec::with_capacity(n);
    let mut searching = vec![false; n];
    for m in 0..n {
        if m == h {
            if let Some(f) = me {
                out.push(f);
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
                    budget: budget * BUDGET_SHARE,
                },
            });
        }
    }
    (out, searching)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::methods::Observation;

    fn picture(captured: Vec<bool>) -> Picture {
        let n = captured.len();
        Picture {
            captured,
            seen: vec![None; n],
            extras: Vec::new(),
            surprise: false,
        }
    }

    /// One UAV's plan: target 0 at step 100, then target 1 at step 200.
    fn planned() -> HolderPlan {
        let mut plan = HolderPlan::new(1, 2);
        plan.plans = 1;
        plan.routes[0] = vec![
            Stop {
                goal: Goal::Target(0),
                step: 100.0,
            },
            Stop {
                goal: Goal::Target(1),
                step: 200.0,
            },
        ];
        plan
    }

    #[test]
    fn a_capture_the_plan_expected_moves_the_route_on_and_anything_else_plans_anew() {
        let mut courses = vec![Course::default()];
        let captured = picture(vec![true, false]);
        // Target 0 captured at step 140, within LATE of its planned 100: the route moves on.
        let mut plan = planned();
        assert!(!update_plan(
            &mut courses,
            &mut plan,
            &captured,
            &[true],
            None,
            140
        ));
        assert_eq!(plan.next(0), Some(Goal::Target(1)));
        // The same capture at step 141, more than LATE off: plan anew.
        let mut plan = planned();
        assert!(update_plan(
            &mut courses,
            &mut plan,
            &captured,
            &[true],
            None,
            141
        ));
        // Target 1 captured (by someone else) while the UAV still flies to target 0.
        let mut plan = planned();
        let other = picture(vec![false, true]);
        assert!(update_plan(
            &mut courses,
            &mut plan,
            &other,
            &[true],
            None,
            200
        ));
        // Nothing new: the plan stands; the UAV turning home with goals left breaks it.
        let mut plan = planned();
        let nothing = picture(vec![false, false]);
        assert!(!update_plan(
            &mut courses,
            &mut plan,
            &nothing,
            &[true],
            None,
            50
        ));
        assert!(update_plan(
            &mut courses,
            &mut plan,
            &nothing,
            &[false],
            None,
            51
        ));
        assert_eq!(plan.next(0), None);
    }

    #[test]
    fn a_target_not_seen_where_predicted_is_given_up_after_the_looks() {
        let sighting = Observation {
            pos: DVec2::new(50.0, 50.0),
            speed: 0.0,
            heading: 0.0,
            t: 0.0,
        };
        let predictions = [Prediction::new(&[sighting], DVec2::splat(100.0))];
        let mut plan = HolderPlan::new(1, 1);
        plan.routes[0] = vec![Stop {
            goal: Goal::Target(0),
            step: 10.0,
        }];
        let nothing = picture(vec![false]);
        let r_uav = 50.0;
        // Farther than R_uav / 2 from the prediction: not a look.
        let far = DVec2::new(50.0, 76.0);
        look_again(&mut plan, &nothing, (0, far), &predictions, (2, r_uav), 10);
        assert_eq!(plan.targets[0].near, 0);
        let near = DVec2::new(50.0, 74.0);
        look_again(&mut plan, &nothing, (0, near), &predictions, (2, r_uav), 11);
        assert!(!plan.targets[0].given_up);
        look_again(&mut plan, &nothing, (0, near), &predictions, (2, r_uav), 12);
        assert!(plan.targets[0].given_up);
        // Given up, the route holding it is made anew.
        let mut courses = vec![Course::default()];
        assert!(update_plan(
            &mut courses,
            &mut plan,
            &nothing,
            &[true],
            None,
            13
        ));
    }
}
