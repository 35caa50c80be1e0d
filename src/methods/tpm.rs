//! The traditional TPM baseline (MODEL.md section 4).

use super::{Covariance, Observation, PriorMethod};
use crate::scenario::Params;

/// One isotropic normal per observation, sigma = delta / (3 sqrt 2): the same 3-sigma radius as
/// MTPM's, without direction.
#[derive(Debug, Clone, Copy)]
pub struct Tpm;

impl PriorMethod for Tpm {
    fn name(&self) -> &'static str {
        "tpm"
    }

    fn describe(&self) -> &'static str {
        "the traditional TPM: an isotropic normal per observation"
    }

    fn covariance(&self, obs: &Observation, p: &Params) -> Covariance {
        let s = (obs.speed * p.tau_scan / (3.0 * std::f64::consts::SQRT_2)).max(p.sigma_min);
        Covariance::from_sigmas(s, s, 0.0)
    }
}
