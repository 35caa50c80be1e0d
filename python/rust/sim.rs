//! One environment's mission: a [`Driver`] with its observation buffers and reward bookkeeping,
//! reset onto the world of a seed. Pure Rust (no Python types), so that many step in threads.

use crate::obs::{self, ObsConfig};
use glam::IVec2;
use std::sync::Arc;
use swarmsearch::agents::UavMode;
use swarmsearch::driver::{Driver, Returns};
use swarmsearch::maps::{CoverageMap, ProbabilityMap};
use swarmsearch::methods::Method;
use swarmsearch::metrics::{Recorder, Recording};
use swarmsearch::mission::Mission;
use swarmsearch::planners::common::towards;
use swarmsearch::planning::constraints::CandidateSet;
use swarmsearch::planning::decision::DecisionKind;
use swarmsearch::planning::moves::NEIGHBOURS;
use swarmsearch::prepared::PreparedWorld;
use swarmsearch::scenario::Params;
use swarmsearch::scenario::Scenario;
use swarmsearch::seeds::world_seed;
use swarmsearch::systems::return_home::home_direction;

/// The reward's terms and their weights (see the Python docs for the defaults).
#[derive(Debug, Clone, Copy)]
pub struct Rewards {
    /// Per target the agent captured.
    pub capture: f64,
    /// Per expected target of probability mass newly searched (shared by every agent).
    pub search: f64,
    /// Per unit of coverage rate r_cov gained (shared).
    pub coverage: f64,
    /// Every step (shared).
    pub step: f64,
    /// When the agent's action was not allowed (replaced by the core).
    pub illegal: f64,
    /// When the agent is lost (out of resource before landing).
    pub lost: f64,
}

/// How an environment is built.
#[derive(Clone)]
pub struct SimConfig {
    pub scenario: Scenario,
    pub method: Method,
    pub obs: ObsConfig,
    pub rewards: Rewards,
    pub returns: Returns,
    /// Keep the per-step series and tracks (for `tracks_csv`, `summary`).
    pub record: bool,
}

/// What one step gave.
#[derive(Debug, Clone, Default)]
pub struct StepResult {
    /// Each agent's reward (its own terms plus the shared ones).
    pub rewards: Vec<f32>,
    /// The team's reward: the shared terms once plus every agent's own.
    pub team: f32,
    /// Per agent: its UAV has landed or is lost.
    pub terminated: Vec<bool>,
    /// Per agent: its action was replaced by the core (forbidden by eq. 2).
    pub illegal: Vec<bool>,
    /// The mission has ended.
    pub ended: bool,
    /// ... by max_steps.
    pub timed_out: bool,
}

/// A mission built for [`Sim::install`].
pub struct Built {
    driver: Driver,
    seed: u64,
    batch: (u64, u64),
}

/// One environment.
pub struct Sim {
    pub cfg: SimConfig,
    pub driver: Driver,
    pub world_seed: u64,
    /// The batch seed and world index of the current world, when it came from one.
    pub batch: Option<(u64, u64)>,
    captures: usize,
    lost: usize,
    removed: f64,
    coverage: f64,
    /// Every move flown since the mission began, one byte per agent and step (the index into
    /// the neighbour moves, [`NO_MOVE`] for none): what [`Self::fork`] replays.
    history: Vec<u8>,
}

/// A step's "no move" in [`Sim`]'s history (the core replaces it, as any forbidden move).
const NO_MOVE: u8 = u8::MAX;

impl Sim {
    /// The mission of `cfg` on the world with seed `world_seed`.
    pub fn new(cfg: SimConfig, world_seed: u64) -> Result<Self, String> {
        let driver = build(&cfg, world_seed)?;
        let mut s = Self {
            cfg,
            driver,
            world_seed,
            batch: None,
            captures: 0,
            lost: 0,
            removed: 0.0,
            coverage: 0.0,
            history: Vec::new(),
        };
        s.mark();
        Ok(s)
    }

