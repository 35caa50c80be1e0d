//! Wider vector lanes for the hot loops, chosen at run time.
//!
//! The crate is built for the baseline x86-64 instruction set (SSE2: 2 f64 or 4 f32 lanes), so a
//! binary, or an app embedding the plugin, runs on any x86-64 machine. The few loops where a
//! mission's time goes (the sensor disc update of MODEL.md section 3, the exps of the initial
//! maps, the geodesic field's sweeps) run inside [`wide`], which calls them from a function
//! compiled for AVX-512 (8 f64 or 16 f32 lanes) or AVX2 (4 or 8) when the CPU has it. The results
//! are the same bits either way: Rust never reorders or fuses floating-point operations (no
//! fast-math, no FMA contraction), so a wider vector does exactly the arithmetic of a narrower
//! one, lane by lane; `tests/determinism.rs` compares every width this CPU has, and
//! `tests/pin.rs` pins a mission's output.

use std::sync::atomic::{AtomicU8, Ordering};

/// The vector instruction sets [`wide`] can run its loops in, narrowest first.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Lanes {
    /// The baseline the crate is built for (SSE2 on x86-64).
    Baseline,
    /// AVX2.
    Avx2,
    /// AVX-512 (F, VL, DQ and BW).
    Avx512,
}

impl Lanes {
    const ALL: [Lanes; 3] = [Lanes::Baseline, Lanes::Avx2, Lanes::Avx512];

    /// The widest this CPU supports.
    pub fn detected() -> Self {
        #[cfg(target_arch = "x86_64")]
        {
            use std::arch::is_x86_feature_detected as has;
            if has!("avx512f") && has!("avx512vl") && has!("avx512dq") && has!("avx512bw") {
                return Lanes::Avx512;
            }
            if has!("avx2") {
                return Lanes::Avx2;
            }
        }
        Lanes::Baseline
    }

    /// Every width this CPU can run, narrowest first (for comparing them).
    pub fn available() -> Vec<Self> {
        let top = Self::detected();
        Self::ALL.into_iter().filter(|l| *l <= top).collect()
    }
}

/// The widest lanes allowed (a `Lanes` as u8); `u8::MAX` until first use: the detected width.
static LIMIT: AtomicU8 = AtomicU8::new(u8::MAX);

/// Run every [`wide`] loop in at most `lanes` from now on (the CPU's own limit still applies).
/// For the tests that every width gives the same bytes, to measure the difference, or to keep a
/// machine that slows its clock for 512-bit vectors on AVX2; the results never depend on it.
pub fn set_max_lanes(lanes: Lanes) {
    LIMIT.store(lanes.min(Lanes::detected()) as u8, Ordering::Relaxed);
}

/// The lanes [`wide`] runs in now.
pub fn active() -> Lanes {
    let mut l = LIMIT.load(Ordering::Relaxed);
    if l == u8::MAX {
        l = Lanes::detected() as u8;
        LIMIT.store(l, Ordering::Relaxed);
    }
    Lanes::ALL[l as usize]
}

/// Run `f` compiled for the widest lanes allowed on this CPU (see [`active`]).
///
/// `f`'s body, and the `#[inline]` functions it calls, are inlined into the wide function and
/// vectorised there; calls that are not inlined run the baseline code.
#[inline(always)]
pub fn wide<R>(f: impl FnOnce() -> R) -> R {
    #[cfg(target_arch = "x86_64")]
    {
        match active() {
            // SAFETY: `active` never exceeds what `Lanes::detected` found on this CPU.
            Lanes::Avx512 => return unsafe { avx512(f) },
            // SAFETY: as above.
            Lanes::Avx2 => return unsafe { avx2(f) },
            Lanes::Baseline => {}
        }
    }
    f()
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn avx2<R>(f: impl FnOnce() -> R) -> R {
    f()
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx512vl,avx512dq,avx512bw,avx2")]
fn avx512<R>(f: impl FnOnce() -> R) -> R {
    f()
}
