//! Figures 5-7: per-step curves of every method's run on one chart (coverage and r_TPM,
//! targets captured, distance to the nearest obstacle).

use plotters::chart::DualCoordChartContext;
use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

use super::error::OrRender;
use super::load::{RunData, StepRow};
use super::mapchart::{font, tick};

/// Size of each curve figure (px).
pub const SIZE: (u32, u32) = (900, 560);

/// One run to draw, with its legend name and colour.
pub struct Curve<'a> {
    /// Legend name.
    pub name: String,
    /// Line colour.
    pub color: RGBColor,
    /// The run.
    pub run: &'a RunData,
}

type Xy = Cartesian2d<RangedCoordf64, RangedCoordf64>;
type Chart<'a, DB> = DualCoordChartContext<'a, DB, Xy, Xy>;

/// A chart over steps (bottom axis) and minutes (top axis); the y axis is labelled up to
/// `label_top` (the room above it is the legend's).
fn step_chart<'a, DB: DrawingBackend>(
    root: &'a DrawingArea<DB, Shift>,
    title: &str,
    curves: &[Curve<'_>],
    y: (f64, f64),
    y_desc: &str,
    label_top: f64,
) -> Result<Chart<'a, DB>, String> {
    let kmax = curves
        .iter()
        .map(|c| c.run.steps.len())
        .max()
        .unwrap_or(1)
        .max(1) as f64;
    let step_s = curves.first().map_or(5.0, |c| c.run.world.step_s);
    let mut chart = ChartBuilder::on(root)
        .caption(title, font(18.0))
        .margin(14)
        .x_label_area_size(46)
        .top_x_label_area_size(46)
        .y_label_area_size(64)
        .build_cartesian_2d(0.0..kmax, y.0..y.1)
        .rd()?
        .set_secondary_coord(0.0..kmax * step_s / 60.0, y.0..y.1);
    chart
        .configure_mesh()
        .light_line_style(WHITE.mix(0.0))
        .bold_line_style(BLACK.mix(0.1))
        .x_label_formatter(&tick)
        .y_label_formatter(&|v| {
            if *v <= label_top * (1.0 + 1e-9) {
                tick(v)
            } else {
                String::new()
            }
        })
        .x_desc(format!("step k (1 step = {step_s} s)"))
        .y_desc(y_desc)
        .label_style(font(13.0))
        .axis_desc_style(font(14.0))
        .draw()
        .rd()?;
    chart
        .configure_secondary_axes()
        .x_label_formatter(&tick)
        .x_desc("mission time (minutes)")
        .label_style(font(13.0))
        .axis_desc_style(font(14.0))
        .draw()
        .rd()?;
    Ok(chart)
}

fn legend<'a, DB: DrawingBackend + 'a>(
    chart: &mut Chart<'a, DB>,
    pos: SeriesLabelPosition,
) -> Result<(), String> {
    chart
        .configure_series_labels()
        .position(pos)
        .label_font(font(14.0))
        .background_style(WHITE.mix(0.9))
        .border_style(BLACK.mix(0.5))
        .draw()
        .rd()
}

fn series(rows: &[StepRow], f: impl Fn(&StepRow) -> f64) -> Vec<(f64, f64)> {
    rows.iter().map(|r| (r.k as f64, f(r))).collect()
}

/// Figure 5: coverage r_cov(k) (solid) and r_TPM(k) (dashed), in percent.
pub fn coverage<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    curves: &[Curve<'_>],
) -> Result<(), String> {
    root.fill(&WHITE).rd()?;
    let mut chart = step_chart(
        root,
        "Coverage r_cov and TPM search rate r_TPM",
        curves,
        (0.0, 100.0),
        "percent (%)",
        100.0,
    )?;
    for c in curves {
        let col = c.color;
        chart
            .draw_series(LineSeries::new(
                series(&c.run.steps, |r| r.coverage * 100.0),
                col.stroke_width(2),
            ))
            .rd()?
            .label(format!("{}: r_cov", c.name))
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], col.stroke_width(2)));
        chart
            .draw_series(DashedLineSeries::new(
                series(&c.run.steps, |r| r.tpm_search_rate * 100.0),
                8,
                5,
                col.stroke_width(2),
            ))
            .rd()?
            .label(format!("{}: r_TPM", c.name))
            .legend(move |(x, y)| {
                EmptyElement::at((x, y))
                    + PathElement::new(vec![(0, 0), (8, 0)], col.stroke_width(2))
                    + PathElement::new(vec![(14, 0), (22, 0)], col.stroke_width(2))
            });
    }
    legend(&mut chart, SeriesLabelPosition::UpperLeft)?;
    root.present().rd()
}

