//! The 8-neighbour moves of a UAV and the angles between them.

use glam::{DVec2, IVec2};
use std::f64::consts::{PI, TAU};

pub use super::geodesic::NEIGHBOURS;

/// Angle of a move from +x, radians.
#[inline]
pub fn move_angle(d: IVec2) -> f64 {
    libm::atan2(f64::from(d.y), f64::from(d.x))
}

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
