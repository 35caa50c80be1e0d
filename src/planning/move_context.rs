//! The moves eq. (2) allows the flying UAVs of one step (MODEL.md sections 2 and 6): what the
//! core checks every move against, and what it hands every planner. It belongs to the core: a
//! planner asks it, and the core asks it again when it applies the move.

use crate::agents::{Uav, UavMode, others_of};
use crate::mission::Mission;
use crate::planning::bailout::{self, PLAN_REACH, Plan, Track, apart, plans_from};
use crate::planning::constraints::{
    ANGLE_EPS, CandidateSet, ConstraintInput, allowed, candidate_set,
};
use crate::planning::forces::{ForceInput, total_force};
use crate::planning::moves::centre;
use crate::planning::moves::{angle_between, move_angle};
use crate::planning::viable::ViableSet;
use crate::scenario::Params;
use crate::world::Obstacle;
use glam::{DVec2, IVec2};

/// The candidate sets of eq. (2) for the flying UAVs of one step: S_p (turn limit), the map,
/// S_o (R_safe from obstacle boundaries) and S_u (R_safe from the other flying UAVs' cells at
/// the start of the decision: MODEL.md section 6's shared snapshot).
///
/// With hard constraints and the world's viability kernel, S_u holds for good: a move is
/// allowed only when the state it leads to has a bail-out plan R_safe from every other UAV's
/// ([`crate::planning::bailout`]), and the positions S_u is checked against are where the other
/// UAVs will be after the step (the moved ones' new cells, the others' next cells on their
/// plans).
pub struct MoveContext<'a> {
    p: &'a Params,
    obstacles: &'a [Obstacle],
    viable: Option<&'a ViableSet>,
    airports: &'a [DVec2],
    flying: Vec<(u32, DVec2)>,
    others: Vec<DVec2>,
    /// Per flying UAV (index order): its plan (held, or taken this step) and where that plan
    /// has it after this step and on.
    tracks: Vec<(u32, Option<Plan>, Track)>,
    /// The positions S_u is checked against for the UAV last asked about.
    after: Vec<DVec2>,
    /// Per Returning UAV: the way home down the return field from where it is (after this step
    /// and on), which Searching UAVs' plans keep R_safe from, so that no Searching UAV circles
    /// where another must fly to land.
    approaches: std::cell::OnceCell<Vec<(u32, Track)>>,
    /// The Returning UAVs and their cells (the approaches are traced from them when first needed).
    homebound: Vec<(u32, IVec2)>,
    geodesic: Option<&'a crate::planning::geodesic::GeodesicField>,
}

/// Cells beyond R_safe within which another UAV's plan can come near a plan from here: both
/// plans stay within [`PLAN_REACH`] cells (Chebyshev) of where they start, and the other's
/// starts a move from where it is.
fn interaction(r_safe: f64) -> f64 {
    r_safe + (2 * PLAN_REACH + 1) as f64 * std::f64::consts::SQRT_2
}

impl<'a> MoveContext<'a> {
    /// The context of a step: `flying` holds (index, cell centre) of every flying UAV.
    pub fn new(p: &'a Params, mission: &'a Mission, flying: Vec<(u32, DVec2)>) -> Self {
        let never = |_: IVec2| false;
        let tracks = flying
            .iter()
            .map(|&(id, pos)| {
                let cell = pos.floor().as_ivec2();
                let held = mission
                    .plans
                    .iter()
                    .find(|(j, pl)| *j == id && pl.cell == cell)
                    .map(|(_, pl)| *pl);
                let track = match held {
                    Some(pl) => pl.track(1, &never),
                    // A UAV without a plan (it has not moved yet) is taken to stay where it is.
                    None => [Some(cell); bailout::SPAN],
                };
                (id, held, track)
            })
            .collect();
        let homebound = if p.switches.hard_constraints && mission.prepared.geodesic.is_some() {
            flying
                .iter()
                .filter(|(id, _)| mission.homebound.binary_search(id).is_ok())
                .map(|&(id, pos)| (id, pos.floor().as_ivec2()))
                .collect()
        } else {
            Vec::new()
        };
        Self {
            p,
            obstacles: &mission.prepared.world.obstacles,
            viable: mission.prepared.viable.as_ref(),
            airports: &mission.prepared.world.airports,
            geodesic: mission.prepared.geodesic.as_ref(),
            homebound,
            approaches: std::cell::OnceCell::new(),
            others: Vec::with_capacity(flying.len()),
            after: Vec::with_capacity(flying.len()),
            tracks,
            flying,
        }
    }

