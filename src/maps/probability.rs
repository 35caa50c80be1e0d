//! The target probability map: the initial map of eqs. (3)-(7) (MODEL.md section 4) and its
//! search update (MODEL.md section 3).
//!
//! P is stored as its natural logarithm in f32: the densities have full support and far from the
//! bands log P reaches -1e5, where linear doubles underflow to 0 and the roulette of eq. (14) would
//! have nothing to compare. The sums behind r_TPM (eq. 17) are kept incrementally.

use crate::fast::exp;
use crate::methods::{Covariance, Observation, PriorMethod};
use crate::scenario::Params;
use crate::world::WorldSpec;
use bevy_ecs::prelude::Resource;
use glam::DVec2;

/// Cells whose term is this far (in nats) below a density's peak are left out of its
/// normalisation sum: their share is below 1e-26 of the total.
const NORM_CUTOFF: f64 = 60.0;
/// Observation terms this far below a cell's largest term are left out of its log-sum-exp.
const LSE_CUTOFF: f64 = 40.0;
/// Side of the tiles the initial map is computed in, cells, for densities with a narrow axis.
const TILE: u32 = 16;
/// The tile side when every density is at least [`BROAD_SIGMA`] wide along its narrowest axis:
/// such densities are bounded about as tightly over 64-cell tiles, whose rows run longer vector
/// loops. The paper's TPM densities are 8-13 cells wide there; MTPM's are 1 and `mtpm_axis`'s 4,
/// and those maps run 5-15% slower on 64-cell tiles.
const BROAD_TILE: u32 = 64;
/// See [`BROAD_TILE`], cells.
const BROAD_SIGMA: f64 = 6.0;
/// Side of the blocks of tiles whose candidates are found first, cells (a multiple of both tile
/// sides).
const SUPER: u32 = 64;
/// Slack (nats) on the tile bounds, far above their rounding error.
const TILE_MARGIN: f64 = 1.0;
/// A cell whose P is below e^-25 (1.4e-11) of the total is left out of the running sum behind
/// r_TPM. A search removes at most lambda_P of a cell, so a UAV-step loses at most
/// 7,850 x 0.1 x 1.4e-11 = 1.1e-8 of the total this way: 9e-5 over a whole paper mission in the
/// worst case; measured on paper world 7, r_TPM moved by at most 1.5e-6. Decisions never read it.
const NEGLIGIBLE_SHARE: f64 = 25.0;
/// Accumulator lanes of the running sum's per-span loss (the width of an AVX2 f32 vector).
const LANES: usize = 8;

/// e^x for -69 <= x <= 0 (clamped to e^-69 below), to about 2e-7 relative error, in plain IEEE
/// arithmetic (so the same on every machine): 2^(x log2 e) split into an integer power, set in the
/// exponent bits, and a degree-5 polynomial on [-0.5, 0.5]. Branch-free, so loops of it vectorise.
/// Used only for the running sum behind r_TPM, never for decisions.
#[inline(always)]
pub fn exp_approx(x: f32) -> f32 {
    let y = x * std::f32::consts::LOG2_E;
    let y = if y > -100.0 { y } else { -100.0 }; // no subnormals
    // Round to nearest (ties to even) by the 1.5 * 2^23 trick: exact for |y| < 2^22. The integer
    // n is then the difference of the two floats' bits.
    const ROUND: f32 = 12_582_912.0;
    let shifted = y + ROUND;
    let n = (shifted.to_bits() as i32).wrapping_sub(ROUND.to_bits() as i32);
    let f = y - (shifted - ROUND);
    // 2^f = e^(f ln 2), Taylor to degree 5 (|f ln 2| <= 0.35: error < 2e-7).
    let t = f * std::f32::consts::LN_2;
    let p = 1.0 + t * (1.0 + t * (0.5 + t * (1.0 / 6.0 + t * (1.0 / 24.0 + t * (1.0 / 120.0)))));
    f32::from_bits(((n + 127) as u32) << 23) * p
}

/// The paper's prior observations of eq. (3): target i seen exactly `n_scan` times `tau_scan`
/// apart on its orbit, the last at t = 0 (MODEL.md section 4). The sightings a mission uses, with
/// the scenario's noise, age and unsighted targets, are [`crate::world::sightings`]'s, which are
/// these when the scenario keeps the paper's.
pub fn observations(world: &WorldSpec, p: &Params) -> Vec<Vec<Observation>> {
    world
        .targets
        .iter()
        .map(|orbit| {
            (0..p.n_scan)
                .map(|j| {
                    let t = -f64::from(p.n_scan - 1 - j) * p.tau_scan;
                    let v = orbit.velocity(t);
                    Observation {
                        pos: orbit.position(t),
                        speed: v.length(),
                        heading: libm::atan2(v.y, v.x),
                        t,
                    }
                })
                .collect()
        })
        .collect()
}

/// One observation's normal density, in the form the grid evaluates.
#[derive(Debug, Clone, Copy)]
struct Density {
    mean: DVec2,
    /// Inverse covariance entries: Q = a dx^2 + 2 b dx dy + c dy^2.
    a: f64,
    b: f64,
    c: f64,
    /// ln of the normalisation over the map of exp(-Q/2).
    log_z: f64,
    /// ln of the continuous density's constant, 1 / (2 pi sqrt(det)) (linear reading only).
    log_const: f64,
}

