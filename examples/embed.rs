//! Embedding `SwarmSearchPlugins` in a Bevy app of your own: a host system in `PostUpdate` reads
//! the mission's messages and prints them as they happen. The plugins step in `Update` here (one
//! mission step per `app.update()`); see docs/EMBEDDING.md for `FixedUpdate`, pausing and planners.
//!
//! `cargo run --example embed`

use bevy_app::{App, PostUpdate, Update};
use bevy_ecs::prelude::*;
use std::path::Path;
use swarmsearch::prelude::*;

fn report(
    mut captured: MessageReader<TargetCaptured>,
    mut returning: MessageReader<UavReturning>,
    mut landed: MessageReader<UavLanded>,
    mut lost: MessageReader<UavLost>,
    mut ended: MessageReader<MissionEnded>,
) {
    for c in captured.read() {
        println!(
            "k = {:>5}: UAV {} captured target {} at ({:.1}, {:.1})",
            c.step, c.uav, c.target, c.pos.x, c.pos.y
        );
    }
    for r in returning.read() {
        println!(
            "k = {:>5}: UAV {} returns ({:?}, {:.1} cells of resource left)",
            r.step, r.uav, r.reason, r.resource
        );
    }
    for l in landed.read() {
        println!(
            "k = {:>5}: UAV {} landed at airport {} with {:.1} left",
            l.step, l.uav, l.airport, l.resource
        );
    }
    for l in lost.read() {
        println!(
            "k = {:>5}: UAV {} lost at ({:.1}, {:.1})",
            l.step, l.uav, l.pos.x, l.pos.y
        );
    }
    for e in ended.read() {
        println!(
            "k = {:>5}: mission ended{}",
            e.step,
            if e.timed_out { " (timed out)" } else { "" }
        );
    }
}

fn main() {
    let path = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/scenarios/small.ron"));
    let scenario = match load_scenario(path) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(2);
        }
    };
    let plugin = match SwarmSearchPlugins::new(&scenario) {
        Ok(p) => p.in_schedule(Update),
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(2);
        }
    };
    let mut app = App::new();
    app.add_plugins(plugin).add_systems(PostUpdate, report);
    app.finish();
    app.cleanup();
    while app.world().resource::<Mission>().ended().is_none() {
        app.update();
    }
    let m = app.world().resource::<StepMetrics>();
    println!(
        "{} steps: {} captured, coverage {:.1}%, r_TPM {:.1}%",
        m.k,
        m.captured,
        100.0 * m.coverage,
        100.0 * m.tpm_search_rate
    );
}
