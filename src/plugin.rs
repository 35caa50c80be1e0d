//! [`SwarmSearchPlugins`]: the model as a group of headless Bevy plugins. The core
//! ([`SwarmCorePlugin`]) owns the world, the maps, the step and its safety; the planner
//! ([`PlannerPlugin`]) fills the decision stage and can be replaced by one of your own. This file
//! only composes: the systems are in [`crate::systems`] and [`crate::planners`], the state and
//! messages in [`crate::mission`], the schedule in [`crate::schedule`].

use crate::agents::{Steering, Target, TargetId, Uav, UavId, UavMode, UavRng};
use crate::knowledge::{DiscLog, LocalMap, LocalMaps, SwarmKnowledge};
use crate::maps::{CoverageMap, PheromoneMap, ProbabilityMap, SensorKernel};
use crate::methods::{Method, PriorMethod};
use crate::metrics::{Recorder, Recording, StepMetrics};
use crate::mission::{
    Mission, MissionEnded, SimTime, TargetCaptured, UavLanded, UavLost, UavReturning,
};
use crate::planners::{PlannerPlugin, PlannerRef, ReturnHandling, Sightings};
use crate::prepared::{PreparedWorld, SetupError};
use crate::scenario::{Params, Scenario};
use crate::schedule::{
    SimulationControl, StepHalf, SwarmStep, SwarmStepSystems, SwarmSystems, acting, deciding,
    run_step, sync_fixed_timestep,
};
use crate::systems;
use crate::world::Airport;
use bevy_app::{App, First, FixedUpdate, Plugin, PluginGroup, PluginGroupBuilder};
use bevy_ecs::intern::Interned;
use bevy_ecs::prelude::*;
use bevy_ecs::schedule::{ScheduleLabel, SingleThreadedExecutor};
use bevy_time::Time;

use rand::SeedableRng;
use std::path::PathBuf;
use std::sync::Arc;

/// Why the plugins could not be built from a scenario: the one error of every entry point
/// ([`SetupError`]).
pub type PluginError = SetupError;

/// The model as a plugin group: [`SwarmCorePlugin`] then [`PlannerPlugin`] (the scenario's
/// planner).
///
/// ```no_run
/// use bevy_app::{App, Update};
/// use swarmsearch::prelude::*;
///
/// let scenario = Scenario::builtin("small").unwrap();
/// let mut app = App::new();
/// // One mission step per app.update(); by default the plugins step in FixedUpdate.
/// app.add_plugins(SwarmSearchPlugins::new(&scenario).unwrap().in_schedule(Update));
/// ```
///
/// To fly a planner of your own, disable the built-in one and add yours (it sets
/// `Steering::next` in `SwarmSystems::Decision`; see `examples/custom_planner.rs`):
///
/// ```ignore
/// app.add_plugins(SwarmSearchPlugins::new(&scenario)?.build().disable::<PlannerPlugin>())
///     .add_plugins(MyPlanner);
/// ```
pub struct SwarmSearchPlugins {
    core: SwarmCorePlugin,
    planner: PlannerRef,
}

impl SwarmSearchPlugins {
    /// Validate `scenario` (the checks and messages of `swarmsearch validate`), generate its
    /// world from its seed, and fly its method (`method` the prior, `planner` the planner).
    pub fn new(scenario: &Scenario) -> Result<Self, PluginError> {
        let source = PathBuf::from(format!("scenario {:?}", scenario.name));
        let scenario = crate::scenario::check(scenario.clone(), None, &source, &[])
            .map_err(PluginError::Scenario)?;
        let method = Method::of_scenario(&scenario).expect("validated names");
        let prepared = PreparedWorld::with_prior(&scenario, scenario.seed, method.prior())?;
        Ok(Self::from_prepared(prepared, method))
    }

    /// Fly `method` (a [`Method`], or a prior alone for the paper's planner) on a world
    /// prepared once (and shared by other methods).
    pub fn from_prepared(prepared: Arc<PreparedWorld>, method: impl Into<Method>) -> Self {
        let method = method.into();
        Self {
            core: SwarmCorePlugin {
                prepared,
                prior: method.prior(),
                recording: Recording::default(),
                schedule: Some(FixedUpdate.intern()),
            },
            planner: method.planner().clone(),
        }
    }