impl Density {
    #[inline(always)]
    fn new(mean: DVec2, cov: Covariance, width: u32, height: u32) -> Self {
        let det = cov.xx * cov.yy - cov.xy * cov.xy;
        let (a, b, c) = (cov.yy / det, -cov.xy / det, cov.xx / det);
        let mut d = Self {
            mean,
            a,
            b,
            c,
            log_z: 0.0,
            log_const: -libm::log(std::f64::consts::TAU * det.sqrt()),
        };
        // Normalise over the map: sum exp(-Q/2) over the cells where Q/2 <= NORM_CUTOFF, row by
        // row over the x-interval the ellipse Q = 2 NORM_CUTOFF cuts from each row.
        let hy = (2.0 * NORM_CUTOFF * cov.yy).sqrt();
        let y0 = (mean.y - hy).floor().max(0.0) as u32;
        let y1 = (mean.y + hy).ceil().min(f64::from(height)) as u32;
        // The exps of a row run in vector lanes (bit-identical to libm), the sum stays in order.
        // A term below 2^-55 of the sum so far is under half an ulp of every sum it could be
        // added to (the sum only grows) and would round back to it, so the cells at either end
        // of a row whose terms are below that (with a nat to spare for exp's rounding) are not
        // exponentiated: the sum is the one adding every term gives, bit for bit.
        let mut sum = 0.0;
        let mut row = Vec::new();
        for y in y0..y1 {
            let Some((x0, x1)) = d.row_interval(y, 2.0 * NORM_CUTOFF, width) else {
                continue;
            };
            row.clear();
            row.extend((x0..x1).map(|x| d.log_kernel(x, y)));
            let below = if sum > 0.0 {
                libm::log(sum) - 55.0 * std::f64::consts::LN_2 - 1.0
            } else {
                f64::NEG_INFINITY
            };
            // A NaN term is kept (`l >= below || l.is_nan()`): adding it changes the sum.
            let keep = |l: &f64| *l >= below || l.is_nan();
            let Some(i0) = row.iter().position(keep) else {
                continue;
            };
            let i1 = row.iter().rposition(keep).map_or(i0, |i| i) + 1;
            let kept = &mut row[i0..i1];
            exp::exp_in_place(kept);
            for v in kept.iter() {
                sum += v;
            }
        }
        // A density centred off the map with nothing in the window still gets a finite constant.
        d.log_z = if sum > 0.0 { libm::log(sum) } else { 0.0 };
        d
    }

    /// The cells `x0..x1` of row `y` (clamped to the map) whose centres have Q <= `q_max`: the
    /// roots of a dx^2 + 2 b dx dy + (c dy^2 - q_max) = 0, widened by one cell for rounding.
    #[inline(always)]
    fn row_interval(&self, y: u32, q_max: f64, width: u32) -> Option<(u32, u32)> {
        let dy = f64::from(y) + 0.5 - self.mean.y;
        let disc = (self.b * dy).powi(2) - self.a * (self.c * dy * dy - q_max);
        if disc < 0.0 {
            return None;
        }
        let r = disc.sqrt();
        let lo = self.mean.x - 0.5 + (-self.b * dy - r) / self.a;
        let hi = self.mean.x - 0.5 + (-self.b * dy + r) / self.a;
        let x0 = (lo.floor() - 1.0).max(0.0);
        let x1 = (hi.ceil() + 2.0).min(f64::from(width));
        (x1 > x0).then_some((x0 as u32, x1 as u32))
    }

    /// `log_kernel(x, y) - log_z` for x = x0, x0 + 1, ... of row `y`.
    #[inline(always)]
    fn log_terms(&self, x0: u32, y: u32, out: &mut [f64]) {
        let dy = f64::from(y) + 0.5 - self.mean.y;
        for (i, o) in out.iter_mut().enumerate() {
            let dx = f64::from(x0 + i as u32) + 0.5 - self.mean.x;
            *o = -0.5 * (self.a * dx * dx + 2.0 * self.b * dx * dy + self.c * dy * dy) - self.log_z;
        }
    }

    /// Bounds (lowest, highest) of this density's term `-Q/2 - log_z` over the centres of the
    /// cells `x0..x1` x `y0..y1`. Q is convex: its maximum is at a corner, its minimum 0 at the
    /// mean when the mean is inside, else on an edge (a 1-D quadratic, clamped).
    #[inline(always)]
    fn tile_bounds(&self, x0: u32, x1: u32, y0: u32, y1: u32) -> (f64, f64) {
        let q = |dx: f64, dy: f64| self.a * dx * dx + 2.0 * self.b * dx * dy + self.c * dy * dy;
        let (xl, xh) = (
            f64::from(x0) + 0.5 - self.mean.x,
            f64::from(x1) - 0.5 - self.mean.x,
        );
        let (yl, yh) = (
            f64::from(y0) + 0.5 - self.mean.y,
            f64::from(y1) - 0.5 - self.mean.y,
        );
        let q_max = q(xl, yl).max(q(xl, yh)).max(q(xh, yl)).max(q(xh, yh));
        let q_min = if xl <= 0.0 && 0.0 <= xh && yl <= 0.0 && 0.0 <= yh {
            0.0
        } else {
            // max/min rather than clamp: a degenerate (NaN) density must not panic here.
            let on_x = |x: f64| q(x, (-self.b * x / self.c).max(yl).min(yh));
            let on_y = |y: f64| q((-self.b * y / self.a).max(xl).min(xh), y);
            on_x(xl).min(on_x(xh)).min(on_y(yl)).min(on_y(yh))
        };
        (-0.5 * q_max - self.log_z, -0.5 * q_min - self.log_z)
    }

