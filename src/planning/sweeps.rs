//! The geodesic field's distances (MODEL.md section 2) by alternating raster sweeps: Bellman-Ford
//! relaxation in the order of a two-pass distance transform, repeated until nothing changes.
//!
//! A forward pass visits the rows top to bottom, pulling each cell's distance from its three
//! neighbours in the row above and then, left to right, from its left neighbour; a backward pass
//! is its mirror. The graph and its integer step costs are exactly the ones `geodesic.rs` runs
//! Dijkstra on (8 moves, no cut corners between free cells, a step touching a blocked cell at
//! `BLOCKED_FACTOR` times its length), and relaxation stops only at the fixed point, so the
//! distances are Dijkstra's exactly, not a chamfer approximation. On open ground two passes
//! suffice; each bend of a shortest path around an obstacle may cost another pass, so the passes
//! are capped and the caller falls back to Dijkstra past the cap.
//!
//! A pass only touches what can change: each row keeps, per direction, the span of its cells that
//! changed since the adjacent row last pulled from it and since its own scan last ran, so after
//! the first two passes the sweeps follow the few wavefronts still bending around obstacles. The
//! pull is a vector loop (costs chosen by arithmetic, no branch); the scan is a min-plus scan
//! that stops where nothing changed and nothing was pending.

use super::geodesic::{BLOCKED_FACTOR, FreeMask};

const ORTHO: u32 = 1000;
const DIAG: u32 = 1414;
const ORTHO_BLOCKED: u32 = ORTHO * BLOCKED_FACTOR as u32;
const DIAG_BLOCKED: u32 = DIAG * BLOCKED_FACTOR as u32;
/// "Not reached yet": far enough below `u32::MAX` that adding one step cannot wrap. Every cell is
/// reachable once there is a source (orthogonal steps always exist). A step is taken from at most
/// this (`from.min(INF)`), so no sum wraps: a cost that would pass it (a cell tens of thousands of
/// blocked steps deep in a no-fly zone, on the largest maps) saturates there.
const INF: u32 = u32::MAX - DIAG_BLOCKED;
/// Candidate of a move that does not exist (a diagonal cutting a blocked cell's corner).
const NO_EDGE: u32 = u32::MAX;

/// Integer shortest-path costs from `sources` to every cell (`u32::MAX` everywhere without one),
/// or `None` if the sweeps have not converged within `max_passes` passes.
pub(crate) fn sweep_costs(
    mask: &FreeMask,
    sources: &[usize],
    max_passes: usize,
) -> Option<Vec<u32>> {
    let (w, h) = (mask.width as usize, mask.height as usize);
    let mut best = crate::maps::pages::filled(w * h, INF);
    if sources.is_empty() {
        best.fill(u32::MAX);
        return Some(best);
    }
    let mut pending = vec![Pending::default(); h];
    for &s in sources {
        best[s] = 0;
        let (x, y) = (s % w, s / w);
        pending[y].changed(x, x + 1, None, y, h);
    }
    let done = crate::maps::lanes::wide(
        #[inline(always)]
        || {
            // The free flags as bytes (0 or 1), one a cell, for the pull's vector loop.
            let mut free = vec![0u8; w * h];
            for (y, row) in free.chunks_exact_mut(w).enumerate() {
                row_flags(mask, y, row);
            }
            let mut sweeps = Sweeps {
                best: &mut best,
                pending: &mut pending,
                free: &free,
                w,
                h,
            };
            sweeps.relax(max_passes)
        },
    );
    done.then_some(best)
}

/// A half-open span of a row's cells, empty when `lo >= hi`.
#[derive(Debug, Clone, Copy)]
struct Span {
    lo: usize,
    hi: usize,
}

impl Default for Span {
    fn default() -> Self {
        Self {
            lo: usize::MAX,
            hi: 0,
        }
    }
}

impl Span {
    fn add(&mut self, lo: usize, hi: usize) {
        self.lo = self.lo.min(lo);
        self.hi = self.hi.max(hi);
    }

