//! Descriptive and paired-comparison statistics for Monte Carlo experiment results.
//!
//! Everything here is `std`-only and panic-free: empty inputs and NaN values produce
//! NaN fields (documented per item) instead of panics. The Wilcoxon signed-rank test
//! follows `scipy.stats.wilcoxon(d, zero_method="wilcox", alternative="two-sided")`
//! with exact p-values for small tie-free samples and a tie/continuity-corrected normal
//! approximation otherwise.

use std::f64::consts::PI;

/// `method` value of [`Wilcoxon`] when the exact null distribution was used.
pub const METHOD_EXACT: &str = "exact";
/// `method` value of [`Wilcoxon`] when the normal approximation was used.
pub const METHOD_NORMAL: &str = "normal approximation with tie and continuity correction";
/// `method` value of [`Wilcoxon`] when the input contained NaN (all statistics are NaN): in a
/// report, a metric no run defines (the least distance to a zone when no UAV ever flew a step).
pub const METHOD_NAN: &str = "undefined (a value is missing or not a number)";

/// Largest number of non-zero differences for which the exact distribution is used.
const EXACT_MAX_N: usize = 50;

/// Summary of one metric over runs.
///
/// For `n == 0` every float field is NaN. For `n == 1`, `std` is 0 and `ci95` is
/// `(mean, mean)`. If any input is NaN, `mean`, `std`, `median` and `ci95` are NaN.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Describe {
    /// Number of observations.
    pub n: usize,
    /// Arithmetic mean.
    pub mean: f64,
    /// Sample standard deviation (divisor `n - 1`); 0 when `n == 1`, NaN when `n == 0`.
    pub std: f64,
    /// Median (average of the two middle values for even `n`).
    pub median: f64,
    /// Two-sided 95% Student-t confidence interval of the mean (df = `n - 1`);
    /// `(mean, mean)` when `n < 2`.
    pub ci95: (f64, f64),
}

/// Result of a two-sided Wilcoxon signed-rank test on paired differences.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Wilcoxon {
    /// Number of differences left after dropping exact zeros (NaN values are counted).
    pub n_nonzero: usize,
    /// Sum of the ranks of positive differences.
    pub w_plus: f64,
    /// Sum of the ranks of negative differences.
    pub w_minus: f64,
    /// Test statistic `min(w_plus, w_minus)`.
    pub statistic: f64,
    /// Two-sided p-value; 1.0 when `n_nonzero == 0`, NaN on NaN input.
    pub p_value: f64,
    /// One of [`METHOD_EXACT`], [`METHOD_NORMAL`] or [`METHOD_NAN`].
    pub method: &'static str,
}

/// Paired comparison of method A against baseline B on the same worlds.
///
/// For `n == 0` all float fields are NaN and the Wilcoxon p-value is 1.0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Paired {
    /// Number of pairs.
    pub n: usize,
    /// Mean of A.
    pub mean_a: f64,
    /// Mean of B (the baseline).
    pub mean_b: f64,
    /// `100 * (mean_a - mean_b) / |mean_b|`; NaN if `mean_b == 0` (or is NaN).
    pub improvement_pct: f64,
    /// Mean of the differences `a[i] - b[i]`.
    pub mean_diff: f64,
    /// Two-sided 95% Student-t confidence interval of the mean difference.
    pub diff_ci95: (f64, f64),
    /// Wilcoxon signed-rank test on the differences `a[i] - b[i]`.
    pub wilcoxon: Wilcoxon,
}

