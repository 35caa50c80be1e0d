//! The planners a SAREnv run can use, by name: SAREnv's five baselines under SAREnv's names
//! and this project's lane sweep.

use super::baselines;
use super::environment::Environment;
use super::lanes;
use super::path::Path;

/// A planner of SAREnv plans.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Planner {
    /// SAREnv's RandomWalk.
    RandomWalk,
    /// SAREnv's Greedy.
    Greedy,
    /// SAREnv's Spiral.
    Spiral,
    /// SAREnv's Concentric.
    Concentric,
    /// SAREnv's Pizza.
    Pizza,
    /// This project's multi-UAV lane sweep of the most probable ground ([`lanes`]), lanes
    /// 90 m apart.
    LaneSweep,
    /// The same with lanes 60 m apart, inside the 66 m footprint: no unseen strips between
    /// lanes for people on the ground.
    LaneSweep60,
}

impl Planner {
    /// Every planner, baselines first.
    pub const ALL: [Planner; 7] = [
        Planner::RandomWalk,
        Planner::Greedy,
        Planner::Spiral,
        Planner::Concentric,
        Planner::Pizza,
        Planner::LaneSweep,
        Planner::LaneSweep60,
    ];

    /// The name (SAREnv's for its baselines).
    pub fn name(self) -> &'static str {
        match self {
            Planner::RandomWalk => "RandomWalk",
            Planner::Greedy => "Greedy",
            Planner::Spiral => "Spiral",
            Planner::Concentric => "Concentric",
            Planner::Pizza => "Pizza",
            Planner::LaneSweep => "LaneSweep",
            Planner::LaneSweep60 => "LaneSweep60",
        }
    }

    /// From a name, case-insensitively.
    pub fn parse(s: &str) -> Option<Planner> {
        Planner::ALL
            .into_iter()
            .find(|p| p.name().eq_ignore_ascii_case(s.trim()))
    }

    /// Whether this is one of SAREnv's baselines.
    pub fn is_baseline(self) -> bool {
        !matches!(self, Planner::LaneSweep | Planner::LaneSweep60)
    }

    /// The plan for `n` UAVs and a team budget in metres.
    pub fn plan(self, env: &Environment, n: usize, budget: f64, seed: u64) -> Vec<Path> {
        let (c, r) = (env.center, env.radius);
        match self {
            Planner::RandomWalk => baselines::random_walk(env, n, budget, seed),
            Planner::Greedy => baselines::greedy(env, n, budget, seed),
            Planner::Spiral => baselines::spiral(c, r, n, budget),
            Planner::Concentric => baselines::concentric(c, r, n, budget),
            Planner::Pizza => baselines::pizza(c, r, n, budget),
            Planner::LaneSweep => lanes::plan(env, n, budget),
            Planner::LaneSweep60 => lanes::plan_with(env, n, budget, 2),
        }
    }
}
