//! The figure of one SAREnv dataset (`swarmsearch sarenv`, `DIR/<dataset>/figure.png`): the
//! heatmap with each planner's paths over it, one panel a planner, and the likelihood score
//! (SAREnv's: the sum of the heatmap over the ground seen) against the distance each UAV has
//! flown.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::error::OrRender;
use super::mapchart::{Mark, draw_legend, equal_aspect_margins, font, plot_rect};
use super::palette;
use super::raster::{Layer, figure_png};
use crate::sarenv::environment::Environment;
use crate::sarenv::metrics::Scorer;
use crate::sarenv::table::Evaluation;

/// One planner's map panel (px).
const PANEL: (u32, u32) = (340, 360);
/// Map panels a row.
const COLUMNS: u32 = 4;
/// The curve panel, right of the maps (px); the legend goes under it.
const CURVE: (u32, u32) = (560, 480);
/// Metres between the points of the likelihood curve.
const CURVE_STEP_M: f64 = 250.0;

/// The figure's size (px) for `planners` planners.
pub fn size(planners: usize) -> (u32, u32) {
    let rows = (planners as u32).div_ceil(COLUMNS).max(1);
    (
        PANEL.0 * COLUMNS + CURVE.0,
        (PANEL.1 * rows).max(CURVE.1 + 240),
    )
}

/// The PNG of `env`'s figure with the plans of `evals` (all on `env`, one team size): one map
/// panel a planner (the heatmap, each UAV's path in its own colour, the last known point), and
/// beside them every planner's likelihood score over the distance flown, against the ceiling.
pub fn figure(env: &Environment, evals: &[&Evaluation]) -> Result<Vec<u8>, String> {
    palette::ensure_font();
    let (w, h) = size(evals.len());
    let (cx, cy) = env.center;
    let km = |v: f64, c: f64| (v - c) / 1000.0;
    let (x0, x1) = (km(env.extent[0], cx), km(env.extent[2], cx));
    let (y0, y1) = (km(env.extent[1], cy), km(env.extent[3], cy));
    let mut svg = String::new();
    let mut rects = Vec::new();
    {
        let root = SVGBackend::with_string(&mut svg, (w, h)).into_drawing_area();
        for (i, e) in evals.iter().enumerate() {
            let (col, row) = (i as u32 % COLUMNS, i as u32 / COLUMNS);
            let panel = root.clone().shrink((PANEL.0 * col, PANEL.1 * row), PANEL);
            let uavs = if e.n == 1 { "UAV" } else { "UAVs" };
            let title = format!("{}, {} {uavs}", e.planner.name(), e.n);
            let area = panel.margin(6, 0, 0, 0).titled(&title, font(15.0)).rd()?;
            let area = square(&area, (x1 - x0, y1 - y0))?;
            let mut chart = ChartBuilder::on(&area)
                .margin(8)
                .x_label_area_size(LABELS.0)
                .y_label_area_size(LABELS.1)
                .build_cartesian_2d(x0..x1, y0..y1)
                .rd()?;
            chart
                .configure_mesh()
                .disable_mesh()
                .x_desc("east (km)")
                .y_desc("north (km)")
                .label_style(font(11.0))
                .axis_desc_style(font(12.0))
                .x_labels(5)
                .y_labels(5)
                .draw()
                .rd()?;
            rects.push(plot_rect(&chart));
            for (u, p) in e.paths.iter().enumerate() {
                let pts: Vec<(f64, f64)> = p.iter().map(|&(x, y)| (km(x, cx), km(y, cy))).collect();
                let style = palette::category(u).stroke_width(1);
                chart.draw_series(LineSeries::new(pts, style)).rd()?;
            }
            chart
                .draw_series(std::iter::once(TriangleMarker::new(
                    (0.0, 0.0),
                    6,
                    BLACK.filled(),
                )))
                .rd()?;
        }
        let right = PANEL.0 * COLUMNS;
        let curve_area = root.clone().shrink((right, 0), CURVE);
        curve(&curve_area, env, evals)?;
        let legend = root
            .clone()
            .shrink((right + 60, CURVE.1), (CURVE.0 - 60, h - CURVE.1));
        let mut entries: Vec<(Mark, String)> = evals
            .iter()
            .enumerate()
            .map(|(i, e)| {
                (
                    Mark::Line(palette::category(i)),
                    format!("{} (curve)", e.planner.name()),
                )
            })
            .collect();
        entries.push((Mark::Triangle(BLACK), "last known point (launch)".into()));
        let [r, g, b] = palette::viridis(1.0);
        entries.push((
            Mark::Patch(RGBColor(r, g, b)),
            "heatmap (square root of the share of its peak)".into(),
        ));
        draw_legend(&legend, &entries, 8)?;
        root.present().rd()?;
    }
    let layers: Vec<Layer> = rects.into_iter().map(|r| heat_layer(env, r)).collect();
    figure_png(&svg, (w, h), &layers)
}

