//! Renders every figure of a run or batch and writes the files.

use std::path::{Path, PathBuf};

use plotters::prelude::*;

use super::curves::{self, Curve};
use super::error::OrRender;
use super::load::{Input, RunData};
use super::output::{self, Canvas, write_atomic};
use super::{ReportError, batch_fig, palette, paths_fig, prior_fig, replay, world_fig};

/// How a figure is shown in the HTML.
pub enum Embed {
    /// Inline SVG markup.
    Svg(String),
    /// A base64 PNG.
    Png(Vec<u8>),
    /// The replay player.
    Player(replay::Replay, f64),
}

/// A rendered figure.
pub struct Figure {
    /// File stem, e.g. `coverage`.
    pub name: String,
    /// Caption for the HTML.
    pub caption: String,
    /// Files written.
    pub files: Vec<PathBuf>,
    /// What the HTML embeds.
    pub embed: Embed,
}

/// Draws with the same closure on an SVG string and an RGB canvas.
macro_rules! render_both {
    ($name:expr, $size:expr, $draw:expr) => {{
        let (w, h) = $size;
        let mut svg = String::new();
        let mut canvas = Canvas::new(w, h);
        let result: Result<(), String> = (|| {
            {
                let root = SVGBackend::with_string(&mut svg, (w, h)).into_drawing_area();
                ($draw)(&root)?;
                root.present().rd()?;
            }
            let root = canvas.backend().into_drawing_area();
            ($draw)(&root)?;
            root.present().rd()
        })();
        result.map_err(|e| ReportError::render($name, e))?;
        (svg, canvas)
    }};
}

/// Writes a vector figure (SVG and PNG).
fn vector(
    dir: &Path,
    name: &str,
    caption: String,
    svg: String,
    canvas: Canvas,
) -> Result<Figure, ReportError> {
    let png = canvas.to_png().map_err(|e| ReportError::render(name, e))?;
    write_pair(dir, name, caption, &png, svg.clone(), Embed::Svg(svg))
}

/// Writes a raster figure (PNG, and an SVG embedding it).
fn raster(
    dir: &Path,
    name: &str,
    caption: String,
    canvas: Result<Canvas, String>,
) -> Result<Figure, ReportError> {
    let canvas = canvas.map_err(|e| ReportError::render(name, e))?;
    let png = canvas.to_png().map_err(|e| ReportError::render(name, e))?;
    let svg = output::svg_embedding_png(canvas.w, canvas.h, &png, &caption);
    let embed = Embed::Png(png.clone());
    write_pair(dir, name, caption, &png, svg, embed)
}

/// Writes `name.png` and `name.svg` and describes the figure for the HTML.
fn write_pair(
    dir: &Path,
    name: &str,
    caption: String,
    png: &[u8],
    svg: String,
    embed: Embed,
) -> Result<Figure, ReportError> {
    let (p, s) = (
        dir.join(format!("{name}.png")),
        dir.join(format!("{name}.svg")),
    );
    write_atomic(&p, png)?;
    write_atomic(&s, svg.as_bytes())?;
    Ok(Figure {
        name: name.into(),
        caption,
        files: vec![p, s],
        embed,
    })
}

