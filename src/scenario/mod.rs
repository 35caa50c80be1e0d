//! The scenario: one RON file describes a whole experiment (MODEL.md sections 1-7).
//!
//! Every constant of MODEL.md is a named field whose default is MODEL.md's, so a file states only
//! what it changes. Switches that depart from the paper's letter are `Option`s resolved by the
//! [`Profile`] (MODEL.md section 7b): `None` means "whatever the profile says".

mod builtin;
mod load;
mod models;
mod render;
mod resolve;
mod set;
mod tree;
mod validate;

pub use builtin::{
    BUILTIN, BuiltinScenario, SUITE, builtin_names, builtin_text, load_scenario_or_builtin,
    read_scenario_text,
};
pub use load::{
    ScenarioError, check, check_overridden, load_scenario, parse_scenario, parse_unchecked,
    parse_with_overrides, parse_with_sets,
};
pub use models::{CommsSpec, Detection, MotionModel, Tracks};
pub use render::{edit_distance, nearest, path_at};
pub use resolve::{Params, ReturnPath, Switches};
pub use set::{Override, apply_overrides, apply_sets, override_fields, override_with};
pub use validate::{
    MAX_PER_UAV_MAP_BYTES, PER_UAV_BYTES_PER_CELL, Problem, airport_points, locate,
};

use serde::{Deserialize, Serialize};

/// A whole experiment, as written in a RON file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Scenario {
    /// Name used in default output directories.
    pub name: String,
    /// Seed of the world generator and of the UAV random streams.
    pub seed: u64,
    /// The prior, i.e. the initial probability map: `mtpm`, `tpm`, `mtpm_axis` or `uniform` (see
    /// [`crate::methods`]).
    pub method: String,
    /// The planner that flies it: `aco_apf` (the paper's), `random`, `lawnmower`, `greedy`,
    /// `tour`, or `external` (the host app adds its own; see [`crate::planners`]).
    pub planner: String,
    /// `default` (this project's reading) or `literal` (the paper's letter), MODEL.md 7b.
    pub profile: Profile,
    /// Mission length limit in steps; reaching it is reported as a timeout.
    pub max_steps: u32,
    /// The grid.
    pub map: MapSpec,
    /// Return points.
    pub airports: Airports,
    /// UAV parameters, resources and return rule.
    pub uavs: UavSpec,
    /// Sensor and capture.
    pub sensing: SensingSpec,
    /// Pheromone map, eqs. (8)-(9).
    pub pheromone: PheromoneSpec,
    /// Artificial potential field, eqs. (10)-(12).
    pub apf: ApfSpec,
    /// APF/ACO decision, eqs. (13)-(14) and the constraints of eq. (2).
    pub decision: DecisionSpec,
    /// Prior observations and the initial maps, eqs. (3)-(7).
    pub prior: PriorSpec,
    /// Options of the planners beyond the paper's (`greedy`, `lawnmower`, `tour`).
    pub planners: PlannersSpec,
    /// Targets and obstacles: generated (section 5.1) or listed.
    pub world: WorldSource,
    /// How the targets move: target i takes `motion[i mod len]` (default `[orbit]`, eq. 1).
    pub motion: Vec<MotionModel>,
    /// How the UAVs share what they know (default: all of it, at once, at any range).
    pub comms: CommsSpec,
}

impl Default for Scenario {
    fn default() -> Self {
        Self {
            name: "scenario".into(),
            seed: 0,
            method: "mtpm".into(),
            planner: crate::methods::PAPER_PLANNER.into(),
            profile: Profile::Default,
            max_steps: 10_000,
            map: MapSpec::default(),
            airports: Airports::Corners,
            uavs: UavSpec::default(),
            sensing: SensingSpec::default(),
            pheromone: PheromoneSpec::default(),
            apf: ApfSpec::default(),
            decision: DecisionSpec::default(),
            prior: PriorSpec::default(),
            planners: PlannersSpec::default(),
            world: WorldSource::Generated(GeneratorSpec::default()),
            motion: vec![MotionModel::Orbit],
            comms: CommsSpec::default(),
        }
    }
}

