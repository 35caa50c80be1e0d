//! SAREnv's scores of a plan, natively: likelihood, time-discounted score, victims found,
//! area covered and path length, with SAREnv's definitions (its `analytics/metrics.py`, as
//! the data README states them).
//!
//! - Each UAV's path is sampled at `n = ceil(L / s) + 1` evenly spaced points from 0 to its
//!   length `L`, `s = ceil(meter_per_bin / 2)` (15 m); empty and zero-length paths are skipped.
//! - At a sample, the bins seen are those of the 5 x 5 block round the bin holding the sample
//!   (indices by truncation, clipped to the map) whose centre lies within the sensor radius
//!   ([`sensor_radius`], 33.14 m).
//! - Likelihood: the heatmap's sum over the union of bins seen by all UAVs.
//! - Time-discounted: the sum over every sample of the mass it sees (seen again, counted
//!   again) times `0.999^(d + offset)`, `d` the sample's distance along its path and `offset`
//!   the summed lengths of the earlier UAVs' paths (SAREnv's cross-drone offset).
//! - Area: the union of the paths buffered by the sensor radius, km², computed exactly along
//!   horizontal scanlines `h` metres apart ([`buffered_area`]; SAREnv uses Shapely's polygon
//!   buffer).
//! - Victims found: the share of victims within the sensor radius of some path.

use super::environment::Environment;
use super::path::{Pt, dist, length};

/// SAREnv's camera: 45 degrees field of view.
pub const FOV_DEG: f64 = 45.0;
/// SAREnv's altitude, metres.
pub const ALTITUDE_M: f64 = 80.0;
/// SAREnv's discount per metre.
pub const DISCOUNT: f64 = 0.999;
/// Scanline spacing of the area (metres): against 0.1 m, within 0.01% on the baselines' and
/// LaneSweep's plans (measured; `docs/SARENV.md`).
pub const AREA_STEP_M: f64 = 5.0;

/// The footprint radius: `80 tan(22.5 deg)` = 33.137 m.
pub fn sensor_radius() -> f64 {
    ALTITUDE_M * (FOV_DEG.to_radians() / 2.0).tan()
}

/// SAREnv's five scores of one plan.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Scores {
    /// Mass of the union of bins seen.
    pub likelihood: f64,
    /// Time-discounted score.
    pub time_discounted: f64,
    /// Victims found, percent (0 when there are none).
    pub victims_found_pct: f64,
    /// Area of the buffered union, km².
    pub area_km2: f64,
    /// Total path length, km.
    pub path_km: f64,
}

/// Scores plans on one environment.
pub struct Scorer<'a> {
    env: &'a Environment,
    radius: f64,
    step: f64,
}

impl<'a> Scorer<'a> {
    /// A scorer with SAREnv's sensor and sampling step.
    pub fn new(env: &'a Environment) -> Self {
        Self {
            env,
            radius: sensor_radius(),
            step: (env.meter_per_bin / 2.0).ceil(),
        }
    }

    /// Call `f(bin index)` for each bin seen from (x, y).
    #[inline]
    pub fn for_each_visible(&self, x: f64, y: f64, mut f: impl FnMut(usize)) {
        let e = self.env;
        let (w, h) = (e.heatmap.width as i64, e.heatmap.height as i64);
        let (dx, dy) = e.cell;
        let (rx, ry) = (
            (self.radius / dx).ceil() as i64,
            (self.radius / dy).ceil() as i64,
        );
        let cc = ((x - e.extent[0]) / dx) as i64;
        let cr = ((y - e.extent[1]) / dy) as i64;
        let r2 = self.radius * self.radius;
        for row in (cr - ry).max(0)..(cr + ry + 1).min(h) {
            let cy = e.extent[1] + (row as f64 + 0.5) * dy;
            for col in (cc - rx).max(0)..(cc + rx + 1).min(w) {
                let cx = e.extent[0] + (col as f64 + 0.5) * dx;
                let (ex, ey) = (cx - x, cy - y);
                if ex * ex + ey * ey <= r2 {
                    f((row * w + col) as usize);
                }
            }
        }
    }