    fn take(&mut self) -> Option<(usize, usize)> {
        let s = std::mem::take(self);
        (s.lo < s.hi).then_some((s.lo, s.hi))
    }

    fn is_empty(&self) -> bool {
        self.lo >= self.hi
    }
}

/// The cells of one row whose new values some relaxation has not yet used: by the next row's
/// pull in a forward pass (`down`), the previous row's in a backward pass (`up`), and the row's
/// own scan rightwards (`right`) and leftwards (`left`).
#[derive(Debug, Clone, Copy, Default)]
struct Pending {
    down: Span,
    up: Span,
    right: Span,
    left: Span,
}

/// Which scan made a change (its own span need not be revisited), if any.
#[derive(Clone, Copy, PartialEq)]
enum Scan {
    Right,
    Left,
}

impl Pending {
    /// Cells `lo..hi` of row `y` (of `h`) changed, by `scan` or by a pull.
    fn changed(&mut self, lo: usize, hi: usize, scan: Option<Scan>, y: usize, h: usize) {
        if y + 1 < h {
            self.down.add(lo, hi);
        }
        if y > 0 {
            self.up.add(lo, hi);
        }
        if scan != Some(Scan::Right) {
            self.right.add(lo, hi);
        }
        if scan != Some(Scan::Left) {
            self.left.add(lo, hi);
        }
    }

    fn is_empty(&self) -> bool {
        self.down.is_empty() && self.up.is_empty() && self.right.is_empty() && self.left.is_empty()
    }
}

struct Sweeps<'a> {
    best: &'a mut [u32],
    pending: &'a mut [Pending],
    /// Free flags, 0 or 1, row-major.
    free: &'a [u8],
    w: usize,
    h: usize,
}

impl Sweeps<'_> {
    /// Passes until nothing is pending (true) or `max_passes` (false).
    #[inline(always)]
    fn relax(&mut self, max_passes: usize) -> bool {
        for k in 0..max_passes {
            if k % 2 == 0 {
                for y in 0..self.h {
                    self.row(y, y.checked_sub(1), Scan::Right);
                }
            } else {
                for y in (0..self.h).rev() {
                    self.row(y, Some(y + 1).filter(|&a| a < self.h), Scan::Left);
                }
            }
            if self.pending.iter().all(Pending::is_empty) {
                return true;
            }
        }
        false
    }

    /// Relax row `y` from the adjacent row `adj`, then along itself in the direction of `scan`.
    #[inline(always)]
    fn row(&mut self, y: usize, adj: Option<usize>, scan: Scan) {
        let (w, h) = (self.w, self.h);
        let from_adj = adj.and_then(|a| {
            let p = &mut self.pending[a];
            let s = if scan == Scan::Right {
                &mut p.down
            } else {
                &mut p.up
            };
            s.take().map(|span| (a, span))
        });
        let own = {
            let p = &mut self.pending[y];
            if scan == Scan::Right { p.right } else { p.left }
        };
        if from_adj.is_none() && own.is_empty() {
            return;
        }
        let fc = &self.free[y * w..][..w];
        if let Some((a, (lo, hi))) = from_adj {
            let fa = &self.free[a * w..][..w];
            let (lo, hi) = (lo.saturating_sub(1), (hi + 1).min(w));
            let (cur, adj) = if a < y {
                let (done, rest) = self.best.split_at_mut(y * w);
                (&mut rest[..w], &done[a * w..][..w])
            } else {
                let (head, done) = self.best.split_at_mut(a * w);
                (&mut head[y * w..], &done[..w])
            };
            if pull(cur, adj, fc, fa, lo, hi) {
                self.pending[y].changed(lo, hi, None, y, h);
            }
        }
        let cur = &mut self.best[y * w..][..w];
        let p = &mut self.pending[y];
        let changed = if scan == Scan::Right {
            p.right
                .take()
                .and_then(|(lo, hi)| scan_right(cur, fc, lo, hi))
        } else {
            p.left
                .take()
                .and_then(|(lo, hi)| scan_left(cur, fc, lo, hi))
        };
        if let Some((lo, hi)) = changed {
            p.changed(lo, hi, Some(scan), y, h);
        }
    }
}