    /// The standard deviation along the density's narrowest axis: 1 / sqrt of the precision
    /// matrix's largest eigenvalue (NaN for a degenerate density, which compares as narrow).
    fn narrowest_sigma(&self) -> f64 {
        let mean = (self.a + self.c) / 2.0;
        let r = (((self.a - self.c) / 2.0).powi(2) + self.b * self.b).sqrt();
        1.0 / (mean + r).sqrt()
    }

    /// -Q/2 at the centre of cell (x, y).
    #[inline]
    fn log_kernel(&self, x: u32, y: u32) -> f64 {
        let dx = f64::from(x) + 0.5 - self.mean.x;
        let dy = f64::from(y) + 0.5 - self.mean.y;
        -0.5 * (self.a * dx * dx + 2.0 * self.b * dx * dy + self.c * dy * dy)
    }
}

/// The initial log-probability map P(k=0) of a method: per observation a normal density
/// normalised to sum 1 over the map, a target's map the mean over its observations, P the sum over
/// targets (eqs. 3-7). Row-major `y * width + x`, natural log.
///
/// With `switches.log_space` the log-sum-exp is exact everywhere; without it (the paper's letter)
/// the densities are linear doubles, which underflow to 0 (log P = -inf) far from the bands.
pub fn initial_log_map(world: &WorldSpec, method: &dyn PriorMethod, p: &Params) -> Vec<f32> {
    initial_log_map_from(world, &observations(world, p), method, p)
}

/// [`initial_log_map`] from the given sightings (one list per target; an empty list for a target
/// never sighted). The expected number of targets never sighted is spread evenly over the map
/// and added to the densities' sum: the swarm knows N_T, so that much mass is somewhere it has
/// no sighting of.
pub fn initial_log_map_from(
    world: &WorldSpec,
    sightings: &[Vec<Observation>],
    method: &dyn PriorMethod,
    p: &Params,
) -> Vec<f32> {
    let mut map = crate::fast::lanes::wide(
        #[inline(always)]
        || initial_log_map_in(world, sightings, method, p),
    );
    let unsighted = sightings.iter().filter(|s| s.is_empty()).count();
    if method.uses_sightings() && unsighted > 0 {
        let cells = f64::from(world.width) * f64::from(world.height);
        let floor = libm::log(unsighted as f64 / cells);
        for l in &mut map {
            *l = log_add(f64::from(*l), floor) as f32;
        }
    }
    map
}

/// ln(e^a + e^b), exact far from 0 on either side.
pub fn log_add(a: f64, b: f64) -> f64 {
    let (hi, lo) = if a >= b { (a, b) } else { (b, a) };
    if lo == f64::NEG_INFINITY {
        hi
    } else {
        hi + libm::log1p(libm::exp(lo - hi))
    }
}

#[inline(always)]
fn initial_log_map_in(
    world: &WorldSpec,
    sightings: &[Vec<Observation>],
    method: &dyn PriorMethod,
    p: &Params,
) -> Vec<f32> {
    let (w, h) = (world.width, world.height);
    if !method.uses_sightings() {
        // The uniform prior: N_T / (Lx Ly) everywhere (ln 0 = -inf with no target).
        let cells = f64::from(w) * f64::from(h);
        let n = world.targets.len() as f64;
        return crate::fast::pages::filled(w as usize * h as usize, libm::log(n / cells) as f32);
    }
    // A plain loop (not an iterator adapter) so Density::new is inlined into the wide lanes.
    // Each density normalises itself over the map (a sum in a fixed order of its own), so
    // they are built on rayon's threads on large maps, each in the wide lanes, in order.
    let obs: Vec<&Observation> = sightings.iter().flatten().collect();
    let density = |o: &&Observation| {
        crate::fast::lanes::wide(
            #[inline(always)]
            || Density::new(o.pos, method.covariance(o, p), w, h),
        )
    };
    let dens: Vec<Density> = if super::worth_threads(w as usize * h as usize) {
        use rayon::prelude::*;
        obs.par_iter().map(density).collect()
    } else {
        obs.iter().map(density).collect()
    };
    let mut out = crate::fast::pages::filled(w as usize * h as usize, f32::NEG_INFINITY);
    if dens.is_empty() {
        return out;
    }
    let log_n = libm::log(f64::from(p.n_scan));
    if !p.switches.log_space {
        literal_map(&dens, w, h, log_n, &mut out);
        return out;
    }
    // Tile by tile: a density whose largest term over a tile is more than LSE_CUTOFF below the
    // largest *smallest* term of any density there can be neither a cell's maximum nor inside its
    // log-sum-exp, so it is skipped. The cells get exactly the arithmetic of a direct evaluation
    // (max over the densities, then the sum in density order), bit for bit.
    // Tiles in blocks of SUPER x SUPER cells: a density far below the cut-off over a whole
    // block (by twice the margin) is below it over each of the block's tiles and never holds a
    // tile's largest smallest term, so each tile need only bound the block's candidates, and
    // its active set is the one it would have had from every density.
    // Every tile side gives the same bits (the unit tests run both).
    if dens.iter().all(|d| d.narrowest_sigma() >= BROAD_SIGMA) {
        tiled::<{ BROAD_TILE as usize }>(&dens, w, h, log_n, &mut out);
    } else {
        tiled::<{ TILE as usize }>(&dens, w, h, log_n, &mut out);
    }
    out
}

