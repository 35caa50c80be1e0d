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
    /// This project's multi-UAV lane sweep of the most probable ground ([`lanes`]).
    LaneSweep,
}

impl Planner {
    /// Every planner, baselines first.
    pub const ALL: [Planner; 6] = [
        Planner::RandomWalk,
        Planner::Greedy,
        Planner::Spiral,
        Planner::Concentric,
        Planner::Pizza,
        Planner::LaneSweep,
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
        self != Planner::LaneSweep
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
        }
    }
}
