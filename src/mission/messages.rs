//! The messages a mission writes, for the host app's own systems (`MessageReader<T>`).

use bevy_ecs::prelude::Message;
use glam::DVec2;

/// A target was captured: a flying UAV came within R_atk of it (MODEL.md section 7).
#[derive(Debug, Clone, Message, PartialEq)]
pub struct TargetCaptured {
    /// Target index.
    pub target: u32,
    /// UAV that captured it.
    pub uav: u32,
    /// Step.
    pub step: u32,
    /// Where.
    pub pos: DVec2,
}

/// Why a UAV turned home.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ReturnReason {
    /// S_e: resource down to lambda_E times the distance home plus the reserve.
    Resource,
    /// Every target is captured.
    AllCaptured,
    /// The planner sent it home (`Steering::request_return`).
    Planner,
    /// The core sent it home: close to an airport, it was in a Returning UAV's way and no move
    /// let it keep clear (docs/MODEL-NOTES.md, "Giving way").
    GiveWay,
}

/// A UAV switched to Returning.
#[derive(Debug, Clone, Message, PartialEq)]
pub struct UavReturning {
    /// UAV index.
    pub uav: u32,
    /// Step.
    pub step: u32,
    /// Why.
    pub reason: ReturnReason,
    /// Resource left.
    pub resource: f64,
}

/// A UAV landed.
#[derive(Debug, Clone, Message, PartialEq)]
pub struct UavLanded {
    /// UAV index.
    pub uav: u32,
    /// Step.
    pub step: u32,
    /// Airport index.
    pub airport: usize,
    /// Resource left (>= 0).
    pub resource: f64,
}

/// A UAV ran out of resource before landing.
#[derive(Debug, Clone, Message, PartialEq)]
pub struct UavLost {
    /// UAV index.
    pub uav: u32,
    /// Step.
    pub step: u32,
    /// Where it stopped.
    pub pos: DVec2,
}

/// The mission ended: every UAV landed or lost, or max_steps reached.
#[derive(Debug, Clone, Copy, Message, PartialEq)]
pub struct MissionEnded {
    /// The final step k.
    pub step: u32,
    /// Whether max_steps ended it.
    pub timed_out: bool,
}