/// The free flags (0 or 1) of row `y`, from the mask's bits 64 at a time.
#[inline(always)]
fn row_flags(mask: &FreeMask, y: usize, out: &mut [u8]) {
    let base = y * out.len();
    for (k, chunk) in out.chunks_mut(64).enumerate() {
        let bits = mask.bits_from(base + 64 * k);
        for (j, f) in chunk.iter_mut().enumerate() {
            *f = (bits >> j & 1) as u8;
        }
    }
}

/// The candidate of an orthogonal step from a cell at `from`: `both` whether the two cells are
/// free (0 or 1). Plain arithmetic, no branch, so loops of it vectorise.
#[inline(always)]
fn straight(from: u32, both: u8) -> u32 {
    from.min(INF) + ORTHO_BLOCKED - u32::from(both) * (ORTHO_BLOCKED - ORTHO)
}

/// See [`straight`], for a diagonal step; `corners` whether the two cells whose corner it passes
/// are free. A diagonal between free cells that cuts a blocked corner does not exist.
#[inline(always)]
fn diagonal(from: u32, both: u8, corners: u8) -> u32 {
    let cut = u32::from(both & (corners ^ 1));
    (from.min(INF) + DIAG_BLOCKED - u32::from(both) * (DIAG_BLOCKED - DIAG))
        | NO_EDGE.wrapping_mul(cut)
}

/// Relax cells `lo..hi` of `cur` from their three neighbours in the adjacent row `adj` (the same
/// in both directions: the pull is symmetric in x). `fc`, `fa` are the two rows' free flags.
/// Whether anything changed.
#[inline(always)]
fn pull(cur: &mut [u32], adj: &[u32], fc: &[u8], fa: &[u8], lo: usize, hi: usize) -> bool {
    let w = cur.len();
    let mut diff = 0u32;
    // The map's edge cells have one diagonal (none on a one-cell-wide map).
    let mut edge = |x: usize| {
        let mut v = cur[x].min(straight(adj[x], fc[x] & fa[x]));
        for n in [x.wrapping_sub(1), x + 1] {
            if n < w {
                v = v.min(diagonal(adj[n], fc[x] & fa[n], fc[n] & fa[x]));
            }
        }
        diff |= v ^ cur[x];
        cur[x] = v;
    };
    if lo == 0 {
        edge(0);
    }
    if hi == w && w > 1 {
        edge(w - 1);
    }
    let (a, b) = (lo.max(1), hi.min(w - 1));
    if a < b {
        let n = b - a;
        let c = &mut cur[a..b];
        let (al, am, ar) = (&adj[a - 1..][..n], &adj[a..][..n], &adj[a + 1..][..n]);
        let (cl, cm, cr) = (&fc[a - 1..][..n], &fc[a..][..n], &fc[a + 1..][..n]);
        let (ql, qm, qr) = (&fa[a - 1..][..n], &fa[a..][..n], &fa[a + 1..][..n]);
        for i in 0..n {
            let v = c[i]
                .min(straight(am[i], cm[i] & qm[i]))
                .min(diagonal(al[i], cm[i] & ql[i], cl[i] & qm[i]))
                .min(diagonal(ar[i], cm[i] & qr[i], cr[i] & qm[i]));
            diff |= v ^ c[i];
            c[i] = v;
        }
    }
    diff != 0
}

/// Relax each cell from its left neighbour, rightwards from the pending span `lo..hi`: past the
/// span, the first cell that does not change ends the scan (every cell beyond already satisfies
/// its left neighbour). The span of cells changed, if any.
#[inline(always)]
fn scan_right(cur: &mut [u32], fc: &[u8], lo: usize, hi: usize) -> Option<(usize, usize)> {
    let w = cur.len();
    let (mut first, mut end) = (usize::MAX, 0);
    let (mut prev, mut prev_free) = (cur[lo], fc[lo]);
    for x in lo + 1..w {
        let step = straight(prev, prev_free & fc[x]);
        if step < cur[x] {
            cur[x] = step;
            first = first.min(x);
            end = x + 1;
        } else if x >= hi {
            break;
        }
        (prev, prev_free) = (cur[x], fc[x]);
    }
    (first < end).then_some((first, end))
}

