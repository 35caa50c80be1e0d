//! `random`: every Searching UAV takes a move drawn uniformly among those eq. (2) allows, from
//! its own random stream. No chase, no map: the floor every planner should beat (the random-walk
//! baseline of the search literature).

use super::{MoveContext, PluginPlanner};
use crate::agents::{Steering, Uav, UavId, UavMode, UavRng, flying_in_order};
use crate::mission::Mission;
use crate::planning::constraints::CandidateSet;
use crate::planning::decision::DecisionKind;
use crate::scenario::Params;
use crate::schedule::{SwarmStep, SwarmSystems};
use crate::systems::order::InIdOrder;
use bevy_app::{App, Plugin};
use bevy_ecs::prelude::*;
use rand::RngExt;

/// The random walk.
#[derive(Debug, Clone, Copy, Default)]
pub struct RandomWalk;

impl PluginPlanner for RandomWalk {
    const NAME: &'static str = "random";
    const DESCRIBE: &'static str = "uniform among the moves eq. (2) allows: the floor";
}

impl Plugin for RandomWalk {
    fn build(&self, app: &mut App) {
        app.add_systems(SwarmStep, decide.in_set(SwarmSystems::Decision));
    }
}

/// A uniform draw among S_op for every Searching UAV, in index order.
pub fn decide(
    mission: Res<Mission>,
    p: Res<Params>,
    mut order: InIdOrder<UavId>,
    mut uavs: Query<(&UavId, &Uav, &mut Steering, &mut UavRng)>,
) {
    let order = order.entities();
    let flying = flying_in_order(order, |e| uavs.get(e).ok().map(|(id, u, _, _)| (id, u)));
    let mut moves = MoveContext::new(&p, &mission, flying);
    for &(_, e) in order {
        let Ok((id, uav, mut steer, mut rng)) = uavs.get_mut(e) else {
            continue;
        };
        if uav.mode != UavMode::Searching {
            continue;
        }
        let (next, kind) = match moves.candidates(id.0, uav) {
            CandidateSet::Fallback(d) => (d, DecisionKind::Fallback),
            CandidateSet::Options(opts) => (
                opts[rng.0.random_range(0..opts.len())],
                DecisionKind::Planned,
            ),
        };
        moves.commit(id.0, uav.cell + next);
        steer.next = Some(next);
        steer.kind = kind;
    }
}
