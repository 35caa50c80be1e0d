//! The live viewer: the swarmsearch plugin in a windowed Bevy app (`DefaultPlugins`), with the
//! viewer's own systems drawing what the plugin's resources, components and messages hold.
//!
//! ```text
//! cargo run --release --example viewer --features viewer --ignore-rust-version -- \
//!     SCENARIO [--method M] [--planner P] [--seed N] [--speed STEPS_PER_S] \
//!     [--screenshot PATH --after K]
//! ```
//!
//! SCENARIO is a RON file or the name of an embedded scenario (paper, small, swarm8, large,
//! swarm64). Keys: Space pause/resume, N single step (while paused), Up/Down or +/- faster/slower,
//! L next map layer, R restart with the next seed, Esc quit.
//!
//! Modules: `sim` adds the plugins and paces them through their `SimulationControl` (the only
//! part that knows how the mission is built and scheduled), `layers` paints the map texture, `scene` draws obstacles, orbits, targets and
//! UAVs, `overlay` writes the text panel, `controls` reads the keys, `capture` takes the
//! `--screenshot`.

mod capture;
mod controls;
mod layers;
mod overlay;
mod scene;
mod sim;

use bevy::prelude::*;
use bevy::window::WindowResolution;
use clap::Parser;
use std::path::PathBuf;
use swarmsearch::scenario::{Scenario, load_scenario_or_builtin};

/// Watch a swarmsearch mission fly.
#[derive(Parser, Debug, Clone)]
#[command(name = "viewer")]
pub struct Args {
    /// Scenario file (RON), or the name of an embedded one (paper, small, swarm8, large,
    /// swarm64).
    pub scenario: PathBuf,
    /// The prior: mtpm, tpm, mtpm_axis or uniform (default: the scenario's).
    #[arg(long)]
    pub method: Option<String>,
    /// The planner: aco_apf (the paper's), random, ... (default: the scenario's).
    #[arg(long)]
    pub planner: Option<String>,
    /// World seed (default: the scenario's).
    #[arg(long)]
    pub seed: Option<u64>,
    /// Write a PNG of the window to PATH after `--after` steps, then exit.
    #[arg(long, value_name = "PATH")]
    pub screenshot: Option<PathBuf>,
    /// Steps to fly before the screenshot.
    #[arg(long, value_name = "K", default_value_t = 200, requires = "screenshot")]
    pub after: u32,
    /// The map layer shown first (L switches).
    #[arg(long, value_enum, default_value_t = layers::Layer::LogProbability)]
    pub layer: layers::Layer,
    /// Steps per second to start with.
    #[arg(long, default_value_t = 20.0)]
    pub speed: f64,
}

impl Args {
    /// The scenario with `--method`, `--planner` and `--seed` applied, validated like `swarmsearch run`.
    fn scenario(&self) -> Result<Scenario, String> {
        let mut sets = Vec::new();
        if let Some(m) = &self.method {
            sets.push(format!("method={m}"));
        }
        if let Some(p) = &self.planner {
            sets.push(format!("planner={p}"));
        }
        if let Some(s) = self.seed {
            sets.push(format!("seed={s}"));
        }
        load_scenario_or_builtin(&self.scenario, &sets).map_err(|e| e.to_string())
    }
}

/// The window's size in logical pixels (also the screenshot's, at scale factor 1).
const WINDOW: (u32, u32) = (1280, 800);

fn main() {
    let args = Args::parse();
    let scenario = match args.scenario() {
        Ok(s) => s,
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(2);
        }
    };
    let plugins = match sim::mission_plugins(&scenario) {
        Ok(p) => p,
        Err(e) => {
            eprintln!("error: {}: {e}", args.scenario.display());
            std::process::exit(2);
        }
    };
    let mut app = App::new();
    app.add_plugins(DefaultPlugins.set(WindowPlugin {
        primary_window: Some(Window {
            title: format!(
                "swarmsearch: {} ({} + {}, seed {})",
                scenario.name, scenario.method, scenario.planner, scenario.seed
            ),
            resolution: WindowResolution::from(WINDOW).with_scale_factor_override(1.0),
            ..default()
        }),
        ..default()
    }))
    .insert_resource(ClearColor(Color::srgb(0.08, 0.08, 0.1)));
    sim::add_mission(&mut app, plugins, &scenario, &args);
    app.add_plugins((
        layers::LayersPlugin { first: args.layer },
        scene::ScenePlugin,
        overlay::OverlayPlugin,
        controls::ControlsPlugin,
    ));
    if let Some(path) = &args.screenshot {
        app.add_plugins(capture::CapturePlugin {
            path: path.clone(),
            after: args.after,
        });
    }
    app.run();
}
