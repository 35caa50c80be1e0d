//! Shared pieces of the map figures: an equal-aspect chart, legends, colour bars, markers.

use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

use super::error::OrRender;
use super::load::{Obstacle, World};
use super::palette::{self, FAMILY};

/// A chart in cell coordinates.
pub type MapChart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// A text style of the bundled font.
pub fn font(size: f64) -> TextStyle<'static> {
    TextStyle::from((FAMILY, size).into_font()).color(&BLACK)
}

/// Tick label text: integers without decimals, others with at most two.
pub fn tick(v: &f64) -> String {
    if (v - v.round()).abs() < 1e-9 {
        format!("{v:.0}")
    } else {
        let s = format!("{v:.2}");
        s.trim_end_matches('0').to_string()
    }
}

const MARGIN: u32 = 12;
const X_LABELS: u32 = 50;
const Y_LABELS: u32 = 66;

fn builder<'a, 'b, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
) -> ChartBuilder<'a, 'b, DB> {
    let mut b = ChartBuilder::on(area);
    b.margin(MARGIN)
        .x_label_area_size(X_LABELS)
        .y_label_area_size(Y_LABELS);
    b
}

/// Draws `title` at the top of `area` and returns the rest, shrunk so that a map chart built
/// on it has equal x and y scales.
pub fn square_area<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    world: &World,
    title: &str,
) -> Result<DrawingArea<DB, Shift>, String> {
    let (w, h) = (world.width as f64, world.height as f64);
    let area = area.margin(8, 0, 0, 0).titled(title, font(17.0)).rd()?;
    let probe = builder(&area).build_cartesian_2d(0.0..w, 0.0..h).rd()?;
    let (top, bottom, left, right) = equal_aspect_margins(&probe, (w, h));
    Ok(area.margin(top, bottom, left, right))
}

/// The margins (top, bottom, left, right, px) that shrink the area under `probe`, a chart of
/// `(dx, dy)` data units, so that a chart built the same way on what is left has equal x and y
/// scales.
pub fn equal_aspect_margins<DB: DrawingBackend>(
    probe: &MapChart<'_, DB>,
    (dx, dy): (f64, f64),
) -> (u32, u32, u32, u32) {
    let (_, _, pw, ph) = plot_rect(probe);
    let (pw, ph) = (pw as f64, ph as f64);
    let s = (pw / dx).min(ph / dy);
    let ex = (pw - dx * s).max(0.0) as u32;
    let ey = (ph - dy * s).max(0.0) as u32;
    (ey / 2, ey - ey / 2, ex / 2, ex - ex / 2)
}

/// The height of a `w` x `h` map panel cut to the world's aspect: a wide map's panel loses
/// the rows it would leave blank above and below its map (a tall map's keeps `h`); never below
/// `min_h`.
pub fn fitted_height(world: &World, (w, h): (u32, u32), min_h: u32) -> u32 {
    let mut svg = String::new();
    let mut probe = || -> Result<(i32, i32), String> {
        let root = SVGBackend::with_string(&mut svg, (w, h)).into_drawing_area();
        let area = root.margin(8, 0, 0, 0).titled("Title", font(17.0)).rd()?;
        let chart = builder(&area).build_cartesian_2d(0.0..1.0, 0.0..1.0).rd()?;
        let (xr, yr) = chart.plotting_area().get_pixel_range();
        Ok((xr.end - xr.start, yr.end - yr.start))
    };
    let Ok((pw, ph)) = probe() else { return h };
    let need = (f64::from(pw) * world.height as f64 / world.width.max(1) as f64).ceil() as i32;
    let cut = (ph - need).max(0) as u32;
    h.saturating_sub(cut).max(min_h.min(h))
}

