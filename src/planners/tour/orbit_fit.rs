//! Each target's orbit, eq. (1), estimated from its prior sightings.
//!
//! Differentiating eq. (1) gives, at every sighting j (position (x, y), velocity (vx, vy)):
//! x - C_x = Rx cos(phi) = u vy and y - C_y = Ry sin(phi) = -v vx, with u = Rx / (Ry w) and
//! v = Ry / (Rx w). Both are linear in their unknowns, so two least-squares lines give the centre
//! and (u, v); then |w| = 1 / sqrt(u v), its sign is u's, Rx / Ry = u w, and Ry follows from
//! ((x - C_x) / (Rx / Ry))^2 + (y - C_y)^2 = Ry^2. Exact for noiseless sightings; with noise, the
//! residual of the fit says how far to trust it.

use crate::methods::Observation;
use crate::world::Orbit;
use glam::DVec2;

/// An orbit fitted to sightings, with the RMS distance of the sightings from it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FittedOrbit {
    /// The orbit (phase at t = 0, the mission's start).
    pub orbit: Orbit,
    /// RMS distance between the sightings and the fitted orbit's positions at their times, cells.
    pub residual: f64,
}

/// Fit eq. (1) to sightings, each at its time `t` (MODEL.md section 4). `None` with fewer than
/// two sightings, or when they do not determine an ellipse (collinear velocities, a
/// non-positive u v).
pub fn fit(sightings: &[Observation]) -> Option<FittedOrbit> {
    let n = sightings.len();
    if n < 2 {
        return None;
    }
    let vel = |o: &Observation| DVec2::new(libm::cos(o.heading), libm::sin(o.heading)) * o.speed;
    // x_j = C_x + u vy_j ; y_j = C_y + v' vx_j with v' = -v.
    let line = |xs: &[f64], ys: &[f64]| -> Option<(f64, f64)> {
        let m = xs.len() as f64;
        let (mx, my) = (xs.iter().sum::<f64>() / m, ys.iter().sum::<f64>() / m);
        let sxx: f64 = xs.iter().map(|x| (x - mx) * (x - mx)).sum();
        let sxy: f64 = xs.iter().zip(ys).map(|(x, y)| (x - mx) * (y - my)).sum();
        (sxx > 1e-9).then(|| {
            let slope = sxy / sxx;
            (my - slope * mx, slope)
        })
    };
    let vys: Vec<f64> = sightings.iter().map(|o| vel(o).y).collect();
    let vxs: Vec<f64> = sightings.iter().map(|o| vel(o).x).collect();
    let xs: Vec<f64> = sightings.iter().map(|o| o.pos.x).collect();
    let ys: Vec<f64> = sightings.iter().map(|o| o.pos.y).collect();
    let (cx, u) = line(&vys, &xs)?;
    let (cy, v_neg) = line(&vxs, &ys)?;
    let v = -v_neg;
    if u * v <= 0.0 || (u * v).is_nan() {
        return None;
    }
    let w = libm::copysign(1.0 / (u * v).sqrt(), u);
    let ratio = u * w; // Rx / Ry
    let centre = DVec2::new(cx, cy);
    let ry2: f64 = sightings
        .iter()
        .map(|o| {
            let d = o.pos - centre;
            (d.x / ratio).powi(2) + d.y * d.y
        })
        .sum::<f64>()
        / n as f64;
    let ry = ry2.sqrt();
    let rx = ratio * ry;
    if !(rx.is_finite() && ry.is_finite() && rx > 0.0 && ry > 0.0) {
        return None;
    }
    // The phase at t = 0 from every sighting's angle, averaged on the circle.
    let mut s = DVec2::ZERO;
    for o in sightings {
        let t = o.t;
        let d = o.pos - centre;
        let a = libm::atan2(d.y / ry, d.x / rx) - w * t;
        s += DVec2::new(libm::cos(a), libm::sin(a));
    }
    let orbit = Orbit {
        centre,
        rx,
        ry,
        omega: w,
        phase: libm::atan2(s.y, s.x),
    };
    let residual = (sightings
        .iter()
        .map(|o| orbit.position(o.t).distance_squared(o.pos))
        .sum::<f64>()
        / n as f64)
        .sqrt();
    Some(FittedOrbit { orbit, residual })
}