    /// A copy of this mission at this decision point, whose future is this one's from the same
    /// actions: the mission rebuilt from the same prepared world (shared, not prepared again)
    /// and every move flown so far replayed through the core, which is deterministic. Costs the
    /// mission's set-up (its maps copied) plus the steps flown so far, without observations.
    pub fn fork(&self) -> Self {
        let prepared = self.driver.world().resource::<Mission>().prepared().clone();
        let mut driver = driver_on(&self.cfg, prepared);
        let n = self.agents();
        if n > 0 {
            for step in self.history.chunks(n) {
                let moves: Vec<Option<IVec2>> = step
                    .iter()
                    .map(|&a| NEIGHBOURS.get(usize::from(a)).copied())
                    .collect();
                driver.act(&moves);
            }
        }
        let mut s = Self {
            cfg: self.cfg.clone(),
            driver,
            world_seed: self.world_seed,
            batch: self.batch,
            captures: 0,
            lost: 0,
            removed: 0.0,
            coverage: 0.0,
            history: self.history.clone(),
        };
        s.mark();
        s
    }

    /// The mission's outcome so far: (captured, targets, r_cov, step, landed, lost).
    pub fn outcome(&self) -> (u32, u32, f64, u32, u32, u32) {
        let w = self.driver.world();
        let rec = w.resource::<Recorder>();
        (
            rec.captures.len() as u32,
            self.driver.target_count() as u32,
            w.resource::<CoverageMap>().rate(),
            self.driver.step(),
            rec.landings.len() as u32,
            rec.lost.len() as u32,
        )
    }

    /// The mission's progress for a centralised critic: r_cov (eq. 16), the share of targets
    /// captured, the share of the initial probability mass searched (0 when the search reward
    /// is off and the sum not kept), step / max_steps.
    pub fn progress(&self) -> [f32; 4] {
        let w = self.driver.world();
        let prob = w.resource::<ProbabilityMap>();
        let mission = w.resource::<Mission>();
        let targets = self.driver.target_count().max(1) as f64;
        let captured = w.resource::<Recorder>().captures.len() as f64;
        let searched = if prob.initial_total() > 0.0 {
            removed_mass(prob) / prob.initial_total()
        } else {
            0.0
        };
        let max_steps = f64::from(mission.prepared().scenario.max_steps.max(1));
        [
            w.resource::<CoverageMap>().rate() as f32,
            (captured / targets) as f32,
            searched.clamp(0.0, 1.0) as f32,
            (f64::from(mission.step()) / max_steps).min(1.0) as f32,
        ]
    }

    /// Move onto the world with seed `seed` (a fresh mission).
    pub fn reset(&mut self, seed: u64) -> Result<(), String> {
        self.driver = build(&self.cfg, seed)?;
        self.world_seed = seed;
        self.batch = None;
        self.history.clear();
        self.mark();
        Ok(())
    }

    /// Move onto world `index` of the batch with base seed `base`.
    pub fn reset_batch(&mut self, base: u64, index: u64) -> Result<(), String> {
        self.reset(world_seed(base, index))?;
        self.batch = Some((base, index));
        Ok(())
    }

    /// The mission of world `index` of the batch with base seed `base`, built apart (on another
    /// thread, ahead of time) for [`Self::install`]: the same mission [`Self::reset_batch`]
    /// builds.
    pub fn build_batch(cfg: &SimConfig, base: u64, index: u64) -> Result<Built, String> {
        let seed = world_seed(base, index);
        Ok(Built {
            driver: build(cfg, seed)?,
            seed,
            batch: (base, index),
        })
    }

    /// Move onto a mission from [`Self::build_batch`].
    pub fn install(&mut self, built: Built) {
        self.driver = built.driver;
        self.world_seed = built.seed;
        self.batch = Some(built.batch);
        self.history.clear();
        self.mark();
    }

    fn mark(&mut self) {
        let w = self.driver.world();
        let rec = w.resource::<Recorder>();
        self.captures = rec.captures.len();
        self.lost = rec.lost.len();
        self.removed = removed_mass(w.resource::<ProbabilityMap>());
        self.coverage = w.resource::<CoverageMap>().rate();
    }

    /// Number of agents (UAVs).
    pub fn agents(&self) -> usize {
        self.driver.uav_count()
    }

    /// Fill observation buffers (see [`obs::lengths`]).
    pub fn observe(&self, maps: &mut [f32], state: &mut [f32], mask: &mut [i8]) {
        obs::observe(&self.driver, &self.cfg.obs, maps, state, mask);
    }