/// Describes a sample: size, mean, sample std, median and t-based 95% CI of the mean.
///
/// Never panics; see [`Describe`] for the empty and NaN conventions.
pub fn describe(xs: &[f64]) -> Describe {
    let n = xs.len();
    if n == 0 {
        return Describe {
            n,
            mean: f64::NAN,
            std: f64::NAN,
            median: f64::NAN,
            ci95: (f64::NAN, f64::NAN),
        };
    }
    let nf = n as f64;
    let mean = xs.iter().sum::<f64>() / nf;
    let median = if xs.iter().any(|x| x.is_nan()) {
        f64::NAN
    } else {
        let mut s = xs.to_vec();
        s.sort_by(f64::total_cmp);
        if n % 2 == 1 {
            s[n / 2]
        } else {
            0.5 * (s[n / 2 - 1] + s[n / 2])
        }
    };
    if n < 2 {
        let std = if mean.is_nan() { f64::NAN } else { 0.0 };
        return Describe {
            n,
            mean,
            std,
            median,
            ci95: (mean, mean),
        };
    }
    let ss: f64 = xs.iter().map(|x| (x - mean) * (x - mean)).sum();
    let std = (ss / (nf - 1.0)).sqrt();
    let half = student_t_quantile(0.975, nf - 1.0) * std / nf.sqrt();
    Describe {
        n,
        mean,
        std,
        median,
        ci95: (mean - half, mean + half),
    }
}

/// Paired comparison of `a` (method) against `b` (baseline); `a[i]` and `b[i]` belong to
/// the same world `i`.
///
/// Returns `Err` if the lengths differ. Empty input gives `Ok` with NaN statistics
/// (see [`Paired`]); NaN values propagate into the affected fields.
pub fn paired(a: &[f64], b: &[f64]) -> Result<Paired, String> {
    if a.len() != b.len() {
        return Err(format!(
            "paired: length mismatch (a has {}, b has {})",
            a.len(),
            b.len()
        ));
    }
    let diffs: Vec<f64> = a.iter().zip(b).map(|(x, y)| x - y).collect();
    let (da, db, dd) = (describe(a), describe(b), describe(&diffs));
    let improvement_pct = if db.mean == 0.0 || db.mean.is_nan() {
        f64::NAN
    } else {
        100.0 * (da.mean - db.mean) / db.mean.abs()
    };
    Ok(Paired {
        n: a.len(),
        mean_a: da.mean,
        mean_b: db.mean,
        improvement_pct,
        mean_diff: dd.mean,
        diff_ci95: dd.ci95,
        wilcoxon: wilcoxon_signed_rank(&diffs),
    })
}

/// Two-sided Wilcoxon signed-rank test of the paired differences `diffs` against a
/// symmetric distribution around zero.
///
/// Zero differences are dropped (SciPy `zero_method="wilcox"`), `|d|` is ranked with
/// average ranks for ties. With no ties and at most 50 non-zero differences the exact
/// null distribution gives `p = min(1, 2 P(W <= statistic))`; otherwise the normal
/// approximation with tie-corrected variance and continuity correction 0.5 is used.
/// No non-zero differences gives `p_value = 1.0`; any NaN gives NaN statistics and
/// [`METHOD_NAN`].
pub fn wilcoxon_signed_rank(diffs: &[f64]) -> Wilcoxon {
    let d: Vec<f64> = diffs.iter().copied().filter(|&x| x != 0.0).collect();
    let n = d.len();
    if d.iter().any(|x| x.is_nan()) {
        let nan = f64::NAN;
        return Wilcoxon {
            n_nonzero: n,
            w_plus: nan,
            w_minus: nan,
            statistic: nan,
            p_value: nan,
            method: METHOD_NAN,
        };
    }
    if n == 0 {
        return Wilcoxon {
            n_nonzero: 0,
            w_plus: 0.0,
            w_minus: 0.0,
            statistic: 0.0,
            p_value: 1.0,
            method: METHOD_EXACT,
        };
    }
    // Average ranks of |d| and the tie-correction term sum(t^3 - t).
    let mut idx: Vec<usize> = (0..n).collect();
    idx.sort_by(|&i, &j| d[i].abs().total_cmp(&d[j].abs()));
    let mut ranks = vec![0.0; n];
    let mut tie_term = 0.0;
    let mut i = 0;
    while i < n {
        let mut j = i + 1;
        while j < n && d[idx[j]].abs() == d[idx[i]].abs() {
            j += 1;
        }
        let avg = (i + j + 1) as f64 / 2.0; // mean of 1-based ranks i+1..=j
        for &k in &idx[i..j] {
            ranks[k] = avg;
        }
        let t = (j - i) as f64;
        tie_term += t * t * t - t;
        i = j;
    }
    let w_plus: f64 = (0..n).filter(|&k| d[k] > 0.0).map(|k| ranks[k]).sum();
    let w_minus: f64 = (0..n).filter(|&k| d[k] < 0.0).map(|k| ranks[k]).sum();
    let statistic = w_plus.min(w_minus);
    let (p_value, method) = if tie_term == 0.0 && n <= EXACT_MAX_N {
        (exact_two_sided_p(n, statistic), METHOD_EXACT)
    } else {
        let nf = n as f64;
        let mn = nf * (nf + 1.0) / 4.0;
        let var = nf * (nf + 1.0) * (2.0 * nf + 1.0) / 24.0 - tie_term / 48.0;
        let dev = statistic - mn;
        let p = if var > 0.0 {
            let corr = if dev > 0.0 {
                0.5
            } else if dev < 0.0 {
                -0.5
            } else {
                0.0
            };
            let z = (dev - corr) / var.sqrt();
            (2.0 * normal_cdf(-z.abs())).min(1.0)
        } else {
            1.0
        };
        (p, METHOD_NORMAL)
    };
    Wilcoxon {
        n_nonzero: n,
        w_plus,
        w_minus,
        statistic,
        p_value,
        method,
    }
}

