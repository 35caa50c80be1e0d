//! Figure 4: UAV tracks over the world with the searched footprint, captures and landings.

use plotters::prelude::*;

use super::error::OrRender;
use super::load::RunData;
use super::mapchart::{self, Mark};
use super::palette;
use super::raster::Layer;

/// Size of one panel (px).
pub const PANEL: (u32, u32) = (640, 680);
/// Width of the legend column (px).
pub const LEGEND_W: u32 = 210;

/// Size of the paths figure for `n` panels of `world`: less the blank rows a wide map leaves
/// (but room for the legend).
pub fn size(n: usize, world: &super::load::World) -> (u32, u32) {
    let h = mapchart::fitted_height(world, PANEL, 420);
    (PANEL.0 * n as u32 + LEGEND_W, h)
}

/// Draws one panel per run (all on the same world): the vector layer (titles, axes, obstacles,
/// tracks, markers, legend; no background) and, laid under it, each panel's searched
/// footprint.
pub fn render(runs: &[&RunData]) -> Result<(String, Vec<Layer>), String> {
    let (w, h) = size(runs.len(), &runs[0].world);
    let uavs = runs.iter().map(|r| r.tracks.len()).max().unwrap_or(0);
    let mut rects = Vec::new();
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (w, h)).into_drawing_area();
        for (i, run) in runs.iter().enumerate() {
            let area = root.clone().shrink((PANEL.0 * i as u32, 0), (PANEL.0, h));
            let title = format!("{}: UAV paths, k = 0..{}", run.method, run.steps.len());
            let sq = mapchart::square_area(&area, &run.world, &title)?;
            let mut chart = mapchart::map_chart(&sq, &run.world)?;
            rects.push(mapchart::plot_rect(&chart));
            overlay(&mut chart, run)?;
        }
        let legend = root
            .clone()
            .shrink((PANEL.0 * runs.len() as u32, 0), (LEGEND_W, h));
        let mut entries = uav_entries(uavs);
        entries.extend([
            (
                Mark::Patch(palette::FOOTPRINT),
                "searched (within R_uav)".into(),
            ),
            (Mark::Patch(palette::OBSTACLE), "obstacle".into()),
            (Mark::Cross(BLACK), "capture".into()),
            (Mark::Square(WHITE), "landing".into()),
            (Mark::Dot(BLACK), "UAV lost".into()),
            (Mark::Triangle(BLACK), "airport".into()),
        ]);
        mapchart::draw_legend(
            &legend,
            &entries,
            (h / 2) as i32 - 12 * entries.len() as i32,
        )?;
        root.present().rd()?;
    }
    let layers = runs
        .iter()
        .zip(&rects)
        .map(|(run, &rect)| footprint(run, rect))
        .collect();
    Ok((svg, layers))
}

/// Most UAVs listed one by one in the legend; with more, one entry per colour.
const LISTED: usize = 12;

/// The legend's UAV entries: one per UAV for a few; for more, one per colour naming the UAVs
/// that share it (`UAVs 3, 11, ..., 59`: the palette has 8 colours), so that no entry is cut
/// off the figure.
fn uav_entries(uavs: usize) -> Vec<(Mark, String)> {
    let colours = palette::OKABE_ITO.len();
    if uavs <= LISTED {
        return (0..uavs)
            .map(|u| (Mark::Line(palette::category(u)), format!("UAV {u}")))
            .collect();
    }
    (0..colours.min(uavs))
        .map(|c| {
            let ids: Vec<usize> = (c..uavs).step_by(colours).collect();
            let label = match ids.as_slice() {
                [a, b, .., z] if ids.len() > 3 => format!("UAVs {a}, {b}, ..., {z}"),
                _ => format!(
                    "UAVs {}",
                    ids.iter()
                        .map(usize::to_string)
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            };
            (Mark::Line(palette::category(c)), label)
        })
        .collect()
}

/// Obstacles, tracks, airports, captures, landings and losses of `run` on its panel's chart.
fn overlay<DB: DrawingBackend>(
    chart: &mut mapchart::MapChart<'_, DB>,
    run: &RunData,
) -> Result<(), String> {
    mapchart::draw_obstacles(chart, &run.world.obstacles)?;
    for (u, track) in run.tracks.iter().enumerate() {
        let style = palette::category(u).stroke_width(2);
        chart
            .draw_series(LineSeries::new(
                dedup(track.iter().map(|t| (t.x, t.y))),
                style,
            ))
            .rd()?;
    }
    mapchart::draw_airports(chart, &run.world)?;
    let w = &run.world;
    chart
        .draw_series(
            w.captures
                .iter()
                .map(|e| Cross::new((e.x, e.y), 6, BLACK.stroke_width(3))),
        )
        .rd()?;
    chart
        .draw_series(w.landings.iter().map(|e| {
            EmptyElement::at((e.x, e.y))
                + Rectangle::new([(-5, -5), (5, 5)], WHITE.filled())
                + Rectangle::new([(-5, -5), (5, 5)], BLACK.stroke_width(1))
        }))
        .rd()?;
    chart
        .draw_series(
            w.lost
                .iter()
                .map(|e| Circle::new((e.x, e.y), 6, BLACK.filled())),
        )
        .rd()?;
    Ok(())
}

/// The panel's raster (`rect`: x0, y0, w, h): white, shaded on every pixel within R_uav of a
/// point where a UAV was flying.
fn footprint(run: &RunData, rect: (i32, i32, usize, usize)) -> Layer {
    let (x0, y0, pw, ph) = rect;
    let sx = pw as f64 / run.world.width as f64;
    let sy = ph as f64 / run.world.height as f64;
    let r = run.world.r_uav * sx;
    let ri = r.ceil() as i32;
    // Half-width of the disc on each row offset -ri..=ri.
    let halves: Vec<i32> = (-ri..=ri)
        .map(|dy| ((r * r - (dy * dy) as f64).max(0.0)).sqrt() as i32)
        .collect();
    let mut mask = vec![false; pw * ph];
    for track in &run.tracks {
        let mut last = (i32::MIN, i32::MIN);
        for t in track.iter().filter(|t| t.mode.flying()) {
            let cx = (t.x * sx).round() as i32;
            let cy = ph as i32 - 1 - (t.y * sy).round() as i32;
            if (cx, cy) == last {
                continue;
            }
            last = (cx, cy);
            for (dy, half) in (-ri..=ri).zip(&halves) {
                let y = cy + dy;
                if y < 0 || y >= ph as i32 {
                    continue;
                }
                let (a, b) = ((cx - half).max(0), (cx + half).min(pw as i32 - 1));
                if a <= b {
                    let row = y as usize * pw;
                    mask[row + a as usize..=row + b as usize].fill(true);
                }
            }
        }
    }
    let shade = [
        palette::FOOTPRINT.0,
        palette::FOOTPRINT.1,
        palette::FOOTPRINT.2,
    ];
    Layer {
        x: x0,
        y: y0,
        w: pw,
        pixels: mask
            .iter()
            .map(|&m| if m { shade } else { [255; 3] })
            .collect(),
    }
}

/// Drops consecutive repeated points (zero-length segments break wide lines in plotters).
fn dedup(points: impl Iterator<Item = (f64, f64)>) -> Vec<(f64, f64)> {
    let mut out: Vec<(f64, f64)> = Vec::new();
    for p in points {
        if out.last() != Some(&p) {
            out.push(p);
        }
    }
    out
}
