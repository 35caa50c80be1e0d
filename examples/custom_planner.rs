//! A planner of your own, the Bevy way: a system in `SwarmSystems::Decision` that sets each
//! Searching UAV's `Steering::next`. This one flies every UAV to the last sighting of the nearest
//! uncaptured target (or to the target itself once the swarm has detected it), and leaves the
//! rest to the core: it checks every move against eq. (2), flies the Returning UAVs home,
//! captures, ends the mission and keeps the metrics.
//!
//! Two ways to fly it, with the same mission:
//! 1. In an app of your own: `SwarmSearchPlugins` with its built-in planner disabled, plus
//!    your plugin.
//! 2. Through the library's runner (`run_mission`, batches and reports): name the plugin (a
//!    `PluginPlanner`, so a `Planner`) and make a `Method` of it.
//!
//! `cargo run --release --example custom_planner`

use bevy_app::{App, Plugin, Update};
use bevy_ecs::prelude::*;
use swarmsearch::prelude::*;

/// The planner as a plugin: its one system fills the decision stage.
#[derive(Clone, Copy)]
pub struct NearestSightingPlugin;

impl Plugin for NearestSightingPlugin {
    fn build(&self, app: &mut App) {
        app.add_systems(SwarmStep, fly_to_nearest.in_set(SwarmSystems::Decision));
    }
}

/// Named, it is a `Planner` for `Method::with_planner` (runner, batch, report). A planner that
/// is not a `Copy` plugin implements `Planner` itself (`name`, `install`).
impl PluginPlanner for NearestSightingPlugin {
    const NAME: &'static str = "nearest_sighting";
    const DESCRIBE: &'static str = "each UAV to the last sighting of the nearest target left";
}

/// Each Searching UAV, in index order: the allowed move nearest in direction to its goal.
fn fly_to_nearest(
    mission: Res<Mission>,
    p: Res<Params>,
    sightings: Res<Sightings>,
    targets: Query<(&TargetId, &Target)>,
    mut uavs: Query<(&UavId, &Uav, &mut Steering)>,
) {
    // Where each uncaptured target is thought to be: its shared position once detected (the
    // paper's assumption (i)), else its last sighting.
    let goals: Vec<DVec2> = targets
        .iter()
        .filter(|(_, t)| t.captured.is_none())
        .filter_map(|(id, t)| {
            if t.detected {
                Some(t.pos)
            } else {
                sightings.0.get(id.0 as usize)?.last().map(|o| o.pos)
            }
        })
        .collect();
    let flying: Vec<(u32, DVec2)> = uavs
        .iter()
        .sort::<&UavId>()
        .filter(|(_, u, _)| u.mode.flying())
        .map(|(id, u, _)| (id.0, u.cell.as_dvec2() + 0.5))
        .collect();
    // Eq. (2)'s candidates on the snapshot of this step.
    let mut moves = MoveContext::new(&p, &mission, flying);
    for (id, uav, mut steer) in uavs.iter_mut().sort::<&UavId>() {
        if uav.mode != UavMode::Searching {
            continue;
        }
        let here = uav.cell.as_dvec2() + 0.5;
        let Some(goal) = goals
            .iter()
            .copied()
            .min_by(|a, b| a.distance(here).total_cmp(&b.distance(here)))
        else {
            continue; // nothing left: no move, the core flies straight on
        };
        // `Steering::next` is a neighbour offset (x and y in -1..=1). Choose among the allowed
        // ones; with none allowed the core flies its fallback whatever we write.
        if let CandidateSet::Options(options) = moves.candidates(id.0, uav) {
            let best = options
                .iter()
                .copied()
                .min_by(|a, b| {
                    let da = (here + a.as_dvec2()).distance(goal);
                    let db = (here + b.as_dvec2()).distance(goal);
                    da.total_cmp(&db)
                })
                .expect("options are never empty");
            steer.next = Some(best);
        }
    }
}

fn main() {
    let scenario = Scenario::builtin("small").expect("an embedded scenario");

    // 1. In your own app: disable the built-in planner, add yours.
    let mut app = App::new();
    app.add_plugins(
        SwarmSearchPlugins::new(&scenario)
            .expect("a valid scenario")
            .in_schedule(Update)
            .build()
            .disable::<PlannerPlugin>(),
    )
    .add_plugins(NearestSightingPlugin);
    app.finish();
    app.cleanup();
    while app.world().resource::<Mission>().ended().is_none() {
        app.update();
    }
    let m = app.world().resource::<StepMetrics>();
    println!(
        "own app:    {} steps, {} of {} captured, coverage {:.1}%",
        m.k,
        m.captured,
        scenario_targets(&scenario),
        100.0 * m.coverage
    );

    // 2. Through the runner: the same mission, with the summary every method gets.
    let prepared = PreparedWorld::new(&scenario, scenario.seed).expect("the world generates");
    let method = Method::with_planner(&swarmsearch::methods::Mtpm, NearestSightingPlugin);
    let out = run_mission(&prepared, &method, Recording::default());
    let s = &out.summary;
    println!(
        "run_mission: {} steps, {} of {} captured, coverage {:.1}%, custom moves {:.1}%, overridden {:.1}%",
        s.steps,
        s.captured,
        s.targets,
        100.0 * s.coverage,
        100.0 * s.custom_share,
        100.0 * s.overridden_share
    );
}

fn scenario_targets(s: &Scenario) -> usize {
    swarmsearch::world::build_world(s, s.seed).map_or(0, |w| w.targets.len())
}
