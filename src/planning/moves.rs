//! The 8-neighbour moves of a UAV and the angles between them.

use glam::{DVec2, IVec2};
use std::f64::consts::{PI, TAU};

pub use super::geodesic::NEIGHBOURS;

/// Angle of a move from +x, radians.
#[inline]
pub fn move_angle(d: IVec2) -> f64 {
    // The eight moves' angles are libm's atan2 of them, read from a table (a unit test checks
    // every entry's bits); any other vector goes to atan2.
    match (d.x, d.y) {
        (-1..=1, -1..=1) => MOVE_ANGLES[((d.y + 1) * 3 + d.x + 1) as usize],
        _ => libm::atan2(f64::from(d.y), f64::from(d.x)),
    }
}

/// libm::atan2(y, x) for x, y in {-1, 0, 1}, indexed (y + 1) * 3 + x + 1.
const MOVE_ANGLES: [f64; 9] = [
    -3.0 * std::f64::consts::FRAC_PI_4,
    -std::f64::consts::FRAC_PI_2,
    -std::f64::consts::FRAC_PI_4,
    PI,
    0.0,
    0.0,
    3.0 * std::f64::consts::FRAC_PI_4,
    std::f64::consts::FRAC_PI_2,
    std::f64::consts::FRAC_PI_4,
];

/// Length of a move: 1 or sqrt 2 (Table 1's speed [1, sqrt 2]).
#[inline]
pub fn move_length(d: IVec2) -> f64 {
    if d.x != 0 && d.y != 0 {
        std::f64::consts::SQRT_2
    } else {
        1.0
    }
}

/// The unsigned angle between two directions, in [0, pi].
#[inline]
pub fn angle_between(a: f64, b: f64) -> f64 {
    let d = (a - b).rem_euclid(TAU);
    if d > PI { TAU - d } else { d }
}

/// The angle between a move and a vector, in [0, pi] (eq. 13's phi).
#[inline]
pub fn angle_to(d: IVec2, v: DVec2) -> f64 {
    angle_between(move_angle(d), libm::atan2(v.y, v.x))
}

/// The centre of cell `c`.
#[inline]
pub fn centre(c: IVec2) -> DVec2 {
    DVec2::new(f64::from(c.x) + 0.5, f64::from(c.y) + 0.5)
}

/// Whether cell `c` lies on a `width x height` map.
#[inline]
pub fn on_map(c: IVec2, width: u32, height: u32) -> bool {
    c.x >= 0 && c.y >= 0 && (c.x as u32) < width && (c.y as u32) < height
}

/// The airport (index) within `land_radius` of cell `c`'s centre, if any: where a Returning UAV
/// lands (MODEL.md section 2). The first in index order when several are.
pub fn landing_airport(airports: &[DVec2], land_radius: f64, c: IVec2) -> Option<usize> {
    let here = centre(c);
    airports
        .iter()
        .position(|a| a.distance(here) <= land_radius)
}

#[cfg(test)]
mod angle_table_tests {
    use super::*;

    #[test]
    fn the_move_angle_table_is_libms_atan2_bit_for_bit() {
        for y in -1..=1 {
            for x in -1..=1 {
                let want = libm::atan2(f64::from(y), f64::from(x));
                let got = move_angle(IVec2::new(x, y));
                assert_eq!(got.to_bits(), want.to_bits(), "({x}, {y})");
            }
        }
        let far = IVec2::new(3, -7);
        assert_eq!(move_angle(far), libm::atan2(-7.0, 3.0));
    }
}
