//! Polylines in metres: length, a point at a distance along, a sub-line between two
//! distances (as Shapely's `substring`), and cutting a line into equal pieces.

/// A point, metres.
pub type Pt = (f64, f64);

/// A UAV's path: its vertices in order.
pub type Path = Vec<Pt>;

/// Distance between two points.
pub fn dist(a: Pt, b: Pt) -> f64 {
    (b.0 - a.0).hypot(b.1 - a.1)
}

/// Length of a polyline.
pub fn length(p: &[Pt]) -> f64 {
    p.windows(2).map(|w| dist(w[0], w[1])).sum()
}

/// The point `d` metres along `p` (clamped to its ends).
pub fn point_at(p: &[Pt], d: f64) -> Pt {
    let mut left = d.max(0.0);
    for w in p.windows(2) {
        let l = dist(w[0], w[1]);
        if left <= l && l > 0.0 {
            let t = left / l;
            return (
                w[0].0 + t * (w[1].0 - w[0].0),
                w[0].1 + t * (w[1].1 - w[0].1),
            );
        }
        left -= l;
    }
    *p.last().unwrap_or(&(0.0, 0.0))
}

/// The part of `p` from `d0` to `d1` metres along: the points there and the vertices between.
pub fn substring(p: &[Pt], d0: f64, d1: f64) -> Path {
    let total = length(p);
    let (d0, d1) = (d0.clamp(0.0, total), d1.clamp(0.0, total));
    if p.len() < 2 || d1 <= d0 {
        return Vec::new();
    }
    let mut out = vec![point_at(p, d0)];
    let mut at = 0.0;
    for w in p.windows(2) {
        at += dist(w[0], w[1]);
        if at > d0 && at < d1 {
            out.push(w[1]);
        }
    }
    out.push(point_at(p, d1));
    out
}

/// `p` trimmed to at most `max` metres from its start.
pub fn trim(p: Path, max: f64) -> Path {
    if p.len() < 2 || max <= 0.0 || length(&p) <= max {
        return p;
    }
    substring(&p, 0.0, max)
}

/// `p` cut into `n` consecutive pieces of equal length (one piece when `n <= 1`).
pub fn split_equal(p: &[Pt], n: usize) -> Vec<Path> {
    let total = length(p);
    if n <= 1 || p.len() < 2 || total == 0.0 {
        return vec![p.to_vec()];
    }
    let each = total / n as f64;
    (0..n)
        .map(|i| substring(p, i as f64 * each, (i + 1) as f64 * each))
        .collect()
}

/// `n` evenly spaced values from `a` to `b` inclusive (NumPy's `linspace`).
pub fn linspace(a: f64, b: f64, n: usize) -> impl Iterator<Item = f64> {
    let step = if n > 1 { (b - a) / (n - 1) as f64 } else { 0.0 };
    (0..n).map(move |i| {
        if i + 1 == n && n > 1 {
            b
        } else {
            a + step * i as f64
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn substring_and_split_keep_length() {
        let p = vec![(0.0, 0.0), (10.0, 0.0), (10.0, 10.0)];
        assert_eq!(length(&p), 20.0);
        assert_eq!(point_at(&p, 15.0), (10.0, 5.0));
        let s = substring(&p, 5.0, 15.0);
        assert_eq!(s, vec![(5.0, 0.0), (10.0, 0.0), (10.0, 5.0)]);
        let parts = split_equal(&p, 4);
        assert_eq!(parts.len(), 4);
        for q in &parts {
            assert!((length(q) - 5.0).abs() < 1e-12);
        }
        assert_eq!(parts[2][0], (10.0, 0.0));
        assert_eq!(length(&trim(p.clone(), 12.0)), 12.0);
        assert_eq!(trim(p.clone(), 50.0), p);
    }

    #[test]
    fn linspace_hits_both_ends() {
        let v: Vec<f64> = linspace(0.0, 1.0, 5).collect();
        assert_eq!(v, vec![0.0, 0.25, 0.5, 0.75, 1.0]);
    }
}