/// The log-sum-exp of eqs. (3)-(7) over `T` x `T` tiles (see [`initial_log_map_in`]), band by
/// band of [`SUPER`] rows, on rayon's threads on large maps ([`super::worth_threads`]). The
/// bands share nothing (each finds its own candidates), so every
/// cell gets the same bits however the bands are spread over threads.
#[inline(always)]
fn tiled<const T: usize>(dens: &[Density], w: u32, h: u32, log_n: f64, out: &mut [f32]) {
    let band = SUPER as usize * w as usize;
    let one = |(i, rows): (usize, &mut [f32])| {
        let sy = i as u32 * SUPER;
        // Each band is compiled for the wide lanes again: a closure rayon calls is not inlined
        // into the caller's wide function.
        crate::fast::lanes::wide(
            #[inline(always)]
            || tiled_band::<T>(dens, w, (sy, (sy + SUPER).min(h)), log_n, rows),
        );
    };
    if super::worth_threads(out.len()) {
        use rayon::prelude::*;
        out.par_chunks_mut(band).enumerate().for_each(one);
    } else {
        out.chunks_mut(band).enumerate().for_each(one);
    }
}

/// Rows `sy..sy1` of [`tiled`] into `rows` (those rows of the map).
#[inline(always)]
fn tiled_band<const T: usize>(
    dens: &[Density],
    w: u32,
    (sy, sy1): (u32, u32),
    log_n: f64,
    out: &mut [f32],
) {
    let tile = T as u32;
    let wu = w as usize;
    let mut cand: Vec<&Density> = Vec::with_capacity(dens.len());
    let mut active: Vec<&Density> = Vec::with_capacity(dens.len());
    let mut bounds: Vec<(f64, f64)> = Vec::with_capacity(dens.len());
    let mut terms = vec![0.0f64; dens.len() * T];
    let mut counts: Vec<bool> = Vec::with_capacity(dens.len());
    let (mut max, mut sum) = ([0.0f64; T], [0.0f64; T]);
    for sx in (0..w).step_by(SUPER as usize) {
        let sx1 = (sx + SUPER).min(w);
        let all = dens.iter();
        admit(all, (sx, sx1, sy, sy1), 2.0, &mut bounds, &mut cand);
        for ty in (sy..sy1).step_by(T) {
            let y1 = (ty + tile).min(sy1);
            for tx in (sx..sx1).step_by(T) {
                let x1 = (tx + tile).min(sx1);
                let n = (x1 - tx) as usize;
                let block = cand.iter().copied();
                admit(block, (tx, x1, ty, y1), 1.0, &mut bounds, &mut active);
                for y in ty..y1 {
                    let t = &mut terms[..active.len() * n];
                    for (d, row) in active.iter().zip(t.chunks_exact_mut(n)) {
                        d.log_terms(tx, y, row);
                    }
                    let (max, sum) = (&mut max[..n], &mut sum[..n]);
                    max.fill(f64::NEG_INFINITY);
                    for row in t.chunks_exact(n) {
                        for (m, v) in max.iter_mut().zip(row) {
                            *m = m.max(*v);
                        }
                    }
                    // Which densities have a term within the cut-off somewhere in this row.
                    counts.clear();
                    counts.extend(t.chunks_exact(n).map(|row| {
                        row.iter()
                            .zip(max.iter())
                            .fold(false, |any, (v, m)| any | (*v > *m - LSE_CUTOFF))
                    }));
                    let counting = counts.iter().filter(|&&c| c).count();
                    let cells = &mut out[(y - sy) as usize * wu + tx as usize..][..n];
                    if counting == 1 {
                        // Each cell's largest term counts, so the one density that counts
                        // holds every cell's maximum: each sum is 0 + e^0 = 1 (libm's exp(0)
                        // is 1 exactly) and its ln is 0, which the general path below would
                        // compute with an exp and an ln per cell.
                        for (cell, m) in cells.iter_mut().zip(max.iter()) {
                            *cell = (*m + 0.0 - log_n) as f32;
                        }
                        continue;
                    }
                    sum.fill(0.0);
                    // Branch-free so it runs in vector lanes: a skipped term adds +0, which leaves
                    // the (non-negative) sum's bits unchanged, and exp::exp is libm's bit for bit.
                    // A density whose every term in this row is skipped adds only +0s: its exps are
                    // not computed at all (the tile's bounds admit densities up to a tile's spread
                    // below the cut-off; per row, most of those fall out).
                    for (row, _) in t.chunks_exact(n).zip(&counts).filter(|(_, c)| **c) {
                        for ((s, m), v) in sum.iter_mut().zip(max.iter()).zip(row) {
                            let e = exp::exp(*v - *m);
                            *s += if *v > *m - LSE_CUTOFF { e } else { 0.0 };
                        }
                    }
                    // ln of the sums in vector lanes, libm's bit for bit (fast/ln.rs).
                    crate::fast::ln::ln_in_place(sum);
                    for ((cell, m), l) in cells.iter_mut().zip(max.iter()).zip(sum.iter()) {
                        *cell = (*m + *l - log_n) as f32;
                    }
                }
            }
        }
    }
}

/// Into `out`, in order, the densities of `from` that can matter somewhere in the cells
/// `x0..x1` x `y0..y1` (`area`): those whose largest term there is within LSE_CUTOFF, plus
/// `margins` x TILE_MARGIN of slack, of the largest smallest term of any of them (and any whose
/// bounds are NaN). `bounds` is scratch.
#[inline(always)]
fn admit<'a>(
    from: impl Iterator<Item = &'a Density> + Clone,
    (x0, x1, y0, y1): (u32, u32, u32, u32),
    margins: f64,
    bounds: &mut Vec<(f64, f64)>,
    out: &mut Vec<&'a Density>,
) {
    bounds.clear();
    bounds.extend(from.clone().map(|d| d.tile_bounds(x0, x1, y0, y1)));
    let floor = bounds.iter().map(|b| b.0).fold(f64::NEG_INFINITY, f64::max);
    let cut = floor - LSE_CUTOFF - margins * TILE_MARGIN;
    out.clear();
    out.extend(
        from.zip(bounds.iter())
            .filter(|(_, b)| b.1.is_nan() || b.1 >= cut)
            .map(|(d, _)| d),
    );
}

