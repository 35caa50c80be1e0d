//! Wider vector lanes for the hot loops, chosen at run time.
//!
//! The crate is built for the baseline x86-64 instruction set (SSE2: 2 f64 or 4 f32 lanes), so a
//! binary, or an app embedding the plugin, runs on any x86-64 machine. The few loops where a
//! mission's time goes (the sensor disc update of MODEL.md section 3, the exps of the initial
//! maps) run inside [`wide`], which calls them from a function compiled for AVX2 (4 f64 or 8 f32
//! lanes) when the CPU has it. The results are the same bits either way: Rust never reorders or
//! fuses floating-point operations (no fast-math, no FMA contraction), so a wider vector does
//! exactly the arithmetic of a narrower one, lane by lane; `tests/pin.rs` pins a mission's output.

static BASELINE_ONLY: AtomicBool = AtomicBool::new(false);

use std::sync::atomic::{AtomicBool, Ordering};

/// Run every [`wide`] loop in the baseline lanes from now on (`true`), or in the widest this CPU
/// has (`false`, the default). For the test that both give the same bytes, and to measure the
/// difference; the results never depend on it.
pub fn set_baseline_only(on: bool) {
    BASELINE_ONLY.store(on, Ordering::Relaxed);
}

/// Run `f` compiled for AVX2 when this CPU supports it, else as it is.
///
/// `f`'s body, and the `#[inline]` functions it calls, are inlined into the AVX2 function and
/// vectorised there; calls that are not inlined run the baseline code.
#[inline(always)]
pub fn wide<R>(f: impl FnOnce() -> R) -> R {
    #[cfg(target_arch = "x86_64")]
    {
        if !BASELINE_ONLY.load(Ordering::Relaxed) && std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU supports AVX2 (checked just above).
            return unsafe { avx2(f) };
        }
    }
    f()
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn avx2<R>(f: impl FnOnce() -> R) -> R {
    f()
}
