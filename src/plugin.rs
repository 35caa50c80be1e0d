//! [`SwarmSearchPlugin`]: the model as a headless Bevy plugin, its schedule and its messages.

use crate::agents::{Steering, Target, TargetId, Uav, UavId, UavMode, UavRng};
use crate::maps::{CoverageMap, Crescents, PheromoneMap, ProbabilityMap, SensorKernel};
use crate::methods::PriorMethod;
use crate::metrics::{Recorder, Recording, StepMetrics};
use crate::prepared::PreparedWorld;
use crate::scenario::{Params, Scenario};
use crate::systems;
use crate::world::{Airport, GenerateError};
use bevy_app::{App, Plugin, Update};
use bevy_ecs::prelude::*;
use bevy_ecs::schedule::{ScheduleLabel, SingleThreadedExecutor};
use bevy_time::Time;
use glam::{DVec2, IVec2};
use rand::SeedableRng;
use std::sync::Arc;

/// The schedule holding one simulation step. [`SwarmSearchPlugin`] runs it once per
/// `app.update()` from `Update`; a driver may also run it directly with `world.run_schedule`.
#[derive(ScheduleLabel, Clone, Debug, PartialEq, Eq, Hash, Default)]
pub struct SwarmStep;

/// The ordered stages of a step (MODEL.md sections 1-7), chained in this order.
#[derive(SystemSet, Clone, Debug, PartialEq, Eq, Hash)]
pub enum SwarmSystems {
    /// Advance the clock, move targets along eq. (1).
    TargetMotion,
    /// Sensor discs: coverage, pheromone (eq. 9), probability; detection.
    Sensing,
    /// APF, eqs. (10)-(12).
    Forces,
    /// Eq. (2) candidates, eqs. (13)-(14).
    Decision,
    /// Eq. (15).
    Movement,
    /// Targets within R_atk are captured.
    Capture,
    /// Return (S_e), landing, loss, take-off, mission end.
    MissionState,
    /// Eqs. (16)-(17) and the per-step record.
    Metrics,
}

/// Mission time, as a `bevy_time::Time` context: advances tau_k (step_s) per step.
#[derive(Debug, Clone, Copy, Default)]
pub struct SimTime;

/// The mission's progress.
#[derive(Debug, Clone, Resource)]
pub struct Mission {
    /// The world being flown.
    pub prepared: Arc<PreparedWorld>,
    /// The method's name.
    pub method: &'static str,
    /// The step just completed (0 before the first).
    pub step: u32,
    /// Set when the mission ends.
    pub ended: Option<MissionEnded>,
}

/// A target was captured.
#[derive(Debug, Clone, Message, PartialEq)]
pub struct TargetCaptured {
    /// Target index.
    pub target: u32,
    /// UAV that captured it.
    pub uav: u32,
    /// Step.
    pub step: u32,
    /// Where.
    pub pos: DVec2,
}

/// Why a UAV turned home.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ReturnReason {
    /// S_e: resource down to lambda_E times the distance home plus the reserve.
    Resource,
    /// Every target is captured.
    AllCaptured,
}

/// A UAV switched to Returning.
#[derive(Debug, Clone, Message, PartialEq)]
pub struct UavReturning {
    /// UAV index.
    pub uav: u32,
    /// Step.
    pub step: u32,
    /// Why.
    pub reason: ReturnReason,
    /// Resource left.
    pub resource: f64,
}

/// A UAV landed.
#[derive(Debug, Clone, Message, PartialEq)]
pub struct UavLanded {
    /// UAV index.
    pub uav: u32,
    /// Step.
    pub step: u32,
    /// Airport index.
    pub airport: usize,
    /// Resource left (>= 0).
    pub resource: f64,
}

/// A UAV ran out of resource before landing.
#[derive(Debug, Clone, Message, PartialEq)]
pub struct UavLost {
    /// UAV index.
    pub uav: u32,
    /// Step.
    pub step: u32,
    /// Where it stopped.
    pub pos: DVec2,
}

/// The mission ended: every UAV landed or lost, or max_steps reached.
#[derive(Debug, Clone, Copy, Message, PartialEq)]
pub struct MissionEnded {
    /// The final step k.
    pub step: u32,
    /// Whether max_steps ended it.
    pub timed_out: bool,
}

/// The model as a plugin: spawns airports, obstacles, targets and UAVs, holds the maps as
/// resources and runs [`SwarmStep`] once per `app.update()`.
pub struct SwarmSearchPlugin {
    prepared: Arc<PreparedWorld>,
    method: &'static dyn PriorMethod,
    recording: Recording,
}

