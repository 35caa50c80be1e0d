//! The pheromone map, eqs. (8)-(9), with the global rise applied lazily.
//!
//! Every cell rises by Aco_rise each step (before sensing) and stays in [aco_min, aco_max]. Adding
//! the rise cell by cell would cost Lx*Ly per step; instead the rise since a cell's last write is
//! applied when the cell is read or written. A cell is written only by a search, so the step of
//! its last write is the step of its last search, which the coverage map keeps
//! ([`CoverageMap::last_search`]): the two maps share it. The values are exactly those of the
//! eager rule: `min(aco_max, v + rise * (k - last))`.

use super::CoverageMap;
use bevy_ecs::prelude::Resource;

/// Pheromone values as of each cell's last search (the coverage map has its step).
#[derive(Debug, Clone, Resource)]
pub struct PheromoneMap {
    value: Vec<f32>,
    /// Every cell's value until its first search.
    init: f32,
    min: f32,
    max: f32,
    rise: f32,
}

impl PheromoneMap {
    /// A map of `cells` cells at (aco_min + aco_max) / 2, as at the start of the mission.
    pub fn new(cells: usize, min: f64, max: f64, rise: f64) -> Self {
        let init = ((min + max) / 2.0) as f32;
        Self {
            value: crate::fast::pages::filled(cells, init),
            init,
            min: min as f32,
            max: max as f32,
            rise: rise as f32,
        }
    }

    /// Aco of cell `i` at step `k` (the rise of steps `last+1 ..= k` included, `last` the
    /// cell's last search in `cov`).
    #[inline]
    pub fn get(&self, cov: &CoverageMap, i: usize, k: u32) -> f32 {
        let steps = (k as i32 - cov.last_search(i) as i32) as f32;
        (self.value[i] + self.rise * steps).min(self.max)
    }

    /// Aco at step `k` of every cell never searched (its search step in the coverage map is
    /// 0): [`Self::get`] of such a cell, bit for bit, without reading the cell (its value is
    /// still the initial one). For readers of many cells that know which are unsearched (the
    /// Python package's observation crop reads the search steps anyway).
    #[inline]
    pub fn unsearched(&self, k: u32) -> f32 {
        (self.init + self.rise * k as i32 as f32).min(self.max)
    }

    /// Every cell's value as of its last search, row-major, before the rise since
    /// ([`Self::get`] adds it): for readers that fetch many cells (the Python package's
    /// observation crop prefetches their lines).
    pub fn stored(&self) -> &[f32] {
        &self.value
    }

    /// Search cells `start .. start + n` at step `k >= 1`: multiply them by `factors` (eq. 9),
    /// clamped to aco_min, and record the search in `cov` (their step becomes `k`; those never
    /// searched before are counted).
    #[inline(always)]
    pub fn scale_span(&mut self, cov: &mut CoverageMap, start: usize, factors: &[f32], k: u32) {
        assert!(
            k >= 1,
            "searches happen from step 1 (0 means never searched)"
        );
        let n = factors.len();
        let scale = self.scaler(k);
        let vals = &mut self.value[start..start + n];
        let last = cov.steps_mut(start, n);
        let mut fresh = 0;
        for ((v, l), f) in vals.iter_mut().zip(last.iter_mut()).zip(factors) {
            fresh += u32::from(*l == 0);
            scale(v, l, *f);
        }
        cov.add_searched(fresh);
    }

    /// [`Self::scale_span`] and, in the same loop, the search update ln P += ln f of the
    /// probability map (`log_p` from the span's first cell, `log_f` the kernel's row; the
    /// running sum's part is `ProbabilityMap::account_search`). One loop per disc row for the
    /// three maps: the pheromone, the search steps shared with the coverage count, and ln P.
    /// The caller ensures `k >= 1` (the sensing system asserts it per disc).
    #[inline(always)]
    pub fn scale_span_and_search(
        &mut self,
        cov: &mut CoverageMap,
        start: usize,
        factors: &[f32],
        k: u32,
        log_p: &mut [f32],
        log_f: &[f32],
    ) {
        let n = factors.len();
        let scale = self.scaler(k);
        let vals = &mut self.value[start..start + n];
        let last = cov.steps_mut(start, n);
        let (log_p, log_f) = (&mut log_p[..n], &log_f[..n]);
        // Counting the cells first searched here is a compare and an add in the same vector
        // loop (the step is loaded anyway); it replaced a separate coverage bitset whose marking
        // cost 3 ms of a 55 ms mission.
        let mut fresh = 0;
        for i in 0..n {
            fresh += u32::from(last[i] == 0);
            scale(&mut vals[i], &mut last[i], factors[i]);
            log_p[i] += log_f[i];
        }
        cov.add_searched(fresh);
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
