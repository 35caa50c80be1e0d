//! The keys: Space pause/resume, N single step (pauses), Up/Down or +/- faster/slower, L next
//! layer, R restart with the next seed, Esc quit. Pausing and stepping go through the plugins'
//! `SimulationControl`, so the mission itself never knows it is watched.

use crate::layers::Layer;
use crate::sim::{self, Launch, ViewerSystems};
use bevy::prelude::*;
use swarmsearch::mission::Mission;
use swarmsearch::scenario::Params;
use swarmsearch::schedule::SimulationControl;

/// Reads the keyboard.
pub struct ControlsPlugin;

impl Plugin for ControlsPlugin {
    fn build(&self, app: &mut App) {
        app.add_systems(Update, keys.in_set(ViewerSystems::Controls));
    }
}

fn keys(
    input: Res<ButtonInput<KeyCode>>,
    mut control: ResMut<SimulationControl>,
    mut layer: ResMut<Layer>,
    params: Res<Params>,
    launch: Res<Launch>,
    mission: Res<Mission>,
    mut exit: MessageWriter<AppExit>,
) {
    let k = mission.step();
    if input.just_pressed(KeyCode::Space) {
        sim::toggle_pause(&mut control);
        info!(
            "{} at step {k}",
            if control.paused { "paused" } else { "resumed" }
        );
    }
    if input.just_pressed(KeyCode::KeyN) {
        control.pause();
        control.step_once();
        info!("single step from step {k}");
    }
    let faster = input.any_just_pressed([KeyCode::ArrowUp, KeyCode::Equal, KeyCode::NumpadAdd]);
    let slower =
        input.any_just_pressed([KeyCode::ArrowDown, KeyCode::Minus, KeyCode::NumpadSubtract]);
    if faster || slower {
        sim::change_speed(&mut control, params.step_s, faster);
        let rate = sim::steps_per_second(&control, params.step_s);
        info!("{rate} steps per second");
    }
    if input.just_pressed(KeyCode::KeyL) {
        *layer = layer.next();
        info!("layer: {}", layer.name());
    }
    if input.just_pressed(KeyCode::KeyR) {
        info!("restart with seed {}", launch.scenario.seed.wrapping_add(1));
        sim::restart(&launch, &control, params.step_s, *layer);
    }
    if input.just_pressed(KeyCode::Escape) {
        exit.write(AppExit::Success);
    }
}
