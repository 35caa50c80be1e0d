//! The replay: the probability map fading under search, UAVs moving and targets being captured,
//! as an animated GIF (fixed palette, frames storing only what changed) and as PNG frames for
//! the HTML player.

use plotters::prelude::*;
use rayon::prelude::*;

use super::error::OrRender;
use super::heatmap::{self, Scale};
use super::load::{Prior, RunData};
use super::output;
use super::raster;
use super::sensing::{FadingMap, Raster, at};
use super::{gifdelta, palette};

/// Largest size of a GIF frame (px): that of a square map; a frame is as tall as its map
/// drawn on the world's aspect needs ([`Layout`]).
pub const SIZE: (u32, u32) = (500, 500);
/// Largest size of an HTML frame (px): the GIF frame itself, so the header line stays legible.
pub const SMALL: (u32, u32) = SIZE;
/// Most frames in the animation.
pub const MAX_FRAMES: usize = 80;
/// Frames made at a time (bounds the memory held for drawing and encoding).
const CHUNK: usize = 16;

const HEADER: u32 = 30;
const LEVELS: usize = 200;
const GRAY: usize = LEVELS;
const GRAYS: usize = 16;
const UAV: usize = GRAY + GRAYS;
const TARGET_FREE: usize = UAV + 8;
const TARGET_CAPTURED: usize = TARGET_FREE + 1;
const OBSTACLE: usize = TARGET_FREE + 2;
/// Unchanged pixels of a GIF delta frame (one past the palette).
const TRANSPARENT: u8 = OBSTACLE as u8 + 1;

/// Where a frame's parts go: the frame is `w` x `h` px, the header line on top, the map below
/// it at column `map_x`, `map_w` x `map_h` px on the world's own aspect (a cell is as wide as
/// it is tall, so round zones stay round): a square map is 470 px a side, as it always was; a
/// wide one is 500 px wide and shorter, with no blank band.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Layout {
    /// Frame width (px).
    pub w: u32,
    /// Frame height (px).
    pub h: u32,
    map_x: u32,
    map_w: u32,
    map_h: u32,
}

impl Layout {
    /// The layout of a `width` x `height` cell world.
    pub fn of(width: usize, height: usize) -> Self {
        let (cw, ch) = (width.max(1) as f64, height.max(1) as f64);
        let s = (f64::from(SIZE.0) / cw).min(f64::from(SIZE.1 - HEADER) / ch);
        let map_w = ((cw * s).round() as u32).clamp(1, SIZE.0);
        let map_h = ((ch * s).round() as u32).clamp(1, SIZE.1 - HEADER);
        Self {
            w: SIZE.0,
            h: HEADER + map_h,
            map_x: (SIZE.0 - map_w) / 2,
            map_w,
            map_h,
        }
    }

    /// The map's width and height (px).
    pub fn map(&self) -> (u32, u32) {
        (self.map_w, self.map_h)
    }
}

/// A drawn frame: its palette indices (`Layout` px) and its PNG for the player.
type Drawn = (Vec<u8>, Vec<u8>);
/// One byte buffer per frame.
type PerFrame = Vec<Vec<u8>>;

/// The rendered replay.
pub struct Replay {
    /// The GIF file (moved out into the figure's files once the figure is built).
    pub gif: Vec<u8>,
    /// PNG frames (indexed colour, `size` px) for the HTML player.
    pub frames: Vec<Vec<u8>>,
    /// The frames' size (px).
    pub size: (u32, u32),
    /// Mission step of each frame.
    pub ks: Vec<u32>,
}

/// The fixed palette: viridis levels, a gray ramp, UAV and target colours, obstacle grey.
fn palette_rgb() -> Vec<[u8; 3]> {
    let mut p: Vec<[u8; 3]> = (0..LEVELS)
        .map(|i| palette::viridis(i as f64 / (LEVELS - 1) as f64))
        .collect();
    p.extend((0..GRAYS).map(|i| [(i * 255 / (GRAYS - 1)) as u8; 3]));
    p.extend(palette::OKABE_ITO.iter().map(|c| [c.0, c.1, c.2]));
    let rgb = |c: RGBColor| [c.0, c.1, c.2];
    p.push(rgb(palette::TARGET_FREE));
    p.push(rgb(palette::TARGET_CAPTURED));
    p.push(rgb(palette::OBSTACLE));
    p
}

/// The frame steps: up to `MAX_FRAMES` evenly spaced over 0..=steps.
pub fn frame_steps(steps: u32) -> Vec<u32> {
    let n = (steps as usize + 1).clamp(1, MAX_FRAMES);
    if n == 1 {
        return vec![0];
    }
    (0..n)
        .map(|i| (i as u64 * steps as u64 / (n as u64 - 1)) as u32)
        .collect()
}

