//! exp(x) in f64 that vectorises and returns exactly the bits of `libm::exp` (FreeBSD's e_exp.c)
//! over -708 <= x <= 709.
//!
//! The initial maps of eqs. (3)-(7) and the starting sum behind r_TPM (eq. 17) take about three
//! million exps per world. `libm::exp` branches on the argument's range, so a loop of them stays
//! scalar. [`exp`] performs the same operations in the same order on every path that range
//! needs, selecting instead of branching, so LLVM can run a loop of it in vector lanes and every
//! result is bit for bit the one `libm::exp` gives (tested against it below and in
//! `tests/equations.rs`). Outside that range the argument is clamped: callers discard such terms.

// FreeBSD's constants, by their bits (as its source gives them).
const LN2HI: f64 = f64::from_bits(0x3fe6_2e42_fee0_0000);
const LN2LO: f64 = f64::from_bits(0x3dea_39ef_3579_3c76);
const INVLN2: f64 = f64::from_bits(0x3ff7_1547_652b_82fe);
const P1: f64 = f64::from_bits(0x3fc5_5555_5555_553e);
const P2: f64 = f64::from_bits(0xbf66_c16c_16be_bd93);
const P3: f64 = f64::from_bits(0x3f11_566a_af25_de2c);
const P4: f64 = f64::from_bits(0xbebb_bd41_c5d2_6bf1);
const P5: f64 = f64::from_bits(0x3e66_3769_72be_a4d0);

/// 1.5 * 2^52: adding and subtracting it rounds |z| < 2^51 to the nearest integer.
const ROUND: f64 = 6_755_399_441_055_744.0;
/// 2^52 + 1023: k + BIAS holds the biased exponent of 2^k in its low mantissa bits.
const BIAS: f64 = 4_503_599_627_371_519.0;

/// Lowest argument for which [`exp`] equals `libm::exp` (below it the argument is clamped).
pub const EXP_MIN: f64 = -708.0;
/// Highest argument for which [`exp`] equals `libm::exp`.
pub const EXP_MAX: f64 = 709.0;

/// e^x, bit-identical to `libm::exp(x)` for `EXP_MIN <= x <= EXP_MAX`; branch-free.
///
/// libm reduces x = k ln2 + r with k = trunc(x / ln2 +- 1/2) for |x| >= 1.5 ln2, k = +-1 between
/// 0.5 ln2 and 1.5 ln2, and k = 0 below: the first formula gives those same k on the two lower
/// ranges, and with k = 0 the reduction is exact (x - 0 = x), so one path serves all three. The
/// smallest arguments (|x| <= 2^-28) return 1 + x as libm does; the scaling by 2^k is one exact
/// multiplication, as libm's `scalbn` is in this range.
#[inline(always)]
pub fn exp(x: f64) -> f64 {
    let x = x.clamp(EXP_MIN, EXP_MAX);
    let hx = ((x.to_bits() >> 32) as u32) & 0x7fff_ffff;
    // k = trunc(INVLN2 x +- 1/2), as libm's `(int)` cast, but without Rust's saturating float to
    // integer cast, which LLVM can only do one lane at a time: round to the nearest integer by
    // adding and subtracting 1.5 * 2^52 (exact for |z| < 2^51; here |z| < 1024), then step one
    // toward zero where that went past z. NaN stays NaN.
    let z = INVLN2 * x + 0.5f64.copysign(x);
    let near = (z + ROUND) - ROUND;
    let kf = if z >= 0.0 {
        if near > z { near - 1.0 } else { near }
    } else if near < z {
        near + 1.0
    } else {
        near
    };
    let hi = x - kf * LN2HI;
    let lo = kf * LN2LO;
    let r = hi - lo;
    let rr = r * r;
    let c = r - rr * (P1 + rr * (P2 + rr * (P3 + rr * (P4 + rr * P5))));
    let y = 1.0 + (r * c / (2.0 - c) - lo + hi);
    // 2^k: k + 1023 is the low mantissa bits of 2^52 + 1023 + k (exact), shifted to the exponent.
    let scaled = y * f64::from_bits((kf + BIAS).to_bits() << 52);
    if hx <= 0x3e30_0000 { 1.0 + x } else { scaled }
}

/// Replace every value of `xs` by its [`exp`] (a loop that vectorises).
#[inline]
pub fn exp_in_place(xs: &mut [f64]) {
    for x in xs {
        *x = exp(*x);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};

    fn check(x: f64) {
        assert_eq!(
            exp(x).to_bits(),
            libm::exp(x).to_bits(),
            "exp({x:e}) = {:e}, libm {:e}",
            exp(x),
            libm::exp(x)
        );
    }

    #[test]
    fn equals_libm_at_the_range_boundaries() {
        for x in [
            0.0,
            -0.0,
            1e-300,
            -1e-300,
            2f64.powi(-28),
            -(2f64.powi(-28)),
            2f64.powi(-27),
            0.5 * std::f64::consts::LN_2,
            -0.5 * std::f64::consts::LN_2,
            1.5 * std::f64::consts::LN_2,
            -1.5 * std::f64::consts::LN_2,
            1.0,
            -1.0,
            -40.0,
            -60.0,
            -700.0,
            EXP_MIN,
            EXP_MAX,
        ] {
            for ulps in -3i64..=3 {
                let y = f64::from_bits((x.to_bits() as i64 + ulps) as u64);
                if (EXP_MIN..=EXP_MAX).contains(&y) {
                    check(y);
                }
            }
        }
    }

    #[test]
    fn equals_libm_on_random_arguments() {
        let mut rng = rand_pcg::Pcg64::seed_from_u64(5);
        for _ in 0..200_000 {
            check(rng.random_range(EXP_MIN..=EXP_MAX));
            check(rng.random_range(-80.0..=0.0));
            check(rng.random_range(-2.0..=2.0));
        }
    }

    #[test]
    fn in_place_equals_the_scalar() {
        let mut xs: Vec<f64> = (0..1000).map(|i| -0.07 * f64::from(i)).collect();
        let want: Vec<u64> = xs.iter().map(|&x| libm::exp(x).to_bits()).collect();
        exp_in_place(&mut xs);
        assert_eq!(xs.iter().map(|x| x.to_bits()).collect::<Vec<_>>(), want);
    }

    #[test]
    fn vector_lanes_of_every_width_equal_libm() {
        // The loops run in AVX-512 or AVX2 lanes where the CPU has them (fast::lanes): each
        // width's vectorised exp must be libm's bit for bit too.
        use crate::fast::lanes::{Lanes, wide};
        let mut rng = rand_pcg::Pcg64::seed_from_u64(9);
        let xs: Vec<f64> = (0..300_000)
            .map(|i| match i % 3 {
                0 => rng.random_range(EXP_MIN..=EXP_MAX),
                1 => rng.random_range(-80.0..=0.0),
                _ => rng.random_range(-2.0..=2.0),
            })
            .collect();
        let want: Vec<u64> = xs.iter().map(|&x| libm::exp(x).to_bits()).collect();
        for lanes in Lanes::available() {
            let mut got = xs.clone();
            let run = |v: &mut [f64]| wide(|| exp_in_place(v));
            // Forced width for this call only: the limit is process-wide, so restore it.
            crate::fast::lanes::set_max_lanes(lanes);
            run(&mut got);
            crate::fast::lanes::set_max_lanes(Lanes::Avx512);
            let bad = got
                .iter()
                .zip(&want)
                .filter(|(g, w)| g.to_bits() != **w)
                .count();
            assert_eq!(bad, 0, "{lanes:?}: exps differing from libm");
        }
    }
}
