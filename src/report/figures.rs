//! Renders every figure of a run or batch, in parallel, with the files to write.

use std::path::{Path, PathBuf};

use plotters::prelude::*;
use rayon::prelude::*;

use super::curves::{self, Curve};
use super::error::OrRender;
use super::load::{BatchData, Input, Prior, RunData};
use super::raster::{self, Layer};
use super::{
    ReportError, batch_fig, captures_fig, methods_fig, palette, paths_fig, prior_fig, replay,
    world_fig,
};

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
    /// Files to write.
    pub files: Vec<FigureFile>,
    /// What the HTML embeds.
    pub embed: Embed,
}

/// A file of a figure: where it goes and its bytes.
pub struct FigureFile {
    /// Path under the figures directory.
    pub path: PathBuf,
    /// Contents.
    pub bytes: Vec<u8>,
}

/// Draws a figure once, as SVG: `$draw` is given the drawing area of an SVG of `$size` px.
macro_rules! draw_svg {
    ($name:expr, $size:expr, $draw:expr) => {{
        let mut svg = String::new();
        let result: Result<(), String> = (|| {
            let root = SVGBackend::with_string(&mut svg, $size).into_drawing_area();
            ($draw)(&root)?;
            root.present().rd()
        })();
        result.map_err(|e| ReportError::render($name, e))?;
        svg
    }};
}

/// A vector figure: its SVG, and as PNG that SVG rasterised.
fn vector(
    dir: &Path,
    name: &str,
    caption: String,
    size: (u32, u32),
    svg: String,
) -> Result<Figure, ReportError> {
    let png = raster::figure_png(&svg, size, &[]).map_err(|e| ReportError::render(name, e))?;
    Ok(pair(dir, name, caption, png, svg))
}

/// A figure with raster parts: its vector layer over `layers`, as an SVG with `<image>`s and
/// as that SVG rasterised.
fn layered(
    dir: &Path,
    name: &str,
    caption: String,
    size: (u32, u32),
    drawn: Result<(String, Vec<Layer>), String>,
) -> Result<Figure, ReportError> {
    let err = |e| ReportError::render(name, e);
    let (vector, layers) = drawn.map_err(err)?;
    let svg = raster::with_layers(&vector, size, &layers).map_err(err)?;
    let png = raster::figure_png(&vector, size, &layers).map_err(err)?;
    Ok(pair(dir, name, caption, png, svg))
}

/// A figure with files `name.png` and `name.svg`. The report embeds whichever is smaller
/// (the SVG as markup, the PNG as base64): both show the same figure, the SVG at any zoom.
fn pair(dir: &Path, name: &str, caption: String, png: Vec<u8>, svg: String) -> Figure {
    let embed = if svg.len() <= png.len().div_ceil(3) * 4 {
        Embed::Svg(svg.clone())
    } else {
        Embed::Png(png.clone())
    };
    let file = |ext: &str, bytes| FigureFile {
        path: dir.join(format!("{name}.{ext}")),
        bytes,
    };
    Figure {
        name: name.into(),
        caption,
        files: vec![file("png", png), file("svg", svg.into_bytes())],
        embed,
    }
}

/// Renders one figure.
type Job<'a> = Box<dyn FnOnce() -> Result<Figure, ReportError> + Send + 'a>;

/// Renders all figures of `input`, with their files under `dir` (not yet written).
///
/// The figures are independent and drawn in parallel; they come back in the order of the
/// report (the replay last), and the first failure in that order is returned, whatever the
/// number of threads.
pub fn render_all(input: &Input, dir: &Path) -> Result<Vec<Figure>, ReportError> {
    let (runs, names): (Vec<&RunData>, Vec<String>) = match input {
        Input::Run(r) => (vec![r.as_ref()], vec![r.method.clone()]),
        Input::Batch(b) => (b.examples.iter().collect(), b.methods.clone()),
    };
    let curves: Vec<Curve<'_>> = runs
        .iter()
        .zip(&names)
        .enumerate()
        .map(|(i, (r, n))| Curve {
            name: n.clone(),
            color: palette::category(i),
            run: r,
        })
        .collect();
    // A batch that kept no example run (a suite batch) has only the figures of all its
    // worlds, numbered from 1.
    let mut jobs = if runs.is_empty() {
        Vec::new()
    } else {
        let mut jobs = map_jobs(&runs, dir);
        jobs.extend(curve_jobs(&curves, dir));
        jobs
    };
    if let Input::Batch(b) = input {
        // Figures 1 to 6 are the example's (2a and 2b one number).
        let first = if runs.is_empty() { 1 } else { 7 };
        jobs.extend(batch_jobs(b, dir, first));
    }
    if runs.is_empty() {
        return jobs.into_par_iter().map(|job| job()).collect();
    }
    // The replay takes longest, so it starts at once while the other figures share the rest.
    let number = jobs.len();
    let (replay, mut figs) = rayon::join(
        || replay_figure(input, dir, number),
        || jobs.into_par_iter().map(|job| job()).collect::<Vec<_>>(),
    );
    figs.push(replay);
    figs.into_iter().collect()
}

