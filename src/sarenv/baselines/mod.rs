//! SAREnv's five baseline planners, written from their descriptions (SAREnv's
//! `analytics/paths.py` as the data README describes it): path generators that return one
//! polyline per UAV in the environment's frame.
//!
//! Shared rules: vertices 10 m apart along arcs; the pattern's line spacing is the sensor's
//! footprint diameter (66.27 m, no overlap); each UAV's path is trimmed to `budget / n`.
//! Spiral and Concentric are one pattern cut into `n` consecutive pieces of equal length and
//! UAV `i` flies piece `i` **wherever it starts**: those UAVs do not fly there from the launch
//! point (kept, to be faithful to SAREnv's table).

mod concentric;
mod greedy;
mod pizza;
mod spiral;

pub use concentric::concentric;
pub use greedy::{greedy, random_walk};
pub use pizza::pizza;
pub use spiral::spiral;

use super::metrics::sensor_radius;

/// Distance between a pattern's vertices, metres.
pub const POINT_SPACING_M: f64 = 10.0;
/// Length of Concentric's transition from one circle to the next, metres.
pub const TRANSITION_M: f64 = 50.0;
/// Pizza's gap from each sector's borders, metres.
pub const BORDER_GAP_M: f64 = 15.0;

/// The footprint diameter: the spacing of Spiral's loops, Concentric's circles and Pizza's
/// arcs.
pub fn pass_width() -> f64 {
    2.0 * sensor_radius()
}