    /// The sample points of a path: `(distance along, point)`.
    pub fn samples(&self, p: &[Pt]) -> Vec<(f64, Pt)> {
        let l = length(p);
        if p.len() < 2 || l == 0.0 {
            return Vec::new();
        }
        let n = (l / self.step).ceil() as usize + 1;
        let mut out = Vec::with_capacity(n);
        // Walk the segments once, as the distances grow.
        let (mut seg, mut seg_start) = (0usize, 0.0f64);
        for (i, d) in super::path::linspace(0.0, l, n).enumerate() {
            let _ = i;
            while seg + 2 < p.len() && seg_start + dist(p[seg], p[seg + 1]) < d {
                seg_start += dist(p[seg], p[seg + 1]);
                seg += 1;
            }
            let (a, b) = (p[seg], p[seg + 1]);
            let sl = dist(a, b);
            let t = if sl > 0.0 {
                ((d - seg_start) / sl).clamp(0.0, 1.0)
            } else {
                0.0
            };
            out.push((d, (a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1))));
        }
        out
    }

    /// Likelihood and time-discounted score.
    pub fn likelihood_and_discounted(&self, paths: &[Vec<Pt>]) -> (f64, f64) {
        let heat = &self.env.heatmap.data;
        let mut seen = vec![false; heat.len()];
        let mut likelihood = 0.0;
        let mut discounted = 0.0;
        let mut offset = 0.0;
        let ln = DISCOUNT.ln();
        for p in paths {
            let samples = self.samples(p);
            if samples.is_empty() {
                continue;
            }
            for (d, (x, y)) in samples {
                let mut mass = 0.0;
                self.for_each_visible(x, y, |i| {
                    mass += heat[i];
                    if !seen[i] {
                        seen[i] = true;
                        likelihood += heat[i];
                    }
                });
                discounted += mass * (ln * (d + offset)).exp();
            }
            offset += length(p);
        }
        (likelihood, discounted)
    }

    /// The likelihood gathered by the whole team against the distance flown by each UAV,
    /// every `every` metres: `(distance per UAV, likelihood)`, the UAVs flying at once.
    pub fn likelihood_curve(&self, paths: &[Vec<Pt>], every: f64) -> Vec<(f64, f64)> {
        let heat = &self.env.heatmap.data;
        let samples: Vec<Vec<(f64, Pt)>> = paths.iter().map(|p| self.samples(p)).collect();
        let longest = paths.iter().map(|p| length(p)).fold(0.0, f64::max);
        let mut seen = vec![false; heat.len()];
        let mut cursor = vec![0usize; paths.len()];
        let mut total = 0.0;
        let mut out = vec![(0.0, 0.0)];
        let mut at = 0.0;
        while at < longest {
            at = (at + every).min(longest);
            for (k, s) in samples.iter().enumerate() {
                while cursor[k] < s.len() && s[cursor[k]].0 <= at {
                    let (x, y) = s[cursor[k]].1;
                    self.for_each_visible(x, y, |i| {
                        if !seen[i] {
                            seen[i] = true;
                            total += heat[i];
                        }
                    });
                    cursor[k] += 1;
                }
            }
            out.push((at, total));
        }
        out
    }

    /// Victims found (%): the share of `victims` within the sensor radius of some path.
    pub fn victims_found_pct(&self, paths: &[Vec<Pt>], victims: &[Pt]) -> f64 {
        if victims.is_empty() {
            return 0.0;
        }
        let segs: Vec<(Pt, Pt)> = paths
            .iter()
            .filter(|p| p.len() >= 2 && length(p) > 0.0)
            .flat_map(|p| p.windows(2).map(|w| (w[0], w[1])))
            .collect();
        let index = SegmentIndex::new(&segs, self.radius);
        let found = victims.iter().filter(|v| index.near(&segs, **v)).count();
        100.0 * found as f64 / victims.len() as f64
    }

    /// Every score; `victims` are points in the environment's frame.
    pub fn score(&self, paths: &[Vec<Pt>], victims: &[Pt]) -> Scores {
        let (likelihood, time_discounted) = self.likelihood_and_discounted(paths);
        let valid: Vec<&Vec<Pt>> = paths
            .iter()
            .filter(|p| p.len() >= 2 && length(p) > 0.0)
            .collect();
        Scores {
            likelihood,
            time_discounted,
            victims_found_pct: self.victims_found_pct(paths, victims),
            area_km2: buffered_area(&valid, self.radius, AREA_STEP_M) / 1e6,
            path_km: valid.iter().map(|p| length(p)).sum::<f64>() / 1000.0,
        }
    }
}

/// Segments bucketed on a square grid of cells `4 r` wide: a point within `r` of a segment
/// finds it in its own cell's bucket.
struct SegmentIndex {
    origin: Pt,
    cell: f64,
    cols: usize,
    rows: usize,
    buckets: Vec<Vec<u32>>,
    r: f64,
}