/// Renders all figures of `input` into `dir`.
pub fn render_all(input: &Input, dir: &Path) -> Result<Vec<Figure>, ReportError> {
    let (runs, names): (Vec<&RunData>, Vec<String>) = match input {
        Input::Run(r) => (vec![r.as_ref()], vec![r.method.clone()]),
        Input::Batch(b) => (b.examples.iter().collect(), b.methods.clone()),
    };
    let first = runs[0];
    let mut figs = Vec::new();

    let title = "World: obstacles, target orbits, airports";
    let (svg, canvas) = render_both!("world", world_fig::SIZE, |r| world_fig::draw(
        r,
        &first.world,
        title
    ));
    let cap = "Figure 1. The world: obstacles (their union, grey), target orbits with the direction of motion, airports (paper Fig. 2).";
    figs.push(vector(dir, "world", cap.into(), svg, canvas)?);

    let mut priors = Vec::new();
    for run in &runs {
        for p in &run.priors {
            if !priors
                .iter()
                .any(|q: &&super::load::Prior| q.method == p.method)
            {
                priors.push(p);
            }
        }
    }
    let priors: Vec<_> = priors.into_iter().cloned().collect();
    for (name, log) in [("prior", false), ("prior_log", true)] {
        let scale = if log {
            "log scale ln P, clamped to [max - 30, max]"
        } else {
            "linear scale P"
        };
        let cap = format!(
            "Figure 2{}. Initial probability map of each method on one colour scale, {scale} (paper Fig. 3).",
            if log { "b" } else { "a" }
        );
        figs.push(raster(
            dir,
            name,
            cap,
            prior_fig::render(&priors, &first.world, log),
        )?);
    }

    let cap = "Figure 3. UAV paths, captures (x) and landings (squares) over the world; light blue: cells within R_uav of a flying UAV (paper Fig. 4).";
    figs.push(raster(dir, "paths", cap.into(), paths_fig::render(&runs))?);

    let cs: Vec<Curve<'_>> = runs
        .iter()
        .zip(&names)
        .enumerate()
        .map(|(i, (r, n))| Curve {
            name: n.to_uppercase(),
            color: palette::category(i),
            run: r,
        })
        .collect();
    let (svg, canvas) = render_both!("coverage", curves::SIZE, |r| curves::coverage(r, &cs));
    let cap = "Figure 4. Coverage r_cov(k) (solid) and TPM search rate r_TPM(k) (dashed) over steps (paper Fig. 5).";
    figs.push(vector(dir, "coverage", cap.into(), svg, canvas)?);
    let (svg, canvas) = render_both!("captured", curves::SIZE, |r| curves::captured(r, &cs));
    figs.push(vector(
        dir,
        "captured",
        "Figure 5. Targets captured over steps (paper Fig. 6).".into(),
        svg,
        canvas,
    )?);
    let (svg, canvas) = render_both!("obstacle_distance", curves::SIZE, |r| {
        curves::obstacle_distance(r, &cs)
    });
    let cap = "Figure 6. Minimum distance from any flying UAV to an obstacle boundary, with R_safe and R_rep (paper Fig. 7).";
    figs.push(vector(dir, "obstacle_distance", cap.into(), svg, canvas)?);

    if let Input::Batch(b) = input {
        let (svg, canvas) =
            render_both!("per_world", batch_fig::SIZE, |r| batch_fig::per_world(r, b));
        let cap = "Figure 7. Targets captured and coverage per world for every method, with the mean (dashed) and its 95% CI (band) (paper Fig. 8).";
        figs.push(vector(dir, "per_world", cap.into(), svg, canvas)?);
        let (svg, canvas) =
            render_both!("differences", batch_fig::SIZE, |r| batch_fig::differences(
                r, b
            ));
        let cap = format!(
            "Figure 8. Paired differences per world (method minus {}), with the mean difference and its 95% CI.",
            b.baseline.to_uppercase()
        );
        figs.push(vector(dir, "differences", cap, svg, canvas)?);
    }

    let replay_run = match input {
        Input::Run(r) => r.as_ref(),
        Input::Batch(b) => b
            .methods
            .iter()
            .position(|m| *m != b.baseline)
            .map_or(first, |i| &b.examples[i]),
    };
    let prior = replay_run
        .priors
        .iter()
        .find(|p| p.method == replay_run.method)
        .unwrap_or(&replay_run.priors[0]);
    let rep = replay::render(replay_run, prior).map_err(|e| ReportError::render("replay", e))?;
    let gif = dir.join("replay.gif");
    write_atomic(&gif, &rep.gif)?;
    let cap = format!(
        "Figure {}. Replay of the {} mission: the probability map (ln P) fading under search, UAVs (dots, coloured as in Figure 3), targets (squares: white while free, vermillion once captured), obstacles grey; Play animates, the slider picks a frame.",
        figs.len(),
        replay_run.method.to_uppercase()
    );
    figs.push(Figure {
        name: "replay".into(),
        caption: cap,
        files: vec![gif],
        embed: Embed::Player(rep, replay_run.world.step_s),
    });
    Ok(figs)
}
