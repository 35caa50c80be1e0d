//! The pheromone map, eqs. (8)-(9), with the global rise applied lazily.
//!
//! Every cell rises by Aco_rise each step (before sensing) and stays in [aco_min, aco_max]. Adding
//! the rise cell by cell would cost Lx*Ly per step; instead each cell keeps the step of its last
//! write, and the clamped rise since then is applied when the cell is read or written. The values
//! are exactly those of the eager rule: `min(aco_max, v + rise * (k - last))`.

use bevy_ecs::prelude::Resource;

/// Maps of at most this many cells keep their last-write steps on huge pages (128 MiB of them).
const EAGER_CELLS: usize = 1 << 25;

/// Pheromone values with the step of their last write.
#[derive(Debug, Clone, Resource)]
pub struct PheromoneMap {
    value: Vec<f32>,
    /// Step of each cell's last write (i32, so the rise converts to f32 in vector lanes).
    last: Vec<i32>,
    min: f32,
    max: f32,
    rise: f32,
}

impl PheromoneMap {
    /// A map of `cells` cells at (aco_min + aco_max) / 2, as at the start of the mission.
    pub fn new(cells: usize, min: f64, max: f64, rise: f64) -> Self {
        let init = ((min + max) / 2.0) as f32;
        Self {
            value: super::pages::filled(cells, init),
            // Up to EAGER_CELLS the steps are written out on huge pages (a wide map's disc rows
            // are then no TLB misses, and no page is first touched mid-mission: 4000 x 4000
            // steps 1.6-2x faster); above it they stay lazily zeroed 4 KiB pages, so the
            // unvisited area of a huge map is never materialised (10000 x 10000 keeps 12.6 B
            // a cell instead of 16.2).
            last: if cells <= EAGER_CELLS {
                super::pages::filled(cells, 0)
            } else {
                vec![0; cells]
            },
            min: min as f32,
            max: max as f32,
            rise: rise as f32,
        }
    }

    /// Aco of cell `i` at step `k` (the rise of steps `last+1 ..= k` included).
    #[inline]
    pub fn get(&self, i: usize, k: u32) -> f32 {
        let steps = (k as i32 - self.last[i]) as f32;
        (self.value[i] + self.rise * steps).min(self.max)
    }

    /// Multiply cells `start .. start + n` by `factors` at step `k` (eq. 9), clamped to aco_min.
    #[inline(always)]
    pub fn scale_span(&mut self, start: usize, factors: &[f32], k: u32) {
        let n = factors.len();
        let scale = self.scaler(k);
        let (vals, last) = (
            &mut self.value[start..start + n],
            &mut self.last[start..start + n],
        );
        for ((v, l), f) in vals.iter_mut().zip(last.iter_mut()).zip(factors) {
            scale(v, l, *f);
        }
    }

    /// [`Self::scale_span`] and, in the same loop, the search update ln P += ln f of the
    /// probability map (`log_p` from the span's first cell, `log_f` the kernel's row; the
    /// running sum's part is `ProbabilityMap::account_search`). One loop and one remainder per
    /// disc row instead of two; the same operations on every cell.
    #[inline(always)]
    pub fn scale_span_and_search(
        &mut self,
        start: usize,
        factors: &[f32],
        k: u32,
        log_p: &mut [f32],
        log_f: &[f32],
    ) {
        let n = factors.len();
        let scale = self.scaler(k);
        let (vals, last) = (
            &mut self.value[start..start + n],
            &mut self.last[start..start + n],
        );
        let (log_p, log_f) = (&mut log_p[..n], &log_f[..n]);
        for i in 0..n {
            scale(&mut vals[i], &mut last[i], factors[i]);
            log_p[i] += log_f[i];
        }
    }

    /// Eq. (9) on one cell at step `k`: the lazy rise since its last write (capped at aco_max),
    /// times the factor, clamped to aco_min; the cell's last write becomes `k`. Compare-and-select
    /// rather than f32::min/max: the values are never NaN, and this form is one vector
    /// instruction each.
    #[inline(always)]
    fn scaler(&self, k: u32) -> impl Fn(&mut f32, &mut i32, f32) + use<> {
        let (rise, max, min, k) = (self.rise, self.max, self.min, k as i32);
        move |v, l, f| {
            let risen = *v + rise * (k - *l) as f32;
            let risen = if risen < max { risen } else { max };
            let scaled = risen * f;
            *v = if scaled > min { scaled } else { min };
            *l = k;
        }
    }

    /// aco_min.
    pub fn min(&self) -> f32 {
        self.min
    }

    /// aco_max.
    pub fn max(&self) -> f32 {
        self.max
    }

    /// Number of cells.
    pub fn len(&self) -> usize {
        self.value.len()
    }

    /// Whether the map has no cells.
    pub fn is_empty(&self) -> bool {
        self.value.is_empty()
    }
}
