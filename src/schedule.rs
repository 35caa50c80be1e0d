//! The step's schedule, its ordered stages, and how a host app paces it.
//!
//! One mission step is one run of [`SwarmStep`], whose systems run in the chained
//! [`SwarmSystems`]. The plugin runs [`SwarmStep`] from a schedule of the host app (`FixedUpdate`
//! by default: one step per fixed tick; `Update` for one step per `app.update()`), through
//! [`run_step`], which honours [`SimulationControl`]. The headless runner runs [`SwarmStep`]
//! directly, at full speed.

use crate::mission::Mission;
use bevy_ecs::prelude::*;
use bevy_ecs::schedule::ScheduleLabel;

/// The schedule holding one simulation step. A driver may also run it directly with
/// `world.run_schedule(SwarmStep)`.
#[derive(ScheduleLabel, Clone, Debug, PartialEq, Eq, Hash, Default)]
pub struct SwarmStep;

/// The whole step as the host app's schedule sees it: the one system ([`run_step`]) that runs
/// [`SwarmStep`]. Order a host system against it (`.after(SwarmStepSystems)`) to run before or
/// after the step. In the host's schedule every [`SwarmSystems`] set also names the whole step
/// (`.after(SwarmSystems::Metrics)` there runs after the step's metrics, i.e. after the step);
/// to run between two stages, add the system to [`SwarmStep`] itself.
#[derive(SystemSet, Clone, Debug, PartialEq, Eq, Hash)]
pub struct SwarmStepSystems;

/// The ordered stages of a step (MODEL.md sections 1-7), chained in this order.
#[derive(SystemSet, Clone, Debug, PartialEq, Eq, Hash)]
pub enum SwarmSystems {
    /// Advance the clock, move targets along eq. (1).
    TargetMotion,
    /// Sensor discs: coverage, pheromone (eq. 9), probability; detection.
    Sensing,
    /// A planner's forces: APF, eqs. (10)-(12), for the paper's planner.
    Forces,
    /// The planner sets `Steering::next` of every flying Searching UAV (eqs. 13-14 for the
    /// paper's; see [`crate::planners`]).
    Decision,
    /// The core, after every planner: the built-in return of Returning UAVs. Planners add
    /// nothing here.
    Safety,
    /// Eq. (15), each move checked against eq. (2) as it is applied, whoever set it (a move that
    /// breaks it is replaced, counted and reported: [`crate::systems::safety`]).
    Movement,
    /// Targets within R_atk are captured.
    Capture,
    /// Return (S_e), landing, loss, take-off, mission end.
    MissionState,
    /// Eqs. (16)-(17) and the per-step record.
    Metrics,
}

/// Which part of a step a run of [`SwarmStep`] executes. A driver that acts for the planner
/// between the decision and its execution (the Python environments: an action is chosen from
/// the state the planner sees) runs a step as two halves: [`StepPhase::Decide`] (target motion,
/// sensing, forces, decision: the state at the decision point, the built-in planner's choice
/// in `Steering`), then [`StepPhase::Act`] (safety, movement, capture, mission state, metrics).
/// The two halves run in turn give exactly the whole step.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Resource, Default)]
pub enum StepPhase {
    /// Every stage (the default).
    #[default]
    Whole,
    /// `TargetMotion` through `Decision`.
    Decide,
    /// `Safety` through `Metrics`.
    Act,
}

/// The halves of a step (see [`StepPhase`]); every stage is in one.
#[derive(SystemSet, Clone, Debug, PartialEq, Eq, Hash)]
pub enum StepHalf {
    /// Target motion, sensing, forces, decision.
    Decide,
    /// Safety, movement, capture, mission state, metrics.
    Act,
}

/// Run condition of [`StepHalf::Decide`].
pub fn deciding(phase: Option<Res<StepPhase>>) -> bool {
    phase.is_none_or(|p| *p != StepPhase::Act)
}

/// Run condition of [`StepHalf::Act`].
pub fn acting(phase: Option<Res<StepPhase>>) -> bool {
    phase.is_none_or(|p| *p != StepPhase::Decide)
}

