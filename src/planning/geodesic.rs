//! The geodesic return field (MODEL.md section 2) and the free-space mask it is built on.
//!
//! A straight-line return attraction has local minima behind obstacles. Once per world we compute
//! G, the shortest-path distance from every cell to the nearest airport over 8-neighbour moves; a
//! diagonal step may not cut the corner of a blocked cell (one violating S_o), and blocked cells
//! cost `BLOCKED_FACTOR` (100) times their length rather than infinity, so G exists everywhere
//! and leads a UAV out of the margin first. The factor is large so that G does not cut through a
//! zone's margin where it overlaps a map edge or another zone to save a detour: a UAV that may
//! not enter the margin would follow such a G into a dead end (docs/MODEL-NOTES.md, "A return
//! field that does not cut margins"). Following the neighbour of least G(n) + cost is a navigation
//! function: no local minima.

use crate::world::WorldSpec;
use glam::{DVec2, IVec2};

/// Cost factor of a step that touches a blocked cell.
pub const BLOCKED_FACTOR: u64 = 100;
/// Fixed-point scale of the integer path costs (an orthogonal step costs 1000).
const SCALE: f64 = 1000.0;
const ORTHO: u64 = 1000;
const DIAG: u64 = 1414; // sqrt(2) * 1000, rounded: relative error 1.5e-4
/// The most a single step can cost.
const MAX_STEP: u64 = DIAG * BLOCKED_FACTOR;
/// Where costs saturate (as the sweeps' do): a step from it cannot wrap u32.
const SATURATED: u32 = u32::MAX - 2 * MAX_STEP as u32;
/// Raster sweeps tried before Dijkstra (`sweeps.rs`).
const MAX_SWEEPS: usize = 64;

/// The 8 neighbour offsets, counter-clockwise from +x.
pub const NEIGHBOURS: [IVec2; 8] = [
    IVec2::new(1, 0),
    IVec2::new(1, 1),
    IVec2::new(0, 1),
    IVec2::new(-1, 1),
    IVec2::new(-1, 0),
    IVec2::new(-1, -1),
    IVec2::new(0, -1),
    IVec2::new(1, -1),
];

/// Which cells satisfy S_o (their centre is at least R_safe from every obstacle boundary).
#[derive(Debug, Clone)]
pub struct FreeMask {
    /// Lx.
    pub width: u32,
    /// Ly.
    pub height: u32,
    /// Row-major (`y * width + x`) bits, set where the cell centre is clear.
    bits: Vec<u64>,
}

/// Clear bits `lo..hi` of a bit vector (bit i is bit i % 64 of word i / 64).
fn clear_bits(bits: &mut [u64], lo: usize, hi: usize) {
    let mut i = lo;
    while i < hi {
        let (word, bit) = (i / 64, i % 64);
        let n = (hi - i).min(64 - bit);
        let mask = if n == 64 {
            u64::MAX
        } else {
            ((1u64 << n) - 1) << bit
        };
        bits[word] &= !mask;
        i += n;
    }
}

/// The cells `x0..x1` x `y0..y1` (clamped to a `w` x `h` map) that can lie within `r_safe` of
/// obstacle `o`'s boundary: its box widened by `r_safe`.
fn margin_box(o: &crate::world::Obstacle, r_safe: f64, w: i64, h: i64) -> (i64, i64, i64, i64) {
    let reach = o.radius + r_safe;
    (
        ((o.centre.x - reach).floor() as i64).clamp(0, w),
        ((o.centre.x + reach).ceil() as i64).clamp(0, w),
        ((o.centre.y - reach).floor() as i64).clamp(0, h),
        ((o.centre.y + reach).ceil() as i64).clamp(0, h),
    )
}

