//! The environments' native side: [`Env`] (one mission) and [`VecEnv`] (N missions stepped in
//! Rust threads, the GIL released). The Python classes in `swarmsearch/env.py` wrap them in
//! the PettingZoo and Gymnasium APIs.

use crate::load::{self, value_error};
use crate::obs::{self, CHANNELS, ObsConfig, STATE, STATE_LEN};
use crate::runs::{output_dict, source};
use crate::sim::{Built, Rewards, Sim, SimConfig, StepResult};
use crate::workers::{Deferred, Workers};
use numpy::ndarray::{Array, IxDyn};
use numpy::{IntoPyArray, PyArrayDyn, PyArrayMethods, PyReadonlyArrayDyn};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict};
use std::collections::VecDeque;
use swarmsearch::driver::Returns;
use swarmsearch::planning::moves::NEIGHBOURS;

/// The options shared by both classes, from Python keyword arguments.
#[allow(clippy::too_many_arguments)]
fn config(
    scenario: Option<String>,
    scenario_json: Option<String>,
    sets: Vec<String>,
    method: Option<String>,
    planner: Option<String>,
    size: usize,
    view: f64,
    log_floor: f32,
    rewards: (f64, f64, f64, f64, f64, f64),
    policy_returns: bool,
    record: bool,
) -> PyResult<SimConfig> {
    let src = source(scenario, scenario_json)?;
    let s = load::scenario(&src, &sets, method.as_deref(), planner.as_deref(), None)?;
    let m = load::method(&s)?;
    if size == 0 || size > 512 {
        return Err(value_error(format!(
            "obs_size: {size} pixels; give 1 to 512"
        )));
    }
    if !(view.is_finite() && view >= 1.0) {
        return Err(value_error(format!("view: {view} cells; give at least 1")));
    }
    if !(log_floor.is_finite() && log_floor < 0.0) {
        return Err(value_error(format!(
            "log_floor: {log_floor}; give a negative number"
        )));
    }
    let log_ceil = (s.world_targets() as f32).max(1.0).ln() + 1.0;
    let (capture, search, coverage, step, illegal, lost) = rewards;
    for (name, v) in [
        ("capture", capture),
        ("search", search),
        ("coverage", coverage),
        ("step", step),
        ("illegal", illegal),
        ("lost", lost),
    ] {
        if !v.is_finite() {
            return Err(value_error(format!(
                "reward weight {name}: {v} is not finite"
            )));
        }
    }
    Ok(SimConfig {
        scenario: s,
        method: m,
        obs: ObsConfig {
            size,
            view,
            log_floor,
            log_ceil,
            prefetch: false,
        },
        rewards: Rewards {
            capture,
            search,
            coverage,
            step,
            illegal,
            lost,
        },
        returns: if policy_returns {
            Returns::Host
        } else {
            Returns::BuiltIn
        },
        record,
    })
}

/// The lower and upper bound of each map channel.
fn bounds(cfg: &SimConfig) -> (Vec<f32>, Vec<f32>) {
    let p = swarmsearch::scenario::Params::from_scenario(&cfg.scenario);
    let o = &cfg.obs;
    (
        vec![o.log_floor, 0.0, 0.0, 0.0, 0.0, 0.0],
        vec![o.log_ceil, p.aco_max as f32, 1.0, 1.0, 1.0, 1.0],
    )
}

/// Targets a scenario's world has (listed or generated).
trait WorldTargets {
    fn world_targets(&self) -> u32;
}

impl WorldTargets for swarmsearch::scenario::Scenario {
    fn world_targets(&self) -> u32 {
        match &self.world {
            swarmsearch::scenario::WorldSource::Generated(g) => g.targets,
            swarmsearch::scenario::WorldSource::Explicit(e) => e.targets.len() as u32,
        }
    }
}

fn array<'py, T: numpy::Element>(
    py: Python<'py>,
    shape: &[usize],
    v: Vec<T>,
) -> Bound<'py, PyArrayDyn<T>> {
    Array::from_shape_vec(IxDyn(shape), v)
        .expect("buffer lengths match their shapes")
        .into_pyarray(py)
}

