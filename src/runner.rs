//! Running one mission to its end and summarising it (MODEL.md section 7).

use crate::methods::Method;
use crate::metrics::{Recorder, Recording};
use crate::mission::Mission;
use crate::planning::decision::DecisionKind;
use crate::plugin::SwarmSearchPlugins;
use crate::prepared::PreparedWorld;
use crate::schedule::SwarmStep;
use bevy_app::App;
use serde::{Deserialize, Serialize};
use std::sync::Arc;
use std::time::Instant;

/// A run's summary: the fields of `summary.json` and of a `runs.csv` row.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunSummary {
    /// Method name: the prior alone with the paper's planner (`mtpm`), else `prior+planner`.
    pub method: String,
    /// The prior (`mtpm`, `tpm`, `mtpm_axis`, `uniform`).
    #[serde(default)]
    pub prior: String,
    /// The planner (`aco_apf`, `lawnmower`, ...).
    #[serde(default)]
    pub planner: String,
    /// World seed.
    pub seed: u64,
    /// Final step k.
    pub steps: u32,
    /// Ended by max_steps.
    pub timed_out: bool,
    /// N_T.
    pub targets: u32,
    /// Targets captured.
    pub captured: u32,
    /// r_cov at the end, eq. (16).
    pub coverage: f64,
    /// r_TPM at the end, eq. (17).
    pub tpm_search_rate: f64,
    /// Smallest UAV-obstacle boundary distance (infinite without obstacles).
    pub min_obstacle_distance: f64,
    /// Smallest UAV-UAV distance.
    pub min_uav_distance: f64,
    /// Steps with a UAV closer than R_safe to an obstacle boundary.
    pub incursions: u32,
    /// Steps with two flying UAVs closer than R_safe to each other.
    #[serde(default)]
    pub separation_violations: u32,
    /// Step of the last capture (`None` when nothing was captured).
    #[serde(default)]
    pub last_capture_step: Option<u32>,
    /// Steps of the captures, in increasing order (one per target captured). Not part of a
    /// run's `summary.json` (its `world.json` lists the captures); a batch's `runs.csv` has
    /// it as `capture_steps`.
    #[serde(skip)]
    pub capture_steps: Vec<u32>,
    /// N_uav.
    pub uavs: u32,
    /// UAVs landed.
    pub landed: u32,
    /// UAVs lost.
    pub lost: u32,
    /// Share of decisions by APF, eq. (13).
    pub apf_share: f64,
    /// Share of decisions by the roulette, eq. (14) (including those with every weight 0).
    pub roulette_share: f64,
    /// Share of roulette decisions whose weights all underflowed to 0 (literal profile).
    pub roulette_flat_share: f64,
    /// Share of forced fallback moves.
    pub fallback_share: f64,
    /// Share of moves chosen by a built-in planner's own rule (lawnmower, greedy, tour, random).
    #[serde(default)]
    pub planned_share: f64,
    /// Share of moves chosen by a planner of your own and found allowed.
    #[serde(default)]
    pub custom_share: f64,
    /// Share of a custom planner's moves replaced by the core (missing, or breaking eq. 2).
    #[serde(default)]
    pub overridden_share: f64,
    /// Share of flying UAV-steps spent on the map's outermost ring of cells.
    pub edge_share: f64,
    /// Wall time of the mission, milliseconds (excluding world preparation).
    pub wall_ms: f64,
}

/// A finished mission: its summary and its record.
#[derive(Debug, Clone)]
pub struct MissionOutput {
    /// The summary.
    pub summary: RunSummary,
    /// Series and events.
    pub record: Recorder,
}

/// Fly `method` (a [`Method`], or a prior alone for the paper's planner) on `prepared` until
/// every UAV has landed or is lost, or max_steps.
pub fn run_mission(
    prepared: &Arc<PreparedWorld>,
    method: impl Into<Method>,
    recording: Recording,
) -> MissionOutput {
    run_mission_observed(prepared, method, recording, &mut |_| {})
}