    /// The Returning UAVs' ways home down G, traced once a context when first needed.
    fn approaches(&self) -> &[(u32, Track)] {
        self.approaches.get_or_init(|| {
            let Some(g) = self.geodesic else {
                return Vec::new();
            };
            self.homebound
                .iter()
                .map(|&(id, start)| {
                    let mut c = start;
                    let mut t = [None; bailout::SPAN];
                    for slot in t.iter_mut() {
                        match g.descent(c) {
                            Some(d) => c += d,
                            None => break,
                        }
                        *slot = Some(c);
                    }
                    (id, t)
                })
                .collect()
        })
    }

    /// Whether a Returning UAV other than `id` is near enough to `cell` that its way home could
    /// come within reach of a plan from a neighbour of it.
    fn homebound_near(&self, id: u32, cell: IVec2) -> bool {
        let reach = interaction(self.p.r_safe)
            + (PLAN_REACH as f64 + 6.0 + bailout::SPAN as f64) * std::f64::consts::SQRT_2;
        self.homebound
            .iter()
            .any(|&(j, c)| j != id && (c - cell).as_dvec2().length_squared() < reach * reach)
    }

    /// Whether the plans apply: hard constraints and the world's kernel.
    fn planned(&self) -> bool {
        self.p.switches.hard_constraints && self.viable.is_some()
    }

    /// Whether a Returning UAV lands in `c`.
    fn lands(&self, c: IVec2) -> bool {
        super::moves::landing_airport(self.airports, self.p.land_radius, c).is_some()
    }

    /// Whether the bail-out rule lets UAV `id` make the move `d` (a neighbour offset), and the
    /// plan it would then hold: the first plan from the state `d` leads to that fits and keeps
    /// R_safe from every other UAV's plan, trying the turn of the plan it holds first. `None`:
    /// forbidden (plans fit there, but none keeps clear of the others). `Some(None)`: allowed
    /// without a plan, where no plan fits at all (a corridor too narrow to loop in: there S_u is
    /// checked one step ahead only). A Returning UAV landing with the move needs none.
    pub fn plan_after(&self, id: u32, uav: &Uav, d: IVec2) -> Option<Option<Plan>> {
        // Searching UAVs keep clear of the Returning UAVs' way home when some move lets them;
        // when none does, the way home is not held against them (it would pin them where they
        // are, in their plans' loops, and the Returning UAV with them).
        if uav.mode != UavMode::Returning && self.homebound_near(id, uav.cell) {
            let possible = super::moves::NEIGHBOURS.iter().any(|&m| {
                angle_between(move_angle(m), uav.heading) <= self.p.phi_max + ANGLE_EPS
                    && self
                        .plan_with(id, uav, m, true)
                        .is_some_and(|p| p.is_some())
            });
            return self.plan_with(id, uav, d, possible);
        }
        self.plan_with(id, uav, d, false)
    }

