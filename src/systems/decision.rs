//! Stage 4: each flying UAV chooses its next cell: eq. (2)'s candidates, then eq. (13) when
//! |F| > 0, else eq. (14)'s roulette (MODEL.md section 6). Every UAV decides on the same snapshot.

use crate::agents::{Steering, Uav, UavId, UavRng, flying_positions, others_of};
use crate::maps::{CoverageMap, Crescents, PheromoneMap, ProbabilityMap, cell_index};
use crate::metrics::Recorder;
use crate::planning::constraints::{CandidateSet, ConstraintInput, candidate_set};
use crate::planning::decision::{
    DecisionKind, apf_choice, roulette_pick, scored_cell, straightest,
};
use crate::plugin::Mission;
use crate::scenario::{Params, Scoring};
use crate::systems::order::InIdOrder;
use bevy_ecs::prelude::*;
use glam::IVec2;
use rand::RngExt;

/// |F| at or below this counts as "no APF information".
pub const FORCE_EPS: f64 = 1e-12;

/// Choose every flying UAV's move, in UAV index order.
#[allow(clippy::too_many_arguments)]
pub fn decide(
    mission: Res<Mission>,
    p: Res<Params>,
    prob: Res<ProbabilityMap>,
    aco: Res<PheromoneMap>,
    cov: Res<CoverageMap>,
    crescents: Option<Res<Crescents>>,
    mut rec: ResMut<Recorder>,
    mut order: InIdOrder<UavId>,
    mut uavs: Query<(&UavId, &Uav, &mut Steering, &mut UavRng)>,
) {
    let k = mission.step;
    let order = order.entities();
    let flying = flying_positions(
        order
            .iter()
            .filter_map(|&(_, e)| uavs.get(e).ok())
            .map(|(id, u, _, _)| (id, u)),
    );
    let mut others = Vec::with_capacity(flying.len());
    let mut log_w: Vec<f64> = Vec::with_capacity(8);
    for &(_, e) in order {
        let Ok((id, uav, mut steer, mut rng)) = uavs.get_mut(e) else {
            continue;
        };
        if !uav.mode.flying() {
            steer.next = None;
            continue;
        }
        others_of(&flying, id.0, &mut others);
        let input = ConstraintInput {
            width: p.width,
            height: p.height,
            phi_max: p.phi_max,
            r_safe: p.r_safe,
            obstacles: &mission.prepared.world.obstacles,
            others: &others,
            hard: p.switches.hard_constraints,
        };
        if steer.force.length() > FORCE_EPS {
            steer.hold = p.apf_hold;
            steer.held = steer.force;
        } else if steer.hold > 0 {
            // APF hysteresis (`decision.apf_hold`): keep the last force a few steps more.
            steer.hold -= 1;
            steer.force = steer.held;
        }
        let (next, kind) = match candidate_set(uav.cell, uav.heading, &input) {
            CandidateSet::Fallback(d) => (d, DecisionKind::Fallback),
            CandidateSet::Options(opts) if steer.force.length() > FORCE_EPS => (
                apf_choice(&opts, steer.force, uav.heading),
                DecisionKind::Apf,
            ),
            CandidateSet::Options(opts) => {
                log_w.clear();
                log_w.extend(
                    opts.iter()
                        .map(|&d| match (p.scoring, crescents.as_deref()) {
                            (Scoring::Crescent, Some(cr)) => {
                                crescent_log_weight(&prob, (&aco, &cov), &p, cr, uav.cell, d, k)
                            }
                            _ => {
                                let c = scored_cell(uav.cell, d, p.lookahead, p.width, p.height);
                                roulette_log_weight(&prob, (&aco, &cov), &p, c, k)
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
        rec.decision(kind);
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
    let lp = f64::from(prob.log_p[i]);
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
    let (w, h) = (p.width as i32, p.height as i32);
    let cells = crescents.offsets[dir].iter().filter_map(|&(x, y)| {
        let (cx, cy) = (cell.x + x, cell.y + y);
        (cx >= 0 && cy >= 0 && cx < w && cy < h)
            .then(|| f64::from(prob.log_p[cell_index(p.width, cx, cy)]))
    });
    let max = cells.clone().fold(f64::NEG_INFINITY, f64::max);
    let mass = if max == f64::NEG_INFINITY {
        f64::NEG_INFINITY
    } else {
        max + libm::log(cells.map(|l| libm::exp(l - max)).sum::<f64>())
    };
    let dest = cell + d;
    let la = libm::log(f64::from(aco.get(
        cov,
        cell_index(p.width, dest.x, dest.y),
        k,
    )));
    let a = if p.alpha == 0.0 { 0.0 } else { p.alpha * mass };
    a + p.beta * la
}