/// Draws a figure once, as SVG, `draw` given the drawing area of an SVG of `size` px; its SVG
/// and PNG files under `dir` as `name.svg` and `name.png`.
pub(crate) fn vector_figure(
    dir: &Path,
    name: &str,
    caption: String,
    size: (u32, u32),
    draw: impl FnOnce(&DrawingArea<SVGBackend<'_>, plotters::coord::Shift>) -> Result<(), String>,
) -> Result<Figure, ReportError> {
    let svg = draw_svg!(name, size, draw);
    vector(dir, name, caption, size, svg)
}

/// Figures 1-3: the world, the priors (linear and log) and the UAV paths.
fn map_jobs<'a>(runs: &'a [&'a RunData], dir: &'a Path) -> Vec<Job<'a>> {
    let first = runs[0];
    let mut priors: Vec<&Prior> = Vec::new();
    for p in runs.iter().flat_map(|r| &r.priors) {
        if !priors.iter().any(|q| q.method == p.method) {
            priors.push(p);
        }
    }
    let world: Job<'a> = Box::new(move || {
        let title = "World: obstacles, target orbits, airports";
        let size = world_fig::size(&first.world);
        let svg = draw_svg!("world", size, |r| world_fig::draw(r, &first.world, title));
        let cap = "Figure 1. The world: obstacles (their union, grey), target orbits with the direction of motion, airports (paper Fig. 2).";
        vector(dir, "world", cap.into(), size, svg)
    });
    let mut jobs = vec![world];
    for (name, log) in [("prior", false), ("prior_log", true)] {
        let priors = priors.clone();
        jobs.push(Box::new(move || {
            let scale = if log {
                "log scale ln P, clamped to [max - 30, max]"
            } else {
                "linear scale P"
            };
            let cap = format!(
                "Figure 2{}. Initial probability map of each method on one colour scale, {scale} (paper Fig. 3).",
                if log { "b" } else { "a" }
            );
            let size = prior_fig::size(priors.len(), &first.world);
            layered(dir, name, cap, size, prior_fig::render(&priors, &first.world, log))
        }));
    }
    jobs.push(Box::new(move || {
        let cap = "Figure 3. UAV paths, captures (x) and landings (squares) over the world; light blue: cells within R_uav of a flying UAV (paper Fig. 4).";
        let size = paths_fig::size(runs.len(), &runs[0].world);
        layered(dir, "paths", cap.into(), size, paths_fig::render(runs))
    }));
    jobs
}

/// Figures 4-6: coverage, captures and obstacle distance over steps.
fn curve_jobs<'a>(cs: &'a [Curve<'a>], dir: &'a Path) -> Vec<Job<'a>> {
    vec![
        Box::new(move || {
            let svg = draw_svg!("coverage", curves::SIZE, |r| curves::coverage(r, cs));
            let cap = "Figure 4. Coverage r_cov(k) (solid) and TPM search rate r_TPM(k) (dashed) over steps (paper Fig. 5).";
            vector(dir, "coverage", cap.into(), curves::SIZE, svg)
        }),
        Box::new(move || {
            let svg = draw_svg!("captured", curves::SIZE, |r| curves::captured(r, cs));
            let cap = "Figure 5. Targets captured over steps (paper Fig. 6).";
            vector(dir, "captured", cap.into(), curves::SIZE, svg)
        }),
        Box::new(move || {
            let svg = draw_svg!("obstacle_distance", curves::SIZE, |r| {
                curves::obstacle_distance(r, cs)
            });
            let cap = "Figure 6. Minimum distance from any flying UAV to an obstacle boundary, with R_safe and R_rep (paper Fig. 7).";
            vector(dir, "obstacle_distance", cap.into(), curves::SIZE, svg)
        }),
    ]
}

