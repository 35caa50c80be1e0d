//! LaneSweep: a multi-UAV sweep of the most probable ground, planned on the prior under each
//! UAV's budget, every UAV launching from the last known point.
//!
//! Under SAREnv's scoring a path along a row of bins through their centres sees three rows at
//! once (the bins above and below are 30 m away, inside the 33.14 m footprint): a *lane*
//! covers a band of 3 rows, 3 new bins per 30 m flown, which no path beats. So the map is cut
//! into bands of 3 rows (or columns), and the plan is a boustrophedon over parts of them:
//!
//! 1. For a price `lambda` per bin length, each band keeps the stretch of its lane that
//!    maximises `sum(band mass - lambda)` (Kadane's maximum subarray); the band holding the
//!    launch point is split there into two halves, each flown outward from the launch point.
//! 2. The bands north of the launch point (with the east half of its band) make one tour from
//!    the launch point, band after band outward, each lane entered at its nearer end; the
//!    southern bands (with the west half) another. UAVs take consecutive stretches of a tour:
//!    the first from the launch point, each next one flying straight from the launch point to
//!    where the previous one stopped.
//! 3. `lambda` is the smallest price (bisection) at which each tour is covered by its UAVs
//!    within `budget / n` each, transit included.
//!
//! The first UAV opens with a prelude: [`PRELUDE_M`] metres of SAREnv's Greedy walk from the
//! launch point (the most probable ground first, where the time-discounted score is earned),
//! then flies straight back to the launch point and on with its share of the tour; its budget
//! for the tour is what the prelude leaves.
//!
//! The planner tries both lane directions, the three band offsets and every split of the
//! team between the two tours (and one tour for the whole team), and keeps the plan of
//! highest likelihood under SAREnv's scoring. The UAV whose own time-discounted score is
//! highest is listed first (SAREnv discounts later UAVs by the earlier ones' lengths).

use super::environment::Environment;
use super::metrics::Scorer;
use super::path::{Path, Pt, dist, length, substring};

/// Length of the first UAV's greedy prelude, metres: SAREnv's discount 0.999 per metre has a
/// scale of 1 / ln(1 / 0.999) = 1000 m, so 95% of the time-discounted weight lies in the first
/// 3 km of the first path.
pub const PRELUDE_M: f64 = 3000.0;

/// Lanes along rows (east-west) or columns (north-south).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Orient {
    Rows,
    Cols,
}

/// The bands of one orientation and offset.
struct Bands<'a> {
    env: &'a Environment,
    orient: Orient,
    /// Across position of each band's centre line (bin-centre units), ascending.
    centres: Vec<f64>,
    /// Per band, the mass of its 3 bins at each along index.
    mass: Vec<Vec<f64>>,
    /// The launch point in (across, along) bin-centre units.
    launch: (f64, f64),
    /// The band holding the launch point.
    home: usize,
}

impl<'a> Bands<'a> {
    /// Bands `width` bins wide (3: lanes on a row's centre line, seeing 3 rows by SAREnv's
    /// bin-centre rule; 2: lanes on the line between two rows, whose 66 m footprint covers
    /// both rows whole), the first starting at `offset`.
    fn new(env: &'a Environment, orient: Orient, offset: usize, width: usize) -> Option<Self> {
        let g = &env.heatmap;
        let (n_across, n_along) = match orient {
            Orient::Rows => (g.height, g.width),
            Orient::Cols => (g.width, g.height),
        };
        let at = |across: usize, along: usize| match orient {
            Orient::Rows => g.at(across, along),
            Orient::Cols => g.at(along, across),
        };
        // Rows lo..lo + width of each band.
        let starts: Vec<usize> = (offset..n_across).step_by(width).collect();
        let centres: Vec<f64> = starts
            .iter()
            .map(|&lo| lo as f64 + (width as f64 - 1.0) / 2.0)
            .collect();
        let mass = starts
            .iter()
            .map(|&lo| {
                (0..n_along)
                    .map(|a| (lo..(lo + width).min(n_across)).map(|k| at(k, a)).sum())
                    .collect()
            })
            .collect();
        let (cx, cy) = env.center;
        let ux = (cx - env.extent[0]) / env.cell.0 - 0.5;
        let uy = (cy - env.extent[1]) / env.cell.1 - 0.5;
        let launch = match orient {
            Orient::Rows => (uy, ux),
            Orient::Cols => (ux, uy),
        };
        let home = (0..centres.len()).min_by(|&i, &j| {
            (centres[i] - launch.0)
                .abs()
                .total_cmp(&(centres[j] - launch.0).abs())
        })?;
        Some(Self {
            env,
            orient,
            centres,
            mass,
            launch,
            home,
        })
    }

