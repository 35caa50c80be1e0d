//! Greedy and RandomWalk: each UAV steps, in turn, from bin centre to one of its 8 neighbouring
//! bins (inside the disc), the one whose not-yet-seen visible bins hold the most mass; when no
//! neighbour gains anything it steps to a random one. RandomWalk is Greedy on a map of zeros:
//! every step random.
//!
//! As SAREnv's: UAV 0 starts in the centre's bin, UAV `i` two bins away at angle `2 pi i / n`
//! (offsets truncated); the bins seen from a bin centre are those whose centres lie within the
//! sensor radius (the bin and its 4 edge neighbours); ties go to the first neighbour in the
//! order (-1,-1), (-1,0), (-1,1), (0,-1), (0,1), (1,-1), (1,0), (1,1) (row, column); each UAV
//! makes `floor(floor(budget / dx) / n)` moves, then its path is trimmed to `budget / n`.
//! SAREnv's random choice is unseeded; ours is seeded.

use crate::sarenv::environment::Environment;
use crate::sarenv::metrics::sensor_radius;
use crate::sarenv::path::{Path, trim};
use rand::{RngExt, SeedableRng};

const NEIGHBOURS: [(i64, i64); 8] = [
    (-1, -1),
    (-1, 0),
    (-1, 1),
    (0, -1),
    (0, 1),
    (1, -1),
    (1, 0),
    (1, 1),
];

/// The Greedy baseline's paths.
pub fn greedy(env: &Environment, n: usize, budget: f64, seed: u64) -> Vec<Path> {
    walk(env, &env.heatmap.data, n, budget, seed)
}

/// The RandomWalk baseline's paths.
pub fn random_walk(env: &Environment, n: usize, budget: f64, seed: u64) -> Vec<Path> {
    walk(env, &vec![0.0; env.heatmap.data.len()], n, budget, seed)
}

fn walk(env: &Environment, mass: &[f64], n: usize, budget: f64, seed: u64) -> Vec<Path> {
    let (w, h) = (env.heatmap.width as i64, env.heatmap.height as i64);
    let (dx, dy) = env.cell;
    let (x0, y0) = (env.extent[0] + dx / 2.0, env.extent[1] + dy / 2.0);
    let r = sensor_radius();
    let (rx, ry) = ((r / dx).ceil() as i64, (r / dy).ceil() as i64);
    let centre_of = |row: i64, col: i64| (x0 + col as f64 * dx, y0 + row as f64 * dy);
    // The visible bins from a bin centre, as offsets (the same everywhere, clipped at edges).
    let mut offsets = Vec::new();
    for orow in -ry..=ry {
        for ocol in -rx..=rx {
            let (ex, ey) = (ocol as f64 * dx, orow as f64 * dy);
            if (ex * ex + ey * ey).sqrt() <= r {
                offsets.push((orow, ocol));
            }
        }
    }
    let offsets = &offsets;
    let visible = |row: i64, col: i64| {
        offsets.iter().filter_map(move |&(a, b)| {
            let (rr, cc) = (row + a, col + b);
            (rr >= 0 && rr < h && cc >= 0 && cc < w).then_some((rr * w + cc) as usize)
        })
    };
    let mut seen = vec![false; mass.len()];
    let (cx, cy) = env.center;
    let start_col = (((cx - env.extent[0]) / dx) as i64).clamp(0, w - 1);
    let start_row = (((cy - env.extent[1]) / dy) as i64).clamp(0, h - 1);
    let mut pos = vec![(start_row, start_col)];
    for i in 1..n {
        let angle = std::f64::consts::TAU * i as f64 / n as f64;
        let (or, oc) = ((h / 10).min(2) as f64, (w / 10).min(2) as f64);
        pos.push((
            (start_row + (or * angle.sin()) as i64).clamp(0, h - 1),
            (start_col + (oc * angle.cos()) as i64).clamp(0, w - 1),
        ));
    }
    let mut cells: Vec<Vec<(i64, i64)>> = pos.iter().map(|&p| vec![p]).collect();
    for &(row, col) in &pos {
        for i in visible(row, col) {
            seen[i] = true;
        }
    }
    let iterations = if budget > 0.0 {
        ((budget / dx).floor() / n as f64).floor() as usize
    } else {
        (w * h) as usize / n
    };
    let r2 = env.radius * env.radius;
    let mut rng = rand_pcg::Pcg64::seed_from_u64(seed);
    let mut options: Vec<((i64, i64), f64)> = Vec::with_capacity(8);
    for _ in 0..iterations {
        for k in 0..n {
            let (row, col) = pos[k];
            options.clear();
            for (a, b) in NEIGHBOURS {
                let (rr, cc) = (row + a, col + b);
                if rr < 0 || rr >= h || cc < 0 || cc >= w {
                    continue;
                }
                let (px, py) = centre_of(rr, cc);
                if (px - cx).powi(2) + (py - cy).powi(2) >= r2 {
                    continue;
                }
                let gain: f64 = visible(rr, cc).filter(|&i| !seen[i]).map(|i| mass[i]).sum();
                options.push(((rr, cc), gain));
            }
            if options.is_empty() {
                continue;
            }
            let mut best = 0;
            for (j, o) in options.iter().enumerate() {
                if o.1 > options[best].1 {
                    best = j;
                }
            }
            let next = if options[best].1 <= 0.0 {
                options[rng.random_range(0..options.len())].0
            } else {
                options[best].0
            };
            pos[k] = next;
            cells[k].push(next);
            for i in visible(next.0, next.1) {
                seen[i] = true;
            }
        }
    }
    cells
        .into_iter()
        .map(|c| {
            if c.len() > 1 {
                let p: Path = c.iter().map(|&(r, c)| centre_of(r, c)).collect();
                trim(p, budget / n as f64)
            } else {
                Vec::new()
            }
        })
        .collect()
}