/// The paper's letter: linear densities with their continuous constant, normalised by their
/// linear sum over the map; exp underflows to 0 (ln P = -inf) far from the bands.
fn literal_map(dens: &[Density], w: u32, h: u32, log_n: f64, out: &mut [f32]) {
    for y in 0..h {
        for x in 0..w {
            let s: f64 = dens
                .iter()
                .map(|d| {
                    libm::exp(d.log_kernel(x, y) + d.log_const) / libm::exp(d.log_z + d.log_const)
                })
                .sum();
            out[y as usize * w as usize + x as usize] = (libm::log(s) - log_n) as f32;
        }
    }
}

/// Sum of e^l over a log map, in cell order, with the exps in vector lanes (bit-identical to
/// `libm::exp`). A cell below e^-708 adds 0 rather than its subnormal e^l: each such term is
/// below 2^-1022, under half an ulp of any sum above 2^-969, so the total is libm's bit for bit
/// on any map with some cell above that (every generated map sums to N_T; tests/pin.rs).
///
/// A block of 16 cells whose terms are all below half an ulp of the sum so far is skipped: the sum
/// only grows, so each of those terms would round back to the sum it is added to. The total is
/// the one the plain loop gives, bit for bit, and the skipped cells cost neither an exp nor an
/// addition in the dependent chain of the sum. The bound is taken from the sum's exponent e at
/// the start of each 256-cell chunk: a term below 2^(e-54) / e (one nat for exp's rounding) is
/// under half of ulp(2^e) = 2^(e-52). On paper world 0 this skips about two thirds of the MTPM
/// prior's blocks and a third of the TPM prior's.
#[inline(always)]
fn total_probability(log_p: &[f32]) -> f64 {
    const CHUNK: usize = 256;
    const BLOCK: usize = 16;
    let mut buf = [0.0f64; CHUNK];
    let mut keep = [false; CHUNK / BLOCK];
    let mut sum = 0.0f64;
    for chunk in log_p.chunks(CHUNK) {
        let below = if sum >= f64::MIN_POSITIVE {
            let e = ((sum.to_bits() >> 52) & 0x7ff) as i32 - 1023;
            (f64::from(e - 54) * std::f64::consts::LN_2 - 1.0) as f32
        } else {
            f32::NEG_INFINITY
        };
        for ((block, b), k) in chunk
            .chunks(BLOCK)
            .zip(buf.chunks_mut(BLOCK))
            .zip(keep.iter_mut())
        {
            let top = block
                .iter()
                .fold(f32::NEG_INFINITY, |m, &l| if l > m { l } else { m });
            *k = top >= below;
            if *k {
                for (v, &l) in b.iter_mut().zip(block) {
                    let x = f64::from(l);
                    *v = if x >= exp::EXP_MIN { exp::exp(x) } else { 0.0 };
                }
            }
        }
        let blocks = chunk.chunks(BLOCK).zip(buf.chunks(BLOCK)).zip(&keep);
        for ((block, b), _) in blocks.filter(|(_, k)| **k) {
            for v in &b[..block.len()] {
                sum += v;
            }
        }
    }
    sum
}

/// The target probability map during a mission, as a resource.
#[derive(Debug, Clone, Resource)]
///
/// Read it through its accessors ([`Self::probability`], [`Self::log_probability`],
/// [`Self::log_p`], the totals); only the mission's own search updates write it, which keeps the
/// running sum behind r_TPM (eq. 17) consistent with the cells.
pub struct ProbabilityMap {
    /// Lx.
    width: u32,
    /// Ly.
    height: u32,
    /// ln P per cell, row-major.
    log_p: Vec<f32>,
    /// Sum of P now, kept incrementally while [`Self::tracks_sum`] (stale otherwise).
    sum: f64,
    /// Sum of P at k = 0.
    sum0: f64,
    /// ln P below which a cell is left out of the running sum (and of [`Self::disc_mass`]).
    negligible: f32,
    /// Whether the running sum is kept ([`Self::track_sum`]).
    tracking: bool,
}

impl ProbabilityMap {
    /// Start a mission from an initial log map.
    pub fn new(width: u32, height: u32, log_p: Vec<f32>) -> Self {
        let sum0 = crate::fast::lanes::wide(
            #[inline(always)]
            || total_probability(&log_p),
        );
        let negligible = if sum0 > 0.0 {
            (libm::log(sum0) - NEGLIGIBLE_SHARE) as f32
        } else {
            f32::INFINITY
        };
        Self {
            width,
            height,
            log_p,
            sum: sum0,
            sum0,
            negligible,
            tracking: true,
        }
    }

    /// Lx.
    pub fn width(&self) -> u32 {
        self.width
    }

    /// Ly.
    pub fn height(&self) -> u32 {
        self.height
    }

    /// ln P of every cell, row-major (`cell_index(width, x, y)`).
    pub fn log_p(&self) -> &[f32] {
        &self.log_p
    }

    /// ln P of the search update's cells, for the sensing system's fused loop.
    pub(crate) fn log_p_mut(&mut self) -> &mut [f32] {
        &mut self.log_p
    }

    /// ln P at cell (x, y); `None` off the map.
    pub fn log_probability(&self, x: i32, y: i32) -> Option<f32> {
        crate::planning::moves::on_map(glam::IVec2::new(x, y), self.width, self.height)
            .then(|| self.log_p[super::cell_index(self.width, x, y)])
    }