    /// Choose which per-step series are kept in [`Recorder`] (all by default).
    pub fn with_recording(mut self, recording: Recording) -> Self {
        self.core.recording = recording;
        self
    }

    /// Run one step per run of `schedule` (default `FixedUpdate`: one step per fixed tick;
    /// `Update`: one per `app.update()`).
    pub fn in_schedule(mut self, schedule: impl ScheduleLabel) -> Self {
        self.core.schedule = Some(schedule.intern());
        self
    }

    /// Run the step from no schedule of the app: the driver runs [`SwarmStep`] itself
    /// (`world.run_schedule(SwarmStep)`), as the headless runner does.
    pub fn stepped_manually(mut self) -> Self {
        self.core.schedule = None;
        self
    }
}

impl PluginGroup for SwarmSearchPlugins {
    fn build(self) -> PluginGroupBuilder {
        PluginGroupBuilder::start::<Self>()
            .add(self.core)
            .add(PlannerPlugin::new(self.planner))
    }
}

/// The core of a mission: spawns airports, obstacles, targets and UAVs, holds the maps and the
/// prior [`Sightings`] as resources, and builds [`SwarmStep`] with every stage but the planner's:
/// target motion, sensing, the built-in return and the eq. (2) check
/// ([`SwarmSystems::Safety`]), movement, capture, mission state and metrics.
pub struct SwarmCorePlugin {
    prepared: Arc<PreparedWorld>,
    prior: &'static dyn PriorMethod,
    recording: Recording,
    schedule: Option<Interned<dyn ScheduleLabel>>,
}

