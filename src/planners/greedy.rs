//! `greedy`: information-gain look-ahead (`lookahead.rs`). A Searching UAV takes the first move of the sequence of
//! `planners.horizon` moves (each within the turn limit of the one before) whose sensor discs
//! newly cover the most probability mass, the sum over the sequence of the mass of each move's
//! leading crescent; when a force acts (a detected target within R_uav, an obstacle or UAV
//! within R_rep) the APF of eqs. (10)-(13) steers instead, as in the paper's planner.
//!
//! Source: the myopic / receding-horizon probability-of-detection search of the cooperative
//! search literature (e.g. Y. Yang, A. Minai and M. Polycarpou, "Decentralized cooperative
//! search by networked UAVs in an uncertain environment", American Control Conference 2004),
//! here with the sensor crescents of this project's `crescent` scoring.

use super::lookahead::best_move;
use super::{MoveContext, PluginPlanner};
use crate::agents::{Steering, Uav, UavId, UavMode, flying_in_order};
use crate::knowledge::Known;
use crate::maps::Crescents;
use crate::mission::Mission;
use crate::planning::constraints::CandidateSet;
use crate::planning::decision::{DecisionKind, apf_choice};
use crate::planning::forces::FORCE_EPS;
use crate::scenario::Params;
use crate::schedule::{SwarmStep, SwarmSystems};
use crate::systems::order::InIdOrder;
use bevy_app::{App, Plugin};
use bevy_ecs::prelude::*;

/// The greedy look-ahead planner.
#[derive(Debug, Clone, Copy, Default)]
pub struct Greedy;

impl PluginPlanner for Greedy {
    const NAME: &'static str = "greedy";
    const DESCRIBE: &'static str = "the move sequence of horizon H whose sensor crescents cover the most probability mass, with the APF chase";
}

impl Plugin for Greedy {
    fn build(&self, app: &mut App) {
        if !app.world().contains_resource::<Crescents>() {
            let r = app.world().resource::<Params>().r_uav;
            app.world_mut().insert_resource(Crescents::new(r));
        }
        app.add_systems(SwarmStep, decide.in_set(SwarmSystems::Decision));
    }
}

/// Every Searching UAV's move, in index order.
#[allow(clippy::too_many_arguments)]
pub fn decide(
    mission: Res<Mission>,
    p: Res<Params>,
    known: Known,
    crescents: Res<Crescents>,
    mut order: InIdOrder<UavId>,
    mut uavs: Query<(&UavId, &Uav, &mut Steering)>,
) {
    let k = mission.step;
    let order = order.entities();
    let flying = flying_in_order(order, |e| uavs.get(e).ok().map(|(id, u, _)| (id, u)));
    let mut detected = Vec::new();
    let mut moves = MoveContext::new(&p, &mission, flying);
    for &(_, e) in order {
        let Ok((id, uav, mut steer)) = uavs.get_mut(e) else {
            continue;
        };
        if uav.mode != UavMode::Searching {
            continue;
        }
        let candidates = moves.candidates(id.0, uav);
        super::common::contact_positions(known.contacts(id.0), k, &mut detected);
        steer.force = moves.chase_force(uav.cell, &detected);
        let prob = known.prob(id.0);
        let (next, kind) = match candidates {
            CandidateSet::Fallback(d) => (d, DecisionKind::Fallback),
            CandidateSet::Options(opts) if steer.force.length() > FORCE_EPS => (
                apf_choice(&opts, steer.force, uav.heading),
                DecisionKind::Apf,
            ),
            CandidateSet::Options(opts) => (
                best_move(prob, &crescents, &p, uav.cell, &opts, p.horizon),
                DecisionKind::Planned,
            ),
        };
        moves.commit(id.0, uav.cell + next);
        steer.next = Some(next);
        steer.kind = kind;
    }
}