/// How the host app runs the mission: pause, single steps, and the speed of the fixed tick.
///
/// Flip it from any system (`ResMut<SimulationControl>`): pausing stops the mission between
/// steps, so a paused mission resumes exactly where it was and its outputs do not change.
#[derive(Debug, Clone, PartialEq, Resource)]
pub struct SimulationControl {
    /// No step runs while paused, except those asked for by [`Self::step_once`].
    pub paused: bool,
    /// Steps still to run while paused.
    pub pending_steps: u32,
    /// Mission seconds per real second. When the plugin steps in `FixedUpdate` and drives the
    /// tick ([`Self::drive_fixed_timestep`]), the fixed timestep is `step_s / speed`: at speed
    /// 1 a step of the paper (5 s) lasts 5 real seconds.
    pub speed: f64,
    /// Whether the plugin sets `Time<Fixed>`'s timestep from `step_s / speed`. False by
    /// default: the host's clock is the host's, and the mission runs one step per tick of the
    /// app's own fixed timestep. Set it (or [`Self::driving`]) to pace the mission in mission
    /// seconds; that changes the fixed timestep of the whole app.
    pub drive_fixed_timestep: bool,
}

impl Default for SimulationControl {
    fn default() -> Self {
        Self {
            paused: false,
            pending_steps: 0,
            speed: 1.0,
            drive_fixed_timestep: false,
        }
    }
}

/// A [`SimulationControl::speed`] that is negative or not a number.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[error("SimulationControl::speed must be a number >= 0 (0 pauses), got {0}")]
pub struct BadSpeed(pub f64);

impl SimulationControl {
    /// Stop stepping.
    pub fn pause(&mut self) {
        self.paused = true;
    }

    /// Step again.
    pub fn resume(&mut self) {
        self.paused = false;
        self.pending_steps = 0;
    }

    /// While paused, run one more step.
    pub fn step_once(&mut self) {
        self.pending_steps += 1;
    }

    /// Control that drives `Time<Fixed>` at `speed` mission seconds per real second.
    pub fn driving(speed: f64) -> Result<Self, BadSpeed> {
        let mut c = Self {
            drive_fixed_timestep: true,
            ..Self::default()
        };
        c.set_speed(speed)?;
        Ok(c)
    }

    /// Set the speed: mission seconds per real second, 0 to pause; negative or NaN is an error
    /// (and leaves the speed as it was).
    pub fn set_speed(&mut self, speed: f64) -> Result<(), BadSpeed> {
        if speed.is_nan() || speed < 0.0 {
            return Err(BadSpeed(speed));
        }
        self.speed = speed;
        Ok(())
    }
}

/// Run one [`SwarmStep`] unless the mission has ended or [`SimulationControl`] holds it.
///
/// A speed of 0 pauses (as [`SimulationControl::paused`] does); a negative or NaN speed, which
/// [`SimulationControl::set_speed`] refuses but a direct write can set, pauses too.
pub fn run_step(world: &mut World) {
    if world.resource::<Mission>().ended.is_some() {
        return;
    }
    if let Some(mut c) = world.get_resource_mut::<SimulationControl>()
        && (c.paused || c.speed.is_nan() || c.speed <= 0.0)
    {
        if c.pending_steps == 0 {
            return;
        }
        c.pending_steps -= 1;
    }
    world.run_schedule(SwarmStep);
}

/// Keep `Time<Fixed>`'s timestep at `step_s / speed` (when [`SimulationControl`] drives it).
pub fn sync_fixed_timestep(
    control: Res<SimulationControl>,
    p: Res<crate::scenario::Params>,
    time: Option<ResMut<bevy_time::Time<bevy_time::Fixed>>>,
) {
    let Some(mut time) = time else { return };
    if !(control.drive_fixed_timestep && control.speed.is_finite() && control.speed > 0.0) {
        return;
    }
    // A tiny speed asks for a timestep longer than a Duration holds: the longest one.
    let want = std::time::Duration::try_from_secs_f64((p.step_s / control.speed).max(1e-6))
        .unwrap_or(std::time::Duration::MAX);
    if time.timestep() != want {
        time.set_timestep(want);
    }
}
