//! The artificial potential field, eqs. (10)-(12) (MODEL.md section 5).

use crate::world::Obstacle;
use glam::DVec2;

/// |F| at or below this counts as "no APF information" (no force acts: eq. 13 does not
/// decide).
pub const FORCE_EPS: f64 = 1e-12;

/// Magnitude of a repulsion at boundary distance `d` (eq. 10's law):
/// clamp((R_safe / d)^2, (R_safe / R_rep)^2, 1) for d <= R_rep, else 0. Inside (d <= 0): 1.
#[inline]
pub fn repulsion_magnitude(d: f64, r_safe: f64, r_rep: f64) -> f64 {
    if d > r_rep {
        0.0
    } else if d <= 0.0 {
        1.0
    } else {
        (r_safe / d).powi(2).clamp((r_safe / r_rep).powi(2), 1.0)
    }
}

/// Magnitude of a target attraction at distance `d` (section 4.2.1):
/// clamp((R_atk / d)^2, (R_atk / R_uav)^2, 1) for d <= R_uav, else 0.
#[inline]
pub fn attraction_magnitude(d: f64, r_atk: f64, r_uav: f64) -> f64 {
    if d > r_uav {
        0.0
    } else if d <= 0.0 {
        1.0
    } else {
        (r_atk / d).powi(2).clamp((r_atk / r_uav).powi(2), 1.0)
    }
}

/// The inputs of one UAV's force.
pub struct ForceInput<'a> {
    /// The UAV's position.
    pub pos: DVec2,
    /// R_safe.
    pub r_safe: f64,
    /// R_rep.
    pub r_rep: f64,
    /// R_atk.
    pub r_atk: f64,
    /// R_uav.
    pub r_uav: f64,
    /// No-fly zones.
    pub obstacles: &'a [Obstacle],
    /// Other flying UAVs.
    pub others: &'a [DVec2],
    /// Uncaptured targets (attract only within R_uav).
    pub targets: &'a [DVec2],
    /// Map edges repel, for a `width x height` map (Searching UAVs, MODEL.md section 5).
    pub edges: Option<(f64, f64)>,
    /// Unit return attraction, for a Returning UAV.
    pub home: Option<DVec2>,
}

/// Eq. (10): the sum of obstacle, UAV and (optionally) edge repulsions.
pub fn repulsion(f: &ForceInput) -> DVec2 {
    let mut sum = DVec2::ZERO;
    for o in f.obstacles {
        if o.certainly_beyond(f.pos, f.r_rep) {
            continue; // beyond R_rep: no repulsion
        }
        let d = o.boundary_distance(f.pos);
        let m = repulsion_magnitude(d, f.r_safe, f.r_rep);
        if m > 0.0 {
            sum += (f.pos - o.centre).normalize_or_zero() * m;
        }
    }
    for u in f.others {
        let m = repulsion_magnitude(f.pos.distance(*u), f.r_safe, f.r_rep);
        if m > 0.0 {
            sum += (f.pos - *u).normalize_or_zero() * m;
        }
    }
    if let Some((w, h)) = f.edges {
        let walls = [
            (f.pos.x, DVec2::X),
            (w - f.pos.x, DVec2::NEG_X),
            (f.pos.y, DVec2::Y),
            (h - f.pos.y, DVec2::NEG_Y),
        ];
        for (d, inward) in walls {
            sum += inward * repulsion_magnitude(d, f.r_safe, f.r_rep);
        }
    }
    sum
}

/// Eq. (11): the attraction of largest magnitude among the targets within R_uav and the unit
/// return attraction (which wins ties).
pub fn attraction(f: &ForceInput) -> DVec2 {
    let mut best = f.home.map(|h| (1.0, h)).unwrap_or((0.0, DVec2::ZERO));
    for t in f.targets {
        let d = f.pos.distance(*t);
        let m = attraction_magnitude(d, f.r_atk, f.r_uav);
        if m > best.0 {
            best = (m, (*t - f.pos).normalize_or_zero() * m);
        }
    }
    best.1
}

/// Eq. (12): F = F_rep + F_att.
pub fn total_force(f: &ForceInput) -> DVec2 {
    repulsion(f) + attraction(f)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};

    #[test]
    fn skipping_obstacles_beyond_r_rep_leaves_the_repulsion_bit_for_bit() {
        let mut rng = rand_pcg::Pcg64::seed_from_u64(5);
        let mut pushed = 0;
        for case in 0..2000 {
            let obstacles: Vec<Obstacle> = (0..20)
                .map(|_| Obstacle {
                    centre: DVec2::new(rng.random_range(0.0..300.0), rng.random_range(0.0..300.0)),
                    radius: rng.random_range(1.0..50.0),
                })
                .collect();
            let pos = DVec2::new(rng.random_range(0.0..300.0), rng.random_range(0.0..300.0));
            let f = ForceInput {
                pos,
                r_safe: 4.0,
                r_rep: 10.0,
                r_atk: 5.0,
                r_uav: 50.0,
                obstacles: &obstacles,
                others: &[],
                targets: &[],
                edges: None,
                home: None,
            };
            // Eq. (10) over every obstacle, none skipped.
            let mut want = DVec2::ZERO;
            for o in &obstacles {
                let m = repulsion_magnitude(o.boundary_distance(pos), 4.0, 10.0);
                if m > 0.0 {
                    want += (pos - o.centre).normalize_or_zero() * m;
                }
            }
            let got = repulsion(&f);
            pushed += usize::from(want != DVec2::ZERO);
            assert_eq!(
                (got.x.to_bits(), got.y.to_bits()),
                (want.x.to_bits(), want.y.to_bits()),
                "case {case}"
            );
        }
        assert!(
            pushed > 100,
            "some positions must be within R_rep ({pushed})"
        );
    }
}