impl Plugin for SwarmCorePlugin {
    fn build(&self, app: &mut App) {
        let prepared = self.prepared.clone();
        let p: Params = prepared.params.clone();
        let spec = &prepared.world;
        let cells = spec.width as usize * spec.height as usize;
        let prior = prepared.take_prior(self.prior);

        app.add_message::<TargetCaptured>()
            .add_message::<UavReturning>()
            .add_message::<UavLanded>()
            .add_message::<UavLost>()
            .add_message::<MissionEnded>()
            .add_message::<systems::safety::MoveOverridden>();
        let world = app.world_mut();
        world.insert_resource(SensorKernel::with_detection(
            p.r_uav,
            &p.assumed_detection,
            p.lambda_aco,
        ));
        let mut prob = ProbabilityMap::new(spec.width, spec.height, prior);
        prob.track_sum(self.recording.search_rate_each_step);
        let n_uav = p.uav_count as usize;
        if p.per_uav_knowledge() {
            // Each UAV's own maps, from the same prior (see `crate::knowledge`).
            let mut own = prob.clone();
            own.track_sum(false);
            world.insert_resource(LocalMaps {
                maps: (0..n_uav)
                    .map(|_| LocalMap {
                        prob: own.clone(),
                        aco: PheromoneMap::new(cells, p.aco_min, p.aco_max, p.aco_rise),
                        cov: CoverageMap::new(cells),
                    })
                    .collect(),
            });
            world.insert_resource(DiscLog {
                discs: vec![Vec::new(); n_uav],
            });
        }
        world.init_resource::<systems::comms::Outbox>();
        let first_id = if p.tracks == crate::scenario::Tracks::Persistent {
            spec.targets.len() as u32
        } else {
            0
        };
        world.insert_resource(SwarmKnowledge::new(p.per_uav_knowledge(), n_uav, first_id));
        world.insert_resource(prob);
        world.insert_resource(PheromoneMap::new(cells, p.aco_min, p.aco_max, p.aco_rise));
        world.insert_resource(CoverageMap::new(cells));
        world.insert_resource(StepMetrics::default());
        world.insert_resource(Time::<SimTime>::default());
        world.insert_resource(Sightings(prepared.sightings_for(self.prior)));
        world.init_resource::<ReturnHandling>();
        world.init_resource::<SimulationControl>();
        for (index, pos) in spec.airports.iter().enumerate() {
            world.spawn(Airport { index, pos: *pos });
        }
        for o in &spec.obstacles {
            world.spawn(*o);
        }
        for (i, orbit) in spec.targets.iter().enumerate() {
            world.spawn((
                TargetId(i as u32),
                Target {
                    orbit: *orbit,
                    pos: prepared.prehistory.start[i],
                    captured: None,
                    detected: false,
                },
                prepared.prehistory.motions[i].clone(),
            ));
        }
        let n_airports = spec.airports.len();
        let mut recorder = Recorder::new(self.recording);
        let launches = crate::world::launch_states(spec, p.uav_count);
        for (i, (cell, heading)) in (0..p.uav_count).zip(launches) {
            let home = i as usize % n_airports;
            let launch_step = (i / n_airports as u32) * p.takeoff_interval;
            let uav = Uav {
                cell,
                resource: p.resource,
                heading,
                mode: if launch_step == 0 {
                    UavMode::Searching
                } else {
                    UavMode::Waiting
                },
                home,
                launch_step,
                flown: 0.0,
            };
            recorder.track(0, i, &uav);
            let rng =
                rand_pcg::Pcg64Mcg::seed_from_u64(crate::seeds::uav_seed(prepared.world_seed, i));
            world.spawn((UavId(i), uav, UavRng(rng), Steering::default()));
        }
        world.insert_resource(recorder);
        world.insert_resource(p);
        world.insert_resource(Mission {
            prepared,
            prior: self.prior.name(),
            planner: crate::planners::EXTERNAL.to_string(),
            step: 0,
            ended: None,
            plans: Vec::new(),
            homebound: Vec::new(),
            in_the_way: Vec::new(),
        });

        let mut step = Schedule::new(SwarmStep);
        step.set_executor(SingleThreadedExecutor::new());
        step.configure_sets(
            (
                SwarmSystems::TargetMotion,
                SwarmSystems::Sensing,
                SwarmSystems::Forces,
                SwarmSystems::Decision,
                SwarmSystems::Safety,
                SwarmSystems::Movement,
                SwarmSystems::Capture,
                SwarmSystems::MissionState,
                SwarmSystems::Metrics,
            )
                .chain(),
        );
        step.configure_sets(
            (
                SwarmSystems::TargetMotion,
                SwarmSystems::Sensing,
                SwarmSystems::Forces,
                SwarmSystems::Decision,
            )
                .in_set(StepHalf::Decide),
        );
        step.configure_sets(
            (
                SwarmSystems::Safety,
                SwarmSystems::Movement,
                SwarmSystems::Capture,
                SwarmSystems::MissionState,
                SwarmSystems::Metrics,
            )
                .in_set(StepHalf::Act),
        );
        step.configure_sets((
            StepHalf::Decide.run_if(deciding),
            StepHalf::Act.run_if(acting).after(StepHalf::Decide),
        ));
        step.add_systems((
            (
                systems::target_motion::advance,
                systems::target_motion::clear_decisions,
            )
                .chain()
                .in_set(SwarmSystems::TargetMotion),
            (systems::sensing::sense, systems::comms::exchange)
                .chain()
                .in_set(SwarmSystems::Sensing),
            systems::return_home::steer_home.in_set(SwarmSystems::Safety),
            systems::movement::fly.in_set(SwarmSystems::Movement),
            systems::capture::capture.in_set(SwarmSystems::Capture),
            systems::mission_state::update_modes.in_set(SwarmSystems::MissionState),
            systems::metrics::record.in_set(SwarmSystems::Metrics),
        ));
        app.add_schedule(step);
        if let Some(schedule) = self.schedule {
            app.add_systems(
                schedule,
                run_step
                    .in_set(SwarmStepSystems)
                    .in_set(SwarmSystems::TargetMotion)
                    .in_set(SwarmSystems::Sensing)
                    .in_set(SwarmSystems::Forces)
                    .in_set(SwarmSystems::Decision)
                    .in_set(SwarmSystems::Safety)
                    .in_set(SwarmSystems::Movement)
                    .in_set(SwarmSystems::Capture)
                    .in_set(SwarmSystems::MissionState)
                    .in_set(SwarmSystems::Metrics),
            );
            if schedule == FixedUpdate.intern() {
                app.add_systems(First, sync_fixed_timestep);
            }
        }
    }
}