/// [`scan_right`]'s mirror: each cell from its right neighbour, leftwards from `lo..hi`.
#[inline(always)]
fn scan_left(cur: &mut [u32], fc: &[u8], lo: usize, hi: usize) -> Option<(usize, usize)> {
    let (mut first, mut end) = (usize::MAX, 0);
    let (mut prev, mut prev_free) = (cur[hi - 1], fc[hi - 1]);
    for x in (0..hi - 1).rev() {
        let step = straight(prev, prev_free & fc[x]);
        if step < cur[x] {
            cur[x] = step;
            first = x;
            end = end.max(x + 1);
        } else if x < lo {
            break;
        }
        (prev, prev_free) = (cur[x], fc[x]);
    }
    (first < end).then_some((first, end))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::planning::geodesic::dial_costs;
    use crate::world::WorldSpec;
    use glam::DVec2;
    use rand::{RngExt, SeedableRng};

    #[test]
    fn sweeps_give_dijkstras_costs_on_dense_random_worlds() {
        let mut rng = rand_pcg::Pcg64::seed_from_u64(5);
        // Thin maps, word-boundary widths, dense overlapping discs; airports at corners, on
        // edges, inside obstacles and twice on one cell.
        for (w, h, n) in [
            (1, 40, 0),
            (40, 1, 0),
            (2, 30, 3),
            (64, 40, 12),
            (65, 33, 30),
            (130, 70, 60),
            (200, 9, 8),
            (127, 128, 90),
        ] {
            for round in 0..6 {
                let (fw, fh) = (f64::from(w), f64::from(h));
                let obstacles = crate::planning::random_discs(&mut rng, w, h, n);
                let mut airports = vec![DVec2::new(fw - 0.5, fh - 0.5)];
                for _ in 0..round {
                    airports.push(DVec2::new(
                        rng.random_range(0.0..fw),
                        rng.random_range(0.0..fh),
                    ));
                }
                airports.push(airports[0]);
                let world = WorldSpec {
                    width: w,
                    height: h,
                    airports,
                    obstacles,
                    targets: vec![],
                };
                let mask = FreeMask::new(&world, 2.0);
                let mut sources: Vec<usize> = Vec::new();
                for a in &world.airports {
                    let i = mask.index_of(*a).expect("on the map");
                    if !sources.contains(&i) {
                        sources.push(i);
                    }
                }
                let want = dial_costs(&mask, &sources);
                let got = sweep_costs(&mask, &sources, 10_000).expect("converges");
                assert_eq!(got, want, "{w} x {h}, {n} obstacles, round {round}");
                assert!(got.iter().all(|&c| c < INF));
            }
        }
    }

    #[test]
    fn without_a_source_every_cell_is_unreachable_and_a_cap_reports_itself() {
        let world = WorldSpec {
            width: 30,
            height: 20,
            airports: vec![DVec2::new(29.5, 19.5)],
            obstacles: vec![],
            targets: vec![],
        };
        let mask = FreeMask::new(&world, 2.0);
        let none = sweep_costs(&mask, &[], 10).expect("nothing to do");
        assert!(none.iter().all(|&c| c == u32::MAX));
        // From the last cell, the first (forward) pass reaches only that row; one pass is not
        // enough to know it has converged.
        assert_eq!(sweep_costs(&mask, &[mask.len() - 1], 1), None);
        let two = sweep_costs(&mask, &[mask.len() - 1], 3).expect("open ground: few passes");
        assert_eq!(two, dial_costs(&mask, &[mask.len() - 1]));
        assert_eq!(two[0], 19 * DIAG + 10 * ORTHO);
    }
}