    /// [`Self::plan_after`], keeping clear of the Returning UAVs' way home when `clear_way`.
    fn plan_with(&self, id: u32, uav: &Uav, d: IVec2, clear_way: bool) -> Option<Option<Plan>> {
        let Some(viable) = self.viable else {
            return Some(None);
        };
        let Some(heading) = super::viable::direction_index(d).map(|h| h as u8) else {
            return Some(None);
        };
        let cell = uav.cell + d;
        let returning = uav.mode == UavMode::Returning;
        let own = self.tracks.iter().find(|t| t.0 == id);
        let prefer = own.and_then(|t| t.1).map_or(1, |pl| pl.turn);
        let first = Plan {
            cell,
            heading,
            straight: 0,
            turn: prefer,
        };
        if returning && self.lands(cell) {
            return Some(Some(first));
        }
        let reach = interaction(self.p.r_safe);
        let here = centre(cell);
        // No other UAV within reach of a plan from here, nor within two steps of that: no plan
        // is needed now, and one is taken in time (before any other UAV comes within reach,
        // both take plans that are apart, since they start farther apart than plans reach).
        // (Each track stays within PLAN_REACH + 1 cells, Chebyshev, of its first cell.)
        let aware = reach + (PLAN_REACH as f64 + 5.0) * std::f64::consts::SQRT_2;
        let far = |t: &(u32, Option<Plan>, Track)| {
            t.0 == id
                || t.2[0].is_none_or(|c| (c - cell).as_dvec2().length_squared() >= aware * aware)
        };
        let far_way = |a: &(u32, Track)| {
            a.0 == id
                || !clear_way
                || a.1
                    .iter()
                    .flatten()
                    .all(|c| (*c - cell).as_dvec2().length_squared() >= aware * aware)
        };
        if self.tracks.iter().all(far) && (!clear_way || self.approaches().iter().all(far_way)) {
            return Some(None);
        }
        let within = |t: &Track| {
            t.iter()
                .flatten()
                .any(|c| centre(*c).distance(here) < reach)
        };
        let mut near: Vec<&Track> = self
            .tracks
            .iter()
            .filter(|t| t.0 != id && within(&t.2))
            .map(|t| &t.2)
            .collect();
        if clear_way {
            near.extend(
                self.approaches()
                    .iter()
                    .filter(|a| a.0 != id && within(&a.1))
                    .map(|a| &a.1),
            );
        }
        if !viable.near_blocked(cell) && near.is_empty() {
            return Some(Some(first));
        }
        let lands = |c: IVec2| returning && self.lands(c);
        let mut any_fits = false;
        for pl in plans_from(cell, heading, prefer) {
            if !pl.fits(viable, &lands) {
                continue;
            }
            any_fits = true;
            let t = pl.track(0, &lands);
            if near.iter().all(|o| apart(&t, o, self.p.r_safe)) {
                return Some(Some(pl));
            }
        }
        (!any_fits).then_some(None)
    }

    /// The moves UAV `id` may make: S_op, or the one forced move when no move satisfies every
    /// constraint (MODEL.md section 2's fallback).
    pub fn candidates(&mut self, id: u32, uav: &Uav) -> CandidateSet {
        self.ask(id);
        let set = candidate_set(uav.cell, uav.heading, &self.input(uav));
        if !self.planned() {
            return set;
        }
        if let CandidateSet::Options(opts) = &set {
            let kept: Vec<IVec2> = opts
                .iter()
                .copied()
                .filter(|&d| self.plan_after(id, uav, d).is_some())
                .collect();
            if !kept.is_empty() {
                return CandidateSet::Options(kept);
            }
        }
        // None of those has a plan: every move eq. (2) allows that has one (the set above may
        // have kept only the roomy ones), else the next move of the plan the UAV holds.
        let input = self.input(uav);
        let all: Vec<IVec2> = super::moves::NEIGHBOURS
            .iter()
            .copied()
            .filter(|&d| allowed(uav.cell, uav.heading, d, &input))
            .filter(|&d| self.plan_after(id, uav, d).is_some())
            .collect();
        if !all.is_empty() {
            return CandidateSet::Options(all);
        }
        match self.held(id) {
            Some(pl) if pl.cell == uav.cell => CandidateSet::Fallback(pl.first_move()),
            _ => set,
        }
    }

    /// Whether UAV `id` may make the move `d` ([`allowed`]: a member of its candidate set's
    /// options, and with a bail-out plan R_safe from every other UAV's).
    pub fn allows(&mut self, id: u32, uav: &Uav, d: IVec2) -> bool {
        self.ask(id);
        allowed(uav.cell, uav.heading, d, &self.input(uav))
            && (!self.planned() || self.plan_after(id, uav, d).is_some())
    }

    /// The plan UAV `id` holds (as the step began, or as taken this step).
    pub fn held(&self, id: u32) -> Option<Plan> {
        self.tracks.iter().find(|t| t.0 == id).and_then(|t| t.1)
    }

    /// Fill the position lists for a question about UAV `id`: the others where they are (for
    /// the forces) and where they will be after the step (for S_u).
    fn ask(&mut self, id: u32) {
        others_of(&self.flying, id, &mut self.others);
        self.after.clear();
        if self.planned() {
            self.after.extend(
                self.tracks
                    .iter()
                    .filter(|t| t.0 != id)
                    .filter_map(|t| t.2[0].map(centre)),
            );
        } else {
            self.after.extend_from_slice(&self.others);
        }
    }

