//! `aco_apf`, the paper's planner: the APF force of eqs. (10)-(12) on every Searching UAV, then
//! eq. (13) when |F| > 0, else eq. (14)'s roulette over the allowed moves (MODEL.md sections 5-6).
//!
//! Source: the paper, sections 3-4 (the joint ACO-APF decision); the readings the paper leaves
//! open (look-ahead, crescent scoring, APF hysteresis, the prior attraction field) are the
//! scenario's `decision` and `apf` options.

use super::PluginPlanner;
use crate::agents::{Steering, Uav, UavId, UavMode, UavRng, flying_in_order};
use crate::knowledge::Known;
use crate::maps::{CoverageMap, Crescents, PheromoneMap, ProbabilityMap, SensorKernel, cell_index};
use crate::mission::Mission;
use crate::planning::constraints::CandidateSet;
use crate::planning::decision::{
    DecisionKind, apf_choice, roulette_pick, scored_cell, straightest,
};
use crate::planning::forces::{ForceInput, total_force};
use crate::planning::moves::centre;
use crate::scenario::{Params, Scoring};
use crate::schedule::{SwarmStep, SwarmSystems};
use crate::systems::order::InIdOrder;
use bevy_app::{App, Plugin};
use bevy_ecs::prelude::*;
use glam::{DVec2, IVec2};
use rand::RngExt;

pub use crate::planning::forces::FORCE_EPS;

/// The paper's planner.
#[derive(Debug, Clone, Copy, Default)]
pub struct AcoApf;

impl PluginPlanner for AcoApf {
    const NAME: &'static str = "aco_apf";
    const DESCRIBE: &'static str =
        "the paper's: APF (eqs. 10-13) when a force acts, else the ACO roulette (eq. 14)";
}

impl Plugin for AcoApf {
    fn build(&self, app: &mut App) {
        let p = app.world().resource::<Params>().clone();
        if p.scoring == Scoring::Crescent {
            app.world_mut().insert_resource(Crescents::new(p.r_uav));
        }
        app.add_systems(
            SwarmStep,
            (
                compute_forces.in_set(SwarmSystems::Forces),
                decide.in_set(SwarmSystems::Decision),
            ),
        );
    }
}

/// Eq. (12) for every Searching UAV: repulsions (obstacles, other UAVs, map edges) plus the
/// strongest attraction of a contact the UAV knows of (and the prior attraction field when the
/// scenario asks for it). A contact attracts only within R_uav, so with the paper's sensor (every
/// target within R_uav detected) these are the uncaptured targets within R_uav, as in the paper.
#[allow(clippy::too_many_arguments)]
pub fn compute_forces(
    mission: Res<Mission>,
    p: Res<Params>,
    known: Known,
    kernel: Res<SensorKernel>,
    mut uav_order: InIdOrder<UavId>,
    mut uavs: Query<(&UavId, &Uav, &mut Steering)>,
) {
    let k = mission.step;
    let flying = flying_in_order(uav_order.entities(), |e| {
        uavs.get(e).ok().map(|(id, u, _)| (id, u))
    });
    let mut contacts: Vec<DVec2> = Vec::new();
    let mut attractors: Vec<DVec2> = Vec::new();
    let world = &mission.prepared.world;
    let mut others = Vec::with_capacity(flying.len());
    for (id, uav, mut steer) in &mut uavs {
        if uav.mode != UavMode::Searching {
            continue;
        }
        crate::agents::others_of(&flying, id.0, &mut others);
        super::common::contact_positions(known.contacts(id.0), k, &mut contacts);
        attractors.clear();
        attractors.extend_from_slice(&contacts);
        // The prior attraction field: the disc's P-weighted centroid, once its mass suffices.
        if let Some(threshold) = p.prior_attraction {
            let prob = known.prob(id.0);
            let (mass, centroid) = prob.disc_mass(&kernel, uav.cell.x, uav.cell.y);
            if mass >= threshold {
                attractors.push(centroid);
            }
        }
        let input = ForceInput {
            pos: centre(uav.cell),
            r_safe: p.r_safe,
            r_rep: p.r_rep,
            r_atk: p.r_atk,
            r_uav: p.r_uav,
            obstacles: &world.obstacles,
            others: &others,
            targets: &attractors,
            edges: p
                .switches
                .edge_repulsion
                .then(|| (f64::from(p.width), f64::from(p.height))),
            home: None,
        };
        steer.force = total_force(&input);
    }
}

