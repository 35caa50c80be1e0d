//! Figure 8 and the paired differences: per-world results of a batch.

use plotters::coord::Shift;
use plotters::prelude::*;
use serde_json::Value;

use super::error::OrRender;
use super::load::{self, BatchData, BatchRow};
use super::mapchart::{font, tick};
use super::palette;

/// Size of each batch figure (px).
pub const SIZE: (u32, u32) = (900, 760);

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
    let pad = ((hi - lo) * 0.1).max(0.5);
    // Extra room on top for the legend.
    (lo - pad, hi + pad + (hi - lo + 2.0 * pad) * 0.7)
}

/// One panel: per-world series (points and lines) with a mean line and CI band each.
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
    let mut chart = ChartBuilder::on(area)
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
        .y_desc(y_desc)
        .y_label_formatter(&tick)
        .x_labels(worlds.clamp(2, 12))
        .x_label_formatter(&|v| format!("{v:.0}"))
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
    for (name, col, pts, (m, clo, chi)) in series {
        let col = *col;
        chart
            .draw_series(std::iter::once(Rectangle::new(
                [(x.0, *clo), (x.1, *chi)],
                col.mix(0.18).filled(),
            )))
            .rd()?
            .label(format!("{name}: mean {m:.2} (95% CI {clo:.2} to {chi:.2})"))
            .legend(move |(x, y)| {
                Rectangle::new([(x, y - 5), (x + 24, y + 5)], col.mix(0.4).filled())
            });
        chart
            .draw_series(DashedLineSeries::new(
                [(x.0, *m), (x.1, *m)],
                8,
                5,
                col.stroke_width(2),
            ))
            .rd()?;
        chart
            .draw_series(LineSeries::new(pts.clone(), col.stroke_width(1)))
            .rd()?
            .label(format!("{name}: per world"))
            .legend(move |(x, y)| {
                EmptyElement::at((x, y))
                    + PathElement::new(vec![(0, 0), (24, 0)], col.stroke_width(1))
                    + Circle::new((12, 0), 4, col.filled())
            });
        chart
            .draw_series(pts.iter().map(|&p| Circle::new(p, 4, col.filled())))
            .rd()?;
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .label_font(font(13.0))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK.mix(0.5))
        .draw()
        .rd()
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
                    m.to_uppercase(),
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
                let name = format!("{} - {}", m.to_uppercase(), batch.baseline.to_uppercase());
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
            metric.label,
            batch.baseline.to_uppercase()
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
