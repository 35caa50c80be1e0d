//! The natural logarithm, bit-identical to `libm::log` and branch-free, so loops of it vectorise
//! (the last step of the initial map's log-sum-exp, eqs. 3-7: one log per cell).
//!
//! This is FreeBSD's `e_log.c`, as the `libm` crate has it, without its special-case branches:
//! for a positive, normal, finite argument the general path is the one libm takes (its x = 1
//! shortcut returns +0, as the general path does), so the result is libm's bit for bit.
//! [`ln_in_place`] hands any other argument (zero, negative, subnormal, infinite, NaN) to libm.

// libm's constants, by their bits (the hexadecimal values its source gives).
const LN2_HI: f64 = f64::from_bits(0x3fe6_2e42_fee0_0000);
const LN2_LO: f64 = f64::from_bits(0x3dea_39ef_3579_3c76);
const LG1: f64 = f64::from_bits(0x3fe5_5555_5555_5593);
const LG2: f64 = f64::from_bits(0x3fd9_9999_9997_fa04);
const LG3: f64 = f64::from_bits(0x3fd2_4924_9422_9359);
const LG4: f64 = f64::from_bits(0x3fcc_71c5_1d8e_78af);
const LG5: f64 = f64::from_bits(0x3fc7_4664_96cb_03de);
const LG6: f64 = f64::from_bits(0x3fc3_9a09_d078_c69f);
const LG7: f64 = f64::from_bits(0x3fc2_f112_df3e_5244);

/// ln x for positive, normal, finite `x`, bit-identical to `libm::log(x)`; anything for others.
#[inline(always)]
pub fn ln(x: f64) -> f64 {
    let ui = x.to_bits();
    // Reduce x into [sqrt(2)/2, sqrt(2)]: x = 2^k (1 + f).
    let hx = ((ui >> 32) as u32).wrapping_add(0x3ff0_0000 - 0x3fe6_a09e);
    let k = ((hx >> 20) as i32) - 0x3ff;
    let hx = (hx & 0x000f_ffff) + 0x3fe6_a09e;
    let x = f64::from_bits((u64::from(hx) << 32) | (ui & 0xffff_ffff));
    let f = x - 1.0;
    let hfsq = 0.5 * f * f;
    let s = f / (2.0 + f);
    let z = s * s;
    let w = z * z;
    let t1 = w * (LG2 + w * (LG4 + w * LG6));
    let t2 = z * (LG1 + w * (LG3 + w * (LG5 + w * LG7)));
    let r = t2 + t1;
    let dk = f64::from(k);
    s * (hfsq + r) + dk * LN2_LO - hfsq + f + dk * LN2_HI
}

/// Replace every value of `xs` by `libm::log` of it, bit for bit: in vector lanes when every
/// value is positive, normal and finite, by libm itself otherwise.
#[inline(always)]
pub fn ln_in_place(xs: &mut [f64]) {
    let plain = xs.iter().fold(true, |all, &x| {
        all & (f64::MIN_POSITIVE..f64::INFINITY).contains(&x)
    });
    if plain {
        for x in xs {
            *x = ln(*x);
        }
    } else {
        for x in xs {
            *x = libm::log(*x);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fast::lanes::{Lanes, set_max_lanes, wide};
    use rand::{RngExt, SeedableRng};

    fn check(x: f64) {
        assert_eq!(
            ln(x).to_bits(),
            libm::log(x).to_bits(),
            "ln({x:e}) = {:e}, libm {:e}",
            ln(x),
            libm::log(x)
        );
    }

    #[test]
    fn equals_libm_at_the_edges() {
        let sqrt_half = std::f64::consts::FRAC_1_SQRT_2;
        for x in [
            f64::MIN_POSITIVE,
            f64::MAX,
            1.0,
            2.0,
            0.5,
            sqrt_half,
            std::f64::consts::SQRT_2,
            std::f64::consts::E,
            40.0,
            1e-300,
            1e300,
        ] {
            for ulps in -4i64..=4 {
                let y = f64::from_bits((x.to_bits() as i64 + ulps) as u64);
                if y >= f64::MIN_POSITIVE && y.is_finite() {
                    check(y);
                }
            }
        }
        assert_eq!(ln(1.0).to_bits(), 0.0f64.to_bits());
    }

    #[test]
    fn equals_libm_on_random_arguments() {
        let mut rng = rand_pcg::Pcg64::seed_from_u64(17);
        for _ in 0..200_000 {
            // Every exponent (random bits), and the initial map's range: sums of 1 to 40 terms.
            let bits: u64 = rng.random_range(0x0010_0000_0000_0000..0x7ff0_0000_0000_0000);
            check(f64::from_bits(bits));
            check(rng.random_range(1.0..41.0));
            check(rng.random_range(0.5..2.0));
        }
    }

    #[test]
    fn in_place_equals_libm_in_every_width_and_for_odd_arguments() {
        let mut rng = rand_pcg::Pcg64::seed_from_u64(23);
        let xs: Vec<f64> = (0..100_000)
            .map(|i| {
                if i % 2 == 0 {
                    rng.random_range(1.0..41.0)
                } else {
                    f64::from_bits(rng.random_range(0x0010_0000_0000_0000..0x7ff0_0000_0000_0000))
                }
            })
            .collect();
        let want: Vec<u64> = xs.iter().map(|&x| libm::log(x).to_bits()).collect();
        for lanes in Lanes::available() {
            let mut got = xs.clone();
            set_max_lanes(lanes);
            wide(|| ln_in_place(&mut got));
            set_max_lanes(Lanes::Avx512);
            let bad = got
                .iter()
                .zip(&want)
                .filter(|(g, w)| g.to_bits() != **w)
                .count();
            assert_eq!(bad, 0, "{lanes:?}: logs differing from libm");
        }
        let odd = [
            0.0,
            -0.0,
            -1.0,
            5e-324,
            1e-310,
            f64::INFINITY,
            f64::NAN,
            3.0,
        ];
        let mut got = odd;
        ln_in_place(&mut got);
        for (g, x) in got.iter().zip(odd) {
            assert_eq!(g.to_bits(), libm::log(x).to_bits(), "ln_in_place({x:e})");
        }
    }
}