/// Which reading of the paper the `Option` switches default to (MODEL.md 7b).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Profile {
    /// MODEL.md's reading: hard constraints, geodesic return, reserve, edge repulsion, log space.
    #[default]
    Default,
    /// The paper's letter: every departure switched back.
    Literal,
}

/// The grid: `width x height` cells of `cell_km` km, one step is `step_s` seconds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MapSpec {
    /// Lx, cells.
    pub width: u32,
    /// Ly, cells.
    pub height: u32,
    /// Size of one cell in km (0.2 in the paper; used only for reporting).
    pub cell_km: f64,
    /// tau_k, seconds per step (5 in the paper; used only for reporting and `Time`).
    pub step_s: f64,
}

impl Default for MapSpec {
    fn default() -> Self {
        Self {
            width: 1000,
            height: 1000,
            cell_km: 0.2,
            step_s: 5.0,
        }
    }
}

/// Return points (airports).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Airports {
    /// The centres of the four corner cells (the paper's section 5.1).
    Corners,
    /// Explicit points in cell coordinates, `[(x, y), ...]`.
    At(Vec<(f64, f64)>),
}

/// UAV parameters (Table 1) and the return rule S_e (eq. 2).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct UavSpec {
    /// N_uav. UAV i starts at airport i mod (number of airports).
    pub count: u32,
    /// E_uav, flight resource in cells of flight.
    pub resource: f64,
    /// phi_max, maximum turn per step, radians.
    pub phi_max: f64,
    /// R_safe, cells: minimum distance to obstacle boundaries and other UAVs.
    pub r_safe: f64,
    /// R_rep, cells: range of the repulsive fields.
    pub r_rep: f64,
    /// lambda_E, return parameter of S_e.
    pub lambda_e: f64,
    /// e_reserve, cells added to the S_e threshold (`None`: 10, or 0 under `literal`).
    pub e_reserve: Option<f64>,
    /// A Returning UAV lands within this many cells of an airport.
    pub land_radius: f64,
    /// Steps between take-offs of UAVs that share an airport.
    pub takeoff_interval: u32,
    /// `geodesic` or `straight` return distance and direction (`None`: profile).
    pub return_path: Option<ReturnPath>,
}

impl Default for UavSpec {
    fn default() -> Self {
        Self {
            count: 4,
            resource: 2400.0,
            phi_max: std::f64::consts::FRAC_PI_4,
            r_safe: 4.0,
            r_rep: 10.0,
            lambda_e: 1.3,
            e_reserve: None,
            land_radius: 1.5,
            takeoff_interval: 10,
            return_path: None,
        }
    }
}

/// Sensor and capture radii and the probability-map search update.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SensingSpec {
    /// R_uav, detection radius, cells.
    pub r_uav: f64,
    /// R_atk, capture radius, cells.
    pub r_atk: f64,
    /// lambda_P, probability elimination coefficient of the search update: the update is the
    /// Bayesian update of a look that found nothing for a sensor with pd(d) = lambda_P (1 -
    /// d^4 / R_uav^4), unless `assumed_detection` says otherwise.
    pub lambda_p: f64,
    /// The true probability of detecting an uncaptured target within R_uav in one step.
    pub detection: Detection,
    /// Expected false alarms per flying UAV per step: spurious detections at uniformly drawn
    /// points of the disc.
    pub false_alarms: f64,
    /// The detection model the swarm assumes in its search update (P <- (1 - pd(d)) P over the
    /// disc) and in weighing its contacts. `None`: `quartic(lambda_p)`, the paper's update.
    pub assumed_detection: Option<Detection>,
    /// The false-alarm rate the swarm assumes. `None`: the true one.
    pub assumed_false_alarms: Option<f64>,
    /// What a detection tells the swarm: `persistent` (the paper's assumption (i)) or
    /// `last_seen` (a contact as of its last detection).
    pub tracks: Tracks,
    /// The largest target speed the swarm assumes, cells/step: how fast the place where a
    /// contact may be grows with its age.
    pub contact_speed: f64,
}

