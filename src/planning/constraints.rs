//! The candidate set S_op of eq. (2) and its fallbacks (MODEL.md section 2).
//!
//! A move is allowed when it is a neighbour offset within phi_max of the heading (S_p), ends on
//! the map, R_safe from every obstacle boundary (S_o) and from every other flying UAV (S_u), and
//! (with the world's [`ViableSet`]) ends in a state from which the UAV can fly on for ever under
//! S_p, the map and S_o: a UAV is never led into a cell that leaves it no allowed move.

use super::moves::{NEIGHBOURS, angle_between, centre, move_angle, on_map};
use super::viable::ViableSet;
use crate::world::Obstacle;
use glam::{DVec2, IVec2};

/// Tolerance on angle comparisons (moves are at multiples of 45 degrees).
pub const ANGLE_EPS: f64 = 1e-9;

/// Cells beyond R_safe that the candidate sets keep from other UAVs when they can (see
/// [`candidate_set`]): one step of two UAVs flying straight at each other.
pub const SEPARATION_BUFFER: f64 = 2.0 * std::f64::consts::SQRT_2;

/// What the constraints leave a UAV.
#[derive(Debug, Clone, PartialEq)]
pub enum CandidateSet {
    /// S_op: the moves satisfying every constraint, in neighbour order.
    Options(Vec<IVec2>),
    /// No move satisfies them all: the one forced move (MODEL.md's fallback).
    Fallback(IVec2),
}

/// The world as the constraints see it.
pub struct ConstraintInput<'a> {
    /// Lx.
    pub width: u32,
    /// Ly.
    pub height: u32,
    /// phi_max.
    pub phi_max: f64,
    /// R_safe.
    pub r_safe: f64,
    /// No-fly zones.
    pub obstacles: &'a [Obstacle],
    /// Positions of the other flying UAVs.
    pub others: &'a [DVec2],
    /// Whether S_o and S_u are hard constraints.
    pub hard: bool,
    /// The viability kernel of S_p, the map and S_o (with hard constraints).
    pub viable: Option<&'a ViableSet>,
    /// Whether the UAV is Returning: its kernel ends in the cells it lands in.
    pub returning: bool,
}

/// Whether the move `d` from `cell` (heading `heading`) is in S_op: a neighbour offset within
/// phi_max of the heading, on the map and, with hard constraints, into the viability kernel
/// (or R_safe from every obstacle without one) and R_safe from every other flying UAV.
pub fn allowed(cell: IVec2, heading: f64, d: IVec2, c: &ConstraintInput) -> bool {
    NEIGHBOURS.contains(&d)
        && angle_between(move_angle(d), heading) <= c.phi_max + ANGLE_EPS
        && on_map(cell + d, c.width, c.height)
        && safe(cell, d, c)
}

/// S_o (or the kernel) and S_u for a move already within S_p and on the map.
fn safe(cell: IVec2, d: IVec2, c: &ConstraintInput) -> bool {
    if !c.hard {
        return true;
    }
    let p = centre(cell + d);
    let static_ok = match c.viable {
        Some(v) => v.allows(cell, d, c.returning),
        None => clear_of(c.obstacles, p, c.r_safe),
    };
    static_ok && c.others.iter().all(|o| o.distance(p) >= c.r_safe)
}

/// Smallest distance from `p` to an obstacle boundary (infinite with none): the fold of
/// `f64::min` over every obstacle's distance, in order. An obstacle certainly farther than the
/// smallest so far is skipped: its distance would leave the minimum as it is.
pub fn clearance(obstacles: &[Obstacle], p: DVec2) -> f64 {
    let mut best = f64::INFINITY;
    for o in obstacles {
        if !o.certainly_beyond(p, best) {
            best = best.min(o.boundary_distance(p));
        }
    }
    best
}

/// Whether `clearance(obstacles, p) >= margin` (S_o of eq. 2), computing only the distances of
/// the obstacles that could be within `margin`: the others cannot bring the minimum below it.
pub fn clear_of(obstacles: &[Obstacle], p: DVec2, margin: f64) -> bool {
    obstacles
        .iter()
        .filter(|o| !o.certainly_beyond(p, margin))
        .map(|o| o.boundary_distance(p))
        .fold(f64::INFINITY, f64::min)
        >= margin
}

