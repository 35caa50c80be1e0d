//! The batch's methods side by side: each method's mean with its 95% CI, one row per method, in
//! panels for targets captured, coverage and the step of the last capture (from
//! `summary.json`'s `methods.<m>.<metric>`).

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use serde_json::Value;

use super::error::OrRender;
use super::load::BatchData;
use super::mapchart::{font, tick};
use super::palette;

/// Batches of at most this many methods get one colour per method (as Figures 3-6), and the
/// per-world and paired-difference figures, which are unreadable with more.
pub const FEW_METHODS: usize = 6;

/// A method's prior and planner, from its name (`mtpm`: the prior with the paper's planner,
/// else `prior+planner`).
pub fn split(method: &str) -> (&str, &str) {
    method.split_once('+').unwrap_or((method, "aco_apf"))
}

/// The colour of each method (in the order of `methods`): one colour per method for a few
/// methods, else one per prior (in order of first appearance), so that the priors read across
/// the planners.
pub fn colours(methods: &[String]) -> Vec<RGBColor> {
    if methods.len() <= FEW_METHODS {
        return (0..methods.len()).map(palette::category).collect();
    }
    let mut priors: Vec<&str> = Vec::new();
    methods
        .iter()
        .map(|m| {
            let p = split(m).0;
            let i = priors.iter().position(|q| *q == p).unwrap_or_else(|| {
                priors.push(p);
                priors.len() - 1
            });
            palette::category(i)
        })
        .collect()
}

/// A panel's metric: its key in `summary.json`, its label, and the factor to its unit.
struct Metric {
    key: &'static str,
    label: &'static str,
    scale: f64,
    /// Smallest padding either side of the values, in the unit shown.
    pad: f64,
}

const METRICS: [Metric; 3] = [
    Metric {
        key: "captured",
        label: "targets captured",
        scale: 1.0,
        pad: 0.5,
    },
    Metric {
        key: "coverage",
        label: "coverage r_cov (%)",
        scale: 100.0,
        pad: 1.0,
    },
    Metric {
        key: "last_capture_step",
        label: "step k of the last capture",
        scale: 1.0,
        pad: 20.0,
    },
];

/// Width of the figure (px).
const WIDTH: u32 = 1100;

/// Size of the figure for `methods` methods (px): rows of 34 px for a few methods, 26 px for
/// more, below the panel titles and above the axes.
pub fn size(methods: usize) -> (u32, u32) {
    let row = if methods <= FEW_METHODS { 34 } else { 26 };
    (WIDTH, 84 + row * methods.max(1) as u32)
}

/// A mean and its 95% CI (`None` with one world).
type MeanCi = (f64, Option<(f64, f64)>);

/// Mean and 95% CI of `metric` for `method`, in its unit.
fn stats(batch: &BatchData, method: &str, metric: &Metric) -> Option<MeanCi> {
    let node = batch
        .summary
        .pointer(&format!("/methods/{method}/{}", metric.key))?;
    let mean = node.get("mean").and_then(Value::as_f64)? * metric.scale;
    let ci = node
        .get("ci95")
        .and_then(Value::as_array)
        .and_then(|a| Some((a.first()?.as_f64()?, a.get(1)?.as_f64()?)))
        .map(|(lo, hi)| (lo * metric.scale, hi * metric.scale));
    Some((mean, ci))
}

