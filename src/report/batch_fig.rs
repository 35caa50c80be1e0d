//! Figure 8 and the paired differences: per-world results of a batch.

use plotters::coord::Shift;
use plotters::prelude::*;
use serde_json::Value;

use super::error::OrRender;
use super::load::{self, BatchData, BatchRow};
use super::mapchart::{Mark, draw_legend, font, tick};
use super::palette;

/// Size of each batch figure (px): the charts, and the legend column at their right.
pub const SIZE: (u32, u32) = (1240, 760);
/// Width of the legend column (px).
const LEGEND_W: u32 = 360;

/// A metric shown in the batch figures.
struct Metric {
    key: &'static str,
    label: &'static str,
    scale: f64,
    get: fn(&BatchRow) -> f64,
}

const METRICS: [Metric; 2] = [
    Metric {
        key: "captured",
        label: "targets captured",
        scale: 1.0,
        get: |r| r.captured,
    },
    Metric {
        key: "coverage",
        label: "coverage r_cov (%)",
        scale: 100.0,
        get: |r| r.coverage,
    },
];

/// One series of a panel: name, colour, (world, value) points and (mean, CI low, CI high).
type Series = (String, RGBColor, Vec<(f64, f64)>, (f64, f64, f64));

/// Mean and 95% CI of `values` (t ≈ 1.96 normal approximation).
fn mean_ci(values: &[f64]) -> (f64, f64, f64) {
    let n = values.len().max(1) as f64;
    let m = values.iter().sum::<f64>() / n;
    let var = values.iter().map(|v| (v - m).powi(2)).sum::<f64>() / (n - 1.0).max(1.0);
    let h = 1.96 * (var / n).sqrt();
    (m, m - h, m + h)
}

/// Mean and CI from the summary (`node.mean`, `node.ci95`) if present, else computed.
fn stats(node: Option<&Value>, mean_key: &str, values: &[f64], scale: f64) -> (f64, f64, f64) {
    let get = |k: &str| node.and_then(|n| n.get(k));
    let mean = get(mean_key).and_then(Value::as_f64);
    let ci = get("ci95")
        .and_then(Value::as_array)
        .and_then(|a| Some((a.first()?.as_f64()?, a.get(1)?.as_f64()?)));
    match (mean, ci) {
        (Some(m), Some((lo, hi))) => (m * scale, lo * scale, hi * scale),
        _ => mean_ci(values),
    }
}

fn range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
        (a.min(v), b.max(v))
    });
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    // The legend has a column of its own: the axis spans the values and their intervals.
    let pad = ((hi - lo) * 0.08).max(0.5);
    (lo - pad, hi + pad)
}

/// `c` mixed with white, `a` of it: the colour of a translucent patch on white.
fn light(c: RGBColor, a: f64) -> RGBColor {
    let m = |v: u8| (f64::from(v) * a + 255.0 * (1.0 - a)).round() as u8;
    RGBColor(m(c.0), m(c.1), m(c.2))
}