    /// P at cell (x, y), the expected number of targets in it; `None` off the map.
    pub fn probability(&self, x: i32, y: i32) -> Option<f64> {
        self.log_probability(x, y).map(|l| libm::exp(f64::from(l)))
    }

    /// Sum of P at k = 0 (eq. 17's denominator: the expected number of targets).
    pub fn initial_total(&self) -> f64 {
        self.sum0
    }

    /// Sum of P now, from the running sum, while it is kept ([`Self::tracks_sum`]).
    pub fn running_total(&self) -> Option<f64> {
        self.tracking.then_some(self.sum)
    }

    /// Sum of P now, summed afresh over the map with libm's exp (one pass over the map).
    pub fn total(&self) -> f64 {
        crate::fast::lanes::wide(
            #[inline(always)]
            || total_probability(&self.log_p),
        )
    }

    /// Keep the running sum behind r_TPM after every search (`true`, the default), or leave it
    /// (`false`): a search then only adds ln f, with no exp per cell, and r_TPM is known only
    /// from [`Self::exact_search_rate`]. Decisions never read the sum, so missions fly the same.
    pub fn track_sum(&mut self, on: bool) {
        self.tracking = on;
    }

    /// Whether the running sum is kept (see [`Self::track_sum`]).
    pub fn tracks_sum(&self) -> bool {
        self.tracking
    }

    /// The search update's part in the running sum: the loss P (1 - f) from searching cells
    /// `start .. start + removed.len()`, read from ln P before the search's ln P += ln f (which
    /// the sensing system does in the pheromone's loop, `PheromoneMap::scale_span_and_search`);
    /// nothing when the sum is not tracked.
    ///
    /// In blocks of `LANES` (8) cells, branch-free within a block so it vectorises: a block with a
    /// cell above the negligible share adds each cell's loss (0 for the negligible ones) to one of
    /// LANES f32 accumulators, and the lanes are added in order in f64 at the end. Most blocks of
    /// a search are wholly negligible and cost only the scan for the span's largest ln P. The
    /// summation order is fixed by the code, not by the vector width, so the sum is the same on
    /// every machine.
    #[inline(always)]
    pub(crate) fn account_search(&mut self, start: usize, removed: &[f32]) {
        if !self.tracking {
            return;
        }
        let n = removed.len();
        let cells = &self.log_p[start..start + n];
        let neg = self.negligible;
        let mut acc = [0.0f32; LANES];
        // The span's largest ln P, in lanes: most spans of a search are wholly negligible.
        let mut top = [f32::NEG_INFINITY; LANES];
        let mut blocks = cells.chunks_exact(LANES);
        for c in &mut blocks {
            for i in 0..LANES {
                top[i] = if c[i] > top[i] { c[i] } else { top[i] };
            }
        }
        let rest = blocks.remainder();
        if top.iter().chain(rest).any(|&l| l > neg) {
            let mut blocks = cells.chunks_exact(LANES);
            for (c, r) in (&mut blocks).zip(removed.chunks_exact(LANES)) {
                if c.iter().any(|&l| l > neg) {
                    for i in 0..LANES {
                        let loss = exp_approx(c[i]) * r[i];
                        acc[i] += if c[i] > neg { loss } else { 0.0 };
                    }
                }
            }
            let split = n - n % LANES;
            for (i, (l, r)) in blocks.remainder().iter().zip(&removed[split..]).enumerate() {
                if *l > neg {
                    acc[i] += exp_approx(*l) * r;
                }
            }
        }
        let lost: f64 = acc.iter().map(|&a| f64::from(a)).sum();
        self.sum = (self.sum - lost).max(0.0);
    }

    /// Add `mass` expected targets spread as an isotropic normal of standard deviation `sigma`
    /// round `centre` (cut at 3 sigma, normalised over the on-map cells it reaches): a contact
    /// the swarm has lost track of goes back into the map it searches. Nothing when no cell is
    /// reached or `mass` is not positive.
    pub(crate) fn add_blob(&mut self, centre: DVec2, sigma: f64, mass: f64) {
        if !(mass > 0.0 && sigma > 0.0) {
            return;
        }
        let reach = 3.0 * sigma;
        let (w, h) = (self.width as i32, self.height as i32);
        let x0 = ((centre.x - reach).floor() as i32).max(0);
        let x1 = ((centre.x + reach).ceil() as i32).min(w - 1);
        let y0 = ((centre.y - reach).floor() as i32).max(0);
        let y1 = ((centre.y + reach).ceil() as i32).min(h - 1);
        if x1 < x0 || y1 < y0 {
            return;
        }
        let term = |x: i32, y: i32| {
            let d = DVec2::new(f64::from(x) + 0.5, f64::from(y) + 0.5) - centre;
            let q = d.length_squared() / (sigma * sigma);
            (q <= 9.0).then(|| -0.5 * q)
        };
        let mut z = 0.0;
        for y in y0..=y1 {
            for x in x0..=x1 {
                if let Some(t) = term(x, y) {
                    z += libm::exp(t);
                }
            }
        }
        if z <= 0.0 {
            return;
        }
        let log_scale = libm::log(mass / z);
        for y in y0..=y1 {
            for x in x0..=x1 {
                if let Some(t) = term(x, y) {
                    let i = super::cell_index(self.width, x, y);
                    self.log_p[i] = log_add(f64::from(self.log_p[i]), t + log_scale) as f32;
                }
            }
        }
        if self.tracking {
            self.sum += mass;
        }
    }

