//! The information-gain look-ahead that `greedy` flies and `tour` falls back on once it has no
//! target left: the first move of the sequence of `planners.horizon` moves (each within the turn
//! limit of the one before) whose sensor crescents newly bring the most probability mass into
//! the disc.

use crate::maps::{Crescents, ProbabilityMap};
use crate::planning::moves::{NEIGHBOURS, angle_between, move_angle, on_map};
use crate::scenario::Params;
use glam::IVec2;

/// ln(e^a + e^b), exact far from 0 on either side.
fn log_add(a: f64, b: f64) -> f64 {
    let (hi, lo) = if a >= b { (a, b) } else { (b, a) };
    if lo == f64::NEG_INFINITY {
        hi
    } else {
        hi + libm::log1p(libm::exp(lo - hi))
    }
}

/// The moves within the turn limit `phi_max` of a UAV heading `heading`, in neighbour order.
fn turns(heading: f64, phi_max: f64) -> impl Iterator<Item = (usize, IVec2)> {
    NEIGHBOURS
        .iter()
        .copied()
        .enumerate()
        .filter(move |(_, d)| {
            angle_between(move_angle(*d), heading)
                <= phi_max + crate::planning::constraints::ANGLE_EPS
        })
}

/// ln of the mass the best sequence of `depth` moves from `cell` (heading `heading`) newly
/// brings into the sensor disc.
fn best_tail(
    prob: &ProbabilityMap,
    cr: &Crescents,
    p: &Params,
    cell: IVec2,
    heading: f64,
    depth: u32,
) -> f64 {
    if depth == 0 {
        return f64::NEG_INFINITY;
    }
    let mut best = f64::NEG_INFINITY;
    for (dir, d) in turns(heading, p.phi_max) {
        let next = cell + d;
        if !on_map(next, p.width, p.height) {
            continue;
        }
        let here = cr.log_mass_approx(prob, dir, cell);
        let v = log_add(here, best_tail(prob, cr, p, next, move_angle(d), depth - 1));
        best = best.max(v);
    }
    best
}

/// The allowed move whose look-ahead of `horizon` moves gains the most probability mass; ties
/// go to the earlier option (neighbour order).
pub fn best_move(
    prob: &ProbabilityMap,
    cr: &Crescents,
    p: &Params,
    cell: IVec2,
    options: &[IVec2],
    horizon: u32,
) -> IVec2 {
    let mut best = (f64::NEG_INFINITY, options[0]);
    for &d in options {
        let dir = NEIGHBOURS.iter().position(|n| *n == d).unwrap_or(0);
        let here = cr.log_mass_approx(prob, dir, cell);
        let v = log_add(
            here,
            best_tail(
                prob,
                cr,
                p,
                cell + d,
                move_angle(d),
                horizon.saturating_sub(1),
            ),
        );
        if v > best.0 {
            best = (v, d);
        }
    }
    best.1
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::Scenario;

    #[test]
    fn the_look_ahead_turns_towards_the_mass() {
        let p = Params::from_scenario(&Scenario::default());
        let (w, h) = (200u32, 200u32);
        let p = Params {
            width: w,
            height: h,
            ..p
        };
        // A blob of probability north-east of (100, 100), at the edge of the sensor disc,
        // nothing elsewhere.
        let mut log_p = vec![-1000.0f32; (w * h) as usize];
        for y in 132..140 {
            for x in 132..140 {
                log_p[crate::maps::cell_index(w, x, y)] = -2.0;
            }
        }
        let prob = ProbabilityMap::new(w, h, log_p);
        let cr = Crescents::new(p.r_uav);
        let here = IVec2::new(100, 100);
        // Heading north: north-west, north and north-east are allowed (listed in both orders
        // below, so no tie decides it).
        let options = [IVec2::new(-1, 1), IVec2::new(0, 1), IVec2::new(1, 1)];
        for horizon in 1..=3 {
            assert_eq!(
                best_move(&prob, &cr, &p, here, &options, horizon),
                IVec2::new(1, 1),
                "horizon {horizon}"
            );
        }
        // With the blob to the north-west instead, it turns the other way.
        let mut log_p = vec![-1000.0f32; (w * h) as usize];
        for y in 132..140 {
            for x in 61..69 {
                log_p[crate::maps::cell_index(w, x, y)] = -2.0;
            }
        }
        let prob = ProbabilityMap::new(w, h, log_p);
        let flipped = [IVec2::new(1, 1), IVec2::new(0, 1), IVec2::new(-1, 1)];
        for horizon in 1..=3 {
            assert_eq!(
                best_move(&prob, &cr, &p, here, &flipped, horizon),
                IVec2::new(-1, 1),
                "horizon {horizon}"
            );
        }
    }

    #[test]
    fn log_add_is_exact_far_apart() {
        assert_eq!(log_add(-1000.0, f64::NEG_INFINITY), -1000.0);
        assert!((log_add(0.0, 0.0) - std::f64::consts::LN_2).abs() < 1e-15);
        assert!(
            (log_add(-5000.0, -5001.0) - (-5000.0 + libm::log1p(libm::exp(-1.0)))).abs() < 1e-9
        );
    }
}
