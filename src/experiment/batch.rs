//! The paired Monte Carlo batch: world i is generated from a seed derived from (seed, i) alone,
//! and every method flies the same worlds with the same UAV streams.

use crate::methods::Method;
use crate::metrics::Recording;
use crate::prepared::PreparedWorld;
use crate::runner::{MissionOutput, RunSummary, run_mission};
use crate::scenario::Scenario;
use serde::{Deserialize, Serialize};
use std::sync::Arc;

/// `--shard I/N`: this process runs worlds i with i mod N == I - 1.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    /// I, 1-based.
    pub index: u32,
    /// N.
    pub count: u32,
}

impl Shard {
    /// Parse `I/N` (1 <= I <= N).
    pub fn parse(s: &str) -> Result<Self, String> {
        let (i, n) = s
            .split_once('/')
            .ok_or_else(|| format!("shard {s:?}: expected I/N, e.g. 2/8"))?;
        let index: u32 = i
            .trim()
            .parse()
            .map_err(|_| format!("shard {s:?}: I must be an integer"))?;
        let count: u32 = n
            .trim()
            .parse()
            .map_err(|_| format!("shard {s:?}: N must be an integer"))?;
        if count == 0 || index == 0 || index > count {
            return Err(format!("shard {s:?}: need 1 <= I <= N"));
        }
        Ok(Self { index, count })
    }

    /// Whether world `i` belongs to this shard.
    pub fn owns(&self, world: u32) -> bool {
        world % self.count == self.index - 1
    }
}

/// What to run.
#[derive(Clone)]
pub struct BatchSpec {
    /// The scenario (its `seed` is ignored: worlds take theirs from `seeds`).
    pub scenario: Scenario,
    /// Methods (prior x planner), in output order.
    pub methods: Vec<Method>,
    /// Worlds per base seed (with one base seed, the number of worlds).
    pub runs: u32,
    /// The base seeds, at least one, pooled into one paired batch of `runs` worlds each: world
    /// `w` is world `w % runs` of base seed `seeds[w / runs]` ([`BatchSpec::world_seed`]).
    pub seeds: Vec<u64>,
    /// This process's share of the worlds.
    pub shard: Option<Shard>,
    /// Threads (one single-threaded App per task).
    pub jobs: usize,
    /// Keep the per-step series of every run.
    pub steps: bool,
    /// Keep the full record of the example world (for `example/`): world 0, or a shard's
    /// first world, so that every shard's directory can be reported.
    pub example: bool,
}

impl BatchSpec {
    /// Worlds in the whole batch: `runs` per base seed (saturating at `u32::MAX`).
    pub fn world_count(&self) -> u32 {
        pooled_worlds(self.runs, self.seeds.len())
    }

    /// The seed of world `w` (`w` below [`BatchSpec::world_count`]).
    pub fn world_seed(&self, w: u32) -> u64 {
        crate::seeds::batch_world_seed(&self.seeds, self.runs, w)
    }

    /// The worlds this process runs, in order.
    pub fn worlds(&self) -> impl Iterator<Item = u32> + '_ {
        (0..self.world_count()).filter(|w| self.shard.is_none_or(|s| s.owns(*w)))
    }

    /// The world whose full record is kept for `example/` (the first this process runs).
    pub fn example_world(&self) -> Option<u32> {
        self.example.then(|| self.worlds().next()).flatten()
    }
}

/// Worlds of a batch of `runs` worlds for each of `seeds` base seeds (saturating at `u32::MAX`).
fn pooled_worlds(runs: u32, seeds: usize) -> u32 {
    u32::try_from(seeds).map_or(u32::MAX, |n| runs.saturating_mul(n))
}

