//! The mission in the viewer's app: the project's plugins ([`SwarmSearchPlugins`]), added to
//! the `DefaultPlugins` app as any Bevy user would, stepping in `FixedUpdate` (one mission step
//! per fixed tick). The viewer paces them only through the plugins' [`SimulationControl`]:
//! pause, single steps and the speed factor. This is the only module that knows how the
//! mission is built and scheduled; the others read its resources, components and messages.

use crate::Args;
use crate::layers::Layer;
use bevy::prelude::*;
use swarmsearch::methods::Method;
use swarmsearch::planners::{EXTERNAL, PLANNERS};
use swarmsearch::plugin::SwarmSearchPlugins;
use swarmsearch::scenario::{Params, Scenario};
use swarmsearch::schedule::SimulationControl;

/// Ordering of the viewer's systems in `Update`: the keys first, then everything that draws.
/// The mission steps before both, in `FixedUpdate`.
#[derive(SystemSet, Clone, Debug, PartialEq, Eq, Hash)]
pub enum ViewerSystems {
    /// Keys change [`SimulationControl`] and the layer.
    Controls,
    /// Map texture, gizmos and the overlay read the mission.
    Draw,
}

/// Slowest and fastest pace, in mission steps per second of wall time. (Bevy runs at most a
/// quarter of a second of fixed ticks per frame, so a slow map caps the rate on its own.)
pub const STEPS_PER_SECOND: (f64, f64) = (0.25, 4096.0);

/// What the viewer was started with, for the overlay and for restarting.
#[derive(Resource, Debug, Clone)]
pub struct Launch {
    /// The command line.
    pub args: Args,
    /// The scenario being flown (after `--method`, `--planner` and `--seed`).
    pub scenario: Scenario,
}

/// The plugins flying `scenario` (validated as `swarmsearch run` would: an unknown name, a bad
/// value or an impossible world is an error), before any window opens.
pub fn mission_plugins(scenario: &Scenario) -> Result<SwarmSearchPlugins, String> {
    let method = Method::of_scenario(scenario)?;
    if method.planner().name() == EXTERNAL {
        let names: Vec<&str> = PLANNERS.iter().map(|p| p.name()).collect();
        return Err(format!(
            "planner \"external\" means a host app adds its own planner; the viewer flies the \
             built-in ones: {}",
            names.join(", ")
        ));
    }
    SwarmSearchPlugins::new(scenario).map_err(|e| e.to_string())
}

/// Add the mission to `app`: `plugins` (from [`mission_plugins`]), stepping in `FixedUpdate`
/// at `args.speed` steps per second.
pub fn add_mission(app: &mut App, plugins: SwarmSearchPlugins, scenario: &Scenario, args: &Args) {
    app.add_plugins(plugins);
    let step_s = app.world().resource::<Params>().step_s;
    let mut control = app.world_mut().resource_mut::<SimulationControl>();
    // The viewer's window is the mission's own app: its fixed tick is the mission's pace.
    control.drive_fixed_timestep = true;
    set_steps_per_second(&mut control, step_s, args.speed);
    app.configure_sets(
        Update,
        (ViewerSystems::Controls, ViewerSystems::Draw).chain(),
    )
    .insert_resource(Launch {
        args: args.clone(),
        scenario: scenario.clone(),
    });
}

/// Mission steps per second of wall time: [`SimulationControl::speed`] is in mission seconds
/// per real second, and one step is `step_s` mission seconds.
pub fn steps_per_second(control: &SimulationControl, step_s: f64) -> f64 {
    control.speed / step_s
}

/// Set the pace to `rate` steps per second, within [`STEPS_PER_SECOND`].
pub fn set_steps_per_second(control: &mut SimulationControl, step_s: f64, rate: f64) {
    control.speed = rate.clamp(STEPS_PER_SECOND.0, STEPS_PER_SECOND.1) * step_s;
}

/// Double (`faster`) or halve the pace.
pub fn change_speed(control: &mut SimulationControl, step_s: f64, faster: bool) {
    let rate = steps_per_second(control, step_s) * if faster { 2.0 } else { 0.5 };
    set_steps_per_second(control, step_s, rate);
}

/// Pause, or resume a paused mission.
pub fn toggle_pause(control: &mut SimulationControl) {
    if control.paused {
        control.resume();
    } else {
        control.pause();
    }
}

/// Run exactly `n` more steps (as fast as the ticks allow at `rate` steps per second), then
/// stay paused.
pub fn run_steps(control: &mut SimulationControl, step_s: f64, n: u32, rate: f64) {
    control.pause();
    control.pending_steps = n;
    set_steps_per_second(control, step_s, rate);
}

/// Restart with the next seed. The plugins build their world once, into the app they are added
/// to, so a new world needs a new app: the viewer replaces its process with itself, given
/// `--seed` + 1 (the window closes and a new one opens). The pace and the layer shown carry over.
pub fn restart(launch: &Launch, control: &SimulationControl, step_s: f64, layer: Layer) -> ! {
    use clap::ValueEnum;
    let layer = layer
        .to_possible_value()
        .expect("every layer has a name")
        .get_name()
        .to_string();
    let exe = std::env::current_exe().expect("the viewer's own path");
    let mut cmd = std::process::Command::new(exe);
    cmd.arg(&launch.args.scenario)
        .arg("--method")
        .arg(&launch.scenario.method)
        .arg("--planner")
        .arg(&launch.scenario.planner)
        .arg("--seed")
        .arg(launch.scenario.seed.wrapping_add(1).to_string())
        .arg("--speed")
        .arg(steps_per_second(control, step_s).to_string())
        .arg("--layer")
        .arg(layer);
    #[cfg(unix)]
    {
        use std::os::unix::process::CommandExt;
        let e = cmd.exec();
        eprintln!("error: cannot restart the viewer: {e}");
        std::process::exit(1);
    }
    #[cfg(not(unix))]
    {
        match cmd.spawn() {
            Ok(_) => std::process::exit(0),
            Err(e) => {
                eprintln!("error: cannot restart the viewer: {e}");
                std::process::exit(1);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_pace_doubles_halves_and_stays_in_range() {
        let mut c = SimulationControl::default();
        set_steps_per_second(&mut c, 5.0, 20.0);
        assert_eq!(c.speed, 100.0, "20 steps of 5 s per second");
        change_speed(&mut c, 5.0, true);
        assert_eq!(steps_per_second(&c, 5.0), 40.0);
        change_speed(&mut c, 5.0, false);
        change_speed(&mut c, 5.0, false);
        assert_eq!(steps_per_second(&c, 5.0), 10.0);
        set_steps_per_second(&mut c, 5.0, 1e9);
        assert_eq!(steps_per_second(&c, 5.0), STEPS_PER_SECOND.1);
        set_steps_per_second(&mut c, 5.0, 0.0);
        assert_eq!(steps_per_second(&c, 5.0), STEPS_PER_SECOND.0);
    }

    #[test]
    fn pause_resume_and_a_counted_run() {
        let mut c = SimulationControl::default();
        toggle_pause(&mut c);
        assert!(c.paused);
        c.step_once();
        toggle_pause(&mut c);
        assert!(
            !c.paused && c.pending_steps == 0,
            "resuming drops pending steps"
        );
        run_steps(&mut c, 5.0, 300, 3000.0);
        assert!(c.paused);
        assert_eq!(c.pending_steps, 300);
        assert_eq!(steps_per_second(&c, 5.0), 3000.0);
    }
}