/// One panel: per-world series (points: the worlds are independent, nothing joins them) with a
/// mean line and CI band each, and their legend in a column at the right.
fn panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
    y_desc: &str,
    worlds: usize,
    series: &[Series],
    zero_line: bool,
) -> Result<(), String> {
    let all = series
        .iter()
        .flat_map(|s| s.2.iter().map(|p| p.1).chain([s.3.1, s.3.2]))
        .chain(zero_line.then_some(0.0));
    let (lo, hi) = range(all);
    let x = (-0.5, worlds as f64 - 0.5);
    let (w, _) = area.dim_in_pixel();
    let (area, legend_area) = area.split_horizontally(w.saturating_sub(LEGEND_W));
    let mut chart = ChartBuilder::on(&area)
        .caption(title, font(17.0))
        .margin(12)
        .x_label_area_size(44)
        .y_label_area_size(64)
        .build_cartesian_2d(x.0..x.1, lo..hi)
        .rd()?;
    chart
        .configure_mesh()
        .light_line_style(WHITE.mix(0.0))
        .bold_line_style(BLACK.mix(0.1))
        .x_desc("world (Monte Carlo run index)")
        .x_label_formatter(&|v| {
            if (v - v.round()).abs() < 1e-9 {
                format!("{v:.0}")
            } else {
                String::new()
            }
        })
        .y_desc(y_desc)
        .y_label_formatter(&tick)
        .x_labels(worlds.clamp(2, 12))
        .label_style(font(13.0))
        .axis_desc_style(font(14.0))
        .draw()
        .rd()?;
    if zero_line {
        chart
            .draw_series(LineSeries::new(
                [(x.0, 0.0), (x.1, 0.0)],
                BLACK.stroke_width(1),
            ))
            .rd()?;
    }
    let mut entries = Vec::new();
    // Each method's points a little to the side of the world's tick, so equal values show.
    let shift = |i: usize| 0.12 * (i as f64 - (series.len() as f64 - 1.0) / 2.0);
    for (i, (name, col, pts, (m, clo, chi))) in series.iter().enumerate() {
        let col = *col;
        chart
            .draw_series(std::iter::once(Rectangle::new(
                [(x.0, *clo), (x.1, *chi)],
                col.mix(0.18).filled(),
            )))
            .rd()?;
        entries.push((
            Mark::Patch(light(col, 0.4)),
            format!("{name}: mean {m:.2} [{clo:.2}, {chi:.2}]"),
        ));
        entries.push((Mark::Dot(col), format!("{name}: per world")));
        chart
            .draw_series(DashedLineSeries::new(
                [(x.0, *m), (x.1, *m)],
                8,
                5,
                col.stroke_width(2),
            ))
            .rd()?;
        chart
            .draw_series(
                pts.iter()
                    .map(|&(w, v)| Circle::new((w + shift(i), v), 4, col.filled())),
            )
            .rd()?;
    }
    legend_area
        .draw(&Text::new(
            "mean [95% CI] (band, dashed)".to_string(),
            (8, 34),
            font(13.0),
        ))
        .rd()?;
    draw_legend(&legend_area, &entries, 64)
}

fn worlds(batch: &BatchData) -> usize {
    batch.rows.iter().map(|r| r.world + 1).max().unwrap_or(1)
}

/// Figure 8: captured and coverage per world for every method, with mean and CI band.
pub fn per_world<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    batch: &BatchData,
) -> Result<(), String> {
    root.fill(&WHITE).rd()?;
    let panels = root.split_evenly((2, 1));
    for (metric, area) in METRICS.iter().zip(&panels) {
        let series: Vec<_> = batch
            .methods
            .iter()
            .enumerate()
            .map(|(i, m)| {
                let map = load::per_world(&batch.rows, m, metric.get);
                let pts: Vec<(f64, f64)> = map
                    .iter()
                    .map(|(&w, &v)| (w as f64, v * metric.scale))
                    .collect();
                let vals: Vec<f64> = pts.iter().map(|p| p.1).collect();
                let node = batch
                    .summary
                    .pointer(&format!("/methods/{m}/{}", metric.key));
                (
                    m.clone(),
                    palette::category(i),
                    pts,
                    stats(node, "mean", &vals, metric.scale),
                )
            })
            .collect();
        let title = format!("{} per world ({} worlds)", metric.label, worlds(batch));
        panel(area, &title, metric.label, worlds(batch), &series, false)?;
    }
    root.present().rd()
}

/// Paired differences per world (method minus baseline) for captured and coverage.
pub fn differences<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    batch: &BatchData,
) -> Result<(), String> {
    root.fill(&WHITE).rd()?;
    let panels = root.split_evenly((2, 1));
    for (metric, area) in METRICS.iter().zip(&panels) {
        let base = load::per_world(&batch.rows, &batch.baseline, metric.get);
        let series: Vec<_> = batch
            .methods
            .iter()
            .enumerate()
            .filter(|(_, m)| **m != batch.baseline)
            .map(|(i, m)| {
                let map = load::per_world(&batch.rows, m, metric.get);
                let pts: Vec<(f64, f64)> = map
                    .iter()
                    .filter_map(|(w, v)| Some((*w as f64, (v - base.get(w)?) * metric.scale)))
                    .collect();
                let vals: Vec<f64> = pts.iter().map(|p| p.1).collect();
                let node = batch
                    .summary
                    .pointer(&format!("/comparisons/{m}/{}", metric.key));
                let name = format!("{} - {}", m, batch.baseline);
                (
                    name,
                    palette::category(i),
                    pts,
                    stats(node, "mean_diff", &vals, metric.scale),
                )
            })
            .collect();
        let title = format!(
            "Paired difference in {} (method - {})",
            metric.label, batch.baseline
        );
        panel(
            area,
            &title,
            &format!("difference, {}", metric.label),
            worlds(batch),
            &series,
            true,
        )?;
    }
    root.present().rd()
}