/// Builds a map chart (cells on both axes) with axis labels in cells and km.
pub fn map_chart<'a, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    world: &World,
) -> Result<MapChart<'a, DB>, String> {
    let mut chart = builder(area)
        .build_cartesian_2d(0.0..world.width as f64, 0.0..world.height as f64)
        .rd()?;
    let km = world.cell_km;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc(format!("x (cells; 1 cell = {km} km)"))
        .y_desc(format!("y (cells; 1 cell = {km} km)"))
        .label_style(font(13.0))
        .axis_desc_style(font(14.0))
        .x_labels(6)
        .y_labels(6)
        .x_label_formatter(&|v| format!("{v:.0}"))
        .y_label_formatter(&|v| format!("{v:.0}"))
        .set_all_tick_mark_size(5)
        .draw()
        .rd()?;
    Ok(chart)
}

/// Pixel rectangle (x0, y0, w, h) of a chart's plotting area in backend coordinates.
pub fn plot_rect<DB: DrawingBackend>(chart: &MapChart<'_, DB>) -> (i32, i32, usize, usize) {
    let (xr, yr) = chart.plotting_area().get_pixel_range();
    (
        xr.start,
        yr.start,
        (xr.end - xr.start) as usize,
        (yr.end - yr.start) as usize,
    )
}

/// Polygon approximating a circle in data coordinates.
pub fn circle_points(cx: f64, cy: f64, r: f64) -> Vec<(f64, f64)> {
    let n = 72;
    (0..n)
        .map(|i| {
            let a = i as f64 / n as f64 * std::f64::consts::TAU;
            (cx + r * a.cos(), cy + r * a.sin())
        })
        .collect()
}

/// Fills every obstacle in one colour with no outlines, so overlaps show as their union.
pub fn draw_obstacles<DB: DrawingBackend>(
    chart: &mut MapChart<'_, DB>,
    obstacles: &[Obstacle],
) -> Result<(), String> {
    chart
        .draw_series(
            obstacles
                .iter()
                .map(|o| Polygon::new(circle_points(o.x, o.y, o.r), palette::OBSTACLE.filled())),
        )
        .rd()?;
    Ok(())
}

/// Draws airports as black triangles.
pub fn draw_airports<DB: DrawingBackend>(
    chart: &mut MapChart<'_, DB>,
    world: &World,
) -> Result<(), String> {
    chart
        .draw_series(
            world
                .airports
                .iter()
                .map(|a| TriangleMarker::new((a[0], a[1]), 9, BLACK.filled())),
        )
        .rd()?;
    Ok(())
}

/// How a legend entry is drawn.
#[derive(Debug, Clone, Copy)]
pub enum Mark {
    /// A line segment.
    Line(RGBColor),
    /// A filled square patch.
    Patch(RGBColor),
    /// A filled dot with a black outline.
    Dot(RGBColor),
    /// A cross.
    Cross(RGBColor),
    /// A filled triangle.
    Triangle(RGBColor),
    /// A filled square marker with a black outline.
    Square(RGBColor),
}

/// Draws a vertical legend (marks and labels) into `area` starting at its top-left.
pub fn draw_legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    entries: &[(Mark, String)],
    top: i32,
) -> Result<(), String> {
    for (i, (mark, label)) in entries.iter().enumerate() {
        let y = top + i as i32 * 24;
        let c = (18, y);
        match *mark {
            Mark::Line(col) => area.draw(&PathElement::new(
                vec![(6, y), (30, y)],
                col.stroke_width(3),
            )),
            Mark::Patch(col) => area.draw(&Rectangle::new([(8, y - 7), (28, y + 7)], col.filled())),
            Mark::Dot(col) => area
                .draw(&Circle::new(c, 6, col.filled()))
                .and_then(|_| area.draw(&Circle::new(c, 6, BLACK.stroke_width(1)))),
            Mark::Cross(col) => area.draw(&Cross::new(c, 6, col.stroke_width(3))),
            Mark::Triangle(col) => area.draw(&TriangleMarker::new(c, 8, col.filled())),
            Mark::Square(col) => area
                .draw(&Rectangle::new([(12, y - 6), (24, y + 6)], col.filled()))
                .and_then(|_| {
                    area.draw(&Rectangle::new(
                        [(12, y - 6), (24, y + 6)],
                        BLACK.stroke_width(1),
                    ))
                }),
        }
        .rd()?;
        area.draw(&Text::new(label.clone(), (38, y - 8), font(14.0)))
            .rd()?;
    }
    Ok(())
}
