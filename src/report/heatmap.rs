//! Raster maps: resampling a cell grid to pixels, colouring, and colour bars.

use std::ops::Range;

use plotters::coord::Shift;
use plotters::prelude::*;
use rayon::prelude::*;

use super::error::OrRender;
use super::mapchart::font;
use super::palette;

/// Resamples a row-major `mw` x `mh` grid (index `y * mw + x`, y up) to `ow` x `oh` pixels
/// (top row first), each pixel taking the maximum of the cells it covers (or the nearest
/// cell when enlarging). NaN cells are ignored.
///
/// Output rows are computed in parallel; each is independent, so the result does not depend
/// on the number of threads.
pub fn resample_max(map: &[f32], mw: usize, mh: usize, ow: usize, oh: usize) -> Vec<f32> {
    let mut out = vec![f32::NEG_INFINITY; ow * oh];
    if ow == 0 {
        return out;
    }
    let cols: Vec<_> = (0..ow).map(|px| span(px, ow, mw)).collect();
    out.par_chunks_mut(ow).enumerate().for_each(|(py, row)| {
        let rows = span(oh - 1 - py, oh, mh);
        for (o, xs) in row.iter_mut().zip(&cols) {
            *o = max_in(map, mw, xs.clone(), rows.clone());
        }
    });
    out
}

/// The cells (of `n_in`) that output pixel `i` (of `n_out`) covers in [`resample_max`]:
/// at least one, unless `n_in` is 0.
pub fn span(i: usize, n_out: usize, n_in: usize) -> Range<usize> {
    let a = i * n_in / n_out;
    let b = ((i + 1) * n_in / n_out).max(a + 1).min(n_in);
    a..b
}

/// The output pixels (of `n_out`) whose [`span`] meets cells `lo..=hi` (of `n_in > 0`), and
/// possibly a neighbour more on each side.
pub fn covering(lo: usize, hi: usize, n_in: usize, n_out: usize) -> Range<usize> {
    // span(i) starts at floor(i n_in / n_out), which is <= hi only for i <= (hi + 1) n_out / n_in,
    // and it reaches past lo only for i >= floor(lo n_out / n_in) - 1 (a conservative bound,
    // checked by the test below).
    let a = (lo * n_out / n_in).saturating_sub(1);
    let b = ((hi + 1) * n_out / n_in + 1).min(n_out);
    a..b
}

/// Largest non-NaN value of the cells `xs` x `ys` of a row-major `mw`-wide map
/// (negative infinity if none).
pub fn max_in(map: &[f32], mw: usize, xs: Range<usize>, ys: Range<usize>) -> f32 {
    let mut m = f32::NEG_INFINITY;
    for y in ys {
        for &v in &map[y * mw + xs.start..y * mw + xs.end] {
            if v > m {
                m = v;
            }
        }
    }
    m
}

/// Largest finite value of a map (0 if none).
pub fn finite_max(map: &[f32]) -> f32 {
    let m = map
        .iter()
        .copied()
        .filter(|v| v.is_finite())
        .fold(f32::NEG_INFINITY, f32::max);
    if m.is_finite() { m } else { 0.0 }
}

/// How a log-probability is turned into a colour position in [0, 1].
#[derive(Debug, Clone, Copy)]
pub enum Scale {
    /// Linear in P, from 0 to exp(max).
    Linear {
        /// Largest ln P.
        max: f32,
    },
    /// Linear in ln P, clamped to [max - span, max].
    Log {
        /// Largest ln P.
        max: f32,
        /// Width of the range (ln units).
        span: f32,
    },
}

impl Scale {
    /// Colour position of `lnp`.
    pub fn t(self, lnp: f32) -> f64 {
        match self {
            Scale::Linear { max } => ((lnp - max) as f64).exp(),
            Scale::Log { max, span } => ((lnp - (max - span)) / span) as f64,
        }
    }

    /// The colour-bar value range (P or ln P).
    pub fn range(self) -> (f64, f64) {
        match self {
            Scale::Linear { max } => (0.0, (max as f64).exp()),
            Scale::Log { max, span } => ((max - span) as f64, max as f64),
        }
    }
}

/// Colours resampled log-probabilities with viridis.
pub fn colorize(values: &[f32], scale: Scale) -> Vec<[u8; 3]> {
    let lut = palette::viridis_table();
    values
        .iter()
        .map(|&v| {
            let t = scale.t(v);
            let t = if t.is_nan() { 0.0 } else { t.clamp(0.0, 1.0) };
            lut[(t * 255.0).round() as usize]
        })
        .collect()
}

/// Width of the gradient of a colour bar (px).
pub const BAR_PX: u32 = 22;

