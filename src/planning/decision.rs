//! The APF/ACO decision, eqs. (13)-(14) (MODEL.md section 6).

use super::constraints::ANGLE_EPS;
use super::moves::{angle_between, angle_to, move_angle};
use glam::{DVec2, IVec2};
use serde::{Deserialize, Serialize};

/// Which rule chose a move: a label the planner sets and the core counts in the decision
/// shares. It never decides whether a move is checked: the core checks every move.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum DecisionKind {
    /// Eq. (13): |F| > 0, the candidate nearest the force.
    Apf,
    /// Eq. (14): the roulette over P^alpha Aco^beta.
    Roulette,
    /// The roulette found every weight 0 (linear densities that underflowed): straight on.
    RouletteFlat,
    /// No candidate satisfied the constraints: MODEL.md's fallback move.
    Fallback,
    /// A built-in planner's own rule (a lawnmower lane, a tour leg, a greedy sequence, a random
    /// pick), drawn from the allowed moves.
    Planned,
    /// A planner of your own chose it, and the core found it allowed.
    #[default]
    Custom,
    /// The move set (by any planner or host system) was missing, not a neighbour offset, or one
    /// eq. (2) forbids: the core replaced it. Only the core sets this kind.
    Overridden,
}

impl DecisionKind {
    /// Every kind, in the order of [`crate::metrics::Recorder::decisions`].
    pub const ALL: [DecisionKind; 7] = [
        Self::Apf,
        Self::Roulette,
        Self::RouletteFlat,
        Self::Fallback,
        Self::Planned,
        Self::Custom,
        Self::Overridden,
    ];

    /// Its index in [`Self::ALL`].
    pub fn index(self) -> usize {
        self as usize
    }
}

/// Eq. (13): the option with the smallest angle to `force`; ties go to the option nearest the
/// heading, then to neighbour order.
pub fn apf_choice(options: &[IVec2], force: DVec2, heading: f64) -> IVec2 {
    let mut best = options[0];
    let mut key = (
        angle_to(best, force),
        angle_between(move_angle(best), heading),
    );
    for &d in &options[1..] {
        let k = (angle_to(d, force), angle_between(move_angle(d), heading));
        if k.0 < key.0 - ANGLE_EPS || (k.0 <= key.0 + ANGLE_EPS && k.1 < key.1 - ANGLE_EPS) {
            best = d;
            key = k;
        }
    }
    best
}

/// Eq. (14) as a softmax: pick index j with probability exp(w_j) / sum exp(w), where
/// w_j = alpha ln P(c_j) + beta ln Aco(c_j), using the uniform draw `u` in [0, 1).
/// Returns `None` when every weight is -inf (every P underflowed to 0).
pub fn roulette_pick(log_w: &[f64], u: f64) -> Option<usize> {
    let max = log_w.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    if max == f64::NEG_INFINITY || max.is_nan() {
        return None;
    }
    let mut probs = [0.0f64; 8];
    let mut total = 0.0;
    for (p, &w) in probs.iter_mut().zip(log_w) {
        *p = libm::exp(w - max);
        total += *p;
    }
    let target = u * total;
    let mut acc = 0.0;
    for (j, p) in probs.iter().take(log_w.len()).enumerate() {
        acc += p;
        if target < acc {
            return Some(j);
        }
    }
    // Rounding can leave `target` a hair above the last cumulative sum.
    (0..log_w.len()).rev().find(|&j| probs[j] > 0.0)
}

/// The option of smallest turn (used when the roulette has nothing to compare).
pub fn straightest(options: &[IVec2], heading: f64) -> IVec2 {
    let mut best = options[0];
    for &d in &options[1..] {
        if angle_between(move_angle(d), heading)
            < angle_between(move_angle(best), heading) - ANGLE_EPS
        {
            best = d;
        }
    }
    best
}

/// The cell whose P and Aco score a move: `lookahead` cells along it, clamped to the map
/// (lookahead 1 is the paper's rule: the neighbour itself).
pub fn scored_cell(cell: IVec2, d: IVec2, lookahead: u32, width: u32, height: u32) -> IVec2 {
    let c = cell + d * lookahead as i32;
    IVec2::new(
        c.x.clamp(0, width as i32 - 1),
        c.y.clamp(0, height as i32 - 1),
    )
}