    /// World point of (across, along) in bin-centre units.
    fn world(&self, across: f64, along: f64) -> Pt {
        let (col, row) = match self.orient {
            Orient::Rows => (along, across),
            Orient::Cols => (across, along),
        };
        (
            self.env.extent[0] + (col + 0.5) * self.env.cell.0,
            self.env.extent[1] + (row + 0.5) * self.env.cell.1,
        )
    }

    /// The stretch `[s, e]` of band `b`'s lane maximising `sum(mass - lambda)` over
    /// `lo..=hi`, if positive; with `from_lo`/`from_hi` the stretch must start at that end.
    fn stretch(
        &self,
        b: usize,
        lambda: f64,
        lo: usize,
        hi: usize,
        anchor: Anchor,
    ) -> Option<(usize, usize)> {
        let m = &self.mass[b];
        if lo > hi {
            return None;
        }
        match anchor {
            Anchor::Free => {
                let (mut best, mut span) = (0.0, None);
                let (mut cur, mut start) = (0.0, lo);
                for (a, &x) in m.iter().enumerate().take(hi + 1).skip(lo) {
                    let v = x - lambda;
                    if cur <= 0.0 {
                        cur = v;
                        start = a;
                    } else {
                        cur += v;
                    }
                    if cur > best {
                        best = cur;
                        span = Some((start, a));
                    }
                }
                span
            }
            Anchor::Lo => {
                let (mut best, mut span, mut cur) = (0.0, None, 0.0);
                for (a, &x) in m.iter().enumerate().take(hi + 1).skip(lo) {
                    cur += x - lambda;
                    if cur > best {
                        best = cur;
                        span = Some((lo, a));
                    }
                }
                span
            }
            Anchor::Hi => {
                let (mut best, mut span, mut cur) = (0.0, None, 0.0);
                for a in (lo..=hi).rev() {
                    cur += m[a] - lambda;
                    if cur > best {
                        best = cur;
                        span = Some((a, hi));
                    }
                }
                span
            }
        }
    }