type ObsArrays<'py> = (
    Bound<'py, PyArrayDyn<f32>>,
    Bound<'py, PyArrayDyn<f32>>,
    Bound<'py, PyArrayDyn<i8>>,
);

/// One environment's part of a vectorised step: its mission, its observation buffers (maps,
/// state, mask), its actions, and the world it resets onto instead, if any.
type StepTask<'a> = (
    (
        (((&'a mut Sim, &'a mut [f32]), &'a mut [f32]), &'a mut [i8]),
        &'a [i64],
    ),
    Option<Pending>,
);

/// The observation arrays of a step, (agent, ...) or (env, agent, ...), created uninitialised
/// in NumPy's memory (`np.empty`): zeroing them first (0.7 MB a step for 16 worlds of the
/// default observation) was a tenth of a 40 x 40 vectorised step, on the calling thread alone.
/// Every element is written by [`obs::observe`] (each plane of the crop, every state entry, the
/// whole mask) before Python can see them; a step that fails drops them unseen.
struct ObsBuffers<'py> {
    maps: Bound<'py, PyArrayDyn<f32>>,
    state: Bound<'py, PyArrayDyn<f32>>,
    mask: Bound<'py, PyArrayDyn<i8>>,
}

impl<'py> ObsBuffers<'py> {
    /// Arrays of shape `lead` + each part's own: `[agents]` or `[envs, agents]`.
    fn new(py: Python<'py>, lead: &[usize], cfg: &ObsConfig) -> Self {
        let shape = |tail: &[usize]| IxDyn(&[lead, tail].concat());
        // SAFETY: see the type's docs: no element is read before it is written.
        unsafe {
            Self {
                maps: PyArrayDyn::new(py, shape(&[CHANNELS.len(), cfg.size, cfg.size]), false),
                state: PyArrayDyn::new(py, shape(&[STATE_LEN]), false),
                mask: PyArrayDyn::new(py, shape(&[NEIGHBOURS.len()]), false),
            }
        }
    }

    /// The three buffers, for [`obs::observe`] to fill.
    fn slices(&mut self) -> (&mut [f32], &mut [f32], &mut [i8]) {
        // SAFETY: the arrays were created above and have not been handed to Python: these are
        // the only references to their memory, and they are C-contiguous.
        unsafe {
            (
                self.maps.as_slice_mut().expect("a new array is contiguous"),
                self.state
                    .as_slice_mut()
                    .expect("a new array is contiguous"),
                self.mask.as_slice_mut().expect("a new array is contiguous"),
            )
        }
    }

    fn arrays(self) -> ObsArrays<'py> {
        (self.maps, self.state, self.mask)
    }
}

/// One mission as an environment.
#[pyclass(module = "swarmsearch._native")]
pub struct Env {
    sim: Sim,
}

