//! The replay's probability map fading under search: the UAVs' sensing applied step by step
//! to the prior, and the map of each frame as colour levels.
//!
//! The map must be advanced in step order, but within one frame interval every cell row is
//! independent, so rows are updated (and drawn) in parallel. Each cell still receives its
//! sensing terms in (step, UAV) order, so the result does not depend on the number of threads.
//! Between frames only the pixels over cells a UAV sensed are redrawn.

use std::ops::Range;

use rayon::prelude::*;

use super::heatmap::{self, Scale};
use super::load::{RunData, TrackRow};

/// Log of the search update's factor for integer cell offsets: 1 - pd(d) of the swarm's
/// assumed detection model, computed by the model's own formula
/// ([`crate::maps::kernel::search_factor`] for the paper's quartic update, else
/// `1 - Detection::pd`): the replay fades the map the swarm held.
pub struct Kernel {
    r: i64,
    w: usize,
    ln: Vec<f32>,
}

impl Kernel {
    /// The kernel of a sensor of radius `r_uav` (cells) and the paper's update with detection
    /// probability `lambda_p` (eq. 9's quartic form).
    pub fn new(r_uav: f64, lambda_p: f64) -> Self {
        Self::with_detection(r_uav, &crate::scenario::Detection::Quartic(lambda_p))
    }

    /// The kernel of a sensor of radius `r_uav` whose look that finds nothing updates P by
    /// 1 - pd(d) of `assumed` (the scenario's `sensing.assumed_detection`).
    pub fn with_detection(r_uav: f64, assumed: &crate::scenario::Detection) -> Self {
        use crate::scenario::Detection;
        let r = r_uav.floor() as i64;
        let w = (2 * r + 1) as usize;
        let mut ln = vec![0.0; w * w];
        for dy in -r..=r {
            for dx in -r..=r {
                let d2 = (dx * dx + dy * dy) as f64;
                if d2 <= r_uav * r_uav {
                    let d = d2.sqrt();
                    let factor = match *assumed {
                        Detection::Quartic(l) => crate::maps::kernel::search_factor(l, d, r_uav),
                        other => 1.0 - other.pd(d, r_uav),
                    };
                    ln[((dy + r) as usize) * w + (dx + r) as usize] = libm::log(factor) as f32;
                }
            }
        }
        Self { r, w, ln }
    }

    /// The kernel of `run`: its scenario's assumed detection (from `summary.json`), else the
    /// paper's update with the world's lambda_p.
    pub fn of_run(run: &RunData) -> Self {
        let assumed = run
            .summary
            .get("scenario")
            .and_then(|s| serde_json::from_value::<crate::scenario::Scenario>(s.clone()).ok())
            .map(|s| crate::scenario::Params::from_scenario(&s).assumed_detection);
        match assumed {
            Some(d) => Self::with_detection(run.world.r_uav, &d),
            None => Self::new(run.world.r_uav, run.world.lambda_p),
        }
    }

    /// The kernel value at cell offset (`dx`, `dy`), both within [-r, r].
    pub fn at(&self, dx: i64, dy: i64) -> f32 {
        self.ln[((dy + self.r) as usize) * self.w + (dx + self.r) as usize]
    }

    /// Adds the sensing of UAVs at cells `looks` (in order) to row `y` of a `row.len()`-wide map.
    fn apply_row(&self, row: &mut [f32], y: i64, looks: &[(i64, i64)]) {
        let mw = row.len() as i64;
        for &(cx, cy) in looks {
            let dy = y - cy;
            if dy.abs() > self.r {
                continue;
            }
            let x0 = (cx - self.r).max(0);
            let x1 = (cx + self.r).min(mw - 1);
            if x0 > x1 {
                continue;
            }
            let krow = &self.ln[((dy + self.r) as usize) * self.w..][..self.w];
            let k0 = (x0 - cx + self.r) as usize;
            let cells = &mut row[x0 as usize..=x1 as usize];
            for (c, k) in cells.iter_mut().zip(&krow[k0..]) {
                *c += k;
            }
        }
    }