/// Choose every Searching UAV's move, in UAV index order: eq. (13) when |F| > 0, else the
/// roulette of eq. (14) drawn from the UAV's own stream.
#[allow(clippy::too_many_arguments)]
pub fn decide(
    mission: Res<Mission>,
    p: Res<Params>,
    known: Known,
    crescents: Option<Res<Crescents>>,
    mut order: InIdOrder<UavId>,
    mut uavs: Query<(&UavId, &Uav, &mut Steering, &mut UavRng)>,
) {
    let k = mission.step;
    let order = order.entities();
    let flying = flying_in_order(order, |e| uavs.get(e).ok().map(|(id, u, _, _)| (id, u)));
    let mut moves = super::MoveContext::new(&p, &mission, flying);
    let mut log_w: Vec<f64> = Vec::with_capacity(8);
    for &(_, e) in order {
        let Ok((id, uav, mut steer, mut rng)) = uavs.get_mut(e) else {
            continue;
        };
        if uav.mode != UavMode::Searching {
            continue;
        }
        steer.apply_hold(p.apf_hold, FORCE_EPS);
        let (next, kind) = match moves.candidates(id.0, uav) {
            CandidateSet::Fallback(d) => (d, DecisionKind::Fallback),
            CandidateSet::Options(opts) if steer.force.length() > FORCE_EPS => (
                apf_choice(&opts, steer.force, uav.heading),
                DecisionKind::Apf,
            ),
            CandidateSet::Options(opts) => {
                let prob = known.prob(id.0);
                let (aco, cov) = known.aco(id.0);
                log_w.clear();
                log_w.extend(
                    opts.iter()
                        .map(|&d| match (p.scoring, crescents.as_deref()) {
                            (Scoring::Crescent, Some(cr)) => {
                                crescent_log_weight(prob, (aco, cov), &p, cr, uav.cell, d, k)
                            }
                            _ => {
                                let c = scored_cell(uav.cell, d, p.lookahead, p.width, p.height);
                                roulette_log_weight(prob, (aco, cov), &p, c, k)
                            }
                        }),
                );
                let u: f64 = rng.0.random();
                match roulette_pick(&log_w, u) {
                    Some(j) => (opts[j], DecisionKind::Roulette),
                    None => (straightest(&opts, uav.heading), DecisionKind::RouletteFlat),
                }
            }
        };
        steer.next = Some(next);
        steer.kind = kind;
    }
}

/// ln of eq. (14)'s numerator at cell `c`: alpha ln P + beta ln Aco.
pub fn roulette_log_weight(
    prob: &ProbabilityMap,
    (aco, cov): (&PheromoneMap, &CoverageMap),
    p: &Params,
    c: IVec2,
    k: u32,
) -> f64 {
    let i = cell_index(p.width, c.x, c.y);
    let lp = f64::from(prob.log_p()[i]);
    let la = libm::log(f64::from(aco.get(cov, i, k)));
    let a = if p.alpha == 0.0 { 0.0 } else { p.alpha * lp };
    a + p.beta * la
}

/// The crescent reading of eq. (14): alpha ln(sum of P over the cells the move newly brings into
/// the sensor disc) + beta ln Aco(destination). The sum is a log-sum-exp, exact far from the bands.
pub fn crescent_log_weight(
    prob: &ProbabilityMap,
    (aco, cov): (&PheromoneMap, &CoverageMap),
    p: &Params,
    crescents: &Crescents,
    cell: IVec2,
    d: IVec2,
    k: u32,
) -> f64 {
    let dir = crate::planning::moves::NEIGHBOURS
        .iter()
        .position(|n| *n == d)
        .unwrap_or(0);
    let mass = crescents.log_mass(prob, dir, cell);
    let dest = cell + d;
    let la = libm::log(f64::from(aco.get(
        cov,
        cell_index(p.width, dest.x, dest.y),
        k,
    )));
    let a = if p.alpha == 0.0 { 0.0 } else { p.alpha * mass };
    a + p.beta * la
}