#[pymethods]
impl Env {
    #[new]
    #[pyo3(signature = (scenario, scenario_json, sets, method=None, planner=None, obs_size=21, view=210.0, log_floor=-30.0, rewards=(1.0, 1.0, 0.0, 0.0, -0.1, -1.0), policy_returns=false, record=false, world_seed=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        scenario: Option<String>,
        scenario_json: Option<String>,
        sets: Vec<String>,
        method: Option<String>,
        planner: Option<String>,
        obs_size: usize,
        view: f64,
        log_floor: f32,
        rewards: (f64, f64, f64, f64, f64, f64),
        policy_returns: bool,
        record: bool,
        world_seed: Option<u64>,
    ) -> PyResult<Self> {
        let cfg = config(
            scenario,
            scenario_json,
            sets,
            method,
            planner,
            obs_size,
            view,
            log_floor,
            rewards,
            policy_returns,
            record,
        )?;
        let seed = world_seed.unwrap_or(cfg.scenario.seed);
        let sim = py.detach(|| Sim::new(cfg, seed)).map_err(value_error)?;
        Ok(Self { sim })
    }

    /// Fly a fresh mission on the world with seed `world_seed`.
    fn reset(&mut self, py: Python<'_>, world_seed: u64) -> PyResult<()> {
        let sim = &mut self.sim;
        py.detach(|| sim.reset(world_seed)).map_err(value_error)
    }

    /// Fly a fresh mission on world `index` of the batch with base seed `base`.
    fn reset_batch(&mut self, py: Python<'_>, base: u64, index: u64) -> PyResult<()> {
        let sim = &mut self.sim;
        py.detach(|| sim.reset_batch(base, index))
            .map_err(value_error)
    }

    /// `(maps, state, mask)` at the decision point: (agent, channel, y, x), (agent, entry),
    /// (agent, move).
    fn observe<'py>(&self, py: Python<'py>) -> ObsArrays<'py> {
        let mut b = ObsBuffers::new(py, &[self.sim.agents()], &self.sim.cfg.obs);
        let (maps, state, mask) = b.slices();
        self.sim.observe(maps, state, mask);
        b.arrays()
    }

    /// Fly one action per agent; returns `(maps, state, mask, rewards, team_reward,
    /// terminated, illegal, ended, timed_out)`.
    #[allow(clippy::type_complexity)]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        actions: PyReadonlyArrayDyn<'py, i64>,
    ) -> PyResult<(
        Bound<'py, PyArrayDyn<f32>>,
        Bound<'py, PyArrayDyn<f32>>,
        Bound<'py, PyArrayDyn<i8>>,
        Bound<'py, PyArrayDyn<f32>>,
        f32,
        Bound<'py, PyArrayDyn<bool>>,
        Bound<'py, PyArrayDyn<bool>>,
        bool,
        bool,
    )> {
        let n = self.sim.agents();
        let actions = actions.as_slice().map_err(|e| value_error(e.to_string()))?;
        if actions.len() != n {
            return Err(value_error(format!(
                "actions: {} given, one per agent ({n}) expected",
                actions.len()
            )));
        }
        let actions = actions.to_vec();
        let mut b = ObsBuffers::new(py, &[n], &self.sim.cfg.obs);
        let (maps, state, mask) = b.slices();
        let sim = &mut self.sim;
        let r = py.detach(|| {
            let r = sim.step(&actions);
            sim.observe(maps, state, mask);
            r
        });
        let (maps, state, mask) = b.arrays();
        Ok((
            maps,
            state,
            mask,
            array(py, &[n], r.rewards),
            r.team,
            array(py, &[n], r.terminated),
            array(py, &[n], r.illegal),
            r.ended,
            r.timed_out,
        ))
    }

    /// The built-in planner's action per agent at this decision point (-1: none).
    fn expert<'py>(&self, py: Python<'py>) -> Bound<'py, PyArrayDyn<i64>> {
        array(py, &[self.sim.agents()], self.sim.expert())
    }

    /// The map as an RGB image (height, width, 3), the longer side `px` pixels.
    fn render<'py>(&self, py: Python<'py>, px: usize) -> Bound<'py, PyArrayDyn<u8>> {
        let (h, w, img) = crate::render::render(&self.sim.driver, px);
        array(py, &[h, w, 3], img)
    }

    /// Number of agents.
    #[getter]
    fn agents(&self) -> usize {
        self.sim.agents()
    }

    /// The step being decided.
    #[getter]
    fn step_index(&self) -> u32 {
        self.sim.driver.step()
    }

    /// Whether the mission has ended.
    #[getter]
    fn ended(&self) -> bool {
        self.sim.driver.ended()
    }

    /// The current world's seed.
    #[getter]
    fn world_seed(&self) -> u64 {
        self.sim.world_seed
    }

    /// `(base seed, world index)` when the world came from a batch's seeds.
    #[getter]
    fn batch_world(&self) -> Option<(u64, u64)> {
        self.sim.batch
    }

    /// The UAV modes (`waiting`, `searching`, `returning`, `landed`, `lost`).
    fn modes(&self) -> Vec<&'static str> {
        (0..self.sim.agents())
            .map(|i| self.sim.driver.uav(i).mode.as_str())
            .collect()
    }

    /// Whether each agent's action is flown this step.
    fn controlled(&self) -> Vec<bool> {
        (0..self.sim.agents())
            .map(|i| self.sim.driver.controlled(i))
            .collect()
    }

    /// The lower and upper bound of each map channel.
    fn bounds(&self) -> (Vec<f32>, Vec<f32>) {
        bounds(&self.sim.cfg)
    }

    /// The method's name, the map's width and height, and max_steps.
    fn info(&self) -> (String, u32, u32, u32) {
        let s = &self.sim.cfg.scenario;
        (
            self.sim.cfg.method.name().to_string(),
            s.map.width,
            s.map.height,
            s.max_steps,
        )
    }

    /// The finished mission as `swarmsearch.run` returns it (needs `record=True` for its
    /// series; `None` before the end). `planner` names who flew it (the summary's `planner`,
    /// and its `method` as `prior+planner`; `None`: the built-in planner's names).
    #[pyo3(signature = (planner=None))]
    fn summary<'py>(
        &mut self,
        py: Python<'py>,
        planner: Option<String>,
    ) -> PyResult<Option<Bound<'py, PyDict>>> {
        let name = self.sim.cfg.scenario.name.clone();
        match self.sim.driver.output(0.0) {
            Some(mut out) => {
                if let Some(p) = planner {
                    out.summary.method = format!("{}+{p}", out.summary.prior);
                    out.summary.planner = p;
                }
                Ok(Some(output_dict(py, &name, &out)?))
            }
            None => Ok(None),
        }
    }

    /// The finished mission as a row of a batch's `runs.csv` (world `world`, method `label`);
    /// `None` before the end.
    fn run_row<'py>(
        &mut self,
        py: Python<'py>,
        world: u32,
        label: String,
    ) -> PyResult<Option<(Bound<'py, PyAny>, f64)>> {
        let Some(out) = self.sim.driver.output(0.0) else {
            return Ok(None);
        };
        let row = crate::runs::row_of(world, &label, &out.summary)?;
        Ok(Some((pythonize::pythonize(py, &row)?, out.summary.wall_ms)))
    }

    /// A copy of the mission at this decision point (see `Sim::fork`).
    fn fork(&self, py: Python<'_>) -> Self {
        let sim = &self.sim;
        Self {
            sim: py.detach(|| sim.fork()),
        }
    }

    /// The mission's progress (see `Sim::progress`).
    fn progress(&self) -> [f32; 4] {
        self.sim.progress()
    }

    /// The finished mission's `tracks.csv`, byte for byte as `swarmsearch run` writes it
    /// (needs `record=True`; `None` before the end).
    fn tracks_csv<'py>(&mut self, py: Python<'py>) -> Option<Bound<'py, PyBytes>> {
        self.sim
            .driver
            .output(0.0)
            .map(|out| PyBytes::new(py, &swarmsearch::output::csv_bytes(&out.record.tracks)))
    }
}

