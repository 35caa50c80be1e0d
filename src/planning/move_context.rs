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
/// plans). A Searching UAV also keeps its plan out of the airports' discs and clear of the
/// Returning UAVs' ways home, and gives way when it cannot ([`MoveContext::plan_after`],
/// docs/MODEL-NOTES.md, "Airports kept clear, and giving way").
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
    /// The level of [`Keep`] last found for a UAV's state ([`MoveContext::keep_level`]),
    /// forgotten when a UAV commits its move.
    level: std::cell::Cell<Option<(LevelKey, Keep)>>,
    geodesic: Option<&'a crate::planning::geodesic::GeodesicField>,
}

/// Cells beyond R_safe within which another UAV's plan can come near a plan from here: both
/// plans stay within [`PLAN_REACH`] cells (Chebyshev) of where they start, and the other's
/// starts a move from where it is.
fn interaction(r_safe: f64) -> f64 {
    r_safe + (2 * PLAN_REACH + 1) as f64 * std::f64::consts::SQRT_2
}

/// Cells beyond the landing radius and R_safe that a Searching UAV's bail-out plan keeps from
/// every airport (room for a Returning UAV's last turns before it lands): see
/// [`MoveContext::plan_after`].
pub const AIRPORT_CLEARANCE: f64 = 3.0;

/// What a Searching UAV's plan keeps clear of, beyond the other UAVs' plans: the Returning UAVs'
/// ways home, and the airports' discs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Keep {
    way: bool,
    airports: bool,
}

/// A UAV's state and what it wants to keep clear of: (index, cell, heading's bits, want).
type LevelKey = (u32, IVec2, u64, Keep);

impl Keep {
    const NONE: Keep = Keep {
        way: false,
        airports: false,
    };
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
            level: std::cell::Cell::new(None),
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

    /// Whether UAV `id` gives way to Returning UAV `j`: every Searching UAV does; Returning UAVs
    /// keep apart by their plans alone.
    fn yields_to(&self, id: u32, uav: &Uav, j: u32) -> bool {
        j != id && uav.mode != UavMode::Returning
    }

    /// Whether a Returning UAV that UAV `id` gives way to is near enough to `uav.cell` that its
    /// way home could come within reach of a plan from a neighbour of it.
    fn homebound_near(&self, id: u32, uav: &Uav) -> bool {
        let reach = interaction(self.p.r_safe)
            + (PLAN_REACH as f64 + 6.0 + bailout::SPAN as f64) * std::f64::consts::SQRT_2;
        self.homebound.iter().any(|&(j, c)| {
            self.yields_to(id, uav, j) && (c - uav.cell).as_dvec2().length_squared() < reach * reach
        })
    }

    /// The radius of the disc round each airport that Searching UAVs' plans keep out of: the
    /// landing radius, R_safe and [`AIRPORT_CLEARANCE`].
    fn airport_radius(&self) -> f64 {
        self.p.land_radius + self.p.r_safe + AIRPORT_CLEARANCE
    }

    /// Whether `c` lies in an airport's disc.
    fn in_airport_disc(&self, c: IVec2) -> bool {
        let (r, at) = (self.airport_radius(), centre(c));
        self.airports.iter().any(|a| at.distance(*a) < r)
    }

    /// Whether a plan from a neighbour of `cell` can reach an airport's disc.
    fn airport_near(&self, cell: IVec2) -> bool {
        let r = self.airport_radius() + (PLAN_REACH as f64 + 2.0) * std::f64::consts::SQRT_2;
        let at = centre(cell);
        self.airports.iter().any(|a| at.distance(*a) < r)
    }