    /// Adds the sensing of UAVs at cells `looks` (in order) to a row-major `mw`-wide map.
    pub fn apply(&self, logp: &mut [f32], mw: usize, looks: &[(i64, i64)]) {
        let Some(&(_, first)) = looks.first() else {
            return;
        };
        let mh = logp.len().checked_div(mw).unwrap_or(0) as i64;
        // Only the rows within reach of a look.
        let (lo, hi) = looks.iter().fold((first, first), |(lo, hi), &(_, cy)| {
            (lo.min(cy), hi.max(cy))
        });
        let (y0, y1) = ((lo - self.r).max(0), (hi + self.r + 1).min(mh));
        if y0 >= y1 {
            return;
        }
        let rows = logp[y0 as usize * mw..y1 as usize * mw].par_chunks_mut(mw);
        rows.enumerate()
            .for_each(|(i, row)| self.apply_row(row, y0 + i as i64, looks));
    }
}

/// The track row at step `k` (or the latest before it), advancing `cursor`.
pub fn at<'a>(track: &'a [TrackRow], cursor: &mut usize, k: u32) -> Option<&'a TrackRow> {
    while *cursor + 1 < track.len() && track[*cursor + 1].k <= k {
        *cursor += 1;
    }
    track.get(*cursor).filter(|t| t.k <= k)
}

/// Colour level (0..levels) of a position `t` on the colour scale (clamped; NaN is 0).
///
/// Equal to `(t.clamp(0.0, 1.0) * (levels - 1) as f64).round()`, without the libm call:
/// for `x >= 0`, `x - trunc(x)` is exact.
pub fn level(t: f64, levels: usize) -> usize {
    let x = t.clamp(0.0, 1.0) * (levels - 1) as f64;
    // A NaN `x` casts to 0 and fails the comparison below, so NaN becomes level 0.
    let i = x as i32;
    (i + i32::from(x - f64::from(i) >= 0.5)) as usize
}

/// How the map of a frame is drawn: `w` x `h` pixels of colour levels (0..`levels`) on
/// `scale` (the map's own aspect), and the pixels where `mask` holds (obstacles) in colour
/// `masked`.
pub struct Raster<'m> {
    /// Width (px).
    pub w: usize,
    /// Height (px).
    pub h: usize,
    /// Colour scale.
    pub scale: Scale,
    /// Number of colour levels.
    pub levels: usize,
    /// Pixels drawn as `masked`, row-major from the top-left.
    pub mask: &'m [bool],
    /// Colour of masked pixels.
    pub masked: u8,
}

/// Inclusive cell rectangle (x0, x1, y0, y1).
type Cells = (usize, usize, usize, usize);

/// The map of a replay: the prior under the sensing of `run`'s flying UAVs, with its raster.
///
/// Only the pixels over cells that changed since the last frame are redrawn, which gives the
/// same raster as redrawing all of them.
pub struct FadingMap<'a> {
    run: &'a RunData,
    raster: Raster<'a>,
    kernel: Kernel,
    logp: Vec<f32>,
    cursor: Vec<usize>,
    k_done: u32,
    /// The raster of the current step.
    pixels: Vec<u8>,
    /// Cells changed since `pixels` was drawn, one rectangle per UAV; all cells when `None`.
    dirty: Option<Vec<Option<Cells>>>,
}

impl<'a> FadingMap<'a> {
    /// The map at step 0: the prior `logp` of `run`'s world.
    pub fn new(run: &'a RunData, logp: &[f32], raster: Raster<'a>) -> Self {
        Self {
            run,
            kernel: Kernel::of_run(run),
            logp: logp.to_vec(),
            cursor: vec![0; run.tracks.len()],
            k_done: 0,
            pixels: vec![0; raster.w * raster.h],
            raster,
            dirty: None,
        }
    }

