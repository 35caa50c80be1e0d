//! The coverage map behind r_cov of eq. (16): the step at which each cell was last searched, and
//! how many cells have been searched.
//!
//! The pheromone map's lazy rise (eq. 8, `maps/pheromone.rs`) counts the steps since a cell's
//! last search, so the two maps share these steps: a search writes its step here once, and both
//! the coverage count and the pheromone read it. Steps start at 1 (the clock advances before
//! sensing), so 0 means "never searched".

use bevy_ecs::prelude::Resource;

/// Maps of at most this many cells keep their steps on huge pages (128 MiB of them).
const EAGER_CELLS: usize = 1 << 25;

/// Each cell's last search step (0: never) and how many cells have been searched.
#[derive(Debug, Clone, Resource)]
pub struct CoverageMap {
    /// Step of each cell's last search (i32, so the pheromone's rise converts to f32 in vector
    /// lanes); 0 before the first.
    last: Vec<i32>,
    count: u64,
    cells: u64,
}

impl CoverageMap {
    /// An unsearched map of `cells` cells.
    pub fn new(cells: usize) -> Self {
        Self {
            // Up to EAGER_CELLS the steps are written out on huge pages (a wide map's disc rows
            // are then no TLB misses, and no page is first touched mid-mission: 4000 x 4000
            // steps 1.6-2x faster); above it they stay lazily zeroed 4 KiB pages, so the
            // unvisited area of a huge map is never materialised (10000 x 10000 keeps 12.5 B
            // a cell instead of 16.2).
            last: if cells <= EAGER_CELLS {
                crate::fast::pages::filled(cells, 0)
            } else {
                vec![0; cells]
            },
            count: 0,
            cells: cells as u64,
        }
    }

    /// The step of cell `i`'s last search, 0 if it has never been searched.
    #[inline]
    pub fn last_search(&self, i: usize) -> u32 {
        self.last[i] as u32
    }

    /// Every cell's last search step (0: never), row-major: for readers that fetch many cells
    /// (the Python package's observation crop prefetches their lines).
    pub fn steps(&self) -> &[i32] {
        &self.last
    }

    /// Whether cell `i` is searched.
    #[inline]
    pub fn is_searched(&self, i: usize) -> bool {
        self.last[i] != 0
    }

    /// Searched cells.
    pub fn count(&self) -> u64 {
        self.count
    }

    /// r_cov, eq. (16).
    pub fn rate(&self) -> f64 {
        self.count as f64 / self.cells as f64
    }

    /// Number of cells.
    pub fn len(&self) -> usize {
        self.last.len()
    }

    /// Whether the map has no cells.
    pub fn is_empty(&self) -> bool {
        self.last.is_empty()
    }

    /// The steps of cells `start .. start + n`, for a search to read and write (the pheromone's
    /// span update, which also counts the cells it finds unsearched: [`Self::add_searched`]).
    #[inline(always)]
    pub(crate) fn steps_mut(&mut self, start: usize, n: usize) -> &mut [i32] {
        &mut self.last[start..start + n]
    }

    /// `n` more cells searched for the first time.
    #[inline(always)]
    pub(crate) fn add_searched(&mut self, n: u32) {
        self.count += u64::from(n);
    }
}