    /// Whether the move from `from` to `to` takes a UAV farther from every airport whose disc
    /// `to` lies in.
    fn leaves_airports(&self, from: IVec2, to: IVec2) -> bool {
        let (r, f, t) = (self.airport_radius(), centre(from), centre(to));
        self.airports
            .iter()
            .all(|a| t.distance(*a) >= r || t.distance(*a) > f.distance(*a) + 1e-9)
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
    ///
    /// A Searching UAV's plan also keeps clear, when some move lets it, of each airport's disc
    /// (the landing radius plus R_safe plus [`AIRPORT_CLEARANCE`]; inside a disc, as after its
    /// launch, it may only fly farther from the airport), and then of the Returning UAVs' way
    /// home. So no Searching UAV circles over an airport, where a Returning UAV must fly to
    /// land, whatever its planner wants: one that holds a plan clear of the discs can always
    /// follow it. Where no move lets it keep clear, what it cannot keep clear of is not held
    /// against it (that would pin it where it is, and a Returning UAV with it).
    pub fn plan_after(&self, id: u32, uav: &Uav, d: IVec2) -> Option<Option<Plan>> {
        let want = self.wants(id, uav);
        if want == Keep::NONE {
            return self.plan_with(id, uav, d, Keep::NONE);
        }
        let keep = self.keep_level(id, uav, want);
        self.plan_with(id, uav, d, keep)
    }

    /// What UAV `id`'s plans would keep clear of, were some move to let them: the way home of a
    /// Returning UAV near enough (for a Searching UAV), and the airports' discs when one is near
    /// (for a Searching UAV).
    fn wants(&self, id: u32, uav: &Uav) -> Keep {
        Keep {
            way: self.homebound_near(id, uav),
            airports: uav.mode != UavMode::Returning && self.airport_near(uav.cell),
        }
    }

    /// The most of `want` that some move of UAV `id` within the turn limit can keep clear of with
    /// a plan (a move allowed without one, far from every other UAV, does not count): the
    /// airports before the way home (remembered for the UAV's state).
    fn keep_level(&self, id: u32, uav: &Uav, want: Keep) -> Keep {
        let key = (id, uav.cell, uav.heading.to_bits(), want);
        if let Some((k, level)) = self.level.get()
            && k == key
        {
            return level;
        }
        let possible = |keep: Keep| {
            super::moves::NEIGHBOURS.iter().any(|&m| {
                angle_between(move_angle(m), uav.heading) <= self.p.phi_max + ANGLE_EPS
                    && self
                        .plan_with(id, uav, m, keep)
                        .is_some_and(|p| p.is_some())
            })
        };
        let levels = [
            want,
            Keep { way: false, ..want },
            Keep {
                airports: false,
                ..want
            },
        ];
        let level = levels
            .into_iter()
            .find(|&k| k != Keep::NONE && possible(k))
            .unwrap_or(Keep::NONE);
        self.level.set(Some((key, level)));
        level
    }

    /// [`Self::plan_after`], keeping clear of what `keep` says.
    fn plan_with(&self, id: u32, uav: &Uav, d: IVec2, keep: Keep) -> Option<Option<Plan>> {
        let clear_way = keep.way;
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
        // Inside an airport's disc a Searching UAV keeping clear only flies away from it (and
        // its plan is not held to the discs); outside, its plan keeps out of them.
        let inside = keep.airports && self.in_airport_disc(cell);
        if inside && !self.leaves_airports(uav.cell, cell) {
            return None;
        }
        let discs = keep.airports && !inside;
        let clear_of_discs =
            |t: &Track| !discs || t.iter().flatten().all(|c| !self.in_airport_disc(*c));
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
            !self.yields_to(id, uav, a.0)
                || !clear_way
                || a.1
                    .iter()
                    .flatten()
                    .all(|c| (*c - cell).as_dvec2().length_squared() >= aware * aware)
        };
        if !keep.airports
            && self.tracks.iter().all(far)
            && (!clear_way || self.approaches().iter().all(far_way))
        {
            return Some(None);
        }
        let within = |t: &Track| {
            t.iter()
                .flatten()
                .any(|c| centre(*c).distance(here) < reach)
        };
        let near: Vec<&Track> = self
            .tracks
            .iter()
            .filter(|t| t.0 != id && within(&t.2))
            .map(|t| &t.2)
            .collect();
        // The ways home are kept clear of in space, not just step by step: a Returning UAV
        // flies its way home only when its own plans from it are clear of this UAV's.
        let ways: Vec<&Track> = if clear_way {
            self.approaches()
                .iter()
                .filter(|a| self.yields_to(id, uav, a.0) && within(&a.1))
                .map(|a| &a.1)
                .collect()
        } else {
            Vec::new()
        };
        let off_ways = |t: &Track| {
            ways.iter().all(|w| {
                t.iter().flatten().all(|c| {
                    w.iter()
                        .flatten()
                        .all(|o| (*c - *o).as_dvec2().length() >= self.p.r_safe)
                })
            })
        };
        if !keep.airports && !viable.near_blocked(cell) && near.is_empty() && ways.is_empty() {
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
            if clear_of_discs(&t)
                && near.iter().all(|o| apart(&t, o, self.p.r_safe))
                && off_ways(&t)
            {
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
                return CandidateSet::Options(self.give_way(id, uav, kept));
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
            return CandidateSet::Options(self.give_way(id, uav, all));
        }
        match self.held(id) {
            Some(pl) if pl.cell == uav.cell => CandidateSet::Fallback(pl.first_move()),
            _ => set,
        }
    }

    /// Whether Searching UAV `id` is in a Returning UAV's way home and no move lets it keep clear
    /// of it (see [`Self::plan_after`]): it then gives way, and close to an airport the core
    /// sends it home ([`crate::mission::ReturnReason::GiveWay`]).
    pub fn in_the_way(&self, id: u32, uav: &Uav) -> bool {
        self.planned() && self.must_give_way(id, uav)
    }

    /// [`Self::in_the_way`], with the plans known to apply.
    fn must_give_way(&self, id: u32, uav: &Uav) -> bool {
        let want = self.wants(id, uav);
        want.way && !self.keep_level(id, uav, want).way
    }

    /// How far the state `d` leads UAV `id` to stays from the Returning UAVs' ways home.
    fn way_distance(&self, id: u32, uav: &Uav, d: IVec2) -> f64 {
        let at = centre(uav.cell + d);
        self.approaches()
            .iter()
            .filter(|a| self.yields_to(id, uav, a.0))
            .flat_map(|a| a.1.iter().flatten())
            .map(|c| centre(*c).distance(at))
            .fold(f64::INFINITY, f64::min)
    }

    /// The moves of `opts` that a Searching UAV in a Returning UAV's way, unable to keep clear of
    /// it in one move, makes to give way: those that take it farthest from the way (all of
    /// `opts` otherwise). It leaves the way within a few moves, whatever its planner wants, and
    /// the Returning UAV is not held circling behind it.
    fn give_way(&self, id: u32, uav: &Uav, opts: Vec<IVec2>) -> Vec<IVec2> {
        if opts.len() < 2 || !self.must_give_way(id, uav) {
            return opts;
        }
        let dist: Vec<f64> = opts
            .iter()
            .map(|&d| self.way_distance(id, uav, d))
            .collect();
        let best = dist.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        opts.into_iter()
            .zip(dist)
            .filter(|&(_, x)| x >= best - 1e-9)
            .map(|(d, _)| d)
            .collect()
    }

    /// Whether UAV `id` may make the move `d` ([`allowed`]: a member of its candidate set's
    /// options, with a bail-out plan R_safe from every other UAV's, and one that gives way to a
    /// Returning UAV when it must).
    pub fn allows(&mut self, id: u32, uav: &Uav, d: IVec2) -> bool {
        self.ask(id);
        let ok = allowed(uav.cell, uav.heading, d, &self.input(uav))
            && (!self.planned() || self.plan_after(id, uav, d).is_some());
        if !ok || !self.in_the_way(id, uav) {
            return ok;
        }
        match self.candidates(id, uav) {
            CandidateSet::Options(opts) => opts.contains(&d),
            CandidateSet::Fallback(f) => f == d,
        }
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
        self.level.set(None);
        self.flying.retain(|(j, _)| *j != id);
        self.tracks.retain(|t| t.0 != id);
    }

    /// UAV `id` has chosen its move to `cell`: the UAVs asked about after it see its next
    /// position rather than its current one, so two UAVs moving at once cannot break S_u
    /// (each later one keeps R_safe from where the earlier ones will be). The paper's planner
    /// checks every UAV against the snapshot instead (MODEL.md section 6).
    pub fn commit(&mut self, id: u32, cell: IVec2) {
        self.level.set(None);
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
        self.level.set(None);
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