impl FreeMask {
    /// Rasterise the obstacles' R_safe margins: each obstacle touches only its bounding box.
    pub fn new(world: &WorldSpec, r_safe: f64) -> Self {
        let (w, h) = (world.width as i64, world.height as i64);
        let mut bits = vec![u64::MAX; ((w * h) as usize).div_ceil(64)];
        for o in &world.obstacles {
            let (x0, x1, y0, y1) = margin_box(o, r_safe, w, h);
            if x1 <= x0 {
                continue;
            }
            for y in y0..y1 {
                // A cell is blocked where its centre is within R_safe of the boundary. Along a
                // row that test is monotone in |dx| (every operation of the distance rounds
                // monotonically, and the cell nearest the centre has the smallest |dx|), so the
                // blocked cells of a row are one run around that cell: two binary searches find
                // its ends, testing the very predicate the plain loop tests at each cell.
                let blocked = |x: i64| {
                    let c = DVec2::new(x as f64 + 0.5, y as f64 + 0.5);
                    o.boundary_distance(c) < r_safe
                };
                let xc = (o.centre.x.floor() as i64).clamp(x0, x1 - 1);
                if !blocked(xc) {
                    continue;
                }
                let (mut lo, mut hi) = (x0, xc);
                while lo < hi {
                    let mid = lo + (hi - lo) / 2;
                    if blocked(mid) { hi = mid } else { lo = mid + 1 }
                }
                let first = lo;
                let (mut lo, mut hi) = (xc, x1 - 1);
                while lo < hi {
                    let mid = lo + (hi - lo + 1) / 2;
                    if blocked(mid) { lo = mid } else { hi = mid - 1 }
                }
                clear_bits(
                    &mut bits,
                    (y * w + first) as usize,
                    (y * w + lo + 1) as usize,
                );
            }
        }
        Self {
            width: world.width,
            height: world.height,
            bits,
        }
    }

    /// [`Self::new`] cell by cell over each obstacle's box: the definition (for the tests).
    #[cfg(test)]
    pub(crate) fn plain(world: &WorldSpec, r_safe: f64) -> Self {
        let (w, h) = (world.width as i64, world.height as i64);
        let mut bits = vec![u64::MAX; ((w * h) as usize).div_ceil(64)];
        for o in &world.obstacles {
            let (x0, x1, y0, y1) = margin_box(o, r_safe, w, h);
            for y in y0..y1 {
                for x in x0..x1 {
                    let c = DVec2::new(x as f64 + 0.5, y as f64 + 0.5);
                    if o.boundary_distance(c) < r_safe {
                        let i = (y * w + x) as usize;
                        bits[i / 64] &= !(1u64 << (i % 64));
                    }
                }
            }
        }
        Self {
            width: world.width,
            height: world.height,
            bits,
        }
    }

    /// The free bits of cells `i .. i + 64` (bit j is cell i + j; 0 past the map's end).
    #[inline]
    pub fn bits_from(&self, i: usize) -> u64 {
        let (q, r) = (i / 64, i % 64);
        let lo = self.bits.get(q).copied().unwrap_or(0) >> r;
        let hi = if r == 0 {
            0
        } else {
            self.bits.get(q + 1).copied().unwrap_or(0) << (64 - r)
        };
        let v = lo | hi;
        let left = self.len().saturating_sub(i);
        if left >= 64 {
            v
        } else {
            v & ((1u64 << left) - 1)
        }
    }

    /// The mask as row-aligned words: row y is words `y * words .. (y + 1) * words` with
    /// `words = width.div_ceil(64)`, bit x % 64 of word x / 64 is cell x; bits past the row's
    /// end are 0 (never free). The layout the reach flood and the viability kernel work on.
    pub fn row_aligned(&self) -> Vec<u64> {
        let (w, h) = (self.width as usize, self.height as usize);
        let words = w.div_ceil(64);
        let mut rows = vec![0u64; words * h];
        for y in 0..h {
            for k in 0..words {
                let n = (w - 64 * k).min(64);
                let bits = self.bits_from(y * w + 64 * k);
                rows[y * words + k] = if n == 64 {
                    bits
                } else {
                    bits & ((1u64 << n) - 1)
                };
            }
        }
        rows
    }

    /// Whether cell `i` satisfies S_o.
    #[inline]
    pub fn is_free(&self, i: usize) -> bool {
        self.bits[i / 64] >> (i % 64) & 1 == 1
    }

    /// Number of cells.
    pub fn len(&self) -> usize {
        self.width as usize * self.height as usize
    }

    /// Whether the map has no cells (never: maps are at least 8 x 8).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The cell index containing point `p`, if it is on the map.
    pub fn index_of(&self, p: DVec2) -> Option<usize> {
        let (x, y) = (p.x.floor(), p.y.floor());
        (x >= 0.0 && y >= 0.0 && x < f64::from(self.width) && y < f64::from(self.height))
            .then(|| y as usize * self.width as usize + x as usize)
    }

    /// Whether cell `c` is on the map.
    #[inline]
    pub(super) fn in_map(&self, c: IVec2) -> bool {
        c.x >= 0 && c.y >= 0 && (c.x as u32) < self.width && (c.y as u32) < self.height
    }

    /// Row-major index of cell `c`.
    #[inline]
    pub(super) fn idx(&self, c: IVec2) -> usize {
        c.y as usize * self.width as usize + c.x as usize
    }

