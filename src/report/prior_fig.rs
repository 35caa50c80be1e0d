//! Figure 3: the initial probability maps of every method, side by side on one colour scale.

use plotters::prelude::*;

use super::error::OrRender;
use super::heatmap::{self, Scale};
use super::load::{Prior, World};
use super::mapchart;
use super::raster::Layer;

/// Width of one map panel (px).
pub const PANEL_W: u32 = 470;
/// Width of the colour bar column (px).
pub const BAR_W: u32 = 110;
/// Height of the figure (px).
pub const HEIGHT: u32 = 520;

/// Size of the prior figure for `n` maps of `world`: less the blank rows a wide map leaves.
pub fn size(n: usize, world: &World) -> (u32, u32) {
    let h = mapchart::fitted_height(world, (PANEL_W, HEIGHT), 260);
    (PANEL_W * n as u32 + BAR_W, h)
}

/// Draws the priors, on a linear or a log colour scale: the vector layer (titles, axes, the
/// colour bar's ticks and labels; no background) and the rasters laid under it (each map, the
/// colour bar's gradient).
pub fn render(priors: &[&Prior], world: &World, log: bool) -> Result<(String, Vec<Layer>), String> {
    let (w, h) = size(priors.len(), world);
    let max = priors
        .iter()
        .map(|p| heatmap::finite_max(&p.logp))
        .fold(f32::NEG_INFINITY, f32::max);
    let scale = if log {
        Scale::Log { max, span: 30.0 }
    } else {
        Scale::Linear { max }
    };
    let mut rects = Vec::new();
    let bar;
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (w, h)).into_drawing_area();
        for (i, p) in priors.iter().enumerate() {
            let area = root.clone().shrink((PANEL_W * i as u32, 0), (PANEL_W, h));
            let what = if log { "ln P" } else { "P" };
            let title = format!("{}: initial map ({what})", p.method);
            let sq = mapchart::square_area(&area, world, &title)?;
            let chart = mapchart::map_chart(&sq, world)?;
            rects.push(mapchart::plot_rect(&chart));
        }
        let (_, y0, _, ph) = rects[0];
        let x = (PANEL_W * priors.len() as u32 + 16) as i32;
        bar = (x, y0, heatmap::BAR_PX as usize, ph);
        let desc = if log { "ln P" } else { "P" };
        heatmap::colorbar_axis(&root, (x, y0, ph as i32), scale, desc)?;
        root.present().rd()?;
    }
    let mut layers: Vec<Layer> = priors
        .iter()
        .zip(&rects)
        .map(|(p, &(x, y, pw, ph))| {
            let v = heatmap::resample_max(&p.logp, world.width, world.height, pw, ph);
            Layer {
                x,
                y,
                w: pw,
                pixels: heatmap::colorize(&v, scale),
            }
        })
        .collect();
    let (bx, by, bw, bh) = bar;
    layers.push(Layer {
        x: bx,
        y: by,
        w: bw,
        pixels: heatmap::gradient(bw, bh),
    });
    Ok((svg, layers))
}
