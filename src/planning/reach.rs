//! Which free cells a UAV can reach from the airports: the world generator's connectivity check
//! (MODEL.md section 2, `switches.connected_check`).
//!
//! Moves are the 8 neighbours, and a diagonal may not cut the corner of a blocked cell. A
//! diagonal is then allowed only when both cells beside it are free, and through either of them
//! the same cell is two orthogonal moves away, so the reachable set is exactly the 4-connected
//! component of the free cells: that is what [`connected_from`] floods, a row of 64 cells per
//! machine word. Within a row, a run of free cells holding a reached cell is filled by one
//! carry-propagating addition each way; between rows, reached cells pass to the free cells
//! straight below (a downward sweep) and above (an upward sweep). Sweeps repeat until nothing
//! changes; for the rare maze that needs many of them, a cell-by-cell flood finishes the job.
//! The result is the same set either way (tests/equations.rs compares it with the flood).

use super::geodesic::{FreeMask, NEIGHBOURS};
use glam::{DVec2, IVec2};

/// Sweep pairs (down, then up) after which the cell-by-cell flood takes over.
const MAX_SWEEPS: usize = 32;

/// The cells a flood reached: a bit a cell, each map row starting a word.
#[derive(Debug, Clone)]
pub struct Reached {
    rows: Vec<u64>,
    words: usize,
    width: usize,
}

impl Reached {
    /// Whether cell `i` (row-major) was reached.
    #[inline]
    pub fn contains(&self, i: usize) -> bool {
        let (x, y) = (i % self.width, i / self.width);
        self.rows[y * self.words + x / 64] >> (x % 64) & 1 == 1
    }

    /// One flag a cell, row-major.
    pub fn to_vec(&self) -> Vec<bool> {
        let h = self.rows.len() / self.words.max(1);
        (0..self.width * h).map(|i| self.contains(i)).collect()
    }
}

/// Cells reachable from the cells of `from` through free cells (8-neighbour, no corner cutting).
pub fn connected_from(mask: &FreeMask, from: &[DVec2]) -> Reached {
    connected_within(mask, from, MAX_SWEEPS)
}

/// [`connected_from`] with at most `max_sweeps` sweep pairs before the cell-by-cell flood.
fn connected_within(mask: &FreeMask, from: &[DVec2], max_sweeps: usize) -> Reached {
    let (w, h) = (mask.width as usize, mask.height as usize);
    let words = w.div_ceil(64);
    let free = mask.row_aligned();
    let mut reach = vec![0u64; words * h];
    for p in from {
        if let Some(i) = mask.index_of(*p).filter(|&i| mask.is_free(i)) {
            let (x, y) = (i % w, i / w);
            reach[y * words + x / 64] |= 1u64 << (x % 64);
        }
    }
    let mut scratch = RowScratch::new(words);
    let mut settled = false;
    for _ in 0..max_sweeps {
        let mut changed = false;
        for y in 0..h {
            changed |= spread_row(&mut reach, &free, words, y, y.checked_sub(1), &mut scratch);
        }
        for y in (0..h).rev() {
            changed |= spread_row(
                &mut reach,
                &free,
                words,
                y,
                (y + 1 < h).then_some(y + 1),
                &mut scratch,
            );
        }
        if !changed {
            settled = true;
            break;
        }
    }
    let mut reached = Reached {
        rows: reach,
        words,
        width: w,
    };
    if !settled {
        // The rare maze: finish cell by cell from what the sweeps reached.
        let mut seen = reached.to_vec();
        let seeds: Vec<usize> = (0..w * h).filter(|&i| seen[i]).collect();
        flood(mask, &seeds, &mut seen);
        for (i, _) in seen.iter().enumerate().filter(|(_, s)| **s) {
            let (x, y) = (i % w, i / w);
            reached.rows[y * words + x / 64] |= 1u64 << (x % 64);
        }
    }
    reached
}

/// Buffers for one row's fill.
struct RowScratch {
    seeds: Vec<u64>,
    up: Vec<u64>,
    rev_free: Vec<u64>,
    rev_seeds: Vec<u64>,
    down: Vec<u64>,
}

impl RowScratch {
    fn new(words: usize) -> Self {
        Self {
            seeds: vec![0; words],
            up: vec![0; words],
            rev_free: vec![0; words],
            rev_seeds: vec![0; words],
            down: vec![0; words],
        }
    }
}