/// Renders the replay of `run` over `prior`.
///
/// Frames are made `CHUNK` at a time, to bound memory: the maps in step order (each itself
/// row-parallel), then the frames drawn and PNG-encoded in parallel, then their GIF frames
/// LZW-encoded in parallel and appended in order. The bytes do not depend on the number of
/// threads.
pub fn render(run: &RunData, prior: &Prior) -> Result<Replay, String> {
    let ks = frame_steps(run.steps.len() as u32);
    let scale = Scale::Log {
        max: heatmap::finite_max(&prior.logp),
        span: 30.0,
    };
    let lay = Layout::of(run.world.width, run.world.height);
    let obstacles = obstacle_mask(run, lay);
    let raster = Raster {
        w: lay.map_w as usize,
        h: lay.map_h as usize,
        scale,
        levels: LEVELS,
        mask: &obstacles,
        masked: OBSTACLE as u8,
    };
    let mut map = FadingMap::new(run, &prior.logp, raster);
    let pal = palette_rgb();
    let mut flat: Vec<u8> = pal.iter().flatten().copied().collect();
    // The transparent index of the delta frames; its colour is never shown.
    flat.extend([255, 255, 255]);
    let mut gif_bytes = Vec::new();
    let mut small = Vec::with_capacity(ks.len());
    {
        let mut enc = gif::Encoder::new(&mut gif_bytes, lay.w as u16, lay.h as u16, &flat).rd()?;
        enc.set_repeat(gif::Repeat::Infinite).rd()?;
        let mut prev: Option<Vec<u8>> = None;
        for (c, chunk) in ks.chunks(CHUNK).enumerate() {
            let maps: PerFrame = chunk
                .iter()
                .map(|&k| {
                    map.advance(k);
                    map.pixels().to_vec()
                })
                .collect();
            let (mut idx, pngs) = draw(run, lay, maps, chunk, &pal)?;
            let first = c * CHUNK;
            for f in gif_frames(lay, prev.as_deref(), &idx, first, ks.len()) {
                enc.write_lzw_pre_encoded_frame(&f).rd()?;
            }
            small.extend(pngs);
            prev = idx.pop();
        }
    }
    Ok(Replay {
        gif: gif_bytes,
        frames: small,
        size: (lay.w, lay.h),
        ks,
    })
}

/// Draws the frames of steps `ks` over their map rasters `maps`, in parallel: their palette
/// indices and their PNGs. The first failure in frame order is returned.
fn draw(
    run: &RunData,
    lay: Layout,
    maps: PerFrame,
    ks: &[u32],
    pal: &[[u8; 3]],
) -> Result<(PerFrame, PerFrame), String> {
    let drawn: Vec<Result<Drawn, String>> = maps
        .into_par_iter()
        .zip(ks)
        .map(|(levels, &k)| {
            let idx = frame(run, lay, &levels, k)?;
            let png = output::encode_indexed_png(lay.w, lay.h, &idx, pal)?;
            Ok((idx, png))
        })
        .collect();
    Ok(drawn
        .into_iter()
        .collect::<Result<Vec<_>, _>>()?
        .into_iter()
        .unzip())
}

/// The LZW-encoded GIF frames of frames `idx`, numbered from `first` of `total`, each storing
/// what changed since the one before (`prev` for the first; none for frame 0).
fn gif_frames(
    lay: Layout,
    prev: Option<&[u8]>,
    idx: &[Vec<u8>],
    first: usize,
    total: usize,
) -> Vec<gif::Frame<'static>> {
    (0..idx.len())
        .into_par_iter()
        .map(|i| {
            let before = if i == 0 {
                prev
            } else {
                Some(idx[i - 1].as_slice())
            };
            let (w, h) = (lay.w as u16, lay.h as u16);
            let mut f = gifdelta::frame(before, &idx[i], w, h, TRANSPARENT);
            f.delay = if first + i + 1 == total { 250 } else { 8 };
            f.make_lzw_pre_encoded();
            f
        })
        .collect()
}

/// Which map pixels (the layout's map, top row first) have their centre inside an obstacle.
fn obstacle_mask(run: &RunData, lay: Layout) -> Vec<bool> {
    let w = &run.world;
    let (nw, nh) = (lay.map_w as usize, lay.map_h as usize);
    let mut m = vec![false; nw * nh];
    m.par_chunks_mut(nw).enumerate().for_each(|(py, row)| {
        let y = (nh - 1 - py) as f64 + 0.5;
        for (px, inside) in row.iter_mut().enumerate() {
            let x = px as f64 + 0.5;
            let (cx, cy) = (
                x / nw as f64 * w.width as f64,
                y / nh as f64 * w.height as f64,
            );
            *inside = w
                .obstacles
                .iter()
                .any(|o| (cx - o.x).powi(2) + (cy - o.y).powi(2) <= o.r * o.r);
        }
    });
    m
}

