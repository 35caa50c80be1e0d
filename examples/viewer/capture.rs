//! `--screenshot PATH --after K`: fly exactly K steps, fast (or to the mission's end, if
//! sooner), let the map texture and the panel catch up for a few frames, write the
//! window to PATH as a PNG, and exit.

use crate::sim;
use bevy::prelude::*;
use bevy::render::view::screenshot::{Screenshot, ScreenshotCaptured};
use std::path::PathBuf;
use swarmsearch::mission::Mission;
use swarmsearch::scenario::Params;
use swarmsearch::schedule::SimulationControl;

/// Steps per second while flying to the K-th step.
const CAPTURE_STEPS_PER_SECOND: f64 = 2048.0;

/// Frames drawn after the K-th step before the capture.
const SETTLE_FRAMES: u32 = 5;

/// Frames to wait for the capture before giving up.
const CAPTURE_TIMEOUT_FRAMES: u32 = 600;

/// Takes the screenshot.
pub struct CapturePlugin {
    /// Where the PNG goes.
    pub path: PathBuf,
    /// Steps before it.
    pub after: u32,
}

/// The capture's progress.
#[derive(Resource)]
struct Capture {
    path: PathBuf,
    after: u32,
    /// Frames since the K-th step (or the end).
    frames: u32,
    requested: bool,
}

impl Plugin for CapturePlugin {
    fn build(&self, app: &mut App) {
        app.insert_resource(Capture {
            path: self.path.clone(),
            after: self.after,
            frames: 0,
            requested: false,
        })
        .add_systems(Startup, start)
        .add_systems(Last, watch);
    }
}

/// Exactly K steps: paused with K steps pending, at a high tick rate.
fn start(capture: Res<Capture>, params: Res<Params>, mut control: ResMut<SimulationControl>) {
    sim::run_steps(
        &mut control,
        params.step_s,
        capture.after,
        CAPTURE_STEPS_PER_SECOND,
    );
}

fn watch(
    mut commands: Commands,
    mut capture: ResMut<Capture>,
    mission: Res<Mission>,
    mut exit: MessageWriter<AppExit>,
) {
    if mission.step() < capture.after && mission.ended().is_none() {
        return;
    }
    capture.frames += 1;
    if capture.frames == SETTLE_FRAMES && !capture.requested {
        capture.requested = true;
        let path = capture.path.clone();
        let step = mission.step();
        commands.spawn(Screenshot::primary_window()).observe(
            move |shot: On<ScreenshotCaptured>, mut exit: MessageWriter<AppExit>| match save(
                &shot.image,
                &path,
            ) {
                Ok(()) => {
                    println!("wrote {} (step {step})", path.display());
                    exit.write(AppExit::Success);
                }
                Err(e) => {
                    eprintln!("error: {}: {e}", path.display());
                    exit.write(AppExit::from_code(1));
                }
            },
        );
    }
    if capture.frames > SETTLE_FRAMES + CAPTURE_TIMEOUT_FRAMES {
        eprintln!(
            "error: no screenshot captured {CAPTURE_TIMEOUT_FRAMES} frames after asking for it"
        );
        exit.write(AppExit::from_code(1));
    }
}

/// Write `image` as an 8-bit RGB PNG at `path`, through a temporary file beside it (so a
/// failed write leaves no partial PNG under the name asked for).
fn save(image: &Image, path: &std::path::Path) -> Result<(), String> {
    let rgb = image
        .clone()
        .try_into_dynamic()
        .map_err(|e| e.to_string())?
        .to_rgb8();
    let tmp = path.with_extension("partial.png");
    rgb.save(&tmp).map_err(|e| e.to_string())?;
    std::fs::rename(&tmp, path).map_err(|e| e.to_string())
}