/// One row of `runs.csv`: a world, a method, and the run's summary (without its wall time,
/// which goes to `timings.csv` so that rows are identical whatever the machine's load).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunRow {
    /// World index.
    pub world: u32,
    /// Method.
    pub method: String,
    /// The world's seed (`swarmsearch run --seed` with it reruns this world alone).
    pub world_seed: u64,
    /// Final step.
    pub steps: u32,
    /// Ended by max_steps.
    pub timed_out: bool,
    /// N_T.
    pub targets: u32,
    /// Captured.
    pub captured: u32,
    /// r_cov.
    pub coverage: f64,
    /// r_TPM.
    pub tpm_search_rate: f64,
    /// Smallest UAV-obstacle boundary distance.
    pub min_obstacle_distance: f64,
    /// Smallest UAV-UAV distance.
    pub min_uav_distance: f64,
    /// Steps with an incursion.
    pub incursions: u32,
    /// Steps with two flying UAVs closer than R_safe.
    pub separation_violations: u32,
    /// Step of the last capture (empty when nothing was captured).
    pub last_capture_step: Option<u32>,
    /// Steps of the captures in increasing order, space separated (`35 120 455`; empty when
    /// nothing was captured; empty too in a file written before the column existed).
    #[serde(default)]
    pub capture_steps: CaptureSteps,
    /// N_uav.
    pub uavs: u32,
    /// Landed.
    pub landed: u32,
    /// Lost.
    pub lost: u32,
    /// APF share.
    pub apf_share: f64,
    /// Roulette share.
    pub roulette_share: f64,
    /// Roulette-with-zero-weights share.
    pub roulette_flat_share: f64,
    /// Fallback share.
    pub fallback_share: f64,
    /// Share of moves by a built-in planner's own rule.
    pub planned_share: f64,
    /// Share of a custom planner's moves found allowed.
    pub custom_share: f64,
    /// Share of a custom planner's moves the core replaced.
    pub overridden_share: f64,
    /// Share of UAV-steps on the map's outer ring.
    pub edge_share: f64,
}

impl RunRow {
    fn new(world: u32, s: &RunSummary) -> Self {
        Self {
            world,
            method: s.method.clone(),
            world_seed: s.seed,
            steps: s.steps,
            timed_out: s.timed_out,
            targets: s.targets,
            captured: s.captured,
            coverage: s.coverage,
            tpm_search_rate: s.tpm_search_rate,
            min_obstacle_distance: s.min_obstacle_distance,
            min_uav_distance: s.min_uav_distance,
            incursions: s.incursions,
            separation_violations: s.separation_violations,
            last_capture_step: s.last_capture_step,
            capture_steps: CaptureSteps(s.capture_steps.clone()),
            uavs: s.uavs,
            landed: s.landed,
            lost: s.lost,
            apf_share: s.apf_share,
            roulette_share: s.roulette_share,
            roulette_flat_share: s.roulette_flat_share,
            fallback_share: s.fallback_share,
            planned_share: s.planned_share,
            custom_share: s.custom_share,
            overridden_share: s.overridden_share,
            edge_share: s.edge_share,
        }
    }

    /// A metric by name (the names of [`crate::experiment::aggregate::METRICS`]).
    pub fn metric(&self, name: &str) -> f64 {
        match name {
            "captured" => f64::from(self.captured),
            "coverage" => self.coverage,
            "tpm_search_rate" => self.tpm_search_rate,
            "steps" => f64::from(self.steps),
            "min_obstacle_distance" => self.min_obstacle_distance,
            "incursions" => f64::from(self.incursions),
            "separation_violations" => f64::from(self.separation_violations),
            "last_capture_step" => self.last_capture_step.map_or(f64::NAN, f64::from),
            "landed" => f64::from(self.landed),
            "lost" => f64::from(self.lost),
            _ => f64::NAN,
        }
    }
}

/// The steps of a run's captures, in increasing order: one CSV field, the steps separated by
/// spaces (`35 120 455`), empty when nothing was captured.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct CaptureSteps(pub Vec<u32>);

impl CaptureSteps {
    /// Parse the field: steps separated by whitespace, in increasing order.
    pub fn parse(s: &str) -> Result<Self, String> {
        let steps = s
            .split_whitespace()
            .map(|t| {
                t.parse::<u32>().map_err(|_| {
                    format!("capture_steps: {t:?} is not a step (a whole number >= 0)")
                })
            })
            .collect::<Result<Vec<u32>, String>>()?;
        if let Some(w) = steps.windows(2).find(|w| w[1] < w[0]) {
            return Err(format!(
                "capture_steps: {} after {}: the steps must be in increasing order",
                w[1], w[0]
            ));
        }
        Ok(Self(steps))
    }
}