/// One indexed frame at step `k`: the header line, the map `levels` (the layout's map of
/// palette indices), targets and UAVs.
fn frame(run: &RunData, lay: Layout, levels: &[u8], k: u32) -> Result<Vec<u8>, String> {
    let w = &run.world;
    let (nw, nh) = (lay.map_w as usize, lay.map_h as usize);
    let mut idx = vec![(GRAY + GRAYS - 1) as u8; (lay.w * lay.h) as usize];
    header(&mut idx, lay, run, k)?;
    for (py, row) in levels.chunks_exact(nw).enumerate() {
        let start = (HEADER as usize + py) * lay.w as usize + lay.map_x as usize;
        idx[start..start + nw].copy_from_slice(row);
    }
    let to_px = |x: f64, y: f64| {
        let px = lay.map_x as f64 + x / w.width as f64 * nw as f64;
        let py = HEADER as f64 + (1.0 - y / w.height as f64) * nh as f64;
        (px.round() as i32, py.round() as i32)
    };
    for (ti, t) in w.targets.iter().enumerate() {
        let cap = w
            .captures
            .iter()
            .filter(|c| c.target == Some(ti))
            .map(|c| c.k)
            .min();
        let tk = cap.map_or(k, |c| c.min(k));
        let (x, y) = t.at(tk as f64);
        let col = if cap.is_some_and(|c| c <= k) {
            TARGET_CAPTURED
        } else {
            TARGET_FREE
        };
        stamp(&mut idx, lay, to_px(x, y), 5, GRAY, |dx, dy| {
            dx.abs().max(dy.abs()) <= 5
        });
        stamp(&mut idx, lay, to_px(x, y), 4, col, |dx, dy| {
            dx.abs().max(dy.abs()) <= 4
        });
    }
    for (u, track) in run.tracks.iter().enumerate() {
        let mut c = 0;
        if let Some(t) = at(track, &mut c, k) {
            // Keep the whole dot inside the map: UAVs sit on corner airports at take-off and landing.
            let (px, py) = to_px(t.x, t.y);
            let p = (
                px.clamp(lay.map_x as i32 + 6, (lay.map_x + lay.map_w) as i32 - 7),
                py.clamp(HEADER as i32 + 6, lay.h as i32 - 7),
            );
            stamp(&mut idx, lay, p, 6, GRAY, |dx, dy| dx * dx + dy * dy <= 36);
            stamp(&mut idx, lay, p, 5, UAV + u % 8, |dx, dy| {
                dx * dx + dy * dy <= 25
            });
        }
    }
    Ok(idx)
}

/// Sets palette index `c` on the pixels around `p` within `r` where `inside` holds.
fn stamp(
    idx: &mut [u8],
    lay: Layout,
    p: (i32, i32),
    r: i32,
    c: usize,
    inside: impl Fn(i32, i32) -> bool,
) {
    for dy in -r..=r {
        for dx in -r..=r {
            let (x, y) = (p.0 + dx, p.1 + dy);
            let in_map = x >= lay.map_x as i32
                && x < (lay.map_x + lay.map_w) as i32
                && y >= HEADER as i32
                && y < lay.h as i32;
            if in_map && inside(dx, dy) {
                idx[(y as u32 * lay.w + x as u32) as usize] = c as u8;
            }
        }
    }
}

/// Draws the caption line (gray-scale text, set as the figures' is) into the top rows of the
/// frame.
fn header(idx: &mut [u8], lay: Layout, run: &RunData, k: u32) -> Result<(), String> {
    let captured = run.world.captures.iter().filter(|c| c.k <= k).count();
    let minutes = k as f64 * run.world.step_s / 60.0;
    let text = format!(
        "{}  k = {k} / {}  ({minutes:.1} min)  captured {captured}/{}",
        run.method,
        run.steps.len(),
        run.world.targets.len()
    );
    // At the map's left edge, but never closer than 15 px to the frame's.
    let left = f64::from(lay.map_x.max(15));
    let gray = raster::text_strip(&text, (lay.w, HEADER), (left, 21.0), 14.0)?;
    for (i, g) in gray.iter().enumerate() {
        let level = (*g as usize * (GRAYS - 1) + 127) / 255;
        idx[i] = (GRAY + level) as u8;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frames_span_the_mission() {
        let ks = frame_steps(1639);
        assert_eq!(ks.len(), MAX_FRAMES);
        assert_eq!((ks[0], *ks.last().unwrap()), (0, 1639));
        assert_eq!(frame_steps(10).len(), 11);
        assert_eq!(frame_steps(0), vec![0]);
    }

    #[test]
    fn the_map_keeps_the_worlds_aspect() {
        // A square world is drawn 470 px a side, as it always was.
        let sq = Layout::of(1000, 1000);
        assert_eq!((sq.w, sq.h, sq.map_x, sq.map()), (500, 500, 15, (470, 470)));
        // 600 x 400 was drawn 470 x 470; now 500 x 333, the frame no taller than it needs.
        let wide = Layout::of(600, 400);
        assert_eq!((wide.map(), wide.h), ((500, 333), 363));
        let tall = Layout::of(400, 600);
        assert_eq!(tall.map(), (313, 470));
        for l in [wide, tall] {
            let (w, h) = l.map();
            let (x, y) = if w > h {
                (600.0, 400.0)
            } else {
                (400.0, 600.0)
            };
            assert!((f64::from(w) / f64::from(h) - x / y).abs() < 0.01, "{l:?}");
        }
    }

    #[test]
    fn palette_fits_a_gif() {
        // With room for the transparent index.
        assert_eq!(palette_rgb().len(), TRANSPARENT as usize);
        assert!(palette_rgb().len() < 256);
    }
}