/// Row `y` takes the reached cells of row `from` (if any) that are free in row `y`, then fills
/// every horizontal run of free cells holding a reached cell. Whether row `y` changed.
fn spread_row(
    reach: &mut [u64],
    free: &[u64],
    words: usize,
    y: usize,
    from: Option<usize>,
    s: &mut RowScratch,
) -> bool {
    let row = y * words..(y + 1) * words;
    let f = &free[row.clone()];
    for k in 0..words {
        let passed = from.map_or(0, |r| reach[r * words + k]);
        s.seeds[k] = (reach[row.start + k] | passed) & f[k];
    }
    if s.seeds.iter().all(|&v| v == 0) {
        return false;
    }
    fill_up(f, &s.seeds, &mut s.up);
    // Towards lower bits: the same fill on the row reversed end to end.
    for k in 0..words {
        s.rev_free[k] = f[words - 1 - k].reverse_bits();
        s.rev_seeds[k] = s.seeds[words - 1 - k].reverse_bits();
    }
    fill_up(&s.rev_free, &s.rev_seeds, &mut s.down);
    let mut changed = false;
    for k in 0..words {
        let v = s.up[k] | s.down[words - 1 - k].reverse_bits();
        changed |= v != reach[row.start + k];
        reach[row.start + k] = v;
    }
    changed
}

/// The cells of each run of ones in `free` from a `seeds` bit up to the run's top (seeds within
/// free), across words: adding the seeds to the run carries through it, so the bits that change
/// (within free) are the seeds' runs above them; the seeds themselves are added back.
fn fill_up(free: &[u64], seeds: &[u64], out: &mut [u64]) {
    let mut carry = false;
    for k in 0..free.len() {
        let (sum, c1) = free[k].overflowing_add(seeds[k]);
        let (sum, c2) = sum.overflowing_add(u64::from(carry));
        carry = c1 || c2;
        out[k] = ((sum ^ free[k]) & free[k]) | seeds[k];
    }
}

/// Cell-by-cell flood from `seeds` (already marked in `seen`): 8 neighbours, no corner cutting.
fn flood(mask: &FreeMask, seeds: &[usize], seen: &mut [bool]) {
    let w = mask.width as usize;
    let mut stack: Vec<IVec2> = seeds
        .iter()
        .map(|&i| IVec2::new((i % w) as i32, (i / w) as i32))
        .collect();
    while let Some(c) = stack.pop() {
        for d in NEIGHBOURS {
            let n = c + d;
            if !mask.in_map(n) {
                continue;
            }
            let i = mask.idx(n);
            if seen[i] || !mask.is_free(i) || mask.cuts_corner(c, d) {
                continue;
            }
            seen[i] = true;
            stack.push(n);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::WorldSpec;
    use rand::SeedableRng;

    /// The cell-by-cell flood from the cells of `from`: the reference.
    fn reference(mask: &FreeMask, from: &[DVec2]) -> Vec<bool> {
        let mut seen = vec![false; mask.len()];
        let seeds: Vec<usize> = from
            .iter()
            .filter_map(|p| mask.index_of(*p).filter(|&i| mask.is_free(i)))
            .collect();
        for &i in &seeds {
            seen[i] = true;
        }
        flood(mask, &seeds, &mut seen);
        seen
    }

    #[test]
    fn row_sweeps_reach_exactly_the_cells_the_flood_reaches() {
        let mut rng = rand_pcg::Pcg64::seed_from_u64(3);
        // Widths around word boundaries; dense fields of overlapping discs seal pockets off.
        for (w, h, n) in [
            (64, 40, 12),
            (65, 33, 30),
            (130, 70, 60),
            (200, 9, 8),
            (127, 128, 90),
        ] {
            for _ in 0..6 {
                let obstacles = crate::planning::random_discs(&mut rng, w, h, n);
                let airports = vec![DVec2::new(0.5, 0.5), DVec2::new(f64::from(w) - 0.5, 4.5)];
                let world = WorldSpec {
                    width: w,
                    height: h,
                    airports: airports.clone(),
                    obstacles,
                    targets: vec![],
                };
                let mask = FreeMask::new(&world, 1.5);
                let want = reference(&mask, &airports);
                assert!(want.iter().any(|&b| b), "some cell is reached");
                for sweeps in [MAX_SWEEPS, 1, 0] {
                    let got = connected_within(&mask, &airports, sweeps).to_vec();
                    let differ = got.iter().zip(&want).filter(|(a, b)| a != b).count();
                    assert_eq!(differ, 0, "{w}x{h}, {n} obstacles, {sweeps} sweeps");
                }
            }
        }
    }
}
