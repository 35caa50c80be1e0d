//! The maps held as resources: target probability (eqs. 3-7 and the search update), pheromone
//! (eqs. 8-9), coverage (eq. 16), and the sensor disc they are all updated over.

pub mod coverage;
pub mod kernel;
pub mod pheromone;
pub mod probability;
pub mod view;

// Their old paths, for the modules that still import them from here (`planning/`, `tests/`).
pub use crate::fast::{lanes, pages, prefetch};

pub use coverage::CoverageMap;
pub use kernel::{Crescents, SensorKernel};
pub use pheromone::PheromoneMap;
pub use probability::ProbabilityMap;
pub use view::Maps;

/// Row-major index of cell (x, y) in a map `width` cells wide.
#[inline]
pub fn cell_index(width: u32, x: i32, y: i32) -> usize {
    y as usize * width as usize + x as usize
}

/// Whether work over a map of `cells` cells is split over rayon's threads (the current pool's,
/// or the global one when called from outside a pool): from 64 Ki cells, below which handing
/// the work over costs more than it saves, and never inside [`on_this_thread`]. Only work whose
/// result does not depend on the split is split (the initial map's bands and densities, the
/// return field beside the initial map).
#[inline]
pub fn worth_threads(cells: usize) -> bool {
    cells >= 1 << 16 && !ONE_THREAD.get()
}

std::thread_local! {
    static ONE_THREAD: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

/// Run `f` with the work [`worth_threads`] would split kept on the calling thread, for callers
/// that schedule their own threads: the Python package's vectorised environment builds worlds
/// on a stepping thread between steps, where rayon's threads would be runnable beside the
/// other stepping threads and preempt them. The results are the same bits either way.
pub fn on_this_thread<R>(f: impl FnOnce() -> R) -> R {
    struct Restore(bool);
    impl Drop for Restore {
        fn drop(&mut self) {
            ONE_THREAD.set(self.0);
        }
    }
    let _restore = Restore(ONE_THREAD.replace(true));
    f()
}