/// N missions stepped in Rust threads.
#[pyclass(module = "swarmsearch._native")]
pub struct VecEnv {
    sims: Vec<Sim>,
    workers: Workers,
    base: u64,
    /// The batch's next unflown world, the next an ended mission resets onto.
    next_world: u64,
    /// Worlds `next_world ..` built ahead ([`AHEAD`] of them), by the helpers between steps.
    ahead: VecDeque<Pending>,
    /// Per environment whose mission ended at the last step, the world it resets onto at this
    /// one.
    pending: Vec<Option<Pending>>,
}

/// Worlds a vectorised env builds ahead of the missions that will fly them.
///
/// Which world an ended mission resets onto is the batch's next unflown one, whichever
/// environment it is, so the next worlds can be built before any mission ends: by the helper
/// threads between steps ([`Workers::defer`]), rather than inside the step that needs one,
/// where it kept one thread busy (a paper-scale world costs about 20 ms, as much as 250 of its
/// steps; a 40 x 40 one 1 ms, 40 steps) while the others waited at the step's end. Each costs
/// the memory of one more mission (about 18 MB on the paper's map, measured).
const AHEAD: u64 = 2;

/// A world being built for a mission to fly.
struct Pending {
    index: u64,
    /// (In a mutex only to make the environment `Sync`, as a Python class must be.)
    built: std::sync::Mutex<Deferred<Result<Built, String>>>,
}

