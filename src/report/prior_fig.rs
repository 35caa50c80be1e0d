//! Figure 3: the initial probability maps of every method, side by side on one colour scale.

use plotters::prelude::*;

use super::error::OrRender;
use super::heatmap::{self, Scale};
use super::load::{Prior, World};
use super::mapchart;
use super::output::Canvas;

/// Width of one map panel (px).
pub const PANEL_W: u32 = 470;
/// Width of the colour bar column (px).
pub const BAR_W: u32 = 110;
/// Height of the figure (px).
pub const HEIGHT: u32 = 520;

/// Size of the prior figure for `n` maps.
pub fn size(n: usize) -> (u32, u32) {
    (PANEL_W * n as u32 + BAR_W, HEIGHT)
}

/// Renders the priors, on a linear or a log colour scale, into a canvas.
pub fn render(priors: &[&Prior], world: &World, log: bool) -> Result<Canvas, String> {
    let (w, h) = size(priors.len());
    let mut canvas = Canvas::new(w, h);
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
    {
        let root = canvas.backend().into_drawing_area();
        root.fill(&WHITE).rd()?;
        for (i, p) in priors.iter().enumerate() {
            let area = root
                .clone()
                .shrink((PANEL_W * i as u32, 0), (PANEL_W, HEIGHT));
            let what = if log { "ln P" } else { "P" };
            let title = format!("{}: initial map ({what})", p.method.to_uppercase());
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
    for (p, &(x0, y0, pw, ph)) in priors.iter().zip(&rects) {
        let v = heatmap::resample_max(&p.logp, world.width, world.height, pw, ph);
        canvas.blit(x0, y0, pw, &heatmap::colorize(&v, scale));
    }
    let (bx, by, bw, bh) = bar;
    canvas.blit(bx, by, bw, &heatmap::gradient(bw, bh));
    Ok(canvas)
}
