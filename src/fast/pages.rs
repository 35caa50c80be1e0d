//! Map storage on huge pages where the OS offers them.
//!
//! A sensor disc touches 2 R_uav + 1 rows of each map, and on a wide map every row lies on its
//! own 4 KiB page: a step of 64 UAVs on a 10000-wide map touches some 19,000 pages per map, far
//! more than the TLB holds, and the geodesic field's sweeps run over the whole map.
//! On Linux the per-cell arrays (maps, field, masks) are therefore allocated with
//! `madvise(MADV_HUGEPAGE)` before they are first written, so transparent huge pages (2 MiB,
//! when the kernel's setting is `madvise` or `always`) back them. Elsewhere, or when the kernel
//! declines, they are ordinary vectors: the values never depend on it.

/// A vector of `n` copies of `value`, on huge pages where available.
pub fn filled<T: Clone>(n: usize, value: T) -> Vec<T> {
    let mut v: Vec<T> = Vec::with_capacity(n);
    advise_huge(v.as_mut_ptr().cast::<u8>(), n * std::mem::size_of::<T>());
    v.resize(n, value);
    v
}

/// Ask for huge pages over the whole 2 MiB pages inside `len` bytes from `ptr`.
#[cfg(target_os = "linux")]
fn advise_huge(ptr: *mut u8, len: usize) {
    const HUGE: usize = 2 << 20;
    if len < 2 * HUGE {
        return;
    }
    let start = (ptr as usize).next_multiple_of(HUGE);
    let end = (ptr as usize + len) / HUGE * HUGE;
    if end > start {
        // SAFETY: [start, end) lies inside the allocation just made; madvise only changes how
        // the kernel backs those pages, never their contents, and a failure is harmless.
        unsafe {
            libc::madvise(start as *mut libc::c_void, end - start, libc::MADV_HUGEPAGE);
        }
    }
}

#[cfg(not(target_os = "linux"))]
fn advise_huge(_ptr: *mut u8, _len: usize) {}

#[cfg(test)]
mod tests {
    #[test]
    fn filled_vectors_have_every_value() {
        for n in [0usize, 1, 1000, 3 << 20] {
            let v = super::filled(n, 7u32);
            assert_eq!(v.len(), n);
            assert!(v.iter().all(|&x| x == 7));
        }
    }
}