impl Pending {
    /// Start building world `index` of the batch with base seed `base`.
    fn start(workers: &Workers, cfg: &SimConfig, base: u64, index: u64) -> Self {
        let cfg = cfg.clone();
        let built = workers.defer(move || Sim::build_batch(&cfg, base, index));
        Self {
            index,
            built: std::sync::Mutex::new(built),
        }
    }

    /// The world, once built (here, if no helper has started it).
    fn wait(self) -> Result<Built, String> {
        let index = self.index;
        self.built
            .into_inner()
            .unwrap_or_else(|e| e.into_inner())
            .wait()
            .map_err(|_| format!("world {index}: its build panicked"))?
    }
}

impl VecEnv {
    /// Start building worlds `next_world .. next_world + AHEAD` that are not yet started.
    fn fill_ahead(&mut self) {
        let cfg = &self.sims[0].cfg;
        let from = self.ahead.back().map_or(self.next_world, |p| p.index + 1);
        for index in from..self.next_world + AHEAD {
            let p = Pending::start(&self.workers, cfg, self.base, index);
            self.ahead.push_back(p);
        }
    }

    fn building_ahead(mut self) -> Self {
        self.fill_ahead();
        self
    }

    fn agents(&self) -> usize {
        self.sims[0].agents()
    }

    fn cfg(&self) -> &ObsConfig {
        &self.sims[0].cfg.obs
    }
}

