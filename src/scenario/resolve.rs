//! Resolving a [`Scenario`] into the flat constants the systems read, with the profile applied.

use super::{Detection, MotionModel, Profile, Scenario, Scoring, Tracks, WorldSource};
use bevy_ecs::prelude::Resource;
use serde::{Deserialize, Serialize};

/// How a Returning UAV measures its distance home and which way it turns (MODEL.md section 2).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ReturnPath {
    /// Shortest-path field around obstacles (a navigation function: no local minima).
    Geodesic,
    /// Straight line to the nearest airport, the paper's literal rule.
    Straight,
}

/// The departures from the paper's letter, each resolved (MODEL.md 7b).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Switches {
    /// S_o and S_u restrict the candidate set.
    pub hard_constraints: bool,
    /// Return distance and direction.
    pub return_path: ReturnPath,
    /// Reserve added to the S_e threshold, cells.
    pub e_reserve: f64,
    /// Map edges repel Searching UAVs.
    pub edge_repulsion: bool,
    /// Full-support log-space densities (false: linear doubles that underflow).
    pub log_space: bool,
    /// Eigenvalue clamp of the covariance (false: sigma_x, sigma_y clamped separately).
    pub eigen_clamp: bool,
    /// Generator requires one connected free region.
    pub connected_check: bool,
}

impl Switches {
    /// Resolve the optional switches of a scenario against its profile.
    pub fn resolve(s: &Scenario) -> Self {
        let lit = s.profile == Profile::Literal;
        let connected = match &s.world {
            WorldSource::Generated(g) => g.connected_check,
            WorldSource::Explicit(_) => None,
        };
        Self {
            hard_constraints: s.decision.hard_constraints.unwrap_or(!lit),
            return_path: s.uavs.return_path.unwrap_or(if lit {
                ReturnPath::Straight
            } else {
                ReturnPath::Geodesic
            }),
            e_reserve: s.uavs.e_reserve.unwrap_or(if lit { 0.0 } else { 10.0 }),
            edge_repulsion: s.apf.edge_repulsion.unwrap_or(!lit),
            log_space: s.prior.log_space.unwrap_or(!lit),
            eigen_clamp: s.prior.eigen_clamp.unwrap_or(!lit),
            connected_check: connected.unwrap_or(!lit),
        }
    }
}

/// The resolved constants of one mission: what every system reads.
#[derive(Debug, Clone, PartialEq, Resource, Serialize, Deserialize)]
pub struct Params {
    /// Lx.
    pub width: u32,
    /// Ly.
    pub height: u32,
    /// km per cell.
    pub cell_km: f64,
    /// Seconds per step.
    pub step_s: f64,
    /// Step limit.
    pub max_steps: u32,
    /// N_uav.
    pub uav_count: u32,
    /// E_uav.
    pub resource: f64,
    /// phi_max.
    pub phi_max: f64,
    /// R_safe.
    pub r_safe: f64,
    /// R_rep.
    pub r_rep: f64,
    /// lambda_E.
    pub lambda_e: f64,
    /// Landing radius.
    pub land_radius: f64,
    /// Steps between take-offs from one airport.
    pub takeoff_interval: u32,
    /// R_uav.
    pub r_uav: f64,
    /// R_atk.
    pub r_atk: f64,
    /// lambda_P.
    pub lambda_p: f64,
    /// aco_min.
    pub aco_min: f64,
    /// aco_max.
    pub aco_max: f64,
    /// Aco_rise.
    pub aco_rise: f64,
    /// lambda_Aco.
    pub lambda_aco: f64,
    /// alpha.
    pub alpha: f64,
    /// beta.
    pub beta: f64,
    /// Look-ahead distance of the roulette, cells.
    pub lookahead: u32,
    /// APF hysteresis, steps.
    pub apf_hold: u32,
    /// Mass threshold of the prior attraction field (`None`: off).
    pub prior_attraction: Option<f64>,
    /// Roulette scoring.
    pub scoring: Scoring,
    /// N_scan.
    pub n_scan: u32,
    /// tau_scan.
    pub tau_scan: f64,
    /// |rho|.
    pub rho_mag: f64,
    /// sigma_min.
    pub sigma_min: f64,
    /// sigma_cross of `mtpm_axis`.
    pub sigma_cross: f64,
    /// `greedy`'s look-ahead, moves.
    pub horizon: u32,
    /// `lawnmower`'s lane spacing, cells.
    pub lane_spacing: f64,
    /// Clearance beyond R_safe kept by the planners that fly to points, cells.
    pub clearance: f64,
    /// The resolved switches.
    pub switches: Switches,
    /// The true probability of detection within R_uav.
    pub detection: Detection,
    /// True false alarms per flying UAV per step.
    pub false_alarms: f64,
    /// The detection model of the swarm's search update: `sensing.assumed_detection`, or
    /// `quartic(lambda_P)`, the paper's update.
    pub assumed_detection: Detection,
    /// The false-alarm rate the swarm assumes.
    pub assumed_false_alarms: f64,
    /// What a detection tells the swarm.
    pub tracks: Tracks,
    /// The largest target speed the swarm assumes for its contacts, cells/step.
    pub contact_speed: f64,
    /// Sighting position noise (standard deviation, cells).
    pub position_noise: f64,
    /// Sighting heading noise (standard deviation, radians).
    pub heading_noise: f64,
    /// Age of the last sighting at t = 0, steps.
    pub prior_age: f64,
    /// Share of targets never sighted.
    pub unsighted: f64,
    /// Motion models, target i taking `motion[i mod len]`.
    pub motion: Vec<MotionModel>,
    /// Communication range (`None`: global sharing).
    pub comm_range: Option<f64>,
    /// Probability that one exchange is lost.
    pub comm_loss: f64,
    /// Steps an exchange takes.
    pub comm_delay: u32,
}

