//! The core's systems of [`crate::schedule::SwarmStep`], one file per stage. The planners'
//! systems (forces and decision) are in [`crate::planners`].

pub mod capture;
pub mod comms;
pub mod metrics;
pub mod mission_state;
pub mod movement;
pub mod order;
pub mod reserve;
pub mod return_home;
pub mod safety;
pub mod sensing;
pub mod target_motion;
