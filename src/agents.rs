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

/// What the forces and decision sets computed for a UAV this step.
#[derive(Debug, Clone, Default, Component)]
pub struct Steering {
    /// F of eq. (12).
    pub force: DVec2,
    /// The chosen move.
    pub next: Option<IVec2>,
    /// Which rule chose it.
    pub kind: DecisionKind,
    /// Steps the last non-zero force still steers (`decision.apf_hold`).
    pub hold: u32,
    /// That force.
    pub held: DVec2,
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

/// Fill `out` with the positions of the flying UAVs other than `id`.
pub fn others_of(flying: &[(u32, DVec2)], id: u32, out: &mut Vec<DVec2>) {
    out.clear();
    out.extend(flying.iter().filter(|(j, _)| *j != id).map(|(_, q)| *q));
}
