//! The systems of [`crate::plugin::SwarmStep`], one file per stage.

pub mod capture;
pub mod decision;
pub mod forces;
pub mod metrics;
pub mod mission_state;
pub mod movement;
pub mod order;
pub mod sensing;
pub mod target_motion;