impl std::fmt::Display for CaptureSteps {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        for (i, k) in self.0.iter().enumerate() {
            if i > 0 {
                f.write_str(" ")?;
            }
            write!(f, "{k}")?;
        }
        Ok(())
    }
}

impl Serialize for CaptureSteps {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_str(self)
    }
}

impl<'de> Deserialize<'de> for CaptureSteps {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let s = String::deserialize(d)?;
        Self::parse(&s).map_err(serde::de::Error::custom)
    }
}

/// One finished run with what the outputs need beyond its row.
pub struct RunResult {
    /// The row.
    pub row: RunRow,
    /// Wall time, ms.
    pub wall_ms: f64,
    /// The full output, when kept (the example world, or every run with `steps`).
    pub output: Option<MissionOutput>,
    /// The prepared world, for the example world's `example/`.
    pub prepared: Option<Arc<PreparedWorld>>,
    /// The method's initial map, for the example world's `example/` (held through the mission
    /// so that it is not computed again to be written; `None` on maps above 4 M cells).
    pub prior: Option<Arc<Vec<f32>>>,
}

/// A batch could not run.
#[derive(Debug, thiserror::Error)]
pub enum BatchError {
    /// World generation failed.
    #[error("world {world} (seed {seed}): {source}")]
    Generate {
        /// World index.
        world: u32,
        /// Its seed.
        seed: u64,
        /// Why.
        source: Box<crate::prepared::SetupError>,
    },
    /// Thread pool.
    #[error("cannot start {0} worker threads")]
    Pool(usize),
    /// A finished run could not be written.
    #[error(transparent)]
    Output(crate::output::OutputError),
}

/// Receives completed runs (in completion order) for progress display.
pub trait Progress: Sync {
    /// A run finished.
    fn done(&self, row: &RunRow);
}

impl Progress for () {
    fn done(&self, _: &RunRow) {}
}

/// Receives each finished run as soon as it completes (from worker threads), e.g. to write it
/// to disk so that an interrupted batch can be resumed. An error stops the batch.
pub trait Sink: Sync {
    /// A run finished; `result.output` holds its full record when the spec keeps it.
    fn finished(&self, result: &RunResult) -> Result<(), crate::output::OutputError>;
    /// Whether the sink has kept what it needs of each run's full output, so that the batch
    /// can drop it at once instead of returning it.
    fn consumes(&self) -> bool {
        false
    }
}

impl Sink for () {
    fn finished(&self, _: &RunResult) -> Result<(), crate::output::OutputError> {
        Ok(())
    }
}

/// Run the batch (this shard's worlds) in parallel; results sorted by (world, method order).
pub fn run_batch(spec: &BatchSpec, progress: &dyn Progress) -> Result<Vec<RunResult>, BatchError> {
    run_batch_with(spec, progress, &|_, _| false, &())
}

