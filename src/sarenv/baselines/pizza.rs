//! Pizza: the disc cut into `n` equal sectors, one a UAV; each flies from the centre a zig-zag
//! of arcs of growing radius (one footprint diameter apart), alternating direction, each arc
//! kept 15 m from the sector's borders.

use super::{BORDER_GAP_M, POINT_SPACING_M, pass_width};
use crate::sarenv::path::{Path, linspace, trim};
use std::f64::consts::TAU;

/// The Pizza baseline's paths for `n` UAVs and a team budget (metres).
pub fn pizza(center: (f64, f64), max_radius: f64, n: usize, budget: f64) -> Vec<Path> {
    let width = pass_width();
    let (cx, cy) = center;
    let sector = TAU / n as f64;
    let mut out = Vec::new();
    for i in 0..n {
        let (base0, base1) = (i as f64 * sector, (i + 1) as f64 * sector);
        let mut points = vec![center];
        let mut r = width;
        let mut forward = true;
        while r <= max_radius {
            let off = BORDER_GAP_M / r;
            let (a0, a1) = (base0 + off, base1 - off);
            if a0 >= a1 {
                r += width;
                continue;
            }
            let k = ((r * (a1 - a0) / POINT_SPACING_M) as usize).max(2);
            let (from, to) = if forward { (a0, a1) } else { (a1, a0) };
            points.extend(linspace(from, to, k).map(|t| (cx + r * t.cos(), cy + r * t.sin())));
            r += width;
            forward = !forward;
        }
        if points.len() > 1 {
            out.push(trim(points, budget / n as f64));
        }
    }
    out
}