#[pymethods]
impl VecEnv {
    #[new]
    #[pyo3(signature = (scenario, scenario_json, sets, num_envs, method=None, planner=None, obs_size=21, view=210.0, log_floor=-30.0, rewards=(1.0, 1.0, 0.0, 0.0, -0.1, -1.0), policy_returns=false, threads=None, seed=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        scenario: Option<String>,
        scenario_json: Option<String>,
        sets: Vec<String>,
        num_envs: usize,
        method: Option<String>,
        planner: Option<String>,
        obs_size: usize,
        view: f64,
        log_floor: f32,
        rewards: (f64, f64, f64, f64, f64, f64),
        policy_returns: bool,
        threads: Option<usize>,
        seed: Option<u64>,
    ) -> PyResult<Self> {
        if num_envs == 0 {
            return Err(value_error("num_envs: give at least 1"));
        }
        let mut cfg = config(
            scenario,
            scenario_json,
            sets,
            method,
            planner,
            obs_size,
            view,
            log_floor,
            rewards,
            policy_returns,
            false,
        )?;
        let threads = threads.unwrap_or_else(|| {
            std::thread::available_parallelism()
                .map(|n| n.get())
                .unwrap_or(1)
        });
        cfg.obs.prefetch = num_envs > threads;
        let workers = Workers::new(threads).map_err(value_error)?;
        let base = seed.unwrap_or(cfg.scenario.seed);
        let sims = py
            .detach(|| {
                workers
                    .run_building((0..num_envs as u64).collect(), |i| {
                        let mut s = Sim::new(cfg.clone(), swarmsearch::seeds::world_seed(base, i))?;
                        s.batch = Some((base, i));
                        Ok(s)
                    })
                    .into_iter()
                    .collect::<Result<Vec<_>, String>>()
            })
            .map_err(value_error)?;
        Ok(Self {
            sims,
            workers,
            base,
            next_world: num_envs as u64,
            ahead: VecDeque::new(),
            pending: (0..num_envs).map(|_| None).collect(),
        }
        .building_ahead())
    }

    /// Reset every environment onto the worlds of the batch with base seed `base`: environment
    /// i flies world `first + i`; each environment that finishes a mission then takes the
    /// batch's next unflown world (`first + N`, ... in the order they finish; environments in
    /// index order within a step).
    #[pyo3(signature = (base, first=0))]
    fn reset<'py>(&mut self, py: Python<'py>, base: u64, first: u64) -> PyResult<ObsArrays<'py>> {
        let n = self.sims.len();
        self.pending.fill_with(|| None);
        self.ahead.clear();
        let sims = &mut self.sims;
        let workers = &self.workers;
        py.detach(|| {
            let tasks: Vec<_> = sims.iter_mut().enumerate().collect();
            workers
                .run_building(tasks, |(i, s)| s.reset_batch(base, first + i as u64))
                .into_iter()
                .collect::<Result<(), String>>()
        })
        .map_err(value_error)?;
        self.base = base;
        self.next_world = first + n as u64;
        self.fill_ahead();
        Ok(self.observe(py))
    }

    /// Observations of every environment: (env, agent, ...).
    fn observe<'py>(&self, py: Python<'py>) -> ObsArrays<'py> {
        let (n, a) = (self.sims.len(), self.agents());
        let cfg = *self.cfg();
        let mut b = ObsBuffers::new(py, &[n, a], &cfg);
        let (lm, ls, lk) = obs::lengths(a, &cfg);
        let (maps, state, mask) = b.slices();
        let sims = &self.sims;
        let workers = &self.workers;
        py.detach(|| {
            let tasks: Vec<_> = sims
                .iter()
                .zip(maps.chunks_mut(lm))
                .zip(state.chunks_mut(ls))
                .zip(mask.chunks_mut(lk))
                .collect();
            workers.run(tasks, |(((s, m), st), k)| s.observe(m, st, k));
        });
        b.arrays()
    }

    /// Step every environment with `actions` (env, agent). An environment whose mission ended
    /// at the last call is reset onto its next world instead (its actions ignored, rewards 0:
    /// Gymnasium's next-step autoreset). Returns `(maps, state, mask, rewards (env, agent),
    /// team_reward (env), terminated (env, agent), illegal (env, agent), ended (env),
    /// timed_out (env), was_reset (env))`.
    #[allow(clippy::type_complexity)]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        actions: PyReadonlyArrayDyn<'py, i64>,
    ) -> PyResult<(
        (
            Bound<'py, PyArrayDyn<f32>>,
            Bound<'py, PyArrayDyn<f32>>,
            Bound<'py, PyArrayDyn<i8>>,
        ),
        Bound<'py, PyArrayDyn<f32>>,
        Bound<'py, PyArrayDyn<f32>>,
        Bound<'py, PyArrayDyn<bool>>,
        Bound<'py, PyArrayDyn<bool>>,
        Bound<'py, PyArrayDyn<bool>>,
        Bound<'py, PyArrayDyn<bool>>,
        Bound<'py, PyArrayDyn<bool>>,
    )> {
        let (n, a) = (self.sims.len(), self.agents());
        let actions = actions.as_slice().map_err(|e| value_error(e.to_string()))?;
        if actions.len() != n * a {
            return Err(value_error(format!(
                "actions: {} given, {n} environments x {a} agents expected",
                actions.len()
            )));
        }
        let actions = actions.to_vec();
        let cfg = *self.cfg();
        let mut b = ObsBuffers::new(py, &[n, a], &cfg);
        let (lm, ls, lk) = obs::lengths(a, &cfg);
        let (maps, state, mask) = b.slices();
        let mut resets: Vec<Option<Pending>> = self.pending.iter_mut().map(Option::take).collect();
        let was_reset: Vec<bool> = resets.iter().map(Option::is_some).collect();
        let sims = &mut self.sims;
        let workers = &self.workers;
        let results: Result<Vec<StepResult>, String> = py.detach(|| {
            let tasks: Vec<_> = sims
                .iter_mut()
                .zip(maps.chunks_mut(lm))
                .zip(state.chunks_mut(ls))
                .zip(mask.chunks_mut(lk))
                .zip(actions.chunks(a))
                .zip(resets.iter_mut().map(Option::take))
                .collect();
            let one = |(((((s, m), st), k), act), reset): StepTask| {
                let r = match reset {
                    Some(pending) => {
                        s.install(pending.wait()?);
                        StepResult {
                            rewards: vec![0.0; a],
                            terminated: vec![false; a],
                            illegal: vec![false; a],
                            ..Default::default()
                        }
                    }
                    None => s.step(act),
                };
                s.observe(m, st, k);
                Ok(r)
            };
            workers.run(tasks, one).into_iter().collect()
        });
        let results = results.map_err(value_error)?;
        // Each ended mission's next world, in environment order: the batch's next unflown one.
        for (i, r) in results.iter().enumerate() {
            if r.ended {
                self.fill_ahead();
                let next = self.ahead.pop_front();
                debug_assert_eq!(next.as_ref().map(|p| p.index), Some(self.next_world));
                self.pending[i] = next;
                self.next_world += 1;
            }
        }
        self.fill_ahead();
        let flat = |f: &dyn Fn(&StepResult) -> Vec<bool>| -> Vec<bool> {
            results.iter().flat_map(f).collect()
        };
        let rewards: Vec<f32> = results.iter().flat_map(|r| r.rewards.clone()).collect();
        let team: Vec<f32> = results.iter().map(|r| r.team).collect();
        let terminated = flat(&|r| r.terminated.clone());
        let illegal = flat(&|r| r.illegal.clone());
        let ended: Vec<bool> = results.iter().map(|r| r.ended).collect();
        let timed_out: Vec<bool> = results.iter().map(|r| r.timed_out).collect();
        Ok((
            b.arrays(),
            array(py, &[n, a], rewards),
            array(py, &[n], team),
            array(py, &[n, a], terminated),
            array(py, &[n, a], illegal),
            array(py, &[n], ended),
            array(py, &[n], timed_out),
            array(py, &[n], was_reset),
        ))
    }

    /// Stop the threads and drop the missions: the Python class refuses every later call.
    fn close(&mut self) {
        self.ahead.clear();
        self.pending.clear();
        self.sims.clear();
        if let Ok(w) = Workers::new(1) {
            // The old workers' drop joins their threads.
            self.workers = w;
        }
    }

    /// Each environment's outcome so far: (captured, targets, coverage, steps, landed, lost),
    /// one array each.
    #[allow(clippy::type_complexity)]
    fn outcomes(&self) -> (Vec<u32>, Vec<u32>, Vec<f64>, Vec<u32>, Vec<u32>, Vec<u32>) {
        let mut out = (vec![], vec![], vec![], vec![], vec![], vec![]);
        for s in &self.sims {
            let (c, t, cov, k, l, lost) = s.outcome();
            out.0.push(c);
            out.1.push(t);
            out.2.push(cov);
            out.3.push(k);
            out.4.push(l);
            out.5.push(lost);
        }
        out
    }

    /// Each environment's progress (see `Sim::progress`), (env, 4).
    fn progress<'py>(&self, py: Python<'py>) -> Bound<'py, PyArrayDyn<f32>> {
        let v: Vec<f32> = self.sims.iter().flat_map(|s| s.progress()).collect();
        array(py, &[self.sims.len(), 4], v)
    }

    /// The built-in planner's actions (env, agent), -1 where it has none.
    fn expert<'py>(&self, py: Python<'py>) -> Bound<'py, PyArrayDyn<i64>> {
        let v: Vec<i64> = self.sims.iter().flat_map(|s| s.expert()).collect();
        array(py, &[self.sims.len(), self.agents()], v)
    }

    /// The lower and upper bound of each map channel.
    fn bounds(&self) -> (Vec<f32>, Vec<f32>) {
        bounds(&self.sims[0].cfg)
    }

    /// Number of environments.
    #[getter]
    fn num_envs(&self) -> usize {
        self.sims.len()
    }

    /// Agents per environment.
    #[getter]
    fn agents_per_env(&self) -> usize {
        self.agents()
    }

    /// Each environment's current world seed.
    fn world_seeds(&self) -> Vec<u64> {
        self.sims.iter().map(|s| s.world_seed).collect()
    }

    /// Each environment's current step.
    fn steps(&self) -> Vec<u32> {
        self.sims.iter().map(|s| s.driver.step()).collect()
    }

    /// The map of environment `i` as an RGB image.
    fn render<'py>(
        &self,
        py: Python<'py>,
        i: usize,
        px: usize,
    ) -> PyResult<Bound<'py, PyArrayDyn<u8>>> {
        let s = self.sims.get(i).ok_or_else(|| {
            value_error(format!("environment {i}: there are {}", self.sims.len()))
        })?;
        let (h, w, img) = crate::render::render(&s.driver, px);
        Ok(array(py, &[h, w, 3], img))
    }
}

/// The names of the map channels and of the own-state entries.
#[pyfunction]
pub fn layout() -> (Vec<&'static str>, Vec<&'static str>) {
    (CHANNELS.to_vec(), STATE.to_vec())
}