/// Draws the ticks and labels of a vertical colour bar whose gradient spans rows `y0..y0 + h`
/// at columns `x..x + BAR_PX` of `root`, and its title `desc` above it.
pub fn colorbar_axis<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    (x, y0, h): (i32, i32, i32),
    scale: Scale,
    desc: &str,
) -> Result<(), String> {
    let (lo, hi) = scale.range();
    let linear = matches!(scale, Scale::Linear { .. });
    root.draw(&Text::new(desc.to_string(), (x - 4, y0 - 24), font(14.0)))
        .rd()?;
    let n = 6;
    for i in 0..=n {
        let v = lo + (hi - lo) * i as f64 / n as f64;
        let y = y0 + h - 1 - ((h - 1) as f64 * i as f64 / n as f64).round() as i32;
        let xr = x + BAR_PX as i32;
        root.draw(&PathElement::new(
            vec![(xr, y), (xr + 5, y)],
            BLACK.stroke_width(1),
        ))
        .rd()?;
        let label = if linear {
            readable(v)
        } else {
            format!("{v:.0}")
        };
        root.draw(&Text::new(label, (xr + 8, y - 6), font(12.0)))
            .rd()?;
    }
    Ok(())
}

/// A colour bar's value as a person reads it: `0`, `0.25`, `0.0012`, `3.5 × 10⁻⁶` (three
/// significant digits at most, powers of ten below 0.001 and from 10 000 on).
pub fn readable(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return if v.is_nan() {
            "n/a".into()
        } else {
            format!("{v:.0}")
        };
    }
    let e = v.abs().log10().floor() as i32;
    let trim = |s: String| {
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        }
    };
    if (-3..4).contains(&e) {
        let decimals = (2 - e).max(0) as usize;
        return trim(format!("{v:.decimals$}"));
    }
    let m = v / 10f64.powi(e);
    let sup: String = e
        .to_string()
        .chars()
        .map(|c| match c {
            '-' => '⁻',
            d => ['⁰', '¹', '²', '³', '⁴', '⁵', '⁶', '⁷', '⁸', '⁹'][d as usize - '0' as usize],
        })
        .collect();
    format!("{} × 10{sup}", trim(format!("{m:.2}")))
}

/// A vertical gradient `w` x `h`, high values on top.
pub fn gradient(w: usize, h: usize) -> Vec<[u8; 3]> {
    let mut out = Vec::with_capacity(w * h);
    for y in 0..h {
        let c = palette::viridis(1.0 - y as f64 / (h.max(2) - 1) as f64);
        out.extend(std::iter::repeat_n(c, w));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn resample_takes_the_max_and_flips_y() {
        // 4x2 grid, y = 0 is the bottom row.
        let map = [0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0];
        assert_eq!(resample_max(&map, 4, 2, 2, 1), vec![5.0, 7.0]);
        assert_eq!(
            resample_max(&map, 4, 2, 4, 2),
            vec![4.0, 5.0, 6.0, 7.0, 0.0, 1.0, 2.0, 3.0]
        );
        assert_eq!(resample_max(&map, 4, 2, 8, 1).len(), 8);
    }

    #[test]
    fn covering_holds_every_pixel_that_meets_the_cells() {
        for (n_in, n_out) in [(1000, 470), (10, 470), (470, 470), (7, 3), (3, 7), (1, 5)] {
            for lo in 0..n_in.min(40) {
                for hi in lo..n_in.min(lo + 12) {
                    let c = covering(lo, hi, n_in, n_out);
                    for i in 0..n_out {
                        let s = span(i, n_out, n_in);
                        if s.start <= hi && s.end > lo {
                            assert!(c.contains(&i), "{n_in}->{n_out}: {lo}..={hi} misses {i}");
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn colour_bar_values_read_plainly() {
        assert_eq!(readable(0.0), "0");
        assert_eq!(readable(0.25), "0.25");
        assert_eq!(readable(0.0012), "0.0012");
        assert_eq!(readable(0.003333), "0.00333");
        assert_eq!(readable(12.5), "12.5");
        assert_eq!(readable(3.5e-6), "3.5 × 10⁻⁶");
        assert_eq!(readable(2.0e5), "2 × 10⁵");
    }

    #[test]
    fn log_scale_clamps() {
        let s = Scale::Log {
            max: -5.0,
            span: 30.0,
        };
        assert_eq!(s.t(-5.0), 1.0);
        assert_eq!(s.t(-35.0), 0.0);
        let c = colorize(&[f32::NEG_INFINITY, -100.0, -5.0], s);
        assert_eq!(c[0], palette::viridis(0.0));
        assert_eq!(c[2], palette::viridis(1.0));
    }
}