/// Figure 6: targets captured over k.
pub fn captured<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    curves: &[Curve<'_>],
) -> Result<(), String> {
    root.fill(&WHITE).rd()?;
    let targets = curves
        .iter()
        .map(|c| c.run.world.targets.len())
        .max()
        .unwrap_or(1)
        .max(1) as f64;
    let mut chart = step_chart(
        root,
        "Targets captured",
        curves,
        (0.0, targets + 0.5),
        "targets captured",
        targets,
    )?;
    for c in curves {
        let col = c.color;
        let mut pts = Vec::new();
        let mut prev = 0.0;
        for r in &c.run.steps {
            let v = r.captured as f64;
            if v != prev {
                pts.push((r.k as f64, prev));
                prev = v;
            }
            pts.push((r.k as f64, v));
        }
        chart
            .draw_series(LineSeries::new(pts, col.stroke_width(2)))
            .rd()?
            .label(c.name.clone())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], col.stroke_width(2)));
    }
    legend(&mut chart, SeriesLabelPosition::UpperLeft)?;
    root.present().rd()
}

/// Figure 7: minimum distance of any UAV to an obstacle boundary, with R_safe and R_rep.
pub fn obstacle_distance<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    curves: &[Curve<'_>],
) -> Result<(), String> {
    root.fill(&WHITE).rd()?;
    let Some(first) = curves.first() else {
        return Ok(());
    };
    let (r_safe, r_rep) = (first.run.world.r_safe, first.run.world.r_rep);
    let data_max = curves
        .iter()
        .flat_map(|c| c.run.steps.iter().filter_map(|r| r.min_obstacle_distance))
        .fold(0.0, f64::max);
    // Show the whole curve unless a far excursion would squash R_safe and R_rep to the axis.
    let cap = r_rep * 20.0;
    let top = data_max.max(r_rep * 3.0).min(cap);
    let clipped = data_max > cap;
    let desc = if clipped {
        format!(
            "distance to nearest obstacle (cells; clipped at {})",
            tick(&cap)
        )
    } else {
        "distance to nearest obstacle (cells)".to_string()
    };
    // Headroom above the curves for the legend in the upper right corner.
    let rows = curves.len() + 2;
    let mut chart = step_chart(
        root,
        "Minimum distance to an obstacle",
        curves,
        (0.0, top * (1.08 + 0.07 * rows as f64)),
        &desc,
        top,
    )?;
    for c in curves {
        let col = c.color;
        let mut first_segment = true;
        for seg in segments(&c.run.steps) {
            // A distance beyond the cap is drawn at it, as the axis says.
            let seg: Vec<(f64, f64)> = seg.into_iter().map(|(k, d)| (k, d.min(top))).collect();
            let s = chart
                .draw_series(LineSeries::new(seg, col.stroke_width(2)))
                .rd()?;
            if first_segment {
                s.label(c.name.clone()).legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 24, y)], col.stroke_width(2))
                });
                first_segment = false;
            }
        }
    }
    let kmax = curves.iter().map(|c| c.run.steps.len()).max().unwrap_or(1) as f64;
    for (v, name, col) in [
        (r_safe, "R_safe", RGBColor(200, 0, 0)),
        (r_rep, "R_rep", RGBColor(90, 90, 90)),
    ] {
        chart
            .draw_series(DashedLineSeries::new(
                [(0.0, v), (kmax, v)],
                10,
                6,
                col.stroke_width(2),
            ))
            .rd()?
            .label(format!("{name} = {v} cells"))
            .legend(move |(x, y)| {
                EmptyElement::at((x, y))
                    + PathElement::new(vec![(0, 0), (8, 0)], col.stroke_width(2))
                    + PathElement::new(vec![(14, 0), (22, 0)], col.stroke_width(2))
            });
    }
    legend(&mut chart, SeriesLabelPosition::UpperRight)?;
    root.present().rd()
}

/// Runs of consecutive steps that have a distance (the line breaks where none is flying).
fn segments(rows: &[StepRow]) -> Vec<Vec<(f64, f64)>> {
    let mut out = vec![Vec::new()];
    for r in rows {
        match r.min_obstacle_distance {
            Some(d) => out.last_mut().expect("non-empty").push((r.k as f64, d)),
            None if !out.last().expect("non-empty").is_empty() => out.push(Vec::new()),
            None => {}
        }
    }
    out.retain(|s| !s.is_empty());
    out
}
