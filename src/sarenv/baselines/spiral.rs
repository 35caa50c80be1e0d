//! Spiral: one Archimedean spiral `r = a theta` from the centre out to the disc's radius, its
//! loops one footprint diameter apart, cut into `n` pieces.

use super::{POINT_SPACING_M, pass_width};
use crate::sarenv::path::{Path, linspace, split_equal, trim};

/// The Spiral baseline's paths for `n` UAVs and a team budget (metres).
pub fn spiral(center: (f64, f64), max_radius: f64, n: usize, budget: f64) -> Vec<Path> {
    let spacing = pass_width();
    let a = spacing / (2.0 * std::f64::consts::PI);
    let theta_max = max_radius / spacing * 2.0 * std::f64::consts::PI;
    // The spiral's arc length, for the number of vertices.
    let length = if theta_max > 0.0 {
        let s = (1.0 + theta_max * theta_max).sqrt();
        0.5 * a * (theta_max * s + (theta_max + s).ln())
    } else {
        0.0
    };
    let points = ((length / POINT_SPACING_M) as usize).max(2);
    let full: Path = linspace(0.0, theta_max, points)
        .map(|t| {
            let r = (a * t).clamp(0.0, max_radius);
            (center.0 + r * t.cos(), center.1 + r * t.sin())
        })
        .collect();
    split_equal(&full, n)
        .into_iter()
        .map(|p| trim(p, budget / n as f64))
        .collect()
}