    /// The probability mass inside the sensor disc centred at cell (cx, cy) and its P-weighted
    /// centroid (cell centres); cells below the negligible share are left out.
    pub fn disc_mass(&self, kernel: &super::SensorKernel, cx: i32, cy: i32) -> (f64, DVec2) {
        let (mut mass, mut mx, mut my) = (0.0f64, 0.0f64, 0.0f64);
        let w = self.width as usize;
        kernel.for_each_span(self.width, self.height, cx, cy, |base, x0, _, n| {
            let y = (base / w) as f64 + 0.5;
            for (i, &l) in self.log_p[base + x0..base + x0 + n].iter().enumerate() {
                if l > self.negligible {
                    let pv = f64::from(exp_approx(l));
                    mass += pv;
                    mx += pv * ((x0 + i) as f64 + 0.5);
                    my += pv * y;
                }
            }
        });
        let centroid = if mass > 0.0 {
            DVec2::new(mx / mass, my / mass)
        } else {
            DVec2::new(f64::from(cx) + 0.5, f64::from(cy) + 0.5)
        };
        (mass, centroid)
    }

    /// r_TPM, eq. (17): 1 - sum P(k) / sum P(0), from the running sum (cells below the
    /// negligible share left out, exps in f32: see `NEGLIGIBLE_SHARE` for how far it may drift from
    /// [`Self::exact_search_rate`]). NaN when the sum is not tracked.
    pub fn search_rate(&self) -> f64 {
        if !self.tracks_sum() {
            f64::NAN
        } else if self.sum0 > 0.0 {
            1.0 - self.sum / self.sum0
        } else {
            0.0
        }
    }

