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
    each_line(s, start, n, line);
}

/// Ask for the cache line of `s[i]`, if `i` is inside `s`.
#[inline(always)]
pub fn cell<T>(s: &[T], i: usize) {
    if let Some(v) = s.get(i) {
        line((v as *const T).cast::<u8>());
    }
}

/// `f` of the start of each cache line that `s[start .. start + n]` (the part inside `s`)
/// touches, in address order.
#[inline(always)]
fn each_line<T>(s: &[T], start: usize, n: usize, mut f: impl FnMut(*const u8)) {
    let end = start.saturating_add(n).min(s.len());
    if start >= end {
        return;
    }
    let at = |i: usize| s.as_ptr().wrapping_add(i).cast::<u8>();
    let last = at(end - 1);
    let mut p = at(start);
    p = p.wrapping_sub(p as usize % LINE);
    while p <= last {
        f(p);
        p = p.wrapping_add(LINE);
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

    /// 64 f32 (four lines) starting on a line.
    #[repr(align(64))]
    struct Lines([f32; 64]);

    fn lines(s: &[f32], start: usize, n: usize) -> Vec<usize> {
        let base = s.as_ptr() as usize;
        let mut v = vec![];
        each_line(s, start, n, |p| v.push((p as usize).wrapping_sub(base)));
        v
    }

    #[test]
    fn a_span_asks_for_each_line_it_touches_once() {
        let a = Lines([1.0; 64]);
        let s = &a.0[..];
        assert_eq!(lines(s, 0, 16), [0]);
        assert_eq!(lines(s, 0, 17), [0, 64]);
        assert_eq!(lines(s, 8, 16), [0, 64]);
        assert_eq!(lines(s, 0, 64), [0, 64, 128, 192]);
        // Clipped to the slice, and nothing outside it.
        assert_eq!(lines(s, 60, 100), [192]);
        assert_eq!(lines(s, 64, 10), Vec::<usize>::new());
        assert_eq!(lines(s, usize::MAX - 1, 10), Vec::<usize>::new());
        // A slice that starts mid-line: its first line starts before it.
        let t = &a.0[4..];
        let before = (t.as_ptr() as usize - s.as_ptr() as usize).wrapping_neg();
        assert_eq!(lines(t, 0, 12), [before]);
        assert_eq!(lines(t, 0, 13), [before, before.wrapping_add(64)]);
        span(s, 0, 64);
        cell(s, 63);
        cell(s, 64);
    }
}