impl SegmentIndex {
    fn new(segs: &[(Pt, Pt)], r: f64) -> Self {
        let (mut x0, mut y0, mut x1, mut y1) = (
            f64::INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NEG_INFINITY,
        );
        for &(a, b) in segs {
            x0 = x0.min(a.0.min(b.0));
            y0 = y0.min(a.1.min(b.1));
            x1 = x1.max(a.0.max(b.0));
            y1 = y1.max(a.1.max(b.1));
        }
        if segs.is_empty() {
            (x0, y0, x1, y1) = (0.0, 0.0, 0.0, 0.0);
        }
        let cell = 4.0 * r.max(1.0);
        let origin = (x0 - r, y0 - r);
        let cols = (((x1 + r - origin.0) / cell).ceil() as usize).max(1);
        let rows = (((y1 + r - origin.1) / cell).ceil() as usize).max(1);
        let mut buckets = vec![Vec::new(); cols * rows];
        let clampc = |v: f64, n: usize| (v.max(0.0) as usize).min(n - 1);
        for (i, &(a, b)) in segs.iter().enumerate() {
            let c0 = clampc((a.0.min(b.0) - r - origin.0) / cell, cols);
            let c1 = clampc((a.0.max(b.0) + r - origin.0) / cell, cols);
            let r0 = clampc((a.1.min(b.1) - r - origin.1) / cell, rows);
            let r1 = clampc((a.1.max(b.1) + r - origin.1) / cell, rows);
            for row in r0..=r1 {
                for col in c0..=c1 {
                    buckets[row * cols + col].push(i as u32);
                }
            }
        }
        Self {
            origin,
            cell,
            cols,
            rows,
            buckets,
            r,
        }
    }

    fn near(&self, segs: &[(Pt, Pt)], v: Pt) -> bool {
        let (fx, fy) = (
            (v.0 - self.origin.0) / self.cell,
            (v.1 - self.origin.1) / self.cell,
        );
        if segs.is_empty() || fx < 0.0 || fy < 0.0 {
            return false;
        }
        let (col, row) = (fx as usize, fy as usize);
        if col >= self.cols || row >= self.rows {
            return false;
        }
        self.buckets[row * self.cols + col]
            .iter()
            .any(|&i| seg_dist2(segs[i as usize].0, segs[i as usize].1, v) <= self.r * self.r)
    }
}

