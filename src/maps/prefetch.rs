//! Software prefetch of map cells: a hint to the caches, with no effect on any value.
//!
//! With one mission a step's sensor discs and crops are mostly still in the core's L2 from the
//! step before (a UAV moves one cell). With many missions stepped in turn on one core (the
//! Python package's vectorised environment: 8 paper-scale worlds a core), each world's lines
//! have left the L2 by its next step and come from L3 or memory, a disc row's few lines at a
//! time. Asking for a row's lines a few rows ahead of the loop that needs them overlaps those
//! fetches with the work on the rows between ([`PrefetchRows`]).

use bevy_ecs::prelude::Resource;

/// A resource: with it, the sensing system asks for each disc row's cache lines a few rows
/// ahead (maps of at least 64 Ki cells). For missions stepped many in turn on one thread (the
/// Python package's vectorised environment inserts it when it has more worlds than threads,
/// through [`crate::driver::Driver::prefetch_rows`]); a lone mission's rows are still in the
/// caches, and the requests only cost it time (a paper mission about 4% slower, measured).
#[derive(Resource, Debug, Clone, Copy, Default)]
pub struct PrefetchRows;

/// Bytes of a cache line.
const LINE: usize = 64;

/// Ask for the cache lines of `s[start .. start + n]` (the part inside `s`). Nothing on targets
/// other than x86-64.
#[inline(always)]
pub fn span<T>(s: &[T], start: usize, n: usize) {
    let end = start.saturating_add(n).min(s.len());
    if start >= end {
        return;
    }
    let size = std::mem::size_of::<T>();
    let base = s.as_ptr().cast::<u8>();
    // Byte offsets of the first and the last line's start, relative to `base`.
    let misalign = base as usize % LINE;
    let first = (start * size + misalign) / LINE * LINE;
    let last = ((end - 1) * size + misalign) / LINE * LINE;
    let mut at = first;
    while at <= last {
        line(base.wrapping_add(at).wrapping_sub(misalign));
        at += LINE;
    }
}

/// Ask for the cache line of `s[i]`, if `i` is inside `s`.
#[inline(always)]
pub fn cell<T>(s: &[T], i: usize) {
    if let Some(v) = s.get(i) {
        line((v as *const T).cast::<u8>());
    }
}

#[inline(always)]
fn line(p: *const u8) {
    #[cfg(target_arch = "x86_64")]
    // SAFETY: a prefetch reads nothing into the program and cannot fault, whatever the address.
    #[allow(unused_unsafe)]
    unsafe {
        std::arch::x86_64::_mm_prefetch::<{ std::arch::x86_64::_MM_HINT_T0 }>(p.cast::<i8>());
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = p;
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spans_inside_and_outside_a_slice_are_safe_to_ask_for() {
        let v = vec![1.0f32; 1000];
        span(&v, 0, 1000);
        span(&v, 990, 100);
        span(&v, 2000, 10);
        span(&v, usize::MAX - 1, 10);
        cell(&v, 999);
        cell(&v, 1000);
        assert!(v.iter().all(|&x| x == 1.0));
    }
}
