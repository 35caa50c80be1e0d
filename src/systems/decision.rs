//! Stage 4: each flying UAV chooses its next cell: eq. (2)'s candidates, then eq. (13) when
//! |F| > 0, else eq. (14)'s roulette (MODEL.md section 6). Every UAV decides on the same snapshot.

use crate::agents::{Steering, Uav, UavId, UavRng};
use crate::maps::{PheromoneMap, ProbabilityMap, cell_index};
use crate::metrics::Recorder;
use crate::planning::constraints::{CandidateSet, ConstraintInput, candidate_set};
use crate::planning::decision::{
    DecisionKind, apf_choice, roulette_pick, scored_cell, straightest,
};
use crate::planning::moves::centre;
use crate::plugin::Mission;
use crate::scenario::Params;
use bevy_ecs::prelude::*;
use glam::{DVec2, IVec2};
use rand::RngExt;

/// |F| at or below this counts as "no APF information".
pub const FORCE_EPS: f64 = 1e-12;

/// Choose every flying UAV's move, in UAV index order.
pub fn decide(
    mission: Res<Mission>,
    p: Res<Params>,
    prob: Res<ProbabilityMap>,
    aco: Res<PheromoneMap>,
    mut rec: ResMut<Recorder>,
    mut uavs: Query<(&UavId, &Uav, &mut Steering, &mut UavRng)>,
) {
    let k = mission.step;
    let flying: Vec<(u32, DVec2)> = uavs
        .iter()
        .sort::<&UavId>()
        .filter(|(_, u, _, _)| u.mode.flying())
        .map(|(id, u, _, _)| (id.0, centre(u.cell)))
        .collect();
    let mut others = Vec::with_capacity(flying.len());
    let mut log_w: Vec<f64> = Vec::with_capacity(8);
    for (id, uav, mut steer, mut rng) in uavs.iter_mut().sort::<&UavId>() {
        if !uav.mode.flying() {
            steer.next = None;
            continue;
        }
        others.clear();
        others.extend(flying.iter().filter(|(j, _)| *j != id.0).map(|(_, q)| *q));
        let input = ConstraintInput {
            width: p.width,
            height: p.height,
            phi_max: p.phi_max,
            r_safe: p.r_safe,
            obstacles: &mission.prepared.world.obstacles,
            others: &others,
            hard: p.switches.hard_constraints,
        };
        let (next, kind) = match candidate_set(uav.cell, uav.heading, &input) {
            CandidateSet::Fallback(d) => (d, DecisionKind::Fallback),
            CandidateSet::Options(opts) if steer.force.length() > FORCE_EPS => (
                apf_choice(&opts, steer.force, uav.heading),
                DecisionKind::Apf,
            ),
            CandidateSet::Options(opts) => {
                log_w.clear();
                log_w.extend(opts.iter().map(|&d| {
                    let c = scored_cell(uav.cell, d, p.lookahead, p.width, p.height);
                    roulette_log_weight(&prob, &aco, &p, c, k)
                }));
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
    aco: &PheromoneMap,
    p: &Params,
    c: IVec2,
    k: u32,
) -> f64 {
    let i = cell_index(p.width, c.x, c.y);
    let lp = f64::from(prob.log_p[i]);
    let la = libm::log(f64::from(aco.get(i, k)));
    let a = if p.alpha == 0.0 { 0.0 } else { p.alpha * lp };
    a + p.beta * la
}
