//! The replay: the probability map fading under search, UAVs moving and targets being captured,
//! as an animated GIF (fixed palette) and as small PNG frames for the HTML player.

use std::borrow::Cow;

use plotters::prelude::*;

use super::error::OrRender;
use super::heatmap::{self, Scale};
use super::load::{Prior, RunData, TrackRow};
use super::mapchart::font;
use super::output::{self, Canvas};
use super::palette;

/// Size of a GIF frame (px).
pub const SIZE: (u32, u32) = (500, 500);
/// Size of an HTML frame (px): the GIF frame itself, so the header line stays legible.
pub const SMALL: (u32, u32) = SIZE;
/// Most frames in the animation.
pub const MAX_FRAMES: usize = 80;

const HEADER: u32 = 30;
const MAP: u32 = SIZE.1 - HEADER;
const MAP_X: u32 = (SIZE.0 - MAP) / 2;
const LEVELS: usize = 200;
const GRAY: usize = LEVELS;
const GRAYS: usize = 16;
const UAV: usize = GRAY + GRAYS;
const TARGET_FREE: usize = UAV + 8;
const TARGET_CAPTURED: usize = TARGET_FREE + 1;
const OBSTACLE: usize = TARGET_FREE + 2;

/// The rendered replay.
pub struct Replay {
    /// The GIF file.
    pub gif: Vec<u8>,
    /// PNG frames (indexed colour, `SMALL` px) for the HTML player.
    pub frames: Vec<Vec<u8>>,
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

/// Log of the sensing factor 1 - lambda_p (1 - d^4 / r^4) for integer cell offsets.
struct Kernel {
    r: i64,
    w: usize,
    ln: Vec<f32>,
}

impl Kernel {
    fn new(r_uav: f64, lambda_p: f64) -> Self {
        let r = r_uav.floor() as i64;
        let w = (2 * r + 1) as usize;
        let mut ln = vec![0.0; w * w];
        for dy in -r..=r {
            for dx in -r..=r {
                let d2 = (dx * dx + dy * dy) as f64;
                if d2 <= r_uav * r_uav {
                    let q = d2 * d2 / r_uav.powi(4);
                    ln[((dy + r) as usize) * w + (dx + r) as usize] =
                        (1.0 - lambda_p * (1.0 - q)).ln() as f32;
                }
            }
        }
        Self { r, w, ln }
    }

    /// Applies one UAV's sensing at cell-centre position (x, y).
    fn apply(&self, logp: &mut [f32], mw: usize, mh: usize, x: f64, y: f64) {
        let (cx, cy) = (x.floor() as i64, y.floor() as i64);
        for dy in -self.r..=self.r {
            let yy = cy + dy;
            if yy < 0 || yy >= mh as i64 {
                continue;
            }
            let krow = &self.ln[((dy + self.r) as usize) * self.w..][..self.w];
            let x0 = (cx - self.r).max(0);
            let x1 = (cx + self.r).min(mw as i64 - 1);
            if x0 > x1 {
                continue;
            }
            let row = &mut logp[yy as usize * mw..][..mw];
            for xx in x0..=x1 {
                row[xx as usize] += krow[(xx - cx + self.r) as usize];
            }
        }
    }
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
pub fn render(run: &RunData, prior: &Prior) -> Result<Replay, String> {
    let w = &run.world;
    let (mw, mh) = (w.width, w.height);
    let steps = run.steps.len() as u32;
    let ks = frame_steps(steps);
    let kernel = Kernel::new(w.r_uav, w.lambda_p);
    let scale = Scale::Log {
        max: heatmap::finite_max(&prior.logp),
        span: 30.0,
    };
    let pal = palette_rgb();
    let flat: Vec<u8> = pal.iter().flatten().copied().collect();
    let obstacles = obstacle_mask(run);
    let mut logp = prior.logp.clone();
    let mut cursor = vec![0usize; run.tracks.len()];
    let mut gif_bytes = Vec::new();
    let mut small = Vec::new();
    {
        let mut enc =
            gif::Encoder::new(&mut gif_bytes, SIZE.0 as u16, SIZE.1 as u16, &flat).rd()?;
        enc.set_repeat(gif::Repeat::Infinite).rd()?;
        let mut k_done = 0u32;
        for (fi, &k) in ks.iter().enumerate() {
            while k_done < k {
                k_done += 1;
                for (u, track) in run.tracks.iter().enumerate() {
                    if let Some(t) = at(track, &mut cursor[u], k_done)
                        && t.mode.flying()
                    {
                        kernel.apply(&mut logp, mw, mh, t.x, t.y);
                    }
                }
            }
            let idx = frame(run, &logp, scale, &obstacles, k)?;
            let delay = if fi + 1 == ks.len() { 250 } else { 8 };
            let f = gif::Frame {
                width: SIZE.0 as u16,
                height: SIZE.1 as u16,
                buffer: Cow::Borrowed(&idx),
                delay,
                ..gif::Frame::default()
            };
            enc.write_frame(&f).rd()?;
            small.push(frame_png(&idx, &pal)?);
        }
    }
    Ok(Replay {
        gif: gif_bytes,
        frames: small,
        ks,
    })
}

/// The track row at step `k` (or the latest before it), advancing `cursor`.
fn at<'a>(track: &'a [TrackRow], cursor: &mut usize, k: u32) -> Option<&'a TrackRow> {
    while *cursor + 1 < track.len() && track[*cursor + 1].k <= k {
        *cursor += 1;
    }
    track.get(*cursor).filter(|t| t.k <= k)
}