    /// The tour of `side` at price `lambda`: a polyline from the launch point.
    fn tour(&self, side: Side, lambda: f64) -> Path {
        let n_along = self.mass[0].len();
        let last = n_along - 1;
        let split = self.launch.1.ceil().clamp(0.0, last as f64) as usize;
        let mut segs: Vec<(usize, (usize, usize))> = Vec::new();
        let home = self.home;
        match side {
            Side::North | Side::South => {
                let north = side == Side::North;
                let half = if north {
                    self.stretch(home, lambda, split, last, Anchor::Lo)
                } else {
                    self.stretch(home, lambda, 0, split.saturating_sub(1), Anchor::Hi)
                };
                if let Some(s) = half {
                    segs.push((home, s));
                }
                let rest: Vec<usize> = if north {
                    (home + 1..self.centres.len()).collect()
                } else {
                    (0..home).rev().collect()
                };
                for b in rest {
                    if let Some(s) = self.stretch(b, lambda, 0, last, Anchor::Free) {
                        segs.push((b, s));
                    }
                }
            }
            Side::All => {
                for b in 0..self.centres.len() {
                    if let Some(s) = self.stretch(b, lambda, 0, last, Anchor::Free) {
                        segs.push((b, s));
                    }
                }
            }
        }
        let start = self.env.center;
        let mut tour = vec![start];
        for (b, (s, e)) in segs {
            let c = self.centres[b];
            let (p, q) = (self.world(c, s as f64), self.world(c, e as f64));
            let here = *tour.last().expect("starts with the launch point");
            let (first, second) = if dist(here, p) <= dist(here, q) {
                (p, q)
            } else {
                (q, p)
            };
            if first != here {
                tour.push(first);
            }
            if second != first {
                tour.push(second);
            }
        }
        tour
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Anchor {
    Free,
    Lo,
    Hi,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Side {
    North,
    South,
    All,
}

/// Cut `tour` between `k` UAVs of `budget` metres each, all launching at `tour[0]`: `None`
/// when they cannot cover it.
fn share(tour: &[Pt], k: usize, budget: f64, prelude: &[Pt]) -> Option<Vec<Path>> {
    let total = length(tour);
    if k == 0 {
        return (total == 0.0).then(Vec::new);
    }
    let launch = tour[0];
    let mut out = Vec::with_capacity(k);
    let mut d = 0.0;
    for j in 0..k {
        if d >= total {
            out.push(Vec::new());
            continue;
        }
        let start = super::path::point_at(tour, d);
        let mut p: Path = Vec::new();
        let transit = if j == 0 {
            if prelude.len() > 1 {
                // The prelude, then back to the launch point.
                p.extend_from_slice(prelude);
                p.push(launch);
            }
            length(&p)
        } else {
            p.push(launch);
            dist(launch, start)
        };
        if transit >= budget {
            return None;
        }
        let end = (d + budget - transit).min(total);
        p.extend(substring(tour, d, end));
        out.push(p);
        d = end;
    }
    (d >= total - 1e-9).then_some(out)
}

/// The plan of `side` for `k` UAVs: the cheapest price whose tour they cover.
fn fit(bands: &Bands, side: Side, k: usize, budget: f64, prelude: &[Pt]) -> Option<Vec<Path>> {
    let top = bands
        .mass
        .iter()
        .flat_map(|m| m.iter())
        .fold(0.0f64, |a, &b| a.max(b));
    let (mut lo, mut hi) = (0.0, top * 1.000001 + 1e-300);
    let mut best = share(&bands.tour(side, hi), k, budget, prelude)?;
    for _ in 0..40 {
        let mid = 0.5 * (lo + hi);
        match share(&bands.tour(side, mid), k, budget, prelude) {
            Some(p) => {
                hi = mid;
                best = p;
            }
            None => lo = mid,
        }
    }
    Some(best)
}

/// LaneSweep's paths for `n` UAVs and a team budget (metres), lanes 90 m apart (bands of 3).
pub fn plan(env: &Environment, n: usize, budget: f64) -> Vec<Path> {
    plan_with(env, n, budget, 3)
}

/// The same with bands of `width` bins: 3 (SAREnv's bin-centre rule sees all 3 rows) or 2
/// (the 66 m footprint covers both rows whole: no gaps between lanes for real people).
pub fn plan_with(env: &Environment, n: usize, budget: f64, width: usize) -> Vec<Path> {
    let scorer = Scorer::new(env);
    let each = budget / n as f64;
    let prelude: Path = if PRELUDE_M > 0.0 && PRELUDE_M < each / 2.0 {
        let mut q = vec![env.center];
        q.extend(super::baselines::greedy(env, 1, PRELUDE_M, 0).swap_remove(0));
        super::path::trim(q, PRELUDE_M)
    } else {
        Vec::new()
    };
    let mut best: Option<(f64, Vec<Path>)> = None;
    for orient in [Orient::Rows, Orient::Cols] {
        for offset in 0..width {
            let Some(bands) = Bands::new(env, orient, offset, width) else {
                continue;
            };
            let mut plans = Vec::new();
            if let Some(p) = fit(&bands, Side::All, n, each, &prelude) {
                plans.push(p);
            }
            for k in 1..n {
                if let (Some(mut a), Some(b)) = (
                    fit(&bands, Side::North, k, each, &prelude),
                    fit(&bands, Side::South, n - k, each, &[]),
                ) {
                    a.extend(b);
                    plans.push(a);
                }
            }
            for p in plans {
                let (lik, _) = scorer.likelihood_and_discounted(&p);
                if best.as_ref().is_none_or(|b| lik > b.0) {
                    best = Some((lik, p));
                }
            }
        }
    }
    let mut paths = best.map(|b| b.1).unwrap_or_else(|| vec![Vec::new(); n]);
    // The UAV with the best time-discounted score of its own first.
    let mut keyed: Vec<(f64, Path)> = paths
        .drain(..)
        .map(|p| {
            (
                scorer.likelihood_and_discounted(std::slice::from_ref(&p)).1,
                p,
            )
        })
        .collect();
    keyed.sort_by(|a, b| b.0.total_cmp(&a.0));
    keyed.into_iter().map(|k| k.1).collect()
}