/// [`run_mission`], calling `on_step(k)` after each step k (for a progress display).
pub fn run_mission_observed(
    prepared: &Arc<PreparedWorld>,
    method: impl Into<Method>,
    recording: Recording,
    on_step: &mut dyn FnMut(u32),
) -> MissionOutput {
    let method = method.into();
    let _ = prepared.prior(method.prior());
    let start = Instant::now();
    let mut app = App::new();
    app.add_plugins(
        SwarmSearchPlugins::from_prepared(prepared.clone(), method.clone())
            .with_recording(recording)
            .stepped_manually(),
    );
    app.finish();
    app.cleanup();
    // The step schedule itself, not `app.update()`: nothing of the mission runs in the App's
    // main schedules, and their empty passes cost 2.8 us a step, 6 ms a paper mission. The
    // messages the mission writes (captures, returns, landings, its end: a few dozen) are kept
    // rather than rotated.
    let world = app.world_mut();
    while world.resource::<Mission>().ended.is_none() {
        world.run_schedule(SwarmStep);
        on_step(world.resource::<Mission>().step);
    }
    let wall_ms = start.elapsed().as_secs_f64() * 1e3;
    summarise(&mut app, &method, wall_ms)
}

/// The summary and record of the mission `app` has flown to its end (the [`Recorder`] is taken
/// out of the app).
pub fn summarise(app: &mut App, method: &Method, wall_ms: f64) -> MissionOutput {
    summarise_world(app.world_mut(), method, wall_ms)
}

/// [`summarise`] for a mission's `World` taken out of its app (as [`crate::driver::Driver`]
/// holds it).
pub fn summarise_world(
    world: &mut bevy_ecs::world::World,
    method: &Method,
    wall_ms: f64,
) -> MissionOutput {
    let record = world
        .remove_resource::<Recorder>()
        .expect("the plugin inserts it");
    let mission = world.resource::<Mission>();
    let prepared = mission.prepared.clone();
    let ended = mission.ended.expect("the mission ran to its end");
    let metrics = world.resource::<crate::metrics::StepMetrics>().clone();
    let total: u64 = record.decisions.iter().sum();
    let share = |n: u64| {
        if total == 0 {
            0.0
        } else {
            n as f64 / total as f64
        }
    };
    let d = |k: DecisionKind| record.decisions[k.index()];
    let p = &prepared.params;
    let summary = RunSummary {
        method: method.name().into(),
        prior: method.prior().name().into(),
        planner: method.planner().name().into(),
        seed: prepared.world_seed,
        steps: ended.step,
        timed_out: ended.timed_out,
        targets: prepared.world.targets.len() as u32,
        captured: metrics.captured,
        coverage: metrics.coverage,
        tpm_search_rate: metrics.tpm_search_rate,
        min_obstacle_distance: record.min_obstacle_distance,
        min_uav_distance: record.min_uav_distance,
        incursions: record.incursions,
        separation_violations: record.separations,
        last_capture_step: record.captures.iter().map(|c| c.k).max(),
        capture_steps: {
            let mut ks: Vec<u32> = record.captures.iter().map(|c| c.k).collect();
            ks.sort_unstable();
            ks
        },
        uavs: p.uav_count,
        landed: record.landings.len() as u32,
        lost: record.lost.len() as u32,
        apf_share: share(d(DecisionKind::Apf)),
        roulette_share: share(d(DecisionKind::Roulette) + d(DecisionKind::RouletteFlat)),
        roulette_flat_share: share(d(DecisionKind::RouletteFlat)),
        fallback_share: share(d(DecisionKind::Fallback)),
        planned_share: share(d(DecisionKind::Planned)),
        custom_share: share(d(DecisionKind::Custom)),
        overridden_share: share(d(DecisionKind::Overridden)),
        edge_share: if record.uav_steps == 0 {
            0.0
        } else {
            record.edge_uav_steps as f64 / record.uav_steps as f64
        },
        wall_ms,
    };
    MissionOutput { summary, record }
}