fn obstacle_mask(run: &RunData) -> Vec<bool> {
    let w = &run.world;
    let n = MAP as usize;
    let mut m = vec![false; n * n];
    for py in 0..n {
        let y = (n - 1 - py) as f64 + 0.5;
        for px in 0..n {
            let x = px as f64 + 0.5;
            let (cx, cy) = (
                x / n as f64 * w.width as f64,
                y / n as f64 * w.height as f64,
            );
            m[py * n + px] = w
                .obstacles
                .iter()
                .any(|o| (cx - o.x).powi(2) + (cy - o.y).powi(2) <= o.r * o.r);
        }
    }
    m
}

/// One indexed frame at step `k`.
fn frame(
    run: &RunData,
    logp: &[f32],
    scale: Scale,
    obstacles: &[bool],
    k: u32,
) -> Result<Vec<u8>, String> {
    let w = &run.world;
    let n = MAP as usize;
    let mut idx = vec![(GRAY + GRAYS - 1) as u8; (SIZE.0 * SIZE.1) as usize];
    header(&mut idx, run, k)?;
    let vals = heatmap::resample_max(logp, w.width, w.height, n, n);
    for (i, v) in vals.iter().enumerate() {
        let c = if obstacles[i] {
            OBSTACLE
        } else {
            let t = scale.t(*v);
            let t = if t.is_nan() { 0.0 } else { t.clamp(0.0, 1.0) };
            (t * (LEVELS - 1) as f64).round() as usize
        };
        let (px, py) = (i % n, i / n);
        idx[(HEADER as usize + py) * SIZE.0 as usize + MAP_X as usize + px] = c as u8;
    }
    let to_px = |x: f64, y: f64| {
        let px = MAP_X as f64 + x / w.width as f64 * n as f64;
        let py = HEADER as f64 + (1.0 - y / w.height as f64) * n as f64;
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
        stamp(&mut idx, to_px(x, y), 5, GRAY, |dx, dy| {
            dx.abs().max(dy.abs()) <= 5
        });
        stamp(&mut idx, to_px(x, y), 4, col, |dx, dy| {
            dx.abs().max(dy.abs()) <= 4
        });
    }
    for (u, track) in run.tracks.iter().enumerate() {
        let mut c = 0;
        if let Some(t) = at(track, &mut c, k) {
            // Keep the whole dot inside the map: UAVs sit on corner airports at take-off and landing.
            let (px, py) = to_px(t.x, t.y);
            let p = (
                px.clamp(MAP_X as i32 + 6, (MAP_X + MAP) as i32 - 7),
                py.clamp(HEADER as i32 + 6, SIZE.1 as i32 - 7),
            );
            stamp(&mut idx, p, 6, GRAY, |dx, dy| dx * dx + dy * dy <= 36);
            stamp(&mut idx, p, 5, UAV + u % 8, |dx, dy| {
                dx * dx + dy * dy <= 25
            });
        }
    }
    Ok(idx)
}

