//! Figure 1 (paper Fig. 2): obstacles, target orbits with their direction, airports.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::error::OrRender;
use super::load::{Target, World};
use super::mapchart::{self, MapChart, Mark};
use super::palette;

/// Size of the world figure of a square (or tall) world (px).
pub const SIZE: (u32, u32) = (860, 700);
/// Width of the legend column (px).
pub const LEGEND_W: u32 = 200;

/// Size of the world figure of `world` (px): [`SIZE`], less the blank rows a wide map leaves.
pub fn size(world: &World) -> (u32, u32) {
    let h = mapchart::fitted_height(world, (SIZE.0 - LEGEND_W, SIZE.1), 300);
    (SIZE.0, h)
}

/// Draws the world figure on any plotters backend.
pub fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    world: &World,
    title: &str,
) -> Result<(), String> {
    root.fill(&WHITE).rd()?;
    let (w, h) = root.dim_in_pixel();
    let (map, legend) = root.split_horizontally(w - LEGEND_W);
    let sq = mapchart::square_area(&map, world, title)?;
    let mut chart = mapchart::map_chart(&sq, world)?;
    mapchart::draw_obstacles(&mut chart, &world.obstacles)?;
    draw_orbits(&mut chart, world)?;
    mapchart::draw_airports(&mut chart, world)?;
    let entries = [
        (
            Mark::Patch(palette::OBSTACLE),
            "obstacle (no-fly)".to_string(),
        ),
        (Mark::Line(palette::ORBIT), "target orbit".to_string()),
        (
            Mark::Triangle(palette::ORBIT),
            "direction of motion".to_string(),
        ),
        (
            Mark::Dot(palette::TARGET_FREE),
            "target at k = 0".to_string(),
        ),
        (Mark::Triangle(BLACK), "airport".to_string()),
    ];
    mapchart::draw_legend(&legend, &entries, (h / 2) as i32 - 60)?;
    Ok(())
}

/// Points of a target's orbit ellipse (closed).
pub fn orbit_points(t: &Target) -> Vec<(f64, f64)> {
    let n = 120;
    (0..=n)
        .map(|i| {
            let a = i as f64 / n as f64 * std::f64::consts::TAU;
            (t.rx * a.cos() + t.cx, t.ry * a.sin() + t.cy)
        })
        .collect()
}

/// An arrowhead triangle on the orbit, ahead of the start position, pointing along the motion.
pub fn arrow_points(t: &Target, size: f64) -> Vec<(f64, f64)> {
    let s = t.omega.signum();
    let a = t.phase + s * 0.9;
    let p = (t.rx * a.cos() + t.cx, t.ry * a.sin() + t.cy);
    let (dx, dy) = (-t.rx * a.sin() * s, t.ry * a.cos() * s);
    let n = (dx * dx + dy * dy).sqrt().max(1e-9);
    let (ux, uy) = (dx / n, dy / n);
    let (nx, ny) = (-uy, ux);
    vec![
        (p.0 + ux * size, p.1 + uy * size),
        (
            p.0 - ux * size * 0.5 + nx * size * 0.6,
            p.1 - uy * size * 0.5 + ny * size * 0.6,
        ),
        (
            p.0 - ux * size * 0.5 - nx * size * 0.6,
            p.1 - uy * size * 0.5 - ny * size * 0.6,
        ),
    ]
}

fn draw_orbits<DB: DrawingBackend>(
    chart: &mut MapChart<'_, DB>,
    world: &World,
) -> Result<(), String> {
    let size = world.width.max(world.height) as f64 * 0.018;
    for (i, t) in world.targets.iter().enumerate() {
        chart
            .draw_series(LineSeries::new(
                orbit_points(t),
                palette::ORBIT.stroke_width(2),
            ))
            .rd()?;
        chart
            .draw_series(std::iter::once(Polygon::new(
                arrow_points(t, size),
                palette::ORBIT.filled(),
            )))
            .rd()?;
        let p = t.at(0.0);
        chart
            .draw_series([
                Circle::new(p, 5, palette::TARGET_FREE.filled()),
                Circle::new(p, 5, BLACK.stroke_width(1)),
            ])
            .rd()?;
        chart
            .draw_series(std::iter::once(Text::new(
                format!("T{i}"),
                (t.cx, t.cy),
                mapchart::font(12.0).pos(plotters::style::text_anchor::Pos::new(
                    plotters::style::text_anchor::HPos::Center,
                    plotters::style::text_anchor::VPos::Center,
                )),
            )))
            .rd()?;
    }
    Ok(())
}