    /// Advances the map to step `k` (no earlier than the current step).
    pub fn advance(&mut self, k: u32) {
        let (mw, mh) = (self.run.world.width as i64, self.run.world.height as i64);
        let r = self.kernel.r;
        let mut looks = Vec::new();
        while self.k_done < k {
            self.k_done += 1;
            for (u, track) in self.run.tracks.iter().enumerate() {
                let Some(t) = at(track, &mut self.cursor[u], self.k_done) else {
                    continue;
                };
                if !t.mode.flying() {
                    continue;
                }
                let (cx, cy) = (t.x.floor() as i64, t.y.floor() as i64);
                looks.push((cx, cy));
                let (x0, x1) = ((cx - r).max(0), (cx + r).min(mw - 1));
                let (y0, y1) = ((cy - r).max(0), (cy + r).min(mh - 1));
                if let Some(dirty) = &mut self.dirty
                    && x0 <= x1
                    && y0 <= y1
                {
                    let c = (x0 as usize, x1 as usize, y0 as usize, y1 as usize);
                    let d = &mut dirty[u];
                    *d = Some(d.map_or(c, |d| {
                        (d.0.min(c.0), d.1.max(c.1), d.2.min(c.2), d.3.max(c.3))
                    }));
                }
            }
        }
        self.kernel
            .apply(&mut self.logp, self.run.world.width, &looks);
    }

    /// The raster of the current step: `w` x `h` palette indices, top row first.
    pub fn pixels(&mut self) -> &[u8] {
        let (mw, mh) = (self.run.world.width, self.run.world.height);
        let (w, h) = (self.raster.w, self.raster.h);
        match self.dirty.replace(vec![None; self.run.tracks.len()]) {
            None => self.draw(0..w, 0..h),
            Some(dirty) => {
                for (x0, x1, y0, y1) in dirty.into_iter().flatten() {
                    let xs = heatmap::covering(x0, x1, mw, w);
                    // Pixel rows run top-down, cell rows bottom-up.
                    let q = heatmap::covering(y0, y1, mh, h);
                    self.draw(xs, h - q.end..h - q.start);
                }
            }
        }
        &self.pixels
    }

