//! [`Driver`]: a mission stepped from outside at the decision point, for hosts that choose the
//! UAVs' moves themselves (the Python environments, a learning planner).
//!
//! A step runs as its two halves ([`StepPhase`]): after [`StepPhase::Decide`] (target motion,
//! sensing, forces, the built-in planner's decision) the driver reads the state the planner
//! saw and the planner's own move in each UAV's `Steering`; [`Driver::act`] writes the host's
//! moves as [`DecisionKind::Custom`] (so the core checks them against eq. (2): a forbidden move
//! is replaced and counted as overridden), runs [`StepPhase::Act`] (safety, movement, capture,
//! mission state, metrics) and the next step's decision half. The built-in planner stays
//! installed, so its state and random streams advance exactly as in a normal run: acting with
//! its own moves ([`Driver::planner_moves`]) flies the mission [`crate::runner::run_mission`]
//! flies, track for track.
//!
//! The driver holds the mission's [`World`] taken out of its `App` (which is not `Send`): the
//! schedule lives in the world, so a driver can be moved to and stepped on any thread, and a
//! host may step many of them in parallel.

use crate::agents::{Steering, Target, TargetId, Uav, UavId, UavMode, flying_positions};
use crate::methods::Method;
use crate::metrics::{Recorder, Recording};
use crate::mission::Mission;
use crate::planners::{MoveContext, ReturnHandling};
use crate::planning::constraints::CandidateSet;
use crate::planning::decision::DecisionKind;
use crate::plugin::SwarmSearchPlugins;
use crate::prepared::PreparedWorld;
use crate::runner::{MissionOutput, summarise_world};
use crate::scenario::Params;
use crate::schedule::{StepPhase, SwarmStep};
use bevy_app::App;
use bevy_ecs::prelude::*;
use glam::IVec2;
use std::sync::Arc;

/// Who flies the Returning UAVs when a host drives the mission.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Returns {
    /// The core's built-in return (the host's moves for them are ignored).
    #[default]
    BuiltIn,
    /// The host, like the Searching UAVs ([`ReturnHandling::Planner`]; still checked).
    Host,
}

/// A mission driven from outside at the decision point (see the module docs).
pub struct Driver {
    world: World,
    method: Method,
    uavs: Vec<Entity>,
    targets: Vec<Entity>,
    returns: Returns,
}

impl Driver {
    /// Build the mission of `method` on `prepared` and run the first step's decision half.
    pub fn new(
        prepared: Arc<PreparedWorld>,
        method: &Method,
        recording: Recording,
        returns: Returns,
    ) -> Self {
        let mut app = App::new();
        app.add_plugins(
            SwarmSearchPlugins::from_prepared(prepared, method.clone())
                .with_recording(recording)
                .stepped_manually(),
        );
        app.finish();
        app.cleanup();
        let mut world = std::mem::take(app.world_mut());
        if returns == Returns::Host {
            world.insert_resource(ReturnHandling::Planner);
        }
        let mut ids: Vec<(u32, Entity)> = world
            .query::<(Entity, &UavId)>()
            .iter(&world)
            .map(|(e, id)| (id.0, e))
            .collect();
        ids.sort_unstable();
        let mut targets: Vec<(u32, Entity)> = world
            .query::<(Entity, &TargetId)>()
            .iter(&world)
            .map(|(e, id)| (id.0, e))
            .collect();
        targets.sort_unstable();
        let mut driver = Self {
            world,
            method: method.clone(),
            uavs: ids.into_iter().map(|(_, e)| e).collect(),
            targets: targets.into_iter().map(|(_, e)| e).collect(),
            returns,
        };
        driver.decide();
        driver
    }

    fn decide(&mut self) {
        if self.ended() {
            return;
        }
        self.world.insert_resource(StepPhase::Decide);
        self.world.run_schedule(SwarmStep);
    }

    /// The mission's world (maps, entities, [`Mission`], [`crate::metrics::Recorder`]), at the
    /// decision point of step [`Self::step`] (or at the end).
    pub fn world(&self) -> &World {
        &self.world
    }

    /// Whether the sensing system asks for its disc rows' cache lines ahead
    /// ([`crate::fast::prefetch::PrefetchRows`]): for drivers stepped many in turn on one
    /// thread. No value changes.
    pub fn prefetch_rows(&mut self, on: bool) {
        if on {
            self.world
                .insert_resource(crate::fast::prefetch::PrefetchRows);
        } else {
            self.world
                .remove_resource::<crate::fast::prefetch::PrefetchRows>();
        }
    }

    /// The method flown.
    pub fn method(&self) -> &Method {
        &self.method
    }

