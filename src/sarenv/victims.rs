//! Stationary people to find, drawn from the environment's heatmap (seeded): a bin with
//! probability proportional to its mass, then a uniform point inside it. SAREnv draws its
//! victims from its map features instead (not shipped with the heatmaps); the heatmap is that
//! distribution smoothed.

use super::environment::Environment;
use super::path::Pt;
use rand::{RngExt, SeedableRng};

/// `count` people for `seed`, in the environment's frame.
pub fn draw(env: &Environment, count: usize, seed: u64) -> Vec<Pt> {
    let data = &env.heatmap.data;
    let mut cum = Vec::with_capacity(data.len());
    let mut total = 0.0;
    for v in data {
        total += v;
        cum.push(total);
    }
    if total <= 0.0 {
        return Vec::new();
    }
    let mut rng = rand_pcg::Pcg64::seed_from_u64(seed ^ 0x005E_ED0F_71C7);
    let w = env.heatmap.width;
    (0..count)
        .map(|_| {
            let u = rng.random_range(0.0..total);
            let i = cum.partition_point(|c| *c <= u).min(data.len() - 1);
            let (row, col) = (i / w, i % w);
            let (fx, fy): (f64, f64) = (rng.random_range(0.0..1.0), rng.random_range(0.0..1.0));
            (
                env.extent[0] + (col as f64 + fx) * env.cell.0,
                env.extent[1] + (row as f64 + fy) * env.cell.1,
            )
        })
        .collect()
}