/// Figures `first` on of a batch (7, after the example's), numbered in order: per-world results and paired differences (for
/// at most [`methods_fig::FEW_METHODS`] methods: with more they are unreadable), the methods'
/// means with CIs, and captures over time (when `runs.csv` has every run's capture steps).
fn batch_jobs<'a>(b: &'a BatchData, dir: &'a Path, first: usize) -> Vec<Job<'a>> {
    let mut jobs: Vec<Job<'a>> = Vec::new();
    let mut number = first;
    let few = b.methods.len() <= methods_fig::FEW_METHODS;
    if few {
        jobs.push(Box::new(move || {
            let svg = draw_svg!("per_world", batch_fig::SIZE, |r| batch_fig::per_world(r, b));
            let cap = format!(
                "Figure {number}. Targets captured and coverage per world for every method, with the mean (dashed) and its 95% CI (band) (paper Fig. 8)."
            );
            vector(dir, "per_world", cap, batch_fig::SIZE, svg)
        }));
        number += 1;
        jobs.push(Box::new(move || {
            let svg = draw_svg!("differences", batch_fig::SIZE, |r| batch_fig::differences(
                r, b
            ));
            let cap = format!(
                "Figure {number}. Paired differences per world (method minus {}), with the mean difference and its 95% CI.",
                b.baseline
            );
            vector(dir, "differences", cap, batch_fig::SIZE, svg)
        }));
        number += 1;
    }
    let coloured = if few {
        "one colour per method"
    } else {
        "coloured by prior"
    };
    jobs.push(Box::new(move || {
        let size = methods_fig::size(b.methods.len());
        let svg = draw_svg!("methods", size, |r| methods_fig::draw(r, b));
        let cap = format!(
            "Figure {number}. Every method of the batch over its {} worlds: the mean (dot) and its 95% CI (whiskers) of targets captured, coverage r_cov and the step of the last capture (over the worlds with a capture), {coloured}; the baseline {} is shaded, its mean dashed.",
            num_worlds(b),
            b.baseline
        );
        vector(dir, "methods", cap, size, svg)
    }));
    number += 1;
    if b.capture_steps().is_some() {
        jobs.push(Box::new(move || {
            let size = captures_fig::size(&b.methods);
            let svg = draw_svg!("captures_over_time", size, |r| captures_fig::draw(r, b));
            let layout = if few {
                "one line per method"
            } else {
                "one panel per planner, its methods coloured by prior, the baseline dashed grey in the others (the methods of a planner that ignores the prior coincide, the last drawn on top)"
            };
            let cap = format!(
                "Figure {number}. Mean number of targets captured by step k over the batch's {} worlds (from each run's capture steps), k from 0 to the longest mission; {layout}.",
                num_worlds(b)
            );
            vector(dir, "captures_over_time", cap, size, svg)
        }));
    }
    jobs
}

/// The number of worlds in a batch's rows.
fn num_worlds(b: &BatchData) -> usize {
    let mut w: Vec<usize> = b.rows.iter().map(|r| r.world).collect();
    w.sort_unstable();
    w.dedup();
    w.len()
}

/// The replay player (figure `number`) of the first non-baseline method's example.
fn replay_figure(input: &Input, dir: &Path, number: usize) -> Result<Figure, ReportError> {
    let replay_run = match input {
        Input::Run(r) => r.as_ref(),
        Input::Batch(b) => b
            .methods
            .iter()
            .position(|m| *m != b.baseline)
            .map_or(&b.examples[0], |i| &b.examples[i]),
    };
    let prior = replay_run
        .priors
        .iter()
        .find(|p| p.method == replay_run.prior)
        .unwrap_or(&replay_run.priors[0]);
    let mut rep =
        replay::render(replay_run, prior).map_err(|e| ReportError::render("replay", e))?;
    let cap = format!(
        "Figure {number}. Replay of the {} mission: the probability map (ln P) fading under search, UAVs (dots, coloured as in Figure 3), targets (squares: white while free, vermillion once captured), obstacles grey; Play animates, the slider picks a frame.",
        replay_run.method
    );
    Ok(Figure {
        name: "replay".into(),
        caption: cap,
        files: vec![FigureFile {
            path: dir.join("replay.gif"),
            bytes: std::mem::take(&mut rep.gif),
        }],
        embed: Embed::Player(rep, replay_run.world.step_s),
    })
}