impl SwarmSearchPlugin {
    /// Generate the world of `scenario` from its seed and fly its method.
    pub fn new(scenario: &Scenario) -> Result<Self, GenerateError> {
        let method = crate::methods::find(&scenario.method).unwrap_or(&crate::methods::Mtpm);
        Ok(Self::from_prepared(
            PreparedWorld::new(scenario, scenario.seed)?,
            method,
        ))
    }

    /// Fly `method` on a world prepared once (and shared by other methods).
    pub fn from_prepared(prepared: Arc<PreparedWorld>, method: &'static dyn PriorMethod) -> Self {
        Self {
            prepared,
            method,
            recording: Recording::default(),
        }
    }

    /// Choose which per-step series are kept in [`Recorder`] (both by default).
    pub fn with_recording(mut self, recording: Recording) -> Self {
        self.recording = recording;
        self
    }
}

impl Plugin for SwarmSearchPlugin {
    fn build(&self, app: &mut App) {
        let prepared = self.prepared.clone();
        let p: Params = prepared.params.clone();
        let spec = &prepared.world;
        let cells = spec.width as usize * spec.height as usize;
        let prior = prepared.take_prior(self.method);

        app.add_message::<TargetCaptured>()
            .add_message::<UavReturning>()
            .add_message::<UavLanded>()
            .add_message::<UavLost>()
            .add_message::<MissionEnded>();
        let world = app.world_mut();
        world.insert_resource(SensorKernel::new(p.r_uav, p.lambda_p, p.lambda_aco));
        if p.scoring == crate::scenario::Scoring::Crescent {
            world.insert_resource(Crescents::new(p.r_uav));
        }
        let mut prob = ProbabilityMap::new(spec.width, spec.height, prior);
        prob.track_sum(self.recording.search_rate_each_step);
        world.insert_resource(prob);
        world.insert_resource(PheromoneMap::new(cells, p.aco_min, p.aco_max, p.aco_rise));
        world.insert_resource(CoverageMap::new(cells));
        world.insert_resource(StepMetrics::default());
        world.insert_resource(Time::<SimTime>::default());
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
                    pos: orbit.position(0.0),
                    captured: None,
                    detected: false,
                },
            ));
        }
        let centre = DVec2::new(f64::from(spec.width), f64::from(spec.height)) / 2.0;
        let n_airports = spec.airports.len();
        let mut recorder = Recorder::new(self.recording);
        for i in 0..p.uav_count {
            let home = i as usize % n_airports;
            let pos = spec.airports[home];
            let cell = IVec2::new(
                (pos.x.floor() as i32).clamp(0, spec.width as i32 - 1),
                (pos.y.floor() as i32).clamp(0, spec.height as i32 - 1),
            );
            let to_centre = centre - pos;
            let launch_step = (i / n_airports as u32) * p.takeoff_interval;
            let uav = Uav {
                cell,
                resource: p.resource,
                heading: libm::atan2(to_centre.y, to_centre.x),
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
            method: self.method.name(),
            step: 0,
            ended: None,
        });

        let mut step = Schedule::new(SwarmStep);
        step.set_executor(SingleThreadedExecutor::new());
        step.configure_sets(
            (
                SwarmSystems::TargetMotion,
                SwarmSystems::Sensing,
                SwarmSystems::Forces,
                SwarmSystems::Decision,
                SwarmSystems::Movement,
                SwarmSystems::Capture,
                SwarmSystems::MissionState,
                SwarmSystems::Metrics,
            )
                .chain(),
        );
        step.add_systems((
            systems::target_motion::advance.in_set(SwarmSystems::TargetMotion),
            systems::sensing::sense.in_set(SwarmSystems::Sensing),
            systems::forces::compute_forces.in_set(SwarmSystems::Forces),
            systems::decision::decide.in_set(SwarmSystems::Decision),
            systems::movement::fly.in_set(SwarmSystems::Movement),
            systems::capture::capture.in_set(SwarmSystems::Capture),
            systems::mission_state::update_modes.in_set(SwarmSystems::MissionState),
            systems::metrics::record.in_set(SwarmSystems::Metrics),
        ));
        app.add_schedule(step);
        app.add_systems(Update, run_step);
    }
}

/// Run one [`SwarmStep`] unless the mission has ended.
pub fn run_step(world: &mut World) {
    if world.resource::<Mission>().ended.is_none() {
        world.run_schedule(SwarmStep);
    }
}