/// Exact two-sided p-value `min(1, 2 P(W <= t))` of the signed-rank statistic for `n`
/// untied ranks, by dynamic programming over rank sums (counts exact for `n <= 50`).
fn exact_two_sided_p(n: usize, t: f64) -> f64 {
    let max_sum = n * (n + 1) / 2;
    let mut counts = vec![0.0f64; max_sum + 1];
    counts[0] = 1.0;
    for r in 1..=n {
        for s in (r..=max_sum).rev() {
            counts[s] += counts[s - r];
        }
    }
    let k = (t.round().max(0.0) as usize).min(max_sum);
    let cdf = counts[..=k].iter().sum::<f64>() / 2f64.powi(n as i32);
    (2.0 * cdf).min(1.0)
}

/// Quantile (inverse CDF) of Student's t distribution with `df` degrees of freedom.
///
/// Solves the CDF (regularized incomplete beta by continued fraction) with bracketed
/// Newton iterations, accurate to about 1e-9 or better for `df >= 1` (any `df > 0`
/// works). `df = 1` and `df = 2` use closed forms, `df > 1e4` the Cornish-Fisher
/// expansion (A&S 26.7.5) and `df = +inf` the normal quantile. Returns `-inf`/`+inf`
/// for `p = 0`/`1`, and NaN for `p` outside `[0, 1]`, `df <= 0` or NaN arguments.
pub fn student_t_quantile(p: f64, df: f64) -> f64 {
    if p.is_nan() || df.is_nan() || !(0.0..=1.0).contains(&p) || df <= 0.0 {
        return f64::NAN;
    }
    if p == 0.0 {
        return f64::NEG_INFINITY;
    }
    if p == 1.0 {
        return f64::INFINITY;
    }
    if df.is_infinite() {
        return normal_quantile(p);
    }
    if df > 1e4 {
        return t_cornish_fisher(p, df);
    }
    let q = p.min(1.0 - p); // tail probability
    if q == 0.5 {
        return 0.0;
    }
    let t = if df == 1.0 {
        1.0 / (PI * q).tan()
    } else if df == 2.0 {
        (1.0 - 2.0 * q) * (2.0 / (4.0 * q * (1.0 - q))).sqrt()
    } else {
        t_upper_solve(q, df)
    };
    if p < 0.5 { -t } else { t }
}

/// Cornish-Fisher expansion of the t quantile in powers of 1/df (A&S 26.7.5).
fn t_cornish_fisher(p: f64, df: f64) -> f64 {
    let x = normal_quantile(p);
    let x2 = x * x;
    let g1 = (x2 + 1.0) * x / 4.0;
    let g2 = ((5.0 * x2 + 16.0) * x2 + 3.0) * x / 96.0;
    let g3 = (((3.0 * x2 + 19.0) * x2 + 17.0) * x2 - 15.0) * x / 384.0;
    let g4 = ((((79.0 * x2 + 776.0) * x2 + 1482.0) * x2 - 1920.0) * x2 - 945.0) * x / 92160.0;
    x + (g1 + (g2 + (g3 + g4 / df) / df) / df) / df
}

