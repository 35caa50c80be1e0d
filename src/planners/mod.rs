//! Planners: the decision stage as a replaceable part. A planner sets, every step, the next move
//! of each flying Searching UAV ([`Steering::next`](crate::agents::Steering::next), one of the
//! eight neighbour offsets) from what the swarm knows: the maps, the prior [`Sightings`] and the
//! targets it has detected. The core ([`crate::plugin::SwarmCorePlugin`]) owns everything else:
//! sensing, the built-in return of Returning UAVs, the check of every move against eq. (2)'s hard
//! constraints, movement, capture, the mission's end and its metrics; so the numbers of every
//! planner compare.
//!
//! Each built-in planner is a file (or a small folder) here, a Bevy plugin adding its systems to
//! [`SwarmSystems::Decision`](crate::schedule::SwarmSystems::Decision) (and
//! [`SwarmSystems::Forces`](crate::schedule::SwarmSystems::Forces) where it has any) of
//! [`SwarmStep`](crate::schedule::SwarmStep), and a [`Planner`] naming it:
//!
//! | name | what it does |
//! | --- | --- |
//! | `aco_apf` | the paper's: APF (eqs. 10-13) when a force acts, else the ACO roulette (eq. 14) |
//! | `random` | uniform among the moves eq. (2) allows: the floor |
//! | `lawnmower` | prior-free boustrophedon coverage of a sector per UAV, with the APF chase |
//! | `greedy` | the move sequence of horizon H that brings the most probability mass into the sensor disc, with the APF chase |
//! | `tour` | this project's: each target's orbit fitted from its sightings, targets routed to UAVs under their resources, flown along shortest paths, re-planned on every capture |
//!
//! What two planners share is a module of its own, never one planner's internals: [`common`]
//! (the sightings, the moves eq. (2) allows, the chase), [`distance`] (steps, octile resource and
//! the way home), [`navigate`] (flying round the obstacles) and [`lookahead`] (the look-ahead
//! `greedy` flies and `tour` falls back on).
//!
//! A planner of your own is a system of your crate in `SwarmSystems::Decision` that sets
//! `Steering::next` (see `examples/custom_planner.rs`): disable [`PlannerPlugin`] in
//! [`SwarmSearchPlugins`](crate::plugin::SwarmSearchPlugins) and add your plugin, or wrap it in a
//! [`Planner`] to run it through [`crate::runner::run_mission`], batches and reports.

pub mod aco_apf;
pub mod common;
pub mod distance;
pub mod greedy;
pub mod lawnmower;
pub mod lookahead;
pub mod navigate;
pub mod random;
pub mod tour;

pub use common::{MoveContext, Sightings};

use bevy_app::{App, Plugin};
use std::sync::Arc;

/// A planner, as methods name it: what fills the decision stage of a mission.
pub trait Planner: Send + Sync + 'static {
    /// The name used in scenarios (`planner`), on the command line and in outputs.
    fn name(&self) -> &str;
    /// One line for `--help` and reports.
    fn describe(&self) -> &str {
        ""
    }
    /// Add the planner's systems (and resources) to the app. Called once, when the mission's
    /// plugins are built, after the core's resources and entities exist.
    fn install(&self, app: &mut App);
    /// Whether it also decides the moves of Returning UAVs ([`ReturnHandling::Planner`]); by
    /// default the core's built-in return flies them home.
    fn takes_returning(&self) -> bool {
        false
    }
}

/// A planner that is a (copyable) plugin: name it with these constants and it is a [`Planner`]
/// whose `install` adds the plugin. Every built-in planner is one; so may yours be.
pub trait PluginPlanner: Plugin + Copy {
    /// [`Planner::name`].
    const NAME: &'static str;
    /// [`Planner::describe`].
    const DESCRIBE: &'static str;
    /// [`Planner::takes_returning`].
    const TAKES_RETURNING: bool = false;
}

impl<T: PluginPlanner> Planner for T {
    fn name(&self) -> &str {
        T::NAME
    }
    fn describe(&self) -> &str {
        T::DESCRIBE
    }
    fn install(&self, app: &mut App) {
        app.add_plugins(*self);
    }
    fn takes_returning(&self) -> bool {
        T::TAKES_RETURNING
    }
}

/// A shared planner, as a [`crate::methods::Method`] holds it.
pub type PlannerRef = Arc<dyn Planner>;

pub use crate::mission::ReturnHandling;

/// The planner named in a scenario whose planner the host app brings itself: the group then
/// has no built-in planner, and the app adds its own to `SwarmSystems::Decision`.
pub const EXTERNAL: &str = "external";

/// Every built-in planner, in the order they are listed to users.
pub static PLANNERS: &[&dyn Planner] = &[
    &aco_apf::AcoApf,
    &random::RandomWalk,
    &lawnmower::Lawnmower,
    &greedy::Greedy,
    &tour::Tour,
];

/// A built-in planner behind a [`PlannerRef`].
struct Static(&'static dyn Planner);

impl Planner for Static {
    fn name(&self) -> &str {
        self.0.name()
    }
    fn describe(&self) -> &str {
        self.0.describe()
    }
    fn install(&self, app: &mut App) {
        self.0.install(app)
    }
    fn takes_returning(&self) -> bool {
        self.0.takes_returning()
    }
}

/// The planner that adds nothing: the host app brings its own ([`EXTERNAL`]).
struct External;

impl Planner for External {
    fn name(&self) -> &str {
        EXTERNAL
    }
    fn describe(&self) -> &str {
        "the host app's own planner, added to SwarmSystems::Decision"
    }
    fn install(&self, _: &mut App) {}
}

/// The built-in planner called `name`, or the [`EXTERNAL`] placeholder.
pub fn find(name: &str) -> Option<PlannerRef> {
    if name == EXTERNAL {
        return Some(Arc::new(External));
    }
    PLANNERS
        .iter()
        .find(|p| p.name() == name)
        .map(|p| Arc::new(Static(*p)) as PlannerRef)
}

/// The valid planner names, comma separated (with `external`).
pub fn names() -> String {
    let mut v: Vec<&str> = PLANNERS.iter().map(|p| p.name()).collect();
    v.push(EXTERNAL);
    v.join(", ")
}

/// The replaceable member of [`SwarmSearchPlugins`](crate::plugin::SwarmSearchPlugins): installs
/// the mission's planner. Disable it (`.build().disable::<PlannerPlugin>()`) and add a plugin of
/// your own to fly your planner instead.
pub struct PlannerPlugin {
    planner: PlannerRef,
}

impl PlannerPlugin {
    /// Install `planner`.
    pub fn new(planner: PlannerRef) -> Self {
        Self { planner }
    }
}

impl Plugin for PlannerPlugin {
    fn build(&self, app: &mut App) {
        let world = app.world_mut();
        if let Some(mut m) = world.get_resource_mut::<crate::mission::Mission>() {
            m.planner = self.planner.name().to_string();
        }
        if self.planner.takes_returning() {
            world.insert_resource(ReturnHandling::Planner);
        }
        self.planner.install(app);
    }
}