impl Default for SensingSpec {
    fn default() -> Self {
        Self {
            r_uav: 50.0,
            r_atk: 5.0,
            lambda_p: 0.1,
            detection: Detection::Certain,
            false_alarms: 0.0,
            assumed_detection: None,
            assumed_false_alarms: None,
            tracks: Tracks::Persistent,
            contact_speed: models::DEFAULT_CONTACT_SPEED,
        }
    }
}

/// The pheromone map, eqs. (8)-(9).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PheromoneSpec {
    /// aco_min.
    pub min: f64,
    /// aco_max.
    pub max: f64,
    /// Aco_rise, global rise per step.
    pub rise: f64,
    /// lambda_Aco, elimination coefficient.
    pub lambda: f64,
}

impl Default for PheromoneSpec {
    fn default() -> Self {
        Self {
            min: 0.1,
            max: 1.0,
            rise: 0.0005,
            lambda: 0.1,
        }
    }
}

/// The artificial potential field, eqs. (10)-(12).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields, default)]
pub struct ApfSpec {
    /// Map edges repel Searching UAVs like obstacle boundaries (`None`: profile).
    pub edge_repulsion: Option<bool>,
    /// The "MTPM attraction field" (the paper's section 4 and conclusion: APF "when the target
    /// information is sufficient"): when the probability mass inside a Searching UAV's sensor disc
    /// reaches this value (an expected number of targets), the P-weighted centroid of the disc
    /// attracts it like a target. `None` (the default): off.
    pub prior_attraction: Option<f64>,
}

/// Options of the planners beyond the paper's (see `crate::planners`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PlannersSpec {
    /// `greedy`: moves looked ahead (2 moves of 3 choices each: 12 sensor crescents scored).
    pub horizon: u32,
    /// `lawnmower`: distance between lanes, cells (`None`: 2 R_uav, the sensor's swath).
    pub lane_spacing: Option<f64>,
    /// `lawnmower`, `tour`: cells kept beyond R_safe from obstacle boundaries when flying to a
    /// point, so the moves stay inside eq. (2)'s S_o with room to turn.
    pub clearance: f64,
}

impl Default for PlannersSpec {
    fn default() -> Self {
        Self {
            horizon: 2,
            lane_spacing: None,
            clearance: 3.0,
        }
    }
}

/// The decision rule, eqs. (13)-(14), and the constraints of eq. (2).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DecisionSpec {
    /// alpha, weight of P in the roulette.
    pub alpha: f64,
    /// beta, weight of Aco in the roulette.
    pub beta: f64,
    /// Evaluate P and Aco this many cells ahead along each candidate (1 = the paper).
    pub lookahead: u32,
    /// S_o and S_u are hard constraints on the candidate set (`None`: profile).
    pub hard_constraints: Option<bool>,
    /// After an APF step, keep steering by that force for this many further steps when |F| = 0
    /// (0 = the paper: no hysteresis between APF and roulette).
    pub apf_hold: u32,
    /// What the roulette weighs a move by: `cell` (P at the cell, eq. 14) or `crescent` (the
    /// probability mass the sensor disc newly covers by the move).
    pub scoring: Scoring,
}

impl Default for DecisionSpec {
    fn default() -> Self {
        Self {
            alpha: 1.0,
            beta: 1.0,
            lookahead: 1,
            hard_constraints: None,
            apf_hold: 0,
            scoring: Scoring::Cell,
        }
    }
}

/// What the roulette of eq. (14) weighs a candidate move by.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Scoring {
    /// P^alpha Aco^beta at the candidate cell (or `lookahead` cells along it): the paper.
    #[default]
    Cell,
    /// (sum of P over the cells the sensor disc newly covers)^alpha Aco^beta: a move is worth
    /// what it lets the UAV search next.
    Crescent,
}