/// Upper-tail probability `P(T > t)` for `t >= 0`.
fn t_upper_tail(t: f64, df: f64) -> f64 {
    let r = t * t / df;
    let (x, y) = (1.0 / (1.0 + r), r / (1.0 + r));
    0.5 * reg_inc_beta(df / 2.0, 0.5, x, y)
}

/// Density of Student's t distribution.
fn t_pdf(t: f64, df: f64) -> f64 {
    (ln_gamma((df + 1.0) / 2.0)
        - ln_gamma(df / 2.0)
        - 0.5 * (df * PI).ln()
        - (df + 1.0) / 2.0 * (t * t / df).ln_1p())
    .exp()
}

/// Positive `t` with `P(T > t) = q` for `0 < q < 0.5`: bracketed Newton/bisection.
fn t_upper_solve(q: f64, df: f64) -> f64 {
    let (mut lo, mut hi) = (0.0f64, 1.0f64);
    while t_upper_tail(hi, df) > q && hi < f64::MAX / 4.0 {
        lo = hi;
        hi *= 2.0;
    }
    let guess = t_cornish_fisher(1.0 - q, df);
    let mut t = if guess > lo && guess < hi {
        guess
    } else {
        0.5 * (lo + hi)
    };
    for _ in 0..300 {
        let f = t_upper_tail(t, df) - q;
        if f == 0.0 {
            return t;
        }
        if f > 0.0 {
            lo = t;
        } else {
            hi = t;
        }
        let newton = t + f / t_pdf(t, df);
        let next = if newton > lo && newton < hi && newton.is_finite() {
            newton
        } else {
            0.5 * (lo + hi)
        };
        if (next - t).abs() <= 1e-15 * t.abs() || hi - lo <= 1e-15 * hi {
            return next;
        }
        t = next;
    }
    t
}

/// Quantile (inverse CDF) of the standard normal distribution.
///
/// Acklam's rational approximation (relative error ~1e-9) refined by one Halley step
/// using an `erfc` computed from the incomplete gamma function; close to full double
/// precision. Returns `-inf`/`+inf` for `p = 0`/`1` and NaN outside `[0, 1]`.
pub fn normal_quantile(p: f64) -> f64 {
    if p.is_nan() || !(0.0..=1.0).contains(&p) {
        return f64::NAN;
    }
    if p == 0.0 {
        return f64::NEG_INFINITY;
    }
    if p == 1.0 {
        return f64::INFINITY;
    }
    let q = p.min(1.0 - p);
    if q == 0.5 {
        return 0.0;
    }
    let mut x = acklam_lower(q);
    let e = normal_cdf(x) - q;
    let u = e * (2.0 * PI).sqrt() * (0.5 * x * x).exp();
    if u.is_finite() {
        x -= u / (1.0 + 0.5 * x * u);
    }
    if p < 0.5 { x } else { -x }
}

/// Acklam's approximation of the normal quantile for `0 < q <= 0.5`.
fn acklam_lower(q: f64) -> f64 {
    const A: [f64; 6] = [
        -3.969683028665376e+01,
        2.209460984245205e+02,
        -2.759285104469687e+02,
        1.38357751867269e+02,
        -3.066479806614716e+01,
        2.506628277459239e+00,
    ];
    const B: [f64; 5] = [
        -5.447609879822406e+01,
        1.615858368580409e+02,
        -1.556989798598866e+02,
        6.680131188771972e+01,
        -1.328068155288572e+01,
    ];
    const C: [f64; 6] = [
        -7.784894002430293e-03,
        -3.223964580411365e-01,
        -2.400758277161838e+00,
        -2.549732539343734e+00,
        4.374664141464968e+00,
        2.938163982698783e+00,
    ];
    const D: [f64; 4] = [
        7.784695709041462e-03,
        3.224671290700398e-01,
        2.445134137142996e+00,
        3.754408661907416e+00,
    ];
    if q < 0.02425 {
        let r = (-2.0 * q.ln()).sqrt();
        (((((C[0] * r + C[1]) * r + C[2]) * r + C[3]) * r + C[4]) * r + C[5])
            / ((((D[0] * r + D[1]) * r + D[2]) * r + D[3]) * r + 1.0)
    } else {
        let s = q - 0.5;
        let r = s * s;
        (((((A[0] * r + A[1]) * r + A[2]) * r + A[3]) * r + A[4]) * r + A[5]) * s
            / (((((B[0] * r + B[1]) * r + B[2]) * r + B[3]) * r + B[4]) * r + 1.0)
    }
}