    /// Whether a diagonal step from `c` by `d` cuts the corner of a blocked cell.
    #[inline]
    pub(super) fn cuts_corner(&self, c: IVec2, d: IVec2) -> bool {
        d.x != 0
            && d.y != 0
            && (!self.is_free(self.idx(IVec2::new(c.x + d.x, c.y)))
                || !self.is_free(self.idx(IVec2::new(c.x, c.y + d.y))))
    }
}

/// G: shortest-path distance (cells, blocked steps weighted) from each cell to the nearest airport.
#[derive(Debug, Clone)]
pub struct GeodesicField {
    /// Lx.
    pub width: u32,
    /// Ly.
    pub height: u32,
    /// Row-major distances.
    pub dist: Vec<f32>,
    /// The mask the field was built on.
    pub mask: FreeMask,
}

impl GeodesicField {
    /// Shortest paths from every airport cell over the whole map (once per world).
    pub fn new(world: &WorldSpec, r_safe: f64) -> Self {
        Self::with_max_sweeps(world, r_safe, MAX_SWEEPS)
    }

    /// [`GeodesicField::new`] with at most `max_sweeps` raster sweeps before falling back to
    /// Dijkstra (0: Dijkstra only). Both give the same distances bit for bit; only the time
    /// differs. For tests and benchmarks.
    pub fn with_max_sweeps(world: &WorldSpec, r_safe: f64, max_sweeps: usize) -> Self {
        let mask = FreeMask::new(world, r_safe);
        let mut sources: Vec<usize> = Vec::new();
        for a in &world.airports {
            if let Some(i) = mask.index_of(*a).filter(|i| !sources.contains(i)) {
                sources.push(i);
            }
        }
        let best = super::sweeps::sweep_costs(&mask, &sources, max_sweeps)
            .unwrap_or_else(|| dial_costs(&mask, &sources));
        // In place (the same allocation: u32 and f32 have one layout), in vector lanes.
        let dist: Vec<f32> = crate::maps::lanes::wide(
            #[inline(always)]
            || {
                best.into_iter()
                    .map(|b| {
                        // Unreachable (no airport on the map): u64::MAX, as it always was.
                        let b = if b == u32::MAX {
                            u64::MAX
                        } else {
                            u64::from(b)
                        };
                        (b as f64 / SCALE) as f32
                    })
                    .collect()
            },
        );
        Self {
            width: mask.width,
            height: mask.height,
            dist,
            mask,
        }
    }

    /// G at a cell.
    #[inline]
    pub fn at(&self, c: IVec2) -> f64 {
        f64::from(self.dist[c.y as usize * self.width as usize + c.x as usize])
    }

    /// The step of steepest descent from `c`: the neighbour n minimising G(n) + cost with
    /// G(n) < G(c); `None` at an airport cell (the bottom of the field).
    pub fn descent(&self, c: IVec2) -> Option<IVec2> {
        let here = self.at(c);
        let i = self.mask.idx(c);
        let mut best: Option<(f64, IVec2)> = None;
        for dir in NEIGHBOURS {
            let nb = c + dir;
            if !self.mask.in_map(nb) {
                continue;
            }
            let j = self.mask.idx(nb);
            let both_free = self.mask.is_free(i) && self.mask.is_free(j);
            if both_free && self.mask.cuts_corner(c, dir) {
                continue;
            }
            let g = self.at(nb);
            if g >= here {
                continue;
            }
            let len = if dir.x != 0 && dir.y != 0 {
                DIAG
            } else {
                ORTHO
            };
            let cost = (if both_free { len } else { len * BLOCKED_FACTOR }) as f64 / SCALE;
            if best.is_none_or(|(b, _)| g + cost < b) {
                best = Some((g + cost, dir));
            }
        }
        best.map(|(_, d)| d)
    }
}