    /// The step being decided (the last step once the mission has ended).
    pub fn step(&self) -> u32 {
        self.world.resource::<Mission>().step
    }

    /// Whether the mission has ended (every UAV landed or lost, or max_steps).
    pub fn ended(&self) -> bool {
        self.world.resource::<Mission>().ended.is_some()
    }

    /// Number of UAVs.
    pub fn uav_count(&self) -> usize {
        self.uavs.len()
    }

    /// UAV `i` (by index).
    pub fn uav(&self, i: usize) -> &Uav {
        self.world
            .get::<Uav>(self.uavs[i])
            .expect("UAV entities live as long as the mission")
    }

    /// Number of targets.
    pub fn target_count(&self) -> usize {
        self.targets.len()
    }

    /// Target `i` (by index).
    pub fn target(&self, i: usize) -> &Target {
        self.world
            .get::<Target>(self.targets[i])
            .expect("target entities live as long as the mission")
    }

    /// Who flies the Returning UAVs.
    pub fn returns(&self) -> Returns {
        self.returns
    }

    /// Whether the host's move for UAV `i` is flown this step: it is flying and Searching, or
    /// Returning when the host flies the return.
    pub fn controlled(&self, i: usize) -> bool {
        !self.ended()
            && match self.uav(i).mode {
                UavMode::Searching => true,
                UavMode::Returning => self.returns == Returns::Host,
                _ => false,
            }
    }

    /// The built-in planner's move for each UAV at this decision point (`None` for a UAV it
    /// does not move: waiting, landed, lost, or Returning under the built-in return).
    pub fn planner_moves(&self) -> Vec<Option<IVec2>> {
        (0..self.uavs.len())
            .map(|i| {
                if !self.controlled(i) {
                    return None;
                }
                self.world
                    .get::<Steering>(self.uavs[i])
                    .and_then(|s| s.next)
            })
            .collect()
    }

    /// The moves eq. (2) allows each UAV the host controls at this decision point (the check
    /// the core applies to the host's moves), `None` for the others.
    pub fn allowed_moves(&self) -> Vec<Option<CandidateSet>> {
        let p = self.world.resource::<Params>();
        let mission = self.world.resource::<Mission>();
        let uavs: Vec<(UavId, &Uav)> = self
            .uavs
            .iter()
            .enumerate()
            .map(|(i, &e)| (UavId(i as u32), self.world.get::<Uav>(e).expect("live")))
            .collect();
        let flying = flying_positions(uavs.iter().map(|(id, u)| (id, *u)));
        let mut ctx = MoveContext::new(p, mission, flying);
        (0..self.uavs.len())
            .map(|i| {
                self.controlled(i)
                    .then(|| ctx.candidates(i as u32, uavs[i].1))
            })
            .collect()
    }

    /// Fly `moves[i]` for every UAV the host controls (checked against eq. (2) by the core; a
    /// `None` or forbidden move is replaced and counted as overridden), ignore the others, and
    /// run the step to the next decision point. Returns the decision kind each UAV's move was
    /// counted as (`None` for the UAVs the host did not control). Does nothing once the mission
    /// has ended.
    pub fn act(&mut self, moves: &[Option<IVec2>]) -> Vec<Option<DecisionKind>> {
        if self.ended() {
            return vec![None; self.uavs.len()];
        }
        let controlled: Vec<bool> = (0..self.uavs.len()).map(|i| self.controlled(i)).collect();
        for (i, &e) in self.uavs.iter().enumerate() {
            if !controlled[i] {
                continue;
            }
            let mut s = self.world.get_mut::<Steering>(e).expect("live");
            s.next = moves.get(i).copied().flatten();
            s.kind = DecisionKind::Custom;
        }
        self.world.insert_resource(StepPhase::Act);
        self.world.run_schedule(SwarmStep);
        let kinds = self
            .uavs
            .iter()
            .zip(&controlled)
            .map(|(&e, &c)| c.then(|| self.world.get::<Steering>(e).expect("live").kind))
            .collect();
        self.decide();
        kinds
    }

    /// The finished mission's summary and record (`None` before the end); the driver keeps
    /// its own. `wall_ms` is the wall time the host measured.
    pub fn output(&mut self, wall_ms: f64) -> Option<MissionOutput> {
        if !self.ended() {
            return None;
        }
        let record = self.world.resource::<Recorder>().clone();
        let out = summarise_world(&mut self.world, &self.method, wall_ms);
        self.world.insert_resource(record);
        Some(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn assert_send<T: Send>() {}

    #[test]
    fn a_driver_can_move_between_threads() {
        assert_send::<Driver>();
    }
}