/// Straight-line motion fitted to sightings: position = `pos` + `vel` t.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinearFit {
    /// Position at t = 0.
    pub pos: DVec2,
    /// Velocity, cells/step.
    pub vel: DVec2,
    /// RMS distance between the sightings and the line's positions at their times, cells.
    pub residual: f64,
}

/// Least squares of the sightings' positions against their times (a drifting target). `None`
/// with fewer than two sightings or all at one time.
pub fn fit_linear(sightings: &[Observation]) -> Option<LinearFit> {
    let n = sightings.len();
    if n < 2 {
        return None;
    }
    let m = n as f64;
    let mt = sightings.iter().map(|o| o.t).sum::<f64>() / m;
    let mp = sightings.iter().map(|o| o.pos).sum::<DVec2>() / m;
    let stt: f64 = sightings.iter().map(|o| (o.t - mt) * (o.t - mt)).sum();
    if stt <= 1e-9 {
        return None;
    }
    let stp: DVec2 = sightings.iter().map(|o| (o.pos - mp) * (o.t - mt)).sum();
    let vel = stp / stt;
    let pos = mp - vel * mt;
    let residual = (sightings
        .iter()
        .map(|o| (pos + vel * o.t).distance_squared(o.pos))
        .sum::<f64>()
        / m)
        .sqrt();
    Some(LinearFit { pos, vel, residual })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sight(o: &Orbit, n: usize, tau: f64) -> Vec<Observation> {
        (0..n)
            .map(|j| {
                let t = -((n - 1 - j) as f64) * tau;
                let v = o.velocity(t);
                Observation {
                    pos: o.position(t),
                    speed: v.length(),
                    heading: libm::atan2(v.y, v.x),
                    t,
                }
            })
            .collect()
    }

    #[test]
    fn noiseless_sightings_give_back_the_orbit() {
        for (clockwise, rx, ry, phase) in [
            (false, 40.0, 25.0, 0.3),
            (true, 21.0, 49.0, -2.0),
            (true, 35.0, 35.0, 3.1),
        ] {
            let o = Orbit::with_speed(DVec2::new(300.0, 620.0), rx, ry, 0.55, phase, clockwise);
            let f = fit(&sight(&o, 4, 120.0)).expect("four sightings determine the orbit");
            assert!(f.residual < 1e-6, "residual {}", f.residual);
            assert!(f.orbit.centre.distance(o.centre) < 1e-6);
            assert!((f.orbit.rx - rx).abs() < 1e-6 && (f.orbit.ry - ry).abs() < 1e-6);
            assert!((f.orbit.omega - o.omega).abs() < 1e-9);
            // The same positions long after the last sighting.
            for t in [0.0, 250.0, 1000.0] {
                assert!(
                    f.orbit.position(t).distance(o.position(t)) < 1e-4,
                    "t = {t}"
                );
            }
        }
    }

    #[test]
    fn one_sighting_or_parallel_velocities_do_not_fit() {
        let o = Orbit::with_speed(DVec2::new(100.0, 100.0), 30.0, 30.0, 0.5, 0.0, false);
        assert!(fit(&sight(&o, 1, 120.0)).is_none());
        // Two sightings a full period apart: the same point twice.
        let period = std::f64::consts::TAU / o.omega.abs();
        assert!(fit(&sight(&o, 2, period)).is_none());
    }

    #[test]
    fn a_straight_drift_is_fitted_by_the_line_better_than_by_an_orbit() {
        let (p0, v) = (DVec2::new(300.0, 200.0), DVec2::new(0.12, -0.05));
        let obs: Vec<Observation> = (0..4)
            .map(|j| {
                let t = -f64::from(3 - j) * 120.0 - 50.0;
                Observation {
                    pos: p0 + v * t,
                    speed: v.length(),
                    heading: libm::atan2(v.y, v.x),
                    t,
                }
            })
            .collect();
        let l = fit_linear(&obs).unwrap();
        assert!(l.residual < 1e-9 && (l.pos - p0).length() < 1e-9 && (l.vel - v).length() < 1e-12);
        assert!(fit(&obs).is_none_or(|f| f.residual > l.residual));
    }
}