/// Dijkstra's integer costs from `sources` (u32::MAX where unreachable), with Dial's bucket
/// queue: the fallback when the raster sweeps of `sweeps.rs` need too many passes.
pub(super) fn dial_costs(mask: &FreeMask, sources: &[usize]) -> Vec<u32> {
    let (w, h) = (mask.width as usize, mask.height as usize);
    let n = mask.len();
    // Integer costs of at most MAX_STEP, so a ring of MAX_STEP + 1 buckets indexed by distance
    // holds every open cell; distances are exactly Dijkstra's (the order cells leave a bucket in
    // cannot change them). Costs fit u32 on every free cell of a map up to 13,000 cells a side
    // (a path through free cells costs at most 2 x DIAG per cell of max(Lx, Ly)); past
    // SATURATED they are not propagated (the sweeps saturate there too).
    let ring = MAX_STEP as usize + 1;
    let mut best = crate::maps::pages::filled(n, u32::MAX);
    let mut buckets: Vec<Vec<u32>> = vec![Vec::new(); ring];
    let mut open = 0usize;
    for &i in sources {
        best[i] = 0;
        buckets[0].push(i as u32);
        open += 1;
    }
    // Per move: index offset, length, and for a diagonal the two cells whose corner it cuts.
    let wi = w as isize;
    let moves = NEIGHBOURS.map(|d| {
        let diag = d.x != 0 && d.y != 0;
        let len = if diag { DIAG } else { ORTHO } as u32;
        (
            d.y as isize * wi + d.x as isize,
            len,
            diag,
            d.x as isize,
            d.y as isize * wi,
        )
    });
    let (mut d, mut slot) = (0u32, 0usize);
    while open > 0 {
        while let Some(i) = buckets[slot].pop() {
            open -= 1;
            let i = i as usize;
            if best[i] != d {
                continue; // superseded by a shorter path
            }
            let (x, y) = (i as u32 % w as u32, i as u32 / w as u32);
            let interior = x > 0 && y > 0 && (x as usize) + 1 < w && (y as usize) + 1 < h;
            let here_free = mask.is_free(i);
            for (k, &(off, len, diag, ox, oy)) in moves.iter().enumerate() {
                if !interior && !mask.in_map(IVec2::new(x as i32, y as i32) + NEIGHBOURS[k]) {
                    continue;
                }
                let j = (i as isize + off) as usize;
                let both_free = here_free && mask.is_free(j);
                if both_free
                    && diag
                    && (!mask.is_free((i as isize + ox) as usize)
                        || !mask.is_free((i as isize + oy) as usize))
                {
                    continue; // cuts the corner of a blocked cell
                }
                let cost = if both_free {
                    len
                } else {
                    len * BLOCKED_FACTOR as u32
                };
                // A cost past SATURATED (tens of thousands of blocked steps deep in a zone, on
                // the largest maps) is not propagated: no sum wraps.
                if u64::from(d) + u64::from(cost) > u64::from(SATURATED) {
                    continue;
                }
                let nd = d + cost;
                if nd < best[j] {
                    best[j] = nd;
                    let s = slot + cost as usize;
                    buckets[if s >= ring { s - ring } else { s }].push(j as u32);
                    open += 1;
                }
            }
        }
        d += 1;
        slot = if slot + 1 == ring { 0 } else { slot + 1 };
    }
    best
}

#[cfg(test)]
mod free_mask_tests {
    use super::*;
    use crate::world::Obstacle;
    use rand::{RngExt, SeedableRng};

    #[test]
    fn the_row_runs_block_exactly_the_cells_the_plain_loop_blocks() {
        let mut rng = rand_pcg::Pcg64::seed_from_u64(17);
        let mut blocked = 0;
        for case in 0..400 {
            let (w, h) = (rng.random_range(1..140u32), rng.random_range(1..90u32));
            let (fw, fh) = (f64::from(w), f64::from(h));
            let n = rng.random_range(0..12);
            let obstacles = (0..n)
                .map(|_| {
                    // Centres on and off the map, some on cell corners and centres exactly.
                    let mut c = DVec2::new(
                        rng.random_range(-30.0..fw + 30.0),
                        rng.random_range(-30.0..fh + 30.0),
                    );
                    match rng.random_range(0..3) {
                        0 => c = c.floor(),
                        1 => c = c.floor() + 0.5,
                        _ => {}
                    }
                    let radius = match rng.random_range(0..3) {
                        0 => rng.random_range(0.01..1.0),
                        1 => f64::from(rng.random_range(1..30)),
                        _ => rng.random_range(1.0..80.0),
                    };
                    Obstacle { centre: c, radius }
                })
                .collect();
            let world = WorldSpec {
                width: w,
                height: h,
                airports: vec![],
                obstacles,
                targets: vec![],
            };
            let r_safe = [0.0, 0.5, 2.0, 4.0, 4.5][case % 5];
            let (got, want) = (
                FreeMask::new(&world, r_safe),
                FreeMask::plain(&world, r_safe),
            );
            for i in 0..got.len() {
                assert_eq!(got.is_free(i), want.is_free(i), "case {case}: cell {i}");
                blocked += usize::from(!want.is_free(i));
            }
        }
        assert!(blocked > 10_000, "the cases must block cells ({blocked})");
    }
}
