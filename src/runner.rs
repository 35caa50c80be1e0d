//! Running one mission to its end and summarising it (MODEL.md section 7).

use crate::methods::PriorMethod;
use crate::metrics::{Recorder, Recording};
use crate::plugin::{Mission, SwarmSearchPlugin};
use crate::prepared::PreparedWorld;
use bevy_app::App;
use serde::{Deserialize, Serialize};
use std::sync::Arc;
use std::time::Instant;

/// A run's summary: the fields of `summary.json` and of a `runs.csv` row.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunSummary {
    /// Method name.
    pub method: String,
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

/// Fly `method` on `prepared` until every UAV has landed or is lost, or max_steps.
pub fn run_mission(
    prepared: &Arc<PreparedWorld>,
    method: &'static dyn PriorMethod,
    recording: Recording,
) -> MissionOutput {
    let _ = prepared.prior(method);
    let start = Instant::now();
    let mut app = App::new();
    app.add_plugins(
        SwarmSearchPlugin::from_prepared(prepared.clone(), method).with_recording(recording),
    );
    app.finish();
    app.cleanup();
    // The step schedule itself, not `app.update()`: nothing of the mission runs in the App's
    // main schedules (the plugin's only system there is the one that runs this schedule), and
    // their empty passes cost 2.8 us a step, 6 ms a paper mission. The messages the mission
    // writes (captures, returns, landings, its end: a few dozen) are kept rather than rotated.
    let world = app.world_mut();
    while world.resource::<Mission>().ended.is_none() {
        world.run_schedule(crate::plugin::SwarmStep);
    }
    let wall_ms = start.elapsed().as_secs_f64() * 1e3;
    let world = app.world_mut();
    let record = world
        .remove_resource::<Recorder>()
        .expect("the plugin inserts it");
    let mission = world.resource::<Mission>();
    let ended = mission.ended.expect("loop ran to the end");
    let metrics = world.resource::<crate::metrics::StepMetrics>().clone();
    let total: u64 = record.decisions.iter().sum();
    let share = |n: u64| {
        if total == 0 {
            0.0
        } else {
            n as f64 / total as f64
        }
    };
    let p = &prepared.params;
    let summary = RunSummary {
        method: method.name().into(),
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
        uavs: p.uav_count,
        landed: record.landings.len() as u32,
        lost: record.lost.len() as u32,
        apf_share: share(record.decisions[0]),
        roulette_share: share(record.decisions[1] + record.decisions[2]),
        roulette_flat_share: share(record.decisions[2]),
        fallback_share: share(record.decisions[3]),
        edge_share: if record.uav_steps == 0 {
            0.0
        } else {
            record.edge_uav_steps as f64 / record.uav_steps as f64
        },
        wall_ms,
    };
    MissionOutput { summary, record }
}