    /// Redraws pixel columns `xs` of pixel rows `ys`.
    fn draw(&mut self, xs: Range<usize>, ys: Range<usize>) {
        let (mw, mh) = (self.run.world.width, self.run.world.height);
        let Raster {
            w,
            h,
            scale,
            levels,
            mask,
            masked,
        } = self.raster;
        if w == 0 || h == 0 {
            return;
        }
        let logp = &self.logp;
        let rows = self.pixels[ys.start * w..ys.end * w].par_chunks_mut(w);
        rows.zip(ys).for_each(|(row, py)| {
            let cells_y = heatmap::span(h - 1 - py, h, mh);
            for px in xs.clone() {
                row[px] = if mask[py * w + px] {
                    masked
                } else {
                    let cells_x = heatmap::span(px, w, mw);
                    let v = heatmap::max_in(logp, mw, cells_x, cells_y.clone());
                    level(scale.t(v), levels) as u8
                };
            }
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::report::load;
    use crate::report::synthetic::{SyntheticRun, write_synthetic_run};

    #[test]
    fn drawing_only_what_changed_gives_the_full_raster() {
        // Enlarged (200 cells on 470 px) and shrunk, non-square (900 x 700).
        for (width, height) in [(200, 200), (900, 700)] {
            let dir = tempfile::tempdir().unwrap();
            let o = SyntheticRun {
                width,
                height,
                steps: 120,
                ..SyntheticRun::default()
            };
            write_synthetic_run(dir.path(), &o).unwrap();
            let run = load::load_run(dir.path()).unwrap();
            let logp = &run.priors[0].logp;
            // The map's aspect on a 470 px side.
            let (w, h) = (470, 470 * height / width);
            let mask: Vec<bool> = (0..w * h).map(|i| i % 97 == 0).collect();
            let scale = Scale::Log {
                max: heatmap::finite_max(logp),
                span: 30.0,
            };
            let raster = || Raster {
                w,
                h,
                scale,
                levels: 200,
                mask: &mask,
                masked: 250,
            };
            let mut map = FadingMap::new(&run, logp, raster());
            let mut changed = 0;
            let mut last = Vec::new();
            for k in [0, 1, 7, 30, 31, 64, 120] {
                map.advance(k);
                let mut fresh = FadingMap::new(&run, logp, raster());
                fresh.advance(k);
                let pixels = map.pixels().to_vec();
                assert_eq!(pixels, fresh.pixels(), "{width}x{height}, k = {k}");
                changed += usize::from(pixels != last);
                last = pixels;
            }
            assert!(changed > 3, "the map should fade under search");
        }
    }

    #[test]
    fn kernel_is_the_sensing_factor() {
        let k = Kernel::new(10.0, 0.1);
        assert!((k.at(0, 0) - 0.9f32.ln()).abs() < 1e-6);
        assert_eq!(k.at(10, 0), 0.0);
        assert_eq!(k.at(10, 10), 0.0);
        let q = 25.0f64 * 25.0 / 1e4;
        assert!((k.at(3, 4) as f64 - (1.0 - 0.1 * (1.0 - q)).ln()).abs() < 1e-6);
    }

    /// The replay fades the map by the swarm's assumed detection (`bench/pd50`, `comm100` and
    /// `combined` assume a constant pd), not always by the paper's quartic factor.
    use crate::scenario::Scenario;

    #[test]
    fn a_constant_assumed_detection_fades_by_its_pd() {
        use crate::scenario::Detection;
        let k = Kernel::with_detection(10.0, &Detection::Constant(0.5));
        for (dx, dy) in [(0, 0), (3, 4), (6, 8), (10, 0)] {
            assert!((k.at(dx, dy) - 0.5f32.ln()).abs() < 1e-6, "({dx}, {dy})");
        }
        assert_eq!(k.at(10, 10), 0.0, "outside the disc");
        // The quartic form is the model's factor, bit for bit as f64 before the cast.
        let q = Kernel::with_detection(10.0, &Detection::Quartic(0.1));
        let model = libm::log(crate::maps::kernel::search_factor(0.1, 5.0, 10.0)) as f32;
        assert_eq!(q.at(3, 4), model);
        // The scenario of a pd50 run says so, and the run's kernel follows it.
        let s = Scenario::builtin("bench/pd50").unwrap();
        let p = crate::scenario::Params::from_scenario(&s);
        assert!(
            !matches!(p.assumed_detection, Detection::Quartic(_)),
            "{:?}",
            p.assumed_detection
        );
    }

    #[test]
    fn kernel_is_clipped_at_the_map_edges() {
        let k = Kernel::new(2.0, 0.5);
        let (mw, mh) = (4, 3);
        let mut map = vec![0.0f32; mw * mh];
        k.apply(&mut map, mw, &[(0, 0), (0, 0)]);
        for y in 0..mh as i64 {
            for x in 0..mw as i64 {
                let want = if x <= 2 && y <= 2 {
                    2.0 * k.at(x, y)
                } else {
                    0.0
                };
                assert_eq!(map[y as usize * mw + x as usize], want, "({x}, {y})");
            }
        }
    }

    #[test]
    fn level_rounds_like_f64_round() {
        for i in 0..=10_000 {
            let t = i as f64 / 10_000.0;
            assert_eq!(level(t, 200), (t * 199.0).round() as usize, "{t}");
        }
        assert_eq!(level(f64::NAN, 200), 0);
        assert_eq!(level(-1.0, 200), 0);
        assert_eq!(level(2.0, 200), 199);
    }
}
