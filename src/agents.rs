//! The agents as ECS components: UAVs and targets (obstacles and airports are in [`crate::world`]).

use crate::planning::decision::DecisionKind;
use crate::world::Orbit;
use bevy_ecs::prelude::Component;
use glam::{DVec2, IVec2};
use rand_pcg::Pcg64Mcg;
use serde::{Deserialize, Serialize};

/// A UAV's index: iteration, random streams and tie breaks follow it, never `Entity`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Component)]
pub struct UavId(pub u32);

/// A target's index.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Component)]
pub struct TargetId(pub u32);

/// What a UAV is doing (MODEL.md section 2).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum UavMode {
    /// On the ground, waiting for its take-off slot at a shared airport.
    Waiting,
    /// Searching: APF or roulette.
    Searching,
    /// Flying home (S_e triggered or every target captured).
    Returning,
    /// Landed: no longer senses or moves.
    Landed,
    /// Ran out of resource before landing: stopped, no longer senses, repels or counts in S_u.
    Lost,
}

impl UavMode {
    /// Searching or Returning.
    pub fn flying(self) -> bool {
        matches!(self, Self::Searching | Self::Returning)
    }

    /// Name used in `tracks.csv`.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Waiting => "waiting",
            Self::Searching => "searching",
            Self::Returning => "returning",
            Self::Landed => "landed",
            Self::Lost => "lost",
        }
    }
}

/// A UAV's state {x, y, e, theta, mode}.
#[derive(Debug, Clone, Component)]
pub struct Uav {
    /// The cell it is in.
    pub cell: IVec2,
    /// e, flight resource left (cells of flight).
    pub resource: f64,
    /// theta, heading (radians from +x).
    pub heading: f64,
    /// Mode.
    pub mode: UavMode,
    /// Its airport (index).
    pub home: usize,
    /// Step at which it takes off.
    pub launch_step: u32,
    /// Distance flown so far.
    pub flown: f64,
}

/// The UAV's own random stream (eq. 14's roulette), seeded from (world seed, UAV index).
#[derive(Debug, Clone, Component)]
pub struct UavRng(pub Pcg64Mcg);

/// What the forces and decision stages computed for a UAV this step: the planner's output.
///
/// A planner writes [`Self::next`] for every flying Searching UAV (and Returning ones when it
/// takes them, [`crate::mission::ReturnHandling`]). The core checks every move, whoever wrote it,
/// as it applies it (`SwarmSystems::Movement`, [`crate::systems::safety`]), moves the UAV
/// (eq. 15) and clears `next` for the next step.
#[derive(Debug, Clone, Component)]
pub struct Steering {
    /// F of eq. (12), for planners that use the APF (the paper's), and for display.
    pub force: DVec2,
    /// The chosen move: the offset to one of the eight neighbour cells, each of x and y in
    /// -1..=1 and not both 0 (`IVec2::new(1, -1)` is one cell right and one down, a diagonal of
    /// length sqrt 2). `None`: no decision, the core flies the allowed move of smallest turn
    /// and counts it as overridden. A move that is not a neighbour offset, or one that breaks
    /// eq. (2), is replaced by the allowed move nearest in direction, counted as overridden and
    /// reported in a [`crate::systems::safety::MoveOverridden`] message.
    pub next: Option<IVec2>,
    /// Which rule chose it: a label for the decision shares (a planner of your own leaves it
    /// [`DecisionKind::Custom`]; the built-in planners set their own kinds). The core checks
    /// every move whatever its kind, and sets [`DecisionKind::Overridden`] or
    /// [`DecisionKind::Fallback`] when it replaces one.
    pub kind: DecisionKind,
    /// Steps the last non-zero force still steers (`decision.apf_hold`).
    pub hold: u32,
    /// That force.
    pub held: DVec2,
    /// Set by a planner to send a Searching UAV home: after this step's move the core switches
    /// it to Returning (`ReturnReason::Planner`) and flies it home.
    pub request_return: bool,
}

impl Default for Steering {
    fn default() -> Self {
        Self {
            force: DVec2::ZERO,
            next: None,
            kind: DecisionKind::Custom,
            hold: 0,
            held: DVec2::ZERO,
            request_return: false,
        }
    }
}

impl Steering {
    /// APF hysteresis (`decision.apf_hold`): a non-zero force re-arms the hold; a zero one is
    /// replaced by the last non-zero force while the hold lasts.
    pub fn apply_hold(&mut self, apf_hold: u32, eps: f64) {
        if self.force.length() > eps {
            self.hold = apf_hold;
            self.held = self.force;
        } else if self.hold > 0 {
            self.hold -= 1;
            self.force = self.held;
        }
    }

    /// Clear this step's decision (after movement): no move, kind [`DecisionKind::Custom`].
    pub fn clear(&mut self) {
        self.next = None;
        self.kind = DecisionKind::Custom;
        self.request_return = false;
    }
}

/// A moving target on the orbit of eq. (1).
#[derive(Debug, Clone, Component)]
pub struct Target {
    /// Its orbit.
    pub orbit: Orbit,
    /// Position now.
    pub pos: DVec2,
    /// Step of capture, once captured: it then stops where it is.
    pub captured: Option<u32>,
    /// Whether a UAV has sensed it (positions are then shared, assumption (i)).
    pub detected: bool,
}

/// Index and cell centre of every flying UAV, in the order given (callers pass UAV index order).
pub fn flying_positions<'a>(uavs: impl Iterator<Item = (&'a UavId, &'a Uav)>) -> Vec<(u32, DVec2)> {
    uavs.filter(|(_, u)| u.mode.flying())
        .map(|(id, u)| (id.0, crate::planning::moves::centre(u.cell)))
        .collect()
}

/// [`flying_positions`] of the UAVs of `order` (ascending index), each read through `get` (a
/// query's `get`, projected to the UAV's index and state).
pub fn flying_in_order<'a>(
    order: &[(UavId, bevy_ecs::entity::Entity)],
    get: impl Fn(bevy_ecs::entity::Entity) -> Option<(&'a UavId, &'a Uav)>,
) -> Vec<(u32, DVec2)> {
    flying_positions(order.iter().filter_map(|&(_, e)| get(e)))
}

/// Fill `out` with the positions of the flying UAVs other than `id`.
pub fn others_of(flying: &[(u32, DVec2)], id: u32, out: &mut Vec<DVec2>) {
    out.clear();
    out.extend(flying.iter().filter(|(j, _)| *j != id).map(|(_, q)| *q));
}