/// Prior observations and the initial probability maps, eqs. (3)-(7).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PriorSpec {
    /// N_scan, observations of each target before the mission.
    pub n_scan: u32,
    /// tau_scan, steps between observations.
    pub tau_scan: f64,
    /// |rho| of eq. (6).
    pub rho_mag: f64,
    /// sigma_min, cells: smallest standard deviation a density may have.
    pub sigma_min: f64,
    /// Cross-track sigma of `mtpm_axis`, cells.
    pub sigma_cross: f64,
    /// Store P as its logarithm with full-support densities (`None`: profile).
    pub log_space: Option<bool>,
    /// Clamp the covariance's smaller eigenvalue (true) or sigma_x, sigma_y separately (false).
    pub eigen_clamp: Option<bool>,
    /// Standard deviation of the error of each sighting's position, cells (per axis).
    pub position_noise: f64,
    /// Standard deviation of the error of each sighting's heading, radians.
    pub heading_noise: f64,
    /// Age of the last sighting at the start of the mission, steps: the sightings are taken at
    /// t = -age - (N_scan - 1 - j) tau_scan (0: the paper's, the last at t = 0).
    pub age: f64,
    /// Share of the targets that were never sighted: round(unsighted N_T) of them, drawn from
    /// the world's seed. The swarm knows N_T, so its prior spreads their expected number evenly
    /// over the map.
    pub unsighted: f64,
}

impl Default for PriorSpec {
    fn default() -> Self {
        Self {
            n_scan: 4,
            tau_scan: 120.0,
            rho_mag: 0.9,
            sigma_min: 1.0,
            sigma_cross: 4.0,
            log_space: None,
            eigen_clamp: None,
            position_noise: 0.0,
            heading_noise: 0.0,
            age: 0.0,
            unsighted: 0.0,
        }
    }
}

/// Targets and obstacles: drawn by the Monte Carlo generator or listed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum WorldSource {
    /// Drawn from ranges (section 5.1, Table 2), seeded by the scenario seed.
    Generated(GeneratorSpec),
    /// Listed explicitly.
    Explicit(ExplicitWorld),
}

/// Ranges of the Monte Carlo generator (Table 2). All ranges are uniform `(low, high)`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GeneratorSpec {
    /// N_T.
    pub targets: u32,
    /// N_O.
    pub obstacles: u32,
    /// R_Tx and R_Ty range, cells.
    pub target_radius: (f64, f64),
    /// V_T range, cells per step.
    pub target_speed: (f64, f64),
    /// R_O range, cells.
    pub obstacle_radius: (f64, f64),
    /// Whole-world draws before giving up with an error.
    pub max_tries: u32,
    /// Require every airport and orbit in one connected free region (`None`: profile).
    pub connected_check: Option<bool>,
}

impl Default for GeneratorSpec {
    fn default() -> Self {
        Self {
            targets: 10,
            obstacles: 20,
            target_radius: (20.0, 50.0),
            target_speed: (0.4, 0.7),
            obstacle_radius: (20.0, 50.0),
            max_tries: 200,
            connected_check: None,
        }
    }
}

/// An explicitly listed world.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields, default)]
pub struct ExplicitWorld {
    /// Target orbits.
    pub targets: Vec<TargetSpec>,
    /// No-fly zones.
    pub obstacles: Vec<ObstacleSpec>,
}

/// One target's orbit, eq. (1).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TargetSpec {
    /// (C_Tx, C_Ty), cells.
    pub centre: (f64, f64),
    /// (R_Tx, R_Ty), cells.
    pub radius: (f64, f64),
    /// V_T, cells per step; omega = V_T / ((R_Tx + R_Ty) / 2).
    pub speed: f64,
    /// omega * t0, the phase at t = 0, radians.
    #[serde(default)]
    pub phase: f64,
    /// Clockwise orbits have omega < 0.
    #[serde(default)]
    pub clockwise: bool,
}

/// One circular no-fly zone.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObstacleSpec {
    /// (C_Ox, C_Oy), cells.
    pub centre: (f64, f64),
    /// R_O, cells.
    pub radius: f64,
}