    /// The built-in planner's action for each agent (-1 where it has none). When the policy
    /// flies the return, a Returning UAV's is the allowed move nearest the direction home (the
    /// core's return without its repulsions), the paper's planner having none.
    pub fn expert(&self) -> Vec<i64> {
        let d = &self.driver;
        let planned = d.planner_moves();
        let allowed = (d.returns() == Returns::Host).then(|| d.allowed_moves());
        let w = d.world();
        (0..d.uav_count())
            .map(|i| {
                let m = planned[i].or_else(|| {
                    let u = d.uav(i);
                    if u.mode != UavMode::Returning {
                        return None;
                    }
                    match allowed.as_ref()?[i].as_ref()? {
                        CandidateSet::Options(o) => {
                            let home = home_direction(
                                w.resource::<Mission>(),
                                w.resource::<Params>(),
                                u.cell,
                            );
                            Some(towards(o, home, u.heading))
                        }
                        CandidateSet::Fallback(f) => Some(*f),
                    }
                });
                m.and_then(obs::move_index).map_or(-1, |j| j as i64)
            })
            .collect()
    }

    /// Fly `actions` (one per agent, an index into the neighbour moves; out-of-range or
    /// negative: no move, which the core replaces) and run to the next decision point.
    pub fn step(&mut self, actions: &[i64]) -> StepResult {
        let n = self.agents();
        let moves: Vec<Option<IVec2>> = (0..n)
            .map(|i| {
                actions
                    .get(i)
                    .and_then(|&a| usize::try_from(a).ok())
                    .and_then(|a| NEIGHBOURS.get(a).copied())
            })
            .collect();
        if !self.driver.ended() {
            self.history.extend(
                moves
                    .iter()
                    .map(|m| m.and_then(obs::move_index).map_or(NO_MOVE, |j| j as u8)),
            );
        }
        let kinds = self.driver.act(&moves);
        let w = self.driver.world();
        let rec = w.resource::<Recorder>();
        let r = self.cfg.rewards;
        let mut own = vec![0.0f64; n];
        for c in &rec.captures[self.captures..] {
            own[c.uav as usize] += r.capture;
        }
        for l in &rec.lost[self.lost..] {
            own[l.uav as usize] += r.lost;
        }
        let illegal: Vec<bool> = kinds
            .iter()
            .map(|k| *k == Some(DecisionKind::Overridden))
            .collect();
        for (o, &bad) in own.iter_mut().zip(&illegal) {
            if bad {
                *o += r.illegal;
            }
        }
        let removed = removed_mass(w.resource::<ProbabilityMap>());
        let coverage = w.resource::<CoverageMap>().rate();
        let shared =
            r.search * (removed - self.removed) + r.coverage * (coverage - self.coverage) + r.step;
        let mission = w.resource::<Mission>();
        let ended = mission.ended();
        let terminated = (0..n)
            .map(|i| matches!(self.driver.uav(i).mode, UavMode::Landed | UavMode::Lost))
            .collect();
        let res = StepResult {
            rewards: own.iter().map(|o| (o + shared) as f32).collect(),
            team: (own.iter().sum::<f64>() + shared) as f32,
            terminated,
            illegal,
            ended: ended.is_some(),
            timed_out: ended.is_some_and(|e| e.timed_out),
        };
        self.mark();
        res
    }
}

/// The probability mass searched so far (expected targets), from the running sum (0 when the
/// sum is not kept: no search reward).
fn removed_mass(prob: &ProbabilityMap) -> f64 {
    prob.running_total()
        .map_or(0.0, |now| prob.initial_total() - now)
}

fn build(cfg: &SimConfig, seed: u64) -> Result<Driver, String> {
    let prepared: Arc<PreparedWorld> =
        PreparedWorld::with_prior(&cfg.scenario, seed, cfg.method.prior())
            .map_err(|e| format!("scenario {:?}, world seed {seed}: {e}", cfg.scenario.name))?;
    Ok(driver_on(cfg, prepared))
}

/// The mission of `cfg` on a prepared world, at its first decision point.
fn driver_on(cfg: &SimConfig, prepared: Arc<PreparedWorld>) -> Driver {
    let recording = Recording {
        steps: cfg.record,
        tracks: cfg.record,
        search_rate_each_step: cfg.record || cfg.rewards.search != 0.0,
    };
    let mut driver = Driver::new(prepared, &cfg.method, recording, cfg.returns);
    driver.prefetch_rows(cfg.obs.prefetch);
    driver
}