/// [`run_batch`], skipping the (world, method) pairs for which `skip` is true and handing each
/// finished run to `sink` as it completes. Returns the runs it made, sorted by (world, method
/// order); with a sink that keeps outputs, callers may drop them from the results.
pub fn run_batch_with(
    spec: &BatchSpec,
    progress: &dyn Progress,
    skip: &(dyn Fn(u32, &str) -> bool + Sync),
    sink: &dyn Sink,
) -> Result<Vec<RunResult>, BatchError> {
    use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
    let stop = AtomicBool::new(false);
    // One task per (world, method), so that the last tasks of a batch are single missions and
    // a batch of few worlds still fills many cores. The world is prepared by the first of its
    // tasks to need it and dropped when the last one is done (`left` counts them down), so
    // memory stays at about one world per thread.
    struct WorldSlot {
        index: u32,
        seed: u64,
        /// None until prepared, and again once its last task is done.
        prepared: std::sync::Mutex<Option<Arc<PreparedWorld>>>,
        left: AtomicUsize,
    }
    let example = spec.example_world();
    let worlds: Vec<WorldSlot> = spec
        .worlds()
        .map(|w| WorldSlot {
            index: w,
            seed: spec.world_seed(w),
            prepared: std::sync::Mutex::new(None),
            left: AtomicUsize::new(spec.methods.iter().filter(|m| !skip(w, m.name())).count()),
        })
        .filter(|w| w.left.load(Ordering::Relaxed) > 0)
        .collect();
    // The tasks in (world, method) order, with each one's world position and method rank.
    type Task<'a> = (&'a WorldSlot, &'a Method);
    let (tasks, keys): (Vec<Task>, Vec<(usize, usize)>) = worlds
        .iter()
        .enumerate()
        .flat_map(|(p, w)| {
            spec.methods
                .iter()
                .enumerate()
                .filter(|(_, m)| !skip(w.index, m.name()))
                .map(move |(r, m)| ((w, m), (p, r)))
        })
        .unzip();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(spec.jobs.max(1))
        .build()
        .map_err(|_| BatchError::Pool(spec.jobs))?;
    let run_task = |&(world, method): &Task| {
        let w = world.index;
        let slot = || world.prepared.lock().unwrap_or_else(|e| e.into_inner());
        // The world's last task releases it (runs still holding an Arc keep theirs).
        let done = || {
            if world.left.fetch_sub(1, Ordering::AcqRel) == 1 {
                slot().take();
            }
        };
        if stop.load(Ordering::Relaxed) {
            done();
            return Ok(None);
        }
        let prepared = {
            let mut held = slot();
            match &*held {
                Some(p) => Ok(p.clone()),
                // Prepared under the lock: a second task of this world waits for it.
                None => PreparedWorld::with_prior(&spec.scenario, world.seed, method.prior())
                    .inspect(|p| {
                        *held = Some(p.clone());
                    }),
            }
        };
        let prepared = match prepared {
            Ok(p) => p,
            Err(source) => {
                done();
                return Err(BatchError::Generate {
                    world: w,
                    seed: world.seed,
                    source: Box::new(source),
                });
            }
        };
        let is_example = example == Some(w);
        let keep = spec.steps || is_example;
        let recording = Recording {
            steps: keep,
            tracks: is_example,
            search_rate_each_step: keep,
        };
        // Held where a run writes its prior (`output::PRIOR_CELLS`): above, two copies would be
        // too many; it is computed again to be written.
        let written = crate::output::writes_prior(prepared.world.width, prepared.world.height);
        let prior = (is_example && written).then(|| prepared.prior(method.prior()));
        let out = run_mission(&prepared, method, recording);
        let row = RunRow::new(w, &out.summary);
        let result = RunResult {
            row,
            wall_ms: out.summary.wall_ms,
            output: keep.then_some(out),
            prepared: is_example.then(|| prepared.clone()),
            prior,
        };
        done();
        if let Err(e) = sink.finished(&result) {
            stop.store(true, Ordering::Relaxed);
            return Err(BatchError::Output(e));
        }
        progress.done(&result.row);
        Ok(Some(if sink.consumes() {
            RunResult {
                output: None,
                prepared: None,
                prior: None,
                ..result
            }
        } else {
            result
        }))
    };
    // Each thread takes the next task in `order` from a shared counter until none is left, so
    // a thread that finishes early takes more and the batch ends within about one mission of
    // balance, whatever the runs cost (the recorded example world costs twice another; split
    // in fixed halves, the other thread idled 0.1-0.2 s of a 1.8 s batch). The order takes the
    // worlds `jobs` at a time, each group's tasks method by method: the tasks running at once
    // are of different worlds, and a world's later tasks start after its first has prepared it.
    let jobs = spec.jobs.max(1);
    let mut order: Vec<usize> = (0..tasks.len()).collect();
    order.sort_by_key(|&t| {
        let (world, rank) = keys[t];
        (world / jobs, rank, world)
    });
    let next = AtomicUsize::new(0);
    type TaskResult = Result<Option<RunResult>, BatchError>;
    let results: Vec<std::sync::Mutex<Option<TaskResult>>> =
        tasks.iter().map(|_| std::sync::Mutex::new(None)).collect();
    pool.broadcast(|_| {
        loop {
            let i = next.fetch_add(1, Ordering::Relaxed);
            let Some(&t) = order.get(i) else { break };
            let r = run_task(&tasks[t]);
            *results[t].lock().unwrap_or_else(|e| e.into_inner()) = Some(r);
        }
    });
    let mut all = Vec::new();
    for r in results {
        let r = r.into_inner().unwrap_or_else(|e| e.into_inner());
        all.extend(r.expect("every task ran")?);
    }
    Ok(all)
}
