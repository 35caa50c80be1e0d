//! The coverage map behind r_cov of eq. (16): a bitset of searched cells and its running count.

use bevy_ecs::prelude::Resource;

/// Searched cells, one bit each, and how many are set.
#[derive(Debug, Clone, Resource)]
pub struct CoverageMap {
    bits: Vec<u64>,
    count: u64,
    cells: u64,
}

impl CoverageMap {
    /// An unsearched map of `cells` cells.
    pub fn new(cells: usize) -> Self {
        Self {
            bits: vec![0; cells.div_ceil(64)],
            count: 0,
            cells: cells as u64,
        }
    }

    /// Mark cells `start .. start + n` searched.
    #[inline(always)]
    pub fn mark_span(&mut self, start: usize, n: usize) {
        let (mut i, end) = (start, start + n);
        while i < end {
            let word = i / 64;
            let lo = i % 64;
            let hi = (end - word * 64).min(64);
            let mask = if hi - lo == 64 {
                u64::MAX
            } else {
                ((1u64 << (hi - lo)) - 1) << lo
            };
            let w = &mut self.bits[word];
            self.count += u64::from((mask & !*w).count_ones());
            *w |= mask;
            i = word * 64 + hi;
        }
    }

    /// Whether cell `i` is searched.
    #[inline]
    pub fn is_searched(&self, i: usize) -> bool {
        self.bits[i / 64] >> (i % 64) & 1 == 1
    }

    /// Searched cells.
    pub fn count(&self) -> u64 {
        self.count
    }

    /// r_cov, eq. (16).
    pub fn rate(&self) -> f64 {
        self.count as f64 / self.cells as f64
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};

    #[test]
    fn marking_spans_equals_marking_cells_one_by_one() {
        let cells = 1000;
        let mut map = CoverageMap::new(cells);
        let mut reference = vec![false; cells];
        let mut rng = rand_pcg::Pcg64::seed_from_u64(9);
        // Word edges first, then random spans.
        let mut spans = vec![
            (0, 1),
            (63, 1),
            (63, 2),
            (64, 64),
            (0, 64),
            (127, 130),
            (999, 1),
        ];
        for _ in 0..500 {
            let start = rng.random_range(0..cells);
            spans.push((start, rng.random_range(1..=(cells - start).min(200))));
        }
        for (start, n) in spans {
            map.mark_span(start, n);
            reference[start..start + n].fill(true);
            let count = reference.iter().filter(|&&c| c).count() as u64;
            assert_eq!(map.count(), count, "after ({start}, {n})");
        }
        for (i, &c) in reference.iter().enumerate() {
            assert_eq!(map.is_searched(i), c, "cell {i}");
        }
    }
}