    /// UAV `id` no longer flies (it was lost): the UAVs asked about after it do not see it.
    pub fn remove(&mut self, id: u32) {
        self.flying.retain(|(j, _)| *j != id);
        self.tracks.retain(|t| t.0 != id);
    }

    /// UAV `id` has chosen its move to `cell`: the UAVs asked about after it see its next
    /// position rather than its current one, so two UAVs moving at once cannot break S_u
    /// (each later one keeps R_safe from where the earlier ones will be). The paper's planner
    /// checks every UAV against the snapshot instead (MODEL.md section 6).
    pub fn commit(&mut self, id: u32, cell: IVec2) {
        let Some(k) = self.flying.iter().position(|(j, _)| *j == id) else {
            return;
        };
        let from = self.flying[k].1.floor().as_ivec2();
        self.flying[k].1 = crate::planning::moves::centre(cell);
        if self.planned() {
            // The plan it takes: as a Searching UAV's (a landing only shortens a plan).
            let probe = Uav {
                cell: from,
                resource: 0.0,
                heading: 0.0,
                mode: UavMode::Searching,
                home: 0,
                launch_step: 0,
                flown: 0.0,
            };
            self.take_plan(id, &probe, cell - from);
        }
    }

    /// UAV `uav` (index `id`, before its move) makes the move `d`: the UAVs asked about after it
    /// see it where `d` takes it, on the plan it takes there ([`Self::plan_after`]; with none, it
    /// is taken to stay there).
    pub fn commit_move(&mut self, id: u32, uav: &Uav, d: IVec2) {
        let Some(k) = self.flying.iter().position(|(j, _)| *j == id) else {
            return;
        };
        self.flying[k].1 = crate::planning::moves::centre(uav.cell + d);
        if self.planned() {
            self.take_plan(id, uav, d);
        }
    }

    fn take_plan(&mut self, id: u32, uav: &Uav, d: IVec2) {
        let cell = uav.cell + d;
        let plan = self.plan_after(id, uav, d).flatten();
        let returning = uav.mode == UavMode::Returning;
        let landed = returning && self.lands(cell);
        let lands = |c: IVec2| returning && self.lands(c);
        let track = match plan {
            _ if landed => [None; bailout::SPAN],
            Some(pl) => pl.track(0, &lands),
            None => [Some(cell); bailout::SPAN],
        };
        if let Some(t) = self.tracks.iter_mut().find(|t| t.0 == id) {
            *t = (id, plan, track);
        }
    }

    /// The plans the UAVs hold after the step (for [`Mission`]).
    pub(crate) fn plans(&self) -> Vec<(u32, Plan)> {
        self.tracks
            .iter()
            .filter_map(|t| t.1.map(|pl| (t.0, pl)))
            .collect()
    }

    /// The positions of the flying UAVs other than the one last asked about.
    pub fn others(&self) -> &[DVec2] {
        &self.others
    }

    fn input(&self, uav: &Uav) -> ConstraintInput<'_> {
        ConstraintInput {
            width: self.p.width,
            height: self.p.height,
            phi_max: self.p.phi_max,
            r_safe: self.p.r_safe,
            obstacles: self.obstacles,
            others: &self.after,
            hard: self.p.switches.hard_constraints,
            viable: self.viable,
            returning: uav.mode == crate::agents::UavMode::Returning,
        }
    }

    /// The APF force on a Searching UAV at `cell` (eq. 12 without the return), as the paper's
    /// planner feels it: obstacle, UAV and (with `apf.edge_repulsion`) map-edge repulsions plus
    /// the strongest attraction of a target of `targets` within R_uav (eq. 11). Zero when
    /// nothing acts. Call after [`Self::candidates`] for the same UAV (it uses the same others).
    pub fn chase_force(&self, cell: IVec2, targets: &[DVec2]) -> DVec2 {
        let p = self.p;
        total_force(&ForceInput {
            pos: centre(cell),
            r_safe: p.r_safe,
            r_rep: p.r_rep,
            r_atk: p.r_atk,
            r_uav: p.r_uav,
            obstacles: self.obstacles,
            others: &self.others,
            targets,
            edges: p
                .switches
                .edge_repulsion
                .then(|| (f64::from(p.width), f64::from(p.height))),
            home: None,
        })
    }
}