/// Sets palette index `c` on the pixels around `p` within `r` where `inside` holds.
fn stamp(idx: &mut [u8], p: (i32, i32), r: i32, c: usize, inside: impl Fn(i32, i32) -> bool) {
    for dy in -r..=r {
        for dx in -r..=r {
            let (x, y) = (p.0 + dx, p.1 + dy);
            let in_map = x >= MAP_X as i32
                && x < (MAP_X + MAP) as i32
                && y >= HEADER as i32
                && y < SIZE.1 as i32;
            if in_map && inside(dx, dy) {
                idx[(y as u32 * SIZE.0 + x as u32) as usize] = c as u8;
            }
        }
    }
}

/// Draws the caption line (gray-scale text) into the top rows of the frame.
fn header(idx: &mut [u8], run: &RunData, k: u32) -> Result<(), String> {
    let mut canvas = Canvas::new(SIZE.0, HEADER);
    let captured = run.world.captures.iter().filter(|c| c.k <= k).count();
    let minutes = k as f64 * run.world.step_s / 60.0;
    let text = format!(
        "{}  k = {k} / {}  ({minutes:.1} min)  captured {captured}/{}",
        run.method.to_uppercase(),
        run.steps.len(),
        run.world.targets.len()
    );
    {
        let root = canvas.backend().into_drawing_area();
        root.draw(&Text::new(text, (MAP_X as i32, 8), font(16.0)))
            .rd()?;
        root.present().rd()?;
    }
    for (i, px) in canvas.buf.chunks_exact(3).enumerate() {
        let level = (px[0] as usize * (GRAYS - 1) + 127) / 255;
        idx[i] = (GRAY + level) as u8;
    }
    Ok(())
}

/// An indexed frame as an HTML player frame (`SMALL` px), as an indexed PNG.
fn frame_png(idx: &[u8], pal: &[[u8; 3]]) -> Result<Vec<u8>, String> {
    let (w, h) = SMALL;
    if (w, h) == SIZE {
        return output::encode_indexed_png(w, h, idx, pal);
    }
    let mut small = Vec::with_capacity((w * h) as usize);
    for y in 0..h {
        let sy = ((y * SIZE.1 + SIZE.1 / 2) / h).min(SIZE.1 - 1);
        for x in 0..w {
            let sx = ((x * SIZE.0 + SIZE.0 / 2) / w).min(SIZE.0 - 1);
            small.push(idx[(sy * SIZE.0 + sx) as usize]);
        }
    }
    output::encode_indexed_png(w, h, &small, pal)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kernel_is_the_sensing_factor() {
        let k = Kernel::new(10.0, 0.1);
        let at = |dx: i64, dy: i64| k.ln[((dy + k.r) as usize) * k.w + (dx + k.r) as usize];
        assert!((at(0, 0) - 0.9f32.ln()).abs() < 1e-6);
        assert_eq!(at(10, 0), 0.0);
        assert_eq!(at(10, 10), 0.0);
        let q = 25.0f64 * 25.0 / 1e4;
        assert!((at(3, 4) as f64 - (1.0 - 0.1 * (1.0 - q)).ln()).abs() < 1e-6);
    }

    #[test]
    fn frames_span_the_mission() {
        let ks = frame_steps(1639);
        assert_eq!(ks.len(), MAX_FRAMES);
        assert_eq!((ks[0], *ks.last().unwrap()), (0, 1639));
        assert_eq!(frame_steps(10).len(), 11);
        assert_eq!(frame_steps(0), vec![0]);
    }

    #[test]
    fn palette_fits_a_gif() {
        assert!(palette_rgb().len() <= 256);
    }
}