    /// r_TPM, eq. (17), from the whole map: sum P(k) summed afresh in cell order with libm's exp,
    /// as sum P(0) was. One pass over the map: for the end of a mission.
    pub fn exact_search_rate(&self) -> f64 {
        if self.sum0 > 0.0 {
            1.0 - self.total() / self.sum0
        } else {
            0.0
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::methods::Covariance;
    use rand::{RngExt, SeedableRng};

    /// The plain loop `total_probability` must equal: libm's exp of every cell, added in order.
    fn plain_sum(log_p: &[f32]) -> f64 {
        let mut sum = 0.0;
        for &l in log_p {
            let x = f64::from(l);
            sum += if x >= exp::EXP_MIN { libm::exp(x) } else { 0.0 };
        }
        sum
    }

    #[test]
    fn the_total_skips_only_blocks_that_cannot_change_it() {
        let mut rng = rand_pcg::Pcg64::seed_from_u64(11);
        for case in 0..40 {
            let n = rng.random_range(1..20_000usize);
            // Bands of likely cells in a sea of unlikely ones, in random places and widths, so
            // that blocks fall on both sides of the skip test and near its edge.
            let sea = rng.random_range(-800.0f32..-20.0);
            let mut map: Vec<f32> = (0..n).map(|_| sea + rng.random_range(-5.0..5.0)).collect();
            for _ in 0..rng.random_range(0..6) {
                let at = rng.random_range(0..n);
                let width = rng.random_range(1..2_000usize);
                let peak = rng.random_range(-60.0f32..5.0);
                for (i, c) in map.iter_mut().enumerate().skip(at).take(width) {
                    *c = peak - 0.01 * (i - at) as f32;
                }
            }
            if case % 7 == 0 {
                map[n - 1] = f32::NEG_INFINITY;
            }
            let got = crate::fast::lanes::wide(|| total_probability(&map));
            assert_eq!(got.to_bits(), plain_sum(&map).to_bits(), "case {case}");
        }
    }

    /// Eqs. (3)-(7) cell by cell, the definition the tiled map must equal bit for bit: every
    /// density's term, the largest, then the terms within LSE_CUTOFF of it added in density
    /// order, their ln, in libm throughout.
    fn direct_map(world: &WorldSpec, method: &dyn PriorMethod, p: &Params) -> Vec<f32> {
        let (w, h) = (world.width, world.height);
        let dens: Vec<Density> = observations(world, p)
            .iter()
            .flatten()
            .map(|o| Density::new(o.pos, method.covariance(o, p), w, h))
            .collect();
        let log_n = libm::log(f64::from(p.n_scan));
        let mut out = Vec::with_capacity(w as usize * h as usize);
        let mut v = vec![0.0f64; dens.len()];
        for y in 0..h {
            for x in 0..w {
                for (t, d) in v.iter_mut().zip(&dens) {
                    d.log_terms(x, y, std::slice::from_mut(t));
                }
                let m = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
                let mut s = 0.0;
                for &t in &v {
                    if t > m - LSE_CUTOFF {
                        s += libm::exp(t - m);
                    }
                }
                out.push((m + libm::log(s) - log_n) as f32);
            }
        }
        out
    }

    #[test]
    fn the_tiled_map_is_the_direct_evaluation_bit_for_bit() {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/scenarios/small.ron");
        let scenario = crate::scenario::load_scenario(std::path::Path::new(path)).unwrap();
        for seed in [1, 2, 3] {
            let world = crate::prepared::PreparedWorld::new(&scenario, seed).unwrap();
            for &method in crate::methods::METHODS {
                let direct = direct_map(&world.world, method, &world.params);
                let chosen = initial_log_map(&world.world, method, &world.params);
                // Both tile sides, whichever the map would choose.
                let (w, h, p) = (world.world.width, world.world.height, &world.params);
                let dens: Vec<Density> = observations(&world.world, p)
                    .iter()
                    .flatten()
                    .map(|o| Density::new(o.pos, method.covariance(o, p), w, h))
                    .collect();
                let log_n = libm::log(f64::from(p.n_scan));
                let mut small = vec![f32::NEG_INFINITY; direct.len()];
                tiled::<{ TILE as usize }>(&dens, w, h, log_n, &mut small);
                let mut broad = vec![f32::NEG_INFINITY; direct.len()];
                tiled::<{ BROAD_TILE as usize }>(&dens, w, h, log_n, &mut broad);
                for (name, map) in [("chosen", &chosen), ("16", &small), ("64", &broad)] {
                    let differ = map
                        .iter()
                        .zip(&direct)
                        .position(|(a, b)| a.to_bits() != b.to_bits());
                    assert_eq!(differ, None, "seed {seed}, {}, tiles {name}", method.name());
                }
            }
        }
    }

    #[test]
    fn a_map_split_over_threads_is_the_direct_evaluation_bit_for_bit() {
        // 320 x 240 is above worth_threads' size: four bands of 64 rows (the last 48 rows
        // short), split over pools of 1 and 3 threads, and computed beside the return field
        // by PreparedWorld::with_prior, split or kept on one thread (on_this_thread), each
        // equal to the definition.
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/scenarios/small.ron");
        let mut scenario = crate::scenario::load_scenario(std::path::Path::new(path)).unwrap();
        scenario.map.width = 320;
        scenario.map.height = 240;
        assert!(super::super::worth_threads(320 * 240));
        let pool = |n| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(n)
                .build()
                .unwrap()
        };
        let (one, three) = (pool(1), pool(3));
        let world = crate::prepared::PreparedWorld::new(&scenario, 4).unwrap();
        for &method in crate::methods::METHODS {
            let direct = direct_map(&world.world, method, &world.params);
            let split = [
                one.install(|| initial_log_map(&world.world, method, &world.params)),
                three.install(|| initial_log_map(&world.world, method, &world.params)),
                three.install(|| {
                    let w = crate::prepared::PreparedWorld::with_prior(&scenario, 4, method);
                    w.unwrap().take_prior(method)
                }),
                three.install(|| {
                    super::super::on_this_thread(|| {
                        assert!(!super::super::worth_threads(320 * 240));
                        let w = crate::prepared::PreparedWorld::with_prior(&scenario, 4, method);
                        w.unwrap().take_prior(method)
                    })
                }),
            ];
            assert!(
                super::super::worth_threads(320 * 240),
                "restored after on_this_thread"
            );
            for (i, map) in split.iter().enumerate() {
                let differ = map
                    .iter()
                    .zip(&direct)
                    .position(|(a, b)| a.to_bits() != b.to_bits());
                assert_eq!(differ, None, "{}, way {i}", method.name());
            }
        }
    }

    /// The normalising sum of eq. (3) as defined: every cell of the window, in row order.
    fn plain_log_z(d: &Density, width: u32, height: u32, cov: &Covariance) -> f64 {
        let hy = (2.0 * NORM_CUTOFF * cov.yy).sqrt();
        let y0 = (d.mean.y - hy).floor().max(0.0) as u32;
        let y1 = (d.mean.y + hy).ceil().min(f64::from(height)) as u32;
        let mut sum = 0.0;
        for y in y0..y1 {
            if let Some((x0, x1)) = d.row_interval(y, 2.0 * NORM_CUTOFF, width) {
                for x in x0..x1 {
                    sum += libm::exp(d.log_kernel(x, y));
                }
            }
        }
        if sum > 0.0 { libm::log(sum) } else { 0.0 }
    }

    #[test]
    fn the_normalisation_skips_only_terms_that_round_away() {
        let mut rng = rand_pcg::Pcg64::seed_from_u64(3);
        let (w, h) = (400, 300);
        for case in 0..300 {
            let mean = DVec2::new(
                rng.random_range(-50.0..450.0),
                rng.random_range(-50.0..350.0),
            );
            let sx = rng.random_range(0.3f64..120.0);
            let sy = rng.random_range(0.3f64..120.0);
            let rho = rng.random_range(-0.95..0.95);
            let cov = Covariance::from_sigmas(sx, sy, rho);
            let d = crate::fast::lanes::wide(|| Density::new(mean, cov, w, h));
            let want = plain_log_z(&d, w, h, &cov);
            assert_eq!(
                d.log_z.to_bits(),
                want.to_bits(),
                "case {case}: {mean} {cov:?}"
            );
        }
        // Degenerate: NaN terms are summed, never skipped (log_z falls back to 0 as before).
        let cov = Covariance::from_sigmas(f64::NAN, 5.0, 0.0);
        let d = Density::new(DVec2::new(50.0, 50.0), cov, w, h);
        assert_eq!(d.log_z.to_bits(), plain_log_z(&d, w, h, &cov).to_bits());
    }

    #[test]
    fn blocks_either_side_of_half_an_ulp_sum_as_the_plain_loop() {
        // The sum is 1 after the first cell, so half an ulp is 2^-53 = e^-36.74: a block of terms
        // above it (-36.0 to -36.7) moves the sum at every cell and must not be skipped; the
        // blocks below it round back to 1 term by term. A skip threshold of 2^(e-52) for a sum in
        // [2^e, 2^(e+1)), the code's without its factor of 4 and its nat of margin, fails here.
        for l in [-36.0f32, -36.5, -36.7, -37.4, -37.43, -37.5, -38.2, -40.0] {
            let mut map = vec![0.0f32];
            map.extend(std::iter::repeat_n(l, 600));
            let got = crate::fast::lanes::wide(|| total_probability(&map));
            assert_eq!(got.to_bits(), plain_sum(&map).to_bits(), "l = {l}");
        }
    }
}
