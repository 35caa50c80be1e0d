//! Concentric: circles of growing radius (one footprint diameter apart) from the centre out,
//! each left 50 m short of closing, to step out to the next; the whole cut into `n` pieces.

use super::{POINT_SPACING_M, TRANSITION_M, pass_width};
use crate::sarenv::path::{Path, linspace, split_equal, trim};
use std::f64::consts::TAU;

/// The Concentric baseline's paths for `n` UAVs and a team budget (metres).
pub fn concentric(center: (f64, f64), max_radius: f64, n: usize, budget: f64) -> Vec<Path> {
    let step = pass_width();
    let (cx, cy) = center;
    let mut full: Path = Vec::new();
    let mut r = step;
    while r <= max_radius {
        let gap = TRANSITION_M / r;
        let arc = r * (TAU - gap);
        let k = ((arc / POINT_SPACING_M) as usize).max(2);
        full.extend(linspace(0.0, TAU - gap, k).map(|t| (cx + r * t.cos(), cy + r * t.sin())));
        let next = r + step;
        if next <= max_radius {
            // Across to the next circle's start, on the x axis.
            full.push((cx + next, cy));
        } else {
            // The last circle is closed.
            let k = (((r * gap) / POINT_SPACING_M) as usize).max(2);
            full.extend(linspace(TAU - gap, TAU, k).map(|t| (cx + r * t.cos(), cy + r * t.sin())));
        }
        r = next;
    }
    split_equal(&full, n)
        .into_iter()
        .map(|p| trim(p, budget / n as f64))
        .collect()
}