/// The figure: a label column with the method names, then one panel per metric.
pub fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    batch: &BatchData,
) -> Result<(), String> {
    root.fill(&WHITE).rd()?;
    let n = batch.methods.len();
    let names: Vec<String> = batch
        .methods
        .iter()
        .map(|m| {
            if *m == batch.baseline {
                format!("{m} (baseline)")
            } else {
                m.clone()
            }
        })
        .collect();
    let longest = names.iter().map(|s| s.chars().count()).max().unwrap_or(4) as u32;
    let label_w = (longest * 8 + 24).clamp(110, 300);
    let (labels, rest) = root.split_horizontally(label_w);
    let colours = colours(&batch.methods);
    let base = batch.methods.iter().position(|m| *m == batch.baseline);
    // Row i from the top: y = n - 1 - i.
    let row_y = |i: usize| (n - 1 - i) as f64;
    let panels = rest.split_evenly((1, METRICS.len()));
    let mut row_px: Vec<i32> = Vec::new();
    for (metric, area) in METRICS.iter().zip(&panels) {
        let values: Vec<Option<MeanCi>> = batch
            .methods
            .iter()
            .map(|m| stats(batch, m, metric))
            .collect();
        let (mut lo, mut hi) = values
            .iter()
            .flatten()
            .flat_map(|(m, ci)| [Some(*m), ci.map(|c| c.0), ci.map(|c| c.1)])
            .flatten()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
                (a.min(v), b.max(v))
            });
        if !lo.is_finite() {
            (lo, hi) = (0.0, 1.0);
        }
        let pad = ((hi - lo) * 0.08).max(metric.pad);
        let x = (
            (lo - pad).max(if lo >= 0.0 { 0.0 } else { f64::MIN }),
            hi + pad,
        );
        let y = (-0.5, n as f64 - 0.5);
        let mut chart = ChartBuilder::on(area)
            .caption(metric.label, font(16.0))
            .margin(10)
            .margin_top(8)
            .x_label_area_size(28)
            .y_label_area_size(0)
            .build_cartesian_2d(x.0..x.1, y.0..y.1)
            .rd()?;
        chart
            .configure_mesh()
            .disable_y_mesh()
            .light_line_style(WHITE.mix(0.0))
            .bold_line_style(BLACK.mix(0.1))
            .x_labels(6)
            .x_label_formatter(&tick)
            .label_style(font(13.0))
            .draw()
            .rd()?;
        if let Some(b) = base {
            let yb = row_y(b);
            chart
                .draw_series(std::iter::once(Rectangle::new(
                    [(x.0, yb - 0.5), (x.1, yb + 0.5)],
                    BLACK.mix(0.07).filled(),
                )))
                .rd()?;
            if let Some((m, _)) = values[b] {
                chart
                    .draw_series(DashedLineSeries::new(
                        [(m, y.0), (m, y.1)],
                        6,
                        4,
                        BLACK.mix(0.6).stroke_width(1),
                    ))
                    .rd()?;
            }
        }
        // Thin separators between the rows.
        chart
            .draw_series((1..n).map(|i| {
                let s = i as f64 - 0.5;
                PathElement::new(vec![(x.0, s), (x.1, s)], BLACK.mix(0.08).stroke_width(1))
            }))
            .rd()?;
        for (i, v) in values.iter().enumerate() {
            let Some((m, ci)) = *v else { continue };
            let (yi, col) = (row_y(i), colours[i]);
            if let Some((clo, chi)) = ci {
                let style = col.stroke_width(2);
                chart
                    .draw_series([
                        PathElement::new(vec![(clo, yi), (chi, yi)], style),
                        PathElement::new(vec![(clo, yi - 0.22), (clo, yi + 0.22)], style),
                        PathElement::new(vec![(chi, yi - 0.22), (chi, yi + 0.22)], style),
                    ])
                    .rd()?;
            }
            chart
                .draw_series([
                    Circle::new((m, yi), 5, col.filled()),
                    Circle::new((m, yi), 5, BLACK.stroke_width(1)),
                ])
                .rd()?;
        }
        if row_px.is_empty() {
            row_px = (0..n)
                .map(|i| chart.backend_coord(&(x.0, row_y(i))).1)
                .collect();
        }
    }
    // The method names, right-aligned against the first panel, level with their rows.
    let (_, ly) = labels.get_base_pixel();
    for (i, name) in names.iter().enumerate() {
        let style = font(13.0).pos(Pos::new(HPos::Right, VPos::Center));
        let at = (label_w as i32 - 6, row_px[i] - ly);
        labels.draw(&Text::new(name.clone(), at, style)).rd()?;
    }
    root.present().rd()
}
