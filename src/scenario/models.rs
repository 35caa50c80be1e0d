//! The parts of a scenario beyond the paper's assumptions, for the benchmark suite
//! (`scenarios/bench/`, `docs/BENCHMARK.md`): the sensor's probability of detection and false
//! alarms, the model the swarm assumes of them, how targets move, and how far the UAVs talk.
//! Every default is the paper's: a certain sensor within R_uav, no false alarm, targets on their
//! orbits (eq. 1), every map and detection shared at once with every UAV (assumption (i)).

use serde::{Deserialize, Serialize};

/// The probability `pd(d)` that a sensor detects an uncaptured target at distance `d <= R_uav`
/// in one step (0 beyond R_uav).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Detection {
    /// pd = 1: the paper's sensor.
    #[default]
    Certain,
    /// pd = p everywhere in the disc.
    Constant(f64),
    /// pd = p (1 - d^4 / R_uav^4): the shape of the paper's search factor (MODEL.md section 3),
    /// whose `quartic(lambda_P)` is the update the paper's swarm makes.
    Quartic(f64),
}

impl Detection {
    /// pd at distance `d` of a disc of radius `r` (0 beyond it).
    #[inline]
    pub fn pd(&self, d: f64, r: f64) -> f64 {
        if d > r {
            return 0.0;
        }
        match *self {
            Self::Certain => 1.0,
            Self::Constant(p) => p,
            Self::Quartic(p) => p * (1.0 - (d / r).powi(4)),
        }
    }

    /// The largest pd over the disc (at its centre).
    pub fn peak(&self) -> f64 {
        match *self {
            Self::Certain => 1.0,
            Self::Constant(p) | Self::Quartic(p) => p,
        }
    }

    /// Whether every target in the disc is detected (pd = 1 everywhere).
    pub fn is_certain(&self) -> bool {
        match *self {
            Self::Certain => true,
            Self::Constant(p) => p >= 1.0,
            Self::Quartic(_) => false,
        }
    }
}

/// What the swarm knows of a target once it has detected it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Tracks {
    /// The paper's assumption (i): once detected, a target's true position is known from then
    /// on (and, by the UAVs that share with its finder, its identity).
    #[default]
    Persistent,
    /// A detection is a contact: where and when a target (or a false alarm) was seen. The swarm
    /// knows only its contacts, each as of its last detection.
    LastSeen,
}

/// How a target moves. Target i takes `motion[i mod len]`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum MotionModel {
    /// The paper's ellipse, eq. (1).
    #[default]
    Orbit,
    /// Random waypoint: straight at its speed V_T to a point drawn uniformly in the square of
    /// half side `region` (cells) around its orbit's centre (clipped to the map, clear of the
    /// obstacles), a pause of `pause` steps, then the next point.
    RandomWaypoint {
        /// Half side of the square, cells.
        region: f64,
        /// Steps spent at each waypoint.
        #[serde(default)]
        pause: u32,
    },
    /// Constant-velocity drift with noise (a person in the water): a heading drawn once, a speed
    /// drawn from `speed` (cells/step), and each step a normal displacement of standard
    /// deviation `noise` cells on each axis. It slides along obstacles and reflects at the map's
    /// edges.
    Drift {
        /// Range of the drift speed, cells/step.
        speed: (f64, f64),
        /// Standard deviation of the per-step displacement noise, cells.
        noise: f64,
    },
    /// Evasive: on its orbit while no UAV is near; while a flying UAV is within `radius` cells it
    /// runs straight away from the nearest one at `speed` cells/step, and afterwards goes on
    /// round its orbit displaced by how far it ran.
    Evasive {
        /// Distance at which it notices a UAV, cells.
        radius: f64,
        /// Running speed, cells/step.
        speed: f64,
    },
}

impl MotionModel {
    /// The name used in messages and docs.
    pub fn name(&self) -> &'static str {
        match self {
            Self::Orbit => "orbit",
            Self::RandomWaypoint { .. } => "random_waypoint",
            Self::Drift { .. } => "drift",
            Self::Evasive { .. } => "evasive",
        }
    }
}

/// How the UAVs share what they know (maps, contacts, captures, where the others are).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields, default)]
pub struct CommsSpec {
    /// Largest distance between two flying UAVs that exchange, cells. `None` (the default): the
    /// paper's global sharing, one map and one list of detections for the swarm. With a range,
    /// each UAV keeps its own maps and contacts and merges them with every flying UAV in range.
    pub range: Option<f64>,
    /// Probability that one exchange (one direction, one step) is lost.
    pub loss: f64,
    /// Steps an exchange takes to arrive: what a UAV receives at step k is its neighbour's
    /// knowledge at step k - delay, from a neighbour that was in range then.
    pub delay: u32,
}

impl CommsSpec {
    /// Whether each UAV keeps its own knowledge (a range is set).
    pub fn limited(&self) -> bool {
        self.range.is_some()
    }
}

/// `sensing.contact_speed`'s default: the paper's fastest target (Table 2's V_T range).
pub const DEFAULT_CONTACT_SPEED: f64 = 0.7;