impl Params {
    /// Whether every UAV keeps its own maps and contacts (a communication range is set).
    pub fn per_uav_knowledge(&self) -> bool {
        self.comm_range.is_some()
    }

    /// The motion model of target `i`.
    pub fn motion_of(&self, i: usize) -> MotionModel {
        self.motion[i % self.motion.len()]
    }

    /// Flatten a scenario.
    pub fn from_scenario(s: &Scenario) -> Self {
        Self {
            width: s.map.width,
            height: s.map.height,
            cell_km: s.map.cell_km,
            step_s: s.map.step_s,
            max_steps: s.max_steps,
            uav_count: s.uavs.count,
            resource: s.uavs.resource,
            phi_max: s.uavs.phi_max,
            r_safe: s.uavs.r_safe,
            r_rep: s.uavs.r_rep,
            lambda_e: s.uavs.lambda_e,
            land_radius: s.uavs.land_radius,
            takeoff_interval: s.uavs.takeoff_interval,
            r_uav: s.sensing.r_uav,
            r_atk: s.sensing.r_atk,
            lambda_p: s.sensing.lambda_p,
            aco_min: s.pheromone.min,
            aco_max: s.pheromone.max,
            aco_rise: s.pheromone.rise,
            lambda_aco: s.pheromone.lambda,
            alpha: s.decision.alpha,
            beta: s.decision.beta,
            lookahead: s.decision.lookahead,
            apf_hold: s.decision.apf_hold,
            prior_attraction: s.apf.prior_attraction,
            scoring: s.decision.scoring,
            n_scan: s.prior.n_scan,
            tau_scan: s.prior.tau_scan,
            rho_mag: s.prior.rho_mag,
            sigma_min: s.prior.sigma_min,
            sigma_cross: s.prior.sigma_cross,
            horizon: s.planners.horizon,
            lane_spacing: s.planners.lane_spacing.unwrap_or(2.0 * s.sensing.r_uav),
            clearance: s.planners.clearance,
            switches: Switches::resolve(s),
            detection: s.sensing.detection,
            false_alarms: s.sensing.false_alarms,
            assumed_detection: s
                .sensing
                .assumed_detection
                .unwrap_or(Detection::Quartic(s.sensing.lambda_p)),
            assumed_false_alarms: s
                .sensing
                .assumed_false_alarms
                .unwrap_or(s.sensing.false_alarms),
            tracks: s.sensing.tracks,
            contact_speed: s.sensing.contact_speed,
            position_noise: s.prior.position_noise,
            heading_noise: s.prior.heading_noise,
            prior_age: s.prior.age,
            unsighted: s.prior.unsighted,
            motion: if s.motion.is_empty() {
                vec![MotionModel::Orbit]
            } else {
                s.motion.clone()
            },
            comm_range: s.comms.range,
            comm_loss: s.comms.loss,
            comm_delay: s.comms.delay,
        }
    }
}