/// Label areas of a map panel (x, y), px.
const LABELS: (u32, u32) = (38, 46);

/// `area` shrunk so that a chart of `(dx, dy)` data units on it has equal scales (as
/// [`super::mapchart::square_area`] does for a world).
fn square<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    (dx, dy): (f64, f64),
) -> Result<DrawingArea<DB, Shift>, String> {
    let probe = ChartBuilder::on(area)
        .margin(8)
        .x_label_area_size(LABELS.0)
        .y_label_area_size(LABELS.1)
        .build_cartesian_2d(0.0..dx, 0.0..dy)
        .rd()?;
    let (top, bottom, left, right) = equal_aspect_margins(&probe, (dx, dy));
    Ok(area.margin(top, bottom, left, right))
}

/// The likelihood score against the distance flown per UAV, one line per planner.
fn curve<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    env: &Environment,
    evals: &[&Evaluation],
) -> Result<(), String> {
    let scorer = Scorer::new(env);
    let curves: Vec<Vec<(f64, f64)>> = evals
        .iter()
        .map(|e| {
            scorer
                .likelihood_curve(&e.paths, CURVE_STEP_M)
                .into_iter()
                .map(|(d, l)| (d / 1000.0, l))
                .collect()
        })
        .collect();
    let dmax = curves
        .iter()
        .flat_map(|c| c.iter().map(|p| p.0))
        .fold(0.0, f64::max)
        .max(1e-3);
    let lmax = evals
        .iter()
        .map(|e| e.ceiling)
        .chain(curves.iter().flat_map(|c| c.iter().map(|p| p.1)))
        .fold(0.0, f64::max)
        .max(1e-6);
    let area = area
        .margin(8, 0, 0, 0)
        .titled("likelihood score over the distance flown", font(17.0))
        .rd()?;
    let mut chart = ChartBuilder::on(&area)
        .margin(16)
        .margin_right(28)
        .x_label_area_size(46)
        .y_label_area_size(60)
        .build_cartesian_2d(0.0..dmax, 0.0..lmax * 1.05)
        .rd()?;
    chart
        .configure_mesh()
        .x_desc("distance flown by each UAV (km)")
        .y_desc("likelihood score")
        .label_style(font(13.0))
        .axis_desc_style(font(14.0))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()
        .rd()?;
    for (i, c) in curves.into_iter().enumerate() {
        chart
            .draw_series(LineSeries::new(c, palette::category(i).stroke_width(2)))
            .rd()?;
    }
    if let Some(ceiling) = evals.first().map(|e| e.ceiling) {
        chart
            .draw_series(DashedLineSeries::new(
                [(0.0, ceiling), (dmax, ceiling)],
                6,
                4,
                BLACK.stroke_width(1),
            ))
            .rd()?;
        chart
            .draw_series(std::iter::once(Text::new(
                "ceiling",
                (dmax * 0.02, ceiling),
                font(12.0),
            )))
            .rd()?;
    }
    Ok(())
}

/// The heatmap under the map panel's plotting area `rect` (x0, y0, w, h): viridis on the
/// square root of each bin's share of the largest (so that the tails show), white outside the
/// disc.
fn heat_layer(env: &Environment, (x0, y0, pw, ph): (i32, i32, usize, usize)) -> Layer {
    let g = &env.heatmap;
    let max = g
        .data
        .iter()
        .copied()
        .fold(0.0, f64::max)
        .max(f64::MIN_POSITIVE);
    let [ex0, ey0, ex1, ey1] = env.extent;
    let mut pixels = Vec::with_capacity(pw * ph);
    for py in 0..ph {
        let y = ey1 - (py as f64 + 0.5) / ph as f64 * (ey1 - ey0);
        let row = ((y - ey0) / env.cell.1).floor();
        for px in 0..pw {
            let x = ex0 + (px as f64 + 0.5) / pw as f64 * (ex1 - ex0);
            let col = ((x - ex0) / env.cell.0).floor();
            let inside =
                row >= 0.0 && col >= 0.0 && (row as usize) < g.height && (col as usize) < g.width;
            let v = if inside {
                g.at(row as usize, col as usize)
            } else {
                0.0
            };
            let dx = x - env.center.0;
            let dy = y - env.center.1;
            pixels.push(if dx * dx + dy * dy > env.radius * env.radius {
                [255; 3]
            } else {
                palette::viridis((v / max).sqrt())
            });
        }
    }
    Layer {
        x: x0,
        y: y0,
        w: pw,
        pixels,
    }
}