/// Standard normal CDF `Phi(x) = erfc(-x / sqrt 2) / 2`.
fn normal_cdf(x: f64) -> f64 {
    0.5 * erfc(-x / std::f64::consts::SQRT_2)
}

/// Complementary error function via `erfc(x) = Q(1/2, x^2)` for `x >= 0`.
fn erfc(x: f64) -> f64 {
    if x.is_nan() {
        return f64::NAN;
    }
    if x < 0.0 {
        return 2.0 - erfc(-x);
    }
    let z = x * x;
    if z == 0.0 {
        return 1.0;
    }
    if z.is_infinite() {
        return 0.0;
    }
    const A: f64 = 0.5;
    let ln_front = -z + A * z.ln() - 0.5 * PI.ln(); // ln(z^a e^-z / Gamma(a))
    if z < A + 1.0 {
        // Series for the lower regularized gamma P(a, z).
        let (mut ap, mut del) = (A, 1.0 / A);
        let mut sum = del;
        for _ in 0..500 {
            ap += 1.0;
            del *= z / ap;
            sum += del;
            if del.abs() < sum.abs() * 1e-17 {
                break;
            }
        }
        1.0 - sum * ln_front.exp()
    } else {
        // Continued fraction (modified Lentz) for the upper regularized gamma Q(a, z).
        const TINY: f64 = 1e-300;
        let mut b = z + 1.0 - A;
        let mut c = 1.0 / TINY;
        let mut d = 1.0 / b;
        let mut h = d;
        for i in 1..500 {
            let an = -(i as f64) * (i as f64 - A);
            b += 2.0;
            d = an * d + b;
            if d.abs() < TINY {
                d = TINY;
            }
            c = b + an / c;
            if c.abs() < TINY {
                c = TINY;
            }
            d = 1.0 / d;
            let del = d * c;
            h *= del;
            if (del - 1.0).abs() < 1e-16 {
                break;
            }
        }
        ln_front.exp() * h
    }
}

/// Natural log of the gamma function for `x > 0` (Lanczos, g = 7, n = 9).
fn ln_gamma(x: f64) -> f64 {
    const G: [f64; 9] = [
        0.999_999_999_999_809_9,
        676.520_368_121_885_1,
        -1_259.139_216_722_402_8,
        771.323_428_777_653_1,
        -176.615_029_162_140_6,
        12.507_343_278_686_905,
        -0.138_571_095_265_720_12,
        9.984_369_578_019_572e-6,
        1.505_632_735_149_311_6e-7,
    ];
    if x < 0.5 {
        return (PI / (PI * x).sin()).ln() - ln_gamma(1.0 - x);
    }
    let x = x - 1.0;
    let mut a = G[0];
    let t = x + 7.5;
    for (i, &g) in G.iter().enumerate().skip(1) {
        a += g / (x + i as f64);
    }
    0.5 * (2.0 * PI).ln() + (x + 0.5) * t.ln() - t + a.ln()
}

/// Regularized incomplete beta `I_x(a, b)`, given both `x` and `y = 1 - x` for accuracy.
fn reg_inc_beta(a: f64, b: f64, x: f64, y: f64) -> f64 {
    if x <= 0.0 {
        return 0.0;
    }
    if y <= 0.0 {
        return 1.0;
    }
    let ln_front = a * x.ln() + b * y.ln() - (ln_gamma(a) + ln_gamma(b) - ln_gamma(a + b));
    if x < (a + 1.0) / (a + b + 2.0) {
        ln_front.exp() * beta_cf(a, b, x) / a
    } else {
        1.0 - ln_front.exp() * beta_cf(b, a, y) / b
    }
}