/// Squared distance from `v` to the segment `a b`.
fn seg_dist2(a: Pt, b: Pt, v: Pt) -> f64 {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let l2 = dx * dx + dy * dy;
    let t = if l2 > 0.0 {
        (((v.0 - a.0) * dx + (v.1 - a.1) * dy) / l2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let (px, py) = (a.0 + t * dx - v.0, a.1 + t * dy - v.1);
    px * px + py * py
}

/// A segment buffered by `r` (a convex capsule), ready to meet horizontal lines.
struct Capsule {
    a: Pt,
    b: Pt,
    r: f64,
    /// Unit direction, length; `None` for a zero-length segment.
    dir: Option<(f64, f64, f64)>,
}

impl Capsule {
    fn new(a: Pt, b: Pt, r: f64) -> Self {
        let l = dist(a, b);
        let dir = (l > 0.0).then(|| ((b.0 - a.0) / l, (b.1 - a.1) / l, l));
        Self { a, b, r, dir }
    }

    /// The x-interval where the horizontal line at `y` meets the capsule (one interval, as it
    /// is convex), if it does.
    #[inline]
    fn span(&self, y: f64) -> Option<(f64, f64)> {
        let r = self.r;
        let mut lo = f64::INFINITY;
        let mut hi = f64::NEG_INFINITY;
        for c in [self.a, self.b] {
            let e = y - c.1;
            if e.abs() <= r {
                let s = (r * r - e * e).sqrt();
                lo = lo.min(c.0 - s);
                hi = hi.max(c.0 + s);
            }
        }
        // The swept rectangle: 0 <= (p - a).u <= L and |(p - a).n| <= r, linear in x.
        if let Some((ux, uy, l)) = self.dir {
            let (nx, ny) = (-uy, ux);
            let ey = y - self.a.1;
            let mut s0 = f64::NEG_INFINITY;
            let mut s1 = f64::INFINITY;
            let mut ok = true;
            for (coef, konst, min, max) in [(ux, ey * uy, 0.0, l), (nx, ey * ny, -r, r)] {
                // min <= coef * (x - ax) + konst <= max
                if coef.abs() < 1e-15 {
                    if konst < min || konst > max {
                        ok = false;
                    }
                } else {
                    let (p, q) = ((min - konst) / coef, (max - konst) / coef);
                    s0 = s0.max(p.min(q));
                    s1 = s1.min(p.max(q));
                }
            }
            if ok && s0 <= s1 {
                lo = lo.min(self.a.0 + s0);
                hi = hi.max(self.a.0 + s1);
            }
        }
        (lo <= hi).then_some((lo, hi))
    }
}

/// The scanlines' angle to the x axis, radians: no multiple of 45 degrees, so that no straight
/// run of a grid-aligned path lies along a scanline (its buffer's edge would be a jump in the
/// integrand, an error of up to `h / 2` times its length).
pub const SCAN_ANGLE: f64 = 0.5;

/// Area (m²) of the union of the polylines buffered by `r`: on parallel scanlines `h` apart
/// (at the middle of each strip, at [`SCAN_ANGLE`] to the axes), the exact union of the
/// capsules' chords, times `h`.
pub fn buffered_area(paths: &[&Vec<Pt>], r: f64, h: f64) -> f64 {
    let (sin, cos) = SCAN_ANGLE.sin_cos();
    let rotated: Vec<Vec<Pt>> = paths
        .iter()
        .map(|p| {
            p.iter()
                .map(|&(x, y)| (x * cos + y * sin, y * cos - x * sin))
                .collect()
        })
        .collect();
    let paths: Vec<&Vec<Pt>> = rotated.iter().collect();
    let pts = paths.iter().flat_map(|p| p.iter());
    let (mut y0, mut y1) = (f64::INFINITY, f64::NEG_INFINITY);
    for p in pts {
        y0 = y0.min(p.1);
        y1 = y1.max(p.1);
    }
    if y0.is_nan() || y1.is_nan() || y0 > y1 {
        return 0.0;
    }
    let base = y0 - r;
    let rows = ((y1 + r - base) / h).ceil() as usize + 1;
    let mut buckets: Vec<Vec<(f64, f64)>> = vec![Vec::new(); rows];
    // Consecutive segments of a path give overlapping chords on most rows: a chord that meets
    // the one the previous segment left on its row extends it instead of adding another.
    let mut stamp: Vec<usize> = vec![usize::MAX; rows];
    let mut seg = 0usize;
    for p in &paths {
        seg += 1;
        for w in p.windows(2) {
            seg += 1;
            let (a, b) = (w[0], w[1]);
            let cap = Capsule::new(a, b, r);
            let lo = ((a.1.min(b.1) - r - base) / h - 0.5).floor().max(0.0) as usize;
            let hi = (((a.1.max(b.1) + r - base) / h - 0.5).ceil() as usize).min(rows - 1);
            for k in lo..=hi {
                let y = base + (k as f64 + 0.5) * h;
                if let Some((s0, s1)) = cap.span(y) {
                    let bucket = &mut buckets[k];
                    match bucket.last_mut() {
                        Some(last) if stamp[k] == seg - 1 && s0 <= last.1 && s1 >= last.0 => {
                            last.0 = last.0.min(s0);
                            last.1 = last.1.max(s1);
                        }
                        _ => bucket.push((s0, s1)),
                    }
                    stamp[k] = seg;
                }
            }
        }
    }
    let mut total = 0.0;
    for mut b in buckets {
        if b.is_empty() {
            continue;
        }
        b.sort_unstable_by(|p, q| p.0.total_cmp(&q.0));
        let (mut s, mut e) = b[0];
        for &(p, q) in &b[1..] {
            if p > e {
                total += e - s;
                s = p;
                e = q;
            } else if q > e {
                e = q;
            }
        }
        total += e - s;
    }
    total * h
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sarenv::environment::{Environment, Size};
    use crate::sarenv::npy::Grid;
    use std::f64::consts::PI;

    /// A 5 x 5 environment of 30 m bins from (0, 0), values 1..25 by index.
    fn tiny() -> Environment {
        Environment {
            name: "t".into(),
            size: Size::Medium,
            env_type: "flat".into(),
            climate: "temperate".into(),
            heatmap: Grid {
                width: 5,
                height: 5,
                data: (1..=25).map(f64::from).collect(),
            },
            extent: [0.0, 0.0, 150.0, 150.0],
            cell: (30.0, 30.0),
            center: (75.0, 75.0),
            radius: 75.0,
            meter_per_bin: 30.0,
        }
    }

    #[test]
    fn sensor_radius_is_33_14_m() {
        assert!((sensor_radius() - 33.137).abs() < 1e-3);
    }

    #[test]
    fn a_sample_at_a_bin_centre_sees_the_plus_of_five() {
        let env = tiny();
        let s = Scorer::new(&env);
        let mut seen = Vec::new();
        s.for_each_visible(75.0, 75.0, |i| seen.push(i));
        assert_eq!(seen, vec![7, 11, 12, 13, 17]);
        // 14 m east of a centre: the bins above and below (30 m, 14 m off: 33.1 m) still seen.
        seen.clear();
        // West neighbour now 44 m away.
        s.for_each_visible(89.0, 75.0, |i| seen.push(i));
        assert_eq!(seen, vec![7, 12, 13, 17]);
        // 15 m east: the vertical neighbours are 33.54 m away; the east neighbour is 15 m.
        seen.clear();
        s.for_each_visible(90.0, 75.0, |i| seen.push(i));
        assert_eq!(seen, vec![12, 13]);
    }

    #[test]
    fn hand_computed_two_drone_scores() {
        let env = tiny();
        let s = Scorer::new(&env);
        // Drone 0: 30 m east along row 2 from the centre of bin (2, 2): samples at 0, 15, 30.
        // Drone 1: a single point path is skipped; drone 2: one sample pair on (0, 0).
        let paths = vec![
            vec![(75.0, 75.0), (105.0, 75.0)],
            vec![(15.0, 15.0)],
            vec![(15.0, 15.0), (15.0, 30.0)],
        ];
        let (lik, td) = s.likelihood_and_discounted(&paths);
        // Drone 0 sees {7,11,12,13,17} at 0, {12,13} at 15, {8,12,13,14,18} at 30; drone 2 sees
        // {0,1,5} at 0 and {0,5} at 15 (the sample at y = 30 is in row 1, 15 m from (0, 0)'s
        // centre and 15 m from (1, 0)'s). Values are index + 1.
        let union: f64 = [7, 11, 12, 13, 17, 8, 14, 18, 0, 1, 5]
            .iter()
            .map(|i| (i + 1) as f64)
            .sum();
        assert_eq!(lik, union);
        let m0 = 8.0 + 12.0 + 13.0 + 14.0 + 18.0;
        let m1 = 13.0 + 14.0;
        let m2 = 9.0 + 13.0 + 14.0 + 15.0 + 19.0;
        let d = DISCOUNT;
        let want = m0 + m1 * d.powf(15.0) + m2 * d.powf(30.0)
            // drone 2's offset is drone 0's length, 30 m (drone 1 is skipped).
            + (1.0 + 2.0 + 6.0) * d.powf(30.0) + (1.0 + 6.0) * d.powf(45.0);
        assert!((td - want).abs() < 1e-9, "{td} vs {want}");
    }

    #[test]
    fn samples_are_sarenvs_linspace() {
        let env = tiny();
        let s = Scorer::new(&env);
        // 40 m: ceil(40 / 15) + 1 = 4 samples, 13.33 m apart.
        let d: Vec<f64> = s
            .samples(&[(0.0, 0.0), (40.0, 0.0)])
            .iter()
            .map(|x| x.0)
            .collect();
        assert_eq!(d.len(), 4);
        assert!((d[1] - 40.0 / 3.0).abs() < 1e-12);
        assert_eq!(d[3], 40.0);
    }

    #[test]
    fn area_of_one_capsule_and_of_overlaps() {
        let r = sensor_radius();
        let line = vec![(0.0, 0.0), (1000.0, 0.0)];
        let a = buffered_area(&[&line], r, 0.5);
        let exact = 2.0 * r * 1000.0 + PI * r * r;
        assert!((a / exact - 1.0).abs() < 1e-4, "{a} vs {exact}");
        let a = buffered_area(&[&line], r, AREA_STEP_M);
        assert!(
            (a / exact - 1.0).abs() < 1e-3,
            "{a} vs {exact} at the default step"
        );
        // A diagonal capsule.
        let diag = vec![(0.0, 0.0), (300.0, 400.0)];
        let a = buffered_area(&[&diag], r, 0.5);
        let exact = 2.0 * r * 500.0 + PI * r * r;
        assert!((a / exact - 1.0).abs() < 1e-4, "{a} vs {exact}");
        // The same line twice counts once; an L-shaped path counts its corner once.
        let twice = buffered_area(&[&line, &line], r, 0.5);
        assert!((twice / (2.0 * r * 1000.0 + PI * r * r) - 1.0).abs() < 1e-4);
        let ell = vec![(0.0, 0.0), (1000.0, 0.0), (1000.0, 1000.0)];
        let a = buffered_area(&[&ell], r, 0.5);
        // |A| + |B| - |A n B|, where A n B is the corner disc plus the square r x r inside the
        // corner, less their shared quarter disc.
        let exact = 4000.0 * r + 1.25 * PI * r * r - r * r;
        assert!((a / exact - 1.0).abs() < 1e-4, "{a} vs {exact}");
    }
}