/// S_op for a UAV at `cell` heading `heading` (eq. 2): within phi_max of the heading (S_p), on the
/// map, at least R_safe from every obstacle boundary (S_o) and every other flying UAV (S_u), and
/// into the viability kernel ([`allowed`]).
///
/// When no move satisfies them all (another UAV is too close): among the moves into the kernel,
/// the one farthest from the nearest UAV; without one (a UAV outside the kernel, or no kernel),
/// the on-map move within phi_max of largest clearance (and, when the obstacles leave R_safe but
/// another UAV does not, the one farthest from the nearest UAV), or, when none is within phi_max
/// (at a wall), the on-map move of smallest turn.
pub fn candidate_set(cell: IVec2, heading: f64, c: &ConstraintInput) -> CandidateSet {
    let turn = |d: IVec2| angle_between(move_angle(d), heading);
    let in_p: Vec<IVec2> = NEIGHBOURS
        .iter()
        .copied()
        .filter(|&d| turn(d) <= c.phi_max + ANGLE_EPS && on_map(cell + d, c.width, c.height))
        .collect();
    let options: Vec<IVec2> = in_p.iter().copied().filter(|&d| safe(cell, d, c)).collect();
    if !options.is_empty() {
        // With the kernel, the moves that also keep SEPARATION_BUFFER more than R_safe from
        // every other UAV come first when there are any: two fixed-wing UAVs closing at up to
        // 2 sqrt 2 cells a step need that much room to turn apart before S_u leaves them no
        // move (the core still accepts any move of `allowed`).
        if c.hard && c.viable.is_some() && !c.others.is_empty() {
            let roomy: Vec<IVec2> = options
                .iter()
                .copied()
                .filter(|&d| {
                    let p = centre(cell + d);
                    c.others
                        .iter()
                        .all(|o| o.distance(p) >= c.r_safe + SEPARATION_BUFFER)
                })
                .collect();
            if !roomy.is_empty() {
                return CandidateSet::Options(roomy);
            }
        }
        return CandidateSet::Options(options);
    }
    if !in_p.is_empty() {
        // Largest obstacle clearance up to R_safe; among moves that clear the obstacles by
        // R_safe (the trap is another UAV), the largest distance to the nearest other UAV up to
        // R_safe; then the largest clearance, the smallest turn, neighbour order. Without a UAV
        // within R_safe this is the largest clearance, as eq. (2)'s fallback always was.
        // (`max_by` would keep the last of equals: a fold keeps the first.)
        // With a kernel, a move into it comes first: it keeps S_o for good.
        let key = |d: IVec2| {
            let p = centre(cell + d);
            let clear = clearance(c.obstacles, p);
            let apart = c
                .others
                .iter()
                .map(|o| o.distance(p))
                .fold(f64::INFINITY, f64::min);
            let kernel = c.viable.is_some_and(|v| v.allows(cell, d, c.returning));
            [
                f64::from(u8::from(kernel)),
                clear.min(c.r_safe),
                apart.min(c.r_safe),
                clear,
                -turn(d),
            ]
        };
        let best = in_p[1..].iter().copied().fold(in_p[0], |best, d| {
            let (kb, kd) = (key(best), key(d));
            let order = kd
                .iter()
                .zip(&kb)
                .fold(std::cmp::Ordering::Equal, |o, (x, y)| {
                    o.then(x.total_cmp(y))
                });
            if order.is_gt() { d } else { best }
        });
        return CandidateSet::Fallback(best);
    }
    // No on-map move within the turn limit: the on-map move of smallest turn. Validation keeps
    // maps at least 8 x 8, so there is one; were there none, the UAV would not move.
    let best = NEIGHBOURS
        .iter()
        .copied()
        .filter(|&d| on_map(cell + d, c.width, c.height))
        .min_by(|a, b| turn(*a).total_cmp(&turn(*b)))
        .unwrap_or(IVec2::ZERO);
    CandidateSet::Fallback(best)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};

    fn plain_clearance(obstacles: &[Obstacle], p: DVec2) -> f64 {
        obstacles
            .iter()
            .map(|o| o.boundary_distance(p))
            .fold(f64::INFINITY, f64::min)
    }

    #[test]
    fn skipping_far_obstacles_changes_no_clearance_and_no_s_o_answer() {
        let mut rng = rand_pcg::Pcg64::seed_from_u64(11);
        let mut skipped = 0;
        for case in 0..2000 {
            let n = rng.random_range(0..40);
            let obstacles: Vec<Obstacle> = (0..n)
                .map(|_| Obstacle {
                    centre: DVec2::new(
                        rng.random_range(0.0..1000.0),
                        rng.random_range(0.0..1000.0),
                    ),
                    radius: rng.random_range(1.0..60.0),
                })
                .collect();
            // Points anywhere, and points just either side of some obstacle's R_safe ring.
            let p = if n > 0 && case % 2 == 0 {
                let o = obstacles[rng.random_range(0..n)];
                let a = rng.random_range(0.0..std::f64::consts::TAU);
                let r = o.radius + 4.0 + rng.random_range(-1e-9..1e-9);
                o.centre + DVec2::new(a.cos(), a.sin()) * r
            } else {
                DVec2::new(
                    rng.random_range(-50.0..1050.0),
                    rng.random_range(-50.0..1050.0),
                )
            };
            let want = plain_clearance(&obstacles, p);
            assert_eq!(
                clearance(&obstacles, p).to_bits(),
                want.to_bits(),
                "case {case}"
            );
            for margin in [0.0, 4.0, 10.0, 50.0] {
                assert_eq!(
                    clear_of(&obstacles, p, margin),
                    want >= margin,
                    "case {case}"
                );
            }
            skipped += obstacles
                .iter()
                .filter(|o| o.certainly_beyond(p, 4.0))
                .count();
        }
        assert!(
            skipped > 10_000,
            "the test must exercise the skip ({skipped})"
        );
        // A NaN distance is ignored by the minimum, as before.
        let nan = [Obstacle {
            centre: DVec2::new(f64::NAN, 5.0),
            radius: 3.0,
        }];
        let p = DVec2::new(1.0, 1.0);
        assert_eq!(
            clearance(&nan, p).to_bits(),
            plain_clearance(&nan, p).to_bits()
        );
        assert!(clear_of(&nan, p, 4.0));
    }
}