/// Continued fraction for the incomplete beta function (modified Lentz).
fn beta_cf(a: f64, b: f64, x: f64) -> f64 {
    const TINY: f64 = 1e-300;
    let clamp = |v: f64| if v.abs() < TINY { TINY } else { v };
    let (qab, qap, qam) = (a + b, a + 1.0, a - 1.0);
    let mut c = 1.0;
    let mut d = 1.0 / clamp(1.0 - qab * x / qap);
    let mut h = d;
    for m in 1..20_000 {
        let m = m as f64;
        let m2 = 2.0 * m;
        let aa = m * (b - m) * x / ((qam + m2) * (a + m2));
        d = 1.0 / clamp(1.0 + aa * d);
        c = clamp(1.0 + aa / c);
        h *= d * c;
        let aa = -(a + m) * (qab + m) * x / ((a + m2) * (qap + m2));
        d = 1.0 / clamp(1.0 + aa * d);
        c = clamp(1.0 + aa / c);
        let del = d * c;
        h *= del;
        if (del - 1.0).abs() < 1e-16 {
            break;
        }
    }
    h
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(got: f64, want: f64, rel: f64) {
        let tol = rel * want.abs().max(1.0);
        assert!(
            (got - want).abs() <= tol,
            "got {got:.17e}, want {want:.17e}, |diff| {:.3e} > tol {tol:.1e}",
            (got - want).abs()
        );
    }

    // Reference values below come from SciPy 1.17.1 (numpy 2.4.6) unless noted.

    #[test]
    fn describe_even_sample() {
        // np.std(ddof=1), np.median, st.t.interval(0.95, 5, mean, st.sem(x))
        let d = describe(&[2.0, 4.0, 4.0, 5.0, 7.0, 9.0]);
        assert_eq!(d.n, 6);
        close(d.mean, 31.0 / 6.0, 1e-15);
        close(d.std, 2.48327740429189, 1e-14);
        assert_eq!(d.median, 4.5);
        close(d.ci95.0, 2.5606268548543683, 1e-12);
        close(d.ci95.1, 7.772706478478966, 1e-12);
    }

    #[test]
    fn describe_odd_sample_unsorted() {
        let d = describe(&[8.0, 1.0, 3.0]);
        assert_eq!((d.n, d.mean, d.median), (3, 4.0, 3.0));
        close(d.std, 13f64.sqrt(), 1e-15); // hand: var = (9 + 1 + 16) / 2 = 13
        close(d.ci95.0, -4.956685895029597, 1e-12);
        close(d.ci95.1, 12.956685895029597, 1e-12);
    }

    #[test]
    fn describe_edge_cases() {
        let e = describe(&[]);
        assert_eq!(e.n, 0);
        assert!(e.mean.is_nan() && e.std.is_nan() && e.median.is_nan());
        assert!(e.ci95.0.is_nan() && e.ci95.1.is_nan());
        let one = describe(&[3.5]);
        assert_eq!(
            one,
            Describe {
                n: 1,
                mean: 3.5,
                std: 0.0,
                median: 3.5,
                ci95: (3.5, 3.5)
            }
        );
        let nan = describe(&[1.0, f64::NAN, 2.0]);
        assert_eq!(nan.n, 3);
        assert!(nan.mean.is_nan() && nan.std.is_nan() && nan.median.is_nan());
        assert!(nan.ci95.0.is_nan());
    }

    #[test]
    fn t_quantiles_match_scipy() {
        // st.t.ppf(p, df)
        let cases = [
            (0.975, 1.0, 12.706204736174694),
            (0.975, 2.0, 4.302652729749462),
            (0.975, 5.0, 2.5705818356363146),
            (0.975, 29.0, 2.045229642132703),
            (0.975, 1000.0, 1.9623390808264083),
            (0.975, 1e5, 1.9599877075346095),
            (0.9, 5000.0, 1.2817209053357181),
            (0.999, 1e5, 3.0903138094272378),
            (0.975, 1e7, 1.959964221767205),
            (0.995, 3.0, 5.840909309733355),
            (0.6, 1.5, 0.30074539256979543),
            (0.025, 10.0, -2.2281388519862753),
            (0.9999, 1.0, 3183.098757118502),
            (1e-12, 7.0, -104.02182926264722),
            (0.975, 0.5, 164.55767348048818),
        ];
        for (p, df, want) in cases {
            close(student_t_quantile(p, df), want, 1e-10);
        }
        // General solver agrees with the closed forms and the large-df expansion.
        close(t_upper_solve(0.025, 1.0), 12.706204736174694, 1e-10);
        close(t_upper_solve(0.025, 2.0), 4.302652729749462, 1e-10);
        close(t_upper_solve(0.001, 1e5), 3.0903138094272378, 1e-10);
        assert_eq!(student_t_quantile(0.5, 7.0), 0.0);
        assert_eq!(student_t_quantile(1.0, 7.0), f64::INFINITY);
        assert_eq!(student_t_quantile(0.0, 7.0), f64::NEG_INFINITY);
        close(
            student_t_quantile(0.975, f64::INFINITY),
            1.959963984540054,
            1e-14,
        );
        for (p, df) in [
            (f64::NAN, 3.0),
            (0.5, f64::NAN),
            (1.5, 3.0),
            (0.5, 0.0),
            (0.5, -1.0),
        ] {
            assert!(student_t_quantile(p, df).is_nan());
        }
    }

    #[test]
    fn normal_quantiles_match_scipy() {
        // st.norm.ppf(p)
        let cases = [
            (0.975, 1.959963984540054),
            (0.01, -2.3263478740408408),
            (1e-10, -6.361340902404056),
            (0.999999, 4.753424308817087),
            (1e-300, -37.0470962993612),
        ];
        for (p, want) in cases {
            close(normal_quantile(p), want, 1e-13);
        }
        assert_eq!(normal_quantile(0.5), 0.0);
        assert!(normal_quantile(f64::NAN).is_nan() && normal_quantile(-0.1).is_nan());
        assert_eq!(normal_quantile(1.0), f64::INFINITY);
    }

    #[test]
    fn wilcoxon_exact_no_ties() {
        // st.wilcoxon(d, method="exact") -> statistic 9.0, pvalue 0.064453125 (= 66/1024)
        let d = [1.5, -0.3, 2.2, 4.1, -1.7, 0.9, 3.3, 2.8, -0.6, 1.1];
        let w = wilcoxon_signed_rank(&d);
        assert_eq!(
            (w.n_nonzero, w.w_plus, w.w_minus, w.statistic),
            (10, 46.0, 9.0, 9.0)
        );
        assert_eq!(w.method, METHOD_EXACT);
        close(w.p_value, 0.064453125, 1e-15);
        // Hand check via scipy too: ranks 1..8, negatives at ranks 2 and 4 -> W = 6, p = 0.109375.
        let w = wilcoxon_signed_rank(&[1.0, -2.0, 3.0, -4.0, 5.0, 6.0, 7.0, 8.0]);
        assert_eq!(w.statistic, 6.0);
        close(w.p_value, 0.109375, 1e-15);
    }

    #[test]
    fn wilcoxon_ties_and_zeros_normal_approx() {
        // st.wilcoxon(d, zero_method="wilcox", correction=True, method="approx")
        // -> statistic 10.5, pvalue 0.0497784326822161
        let d = [
            0.0, 1.0, -1.0, 2.0, 2.0, 2.0, -3.0, 4.0, 0.0, 5.0, 5.0, -0.5, 6.0,
        ];
        let w = wilcoxon_signed_rank(&d);
        assert_eq!(
            (w.n_nonzero, w.w_plus, w.w_minus, w.statistic),
            (11, 55.5, 10.5, 10.5)
        );
        assert_eq!(w.method, METHOD_NORMAL);
        close(w.p_value, 0.0497784326822161, 1e-12);
    }

    #[test]
    fn wilcoxon_large_n_uses_normal_approx() {
        // 60 tie-free values: n > 50 -> normal approximation. scipy approx: W = 585, p = 0.015281075670749017
        let d = [
            0.645584, 1.121618, 0.630437, -1.003157, 1.205356, 0.746375, -0.236953, 0.881118,
            0.664572, 0.594132, 0.328422, 0.846713, -0.436454, 0.13709, -0.182119, 0.898846,
            0.339722, 0.007543, -0.481908, 0.042808, 0.308142, 0.024397, 1.594064, 1.306724,
            -2.411162, -1.589013, 0.125228, -0.12219, 0.513643, 0.517322, 2.417839, -0.812021,
            -0.077605, 2.342772, 0.946703, 0.963063, -0.214006, -1.348075, 0.467465, 0.409014,
            -0.927352, -0.383227, 0.227956, -0.644752, 0.20173, 0.395483, 0.335586, -0.206292,
            0.893748, 1.191167, 0.620848, -0.51823, 1.031652, -0.20144, 1.179161, -0.771787,
            1.214467, 0.279937, -0.948749, -0.013899,
        ];
        let w = wilcoxon_signed_rank(&d);
        assert_eq!(
            (w.n_nonzero, w.statistic, w.method),
            (60, 585.0, METHOD_NORMAL)
        );
        close(w.w_plus + w.w_minus, 1830.0, 0.0);
        close(w.p_value, 0.015281075670749017, 1e-12);
    }

    #[test]
    fn wilcoxon_edge_cases() {
        for d in [&[][..], &[0.0, 0.0][..]] {
            let w = wilcoxon_signed_rank(d);
            assert_eq!((w.n_nonzero, w.statistic, w.p_value), (0, 0.0, 1.0));
        }
        let w = wilcoxon_signed_rank(&[1.0, f64::NAN]);
        assert!(w.p_value.is_nan() && w.statistic.is_nan());
        assert_eq!(w.method, METHOD_NAN);
        // One non-zero difference: exact, P(W <= 0) = 1/2 -> p = 1.
        assert_eq!(wilcoxon_signed_rank(&[2.0]).p_value, 1.0);
    }

    #[test]
    fn paired_tiny_hand_example() {
        // d = a - b = [2, 0, -1, 4]; mean_a = 11.5, mean_b = 10.25, mean_diff = 1.25,
        // improvement = 100 * 1.25 / 10.25. Zeros dropped -> ranks |-1|=1, 2=2, 4=3:
        // W+ = 5, W- = 1, exact p = 2 * P(W <= 1) = 2 * 2/8 = 0.5 (scipy method="exact" agrees).
        let p = paired(&[10.0, 12.0, 9.0, 15.0], &[8.0, 12.0, 10.0, 11.0]).unwrap();
        assert_eq!(
            (p.n, p.mean_a, p.mean_b, p.mean_diff),
            (4, 11.5, 10.25, 1.25)
        );
        close(p.improvement_pct, 12.195121951219512, 1e-14);
        // st.t.interval(0.95, 3, 1.25, st.sem(d))
        close(p.diff_ci95.0, -2.278307858930696, 1e-12);
        close(p.diff_ci95.1, 4.778307858930696, 1e-12);
        let w = p.wilcoxon;
        assert_eq!(
            (w.n_nonzero, w.w_plus, w.w_minus, w.statistic),
            (3, 5.0, 1.0, 1.0)
        );
        assert_eq!((w.p_value, w.method), (0.5, METHOD_EXACT));
    }

    #[test]
    fn paired_edge_cases() {
        let err = paired(&[1.0, 2.0], &[1.0]).unwrap_err();
        assert!(err.contains("length mismatch"), "{err}");
        let e = paired(&[], &[]).unwrap();
        assert_eq!(e.n, 0);
        assert!(e.mean_a.is_nan() && e.mean_diff.is_nan() && e.improvement_pct.is_nan());
        assert_eq!(e.wilcoxon.p_value, 1.0);
        let z = paired(&[1.0, -1.0], &[2.0, -2.0]).unwrap(); // mean_b == 0
        assert!(z.improvement_pct.is_nan());
        let neg = paired(&[-1.0, -1.0], &[-2.0, -2.0]).unwrap(); // |mean_b| in denominator
        close(neg.improvement_pct, 50.0, 1e-15);
        let n = paired(&[1.0, f64::NAN], &[0.5, 0.5]).unwrap();
        assert!(n.mean_a.is_nan() && n.diff_ci95.0.is_nan() && n.wilcoxon.p_value.is_nan());
    }
}
