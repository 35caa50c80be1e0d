//! One SAREnv evaluation: a planner's plan on an environment, scored by SAREnv's rules, with
//! victims found on several victim seeds, the ceiling, and the rows of the results table.

use super::environment::Environment;
use super::metrics::{Scorer, Scores};
use super::path::Path;
use super::planners::Planner;
use super::published::{Published, Table};
use super::victims;

/// One planner's result on one environment.
#[derive(Debug, Clone)]
pub struct Evaluation {
    /// The dataset's name.
    pub dataset: String,
    /// The planner.
    pub planner: Planner,
    /// UAVs.
    pub n: usize,
    /// Team budget, metres.
    pub budget: f64,
    /// Scores; `victims_found_pct` is the mean over the victim seeds.
    pub scores: Scores,
    /// Victims found (%) on each victim seed.
    pub victims_by_seed: Vec<f64>,
    /// The plan.
    pub paths: Vec<Path>,
    /// The ceiling ([`ceiling`]).
    pub ceiling: f64,
}

/// Plan and score. `victim_seeds` each draw `victims` people from the heatmap.
pub fn evaluate(
    env: &Environment,
    planner: Planner,
    n: usize,
    budget: f64,
    seed: u64,
    victims: usize,
    victim_seeds: &[u64],
) -> Evaluation {
    let paths = planner.plan(env, n, budget, seed);
    let scorer = Scorer::new(env);
    let mut scores = scorer.score(&paths, &[]);
    let victims_by_seed: Vec<f64> = victim_seeds
        .iter()
        .map(|&s| {
            let people = victims::draw(env, victims, s);
            scorer.victims_found_pct(&paths, &people)
        })
        .collect();
    scores.victims_found_pct = mean(&victims_by_seed);
    Evaluation {
        dataset: env.name.clone(),
        planner,
        n,
        budget,
        scores,
        victims_by_seed,
        paths,
        ceiling: ceiling(env, n, budget),
    }
}

/// No plan scores more than the sum of the `K` most probable bins, `K = n (5 + 3 floor(b /
/// (n dx)))`: a UAV sees 5 bins where it starts and at most 3 new ones per bin length flown
/// (the data README's bound).
pub fn ceiling(env: &Environment, n: usize, budget: f64) -> f64 {
    let per = (budget / n as f64 / env.cell.0).floor() as usize;
    let k = n * (5 + 3 * per);
    let mut v = env.heatmap.data.clone();
    v.sort_unstable_by(|a, b| b.total_cmp(a));
    v.iter().take(k).sum()
}

/// Mean of a list (0 when empty).
pub fn mean(v: &[f64]) -> f64 {
    if v.is_empty() {
        0.0
    } else {
        v.iter().sum::<f64>() / v.len() as f64
    }
}

/// Half-width of a 95% interval of the mean (normal approximation; 0 below two values).
pub fn ci95(v: &[f64]) -> f64 {
    if v.len() < 2 {
        return 0.0;
    }
    let m = mean(v);
    let var = v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (v.len() - 1) as f64;
    1.96 * (var / v.len() as f64).sqrt()
}

/// A row of `sarenv.csv`, with SAREnv's column names.
#[derive(Debug, Clone, serde::Serialize)]
pub struct CsvRow {
    /// Dataset.
    #[serde(rename = "Dataset")]
    pub dataset: String,
    /// Algorithm.
    #[serde(rename = "Algorithm")]
    pub algorithm: String,
    /// Environment Type.
    #[serde(rename = "Environment Type")]
    pub env_type: String,
    /// Climate.
    #[serde(rename = "Climate")]
    pub climate: String,
    /// Environment Size.
    #[serde(rename = "Environment Size")]
    pub size: String,
    /// n_agents.
    #[serde(rename = "n_agents")]
    pub n_agents: usize,
    /// Budget (m).
    #[serde(rename = "Budget (m)")]
    pub budget: i64,
    /// Likelihood Score.
    #[serde(rename = "Likelihood Score")]
    pub likelihood: f64,
    /// Time-Discounted Score.
    #[serde(rename = "Time-Discounted Score")]
    pub time_discounted: f64,
    /// Victims Found (%).
    #[serde(rename = "Victims Found (%)")]
    pub victims_found_pct: f64,
    /// Area Covered (km²).
    #[serde(rename = "Area Covered (km²)")]
    pub area_km2: f64,
    /// Total Path Length (km).
    #[serde(rename = "Total Path Length (km)")]
    pub path_km: f64,
}

impl CsvRow {
    /// The row of an evaluation on `env`.
    pub fn of(env: &Environment, e: &Evaluation) -> Self {
        Self {
            dataset: e.dataset.clone(),
            algorithm: e.planner.name().into(),
            env_type: env.env_type.clone(),
            climate: env.climate.clone(),
            size: env.size.name().into(),
            n_agents: e.n,
            budget: e.budget.round() as i64,
            likelihood: e.scores.likelihood,
            time_discounted: e.scores.time_discounted,
            victims_found_pct: e.scores.victims_found_pct,
            area_km2: e.scores.area_km2,
            path_km: e.scores.path_km,
        }
    }
}

/// The published row for an evaluation, if the table has it.
pub fn published_for<'a>(t: &'a Table, e: &Evaluation, size: &str) -> Option<&'a Published> {
    t.get(&(
        e.dataset.clone(),
        e.planner.name().to_string(),
        size.to_string(),
    ))
}

/// `100 (ours / theirs - 1)`.
pub fn rel_pct(ours: f64, theirs: f64) -> f64 {
    if theirs == 0.0 {
        0.0
    } else {
        100.0 * (ours / theirs - 1.0)
    }
}
