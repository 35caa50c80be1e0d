//! MTPM, the paper's method: eqs. (4)-(6) (MODEL.md section 4).

use super::{Covariance, Observation, PriorMethod};
use crate::scenario::Params;
use std::f64::consts::{FRAC_PI_2, PI};

/// The modified target probability map: a directional band per observation.
#[derive(Debug, Clone, Copy)]
pub struct Mtpm;

/// sigma_x and sigma_y of eq. (5), rewritten without tan so theta = +-pi/2 is finite:
/// sigma_x = delta cos^2 / (3 sqrt(sin^4 + cos^4)), sigma_y = delta sin^2 / (3 sqrt(...)).
pub fn mtpm_sigmas(delta: f64, theta: f64) -> (f64, f64) {
    let (s2, c2) = (libm::sin(theta).powi(2), libm::cos(theta).powi(2));
    let n = 3.0 * (s2 * s2 + c2 * c2).sqrt();
    (delta * c2 / n, delta * s2 / n)
}

/// The sign rule of eq. (6): rho > 0 when theta is in [0, pi/2] or [-pi, -pi/2], else < 0
/// (theta taken in [-pi, pi), so theta = pi counts as -pi).
pub fn rho_sign(theta: f64) -> f64 {
    let t = (theta + PI).rem_euclid(2.0 * PI) - PI;
    if (0.0..=FRAC_PI_2).contains(&t) || (-PI..=-FRAC_PI_2).contains(&t) {
        1.0
    } else {
        -1.0
    }
}

impl PriorMethod for Mtpm {
    fn name(&self) -> &'static str {
        "mtpm"
    }

    fn describe(&self) -> &'static str {
        "the paper's modified TPM: eq. (5) sigmas with correlation rho along the heading"
    }

    fn covariance(&self, obs: &Observation, p: &Params) -> Covariance {
        let delta = obs.speed * p.tau_scan;
        let (sx, sy) = mtpm_sigmas(delta, obs.heading);
        let rho = rho_sign(obs.heading) * p.rho_mag;
        if p.switches.eigen_clamp {
            Covariance::from_sigmas(sx, sy, rho).clamp_eigen(p.sigma_min * p.sigma_min)
        } else {
            Covariance::from_sigmas(sx.max(p.sigma_min), sy.max(p.sigma_min), rho)
        }
    }
}
