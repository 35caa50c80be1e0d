//! `mtpm_axis`, MODEL.md's variant: the band's principal axis exactly along the heading.

use super::{Covariance, Observation, PriorMethod};
use crate::scenario::Params;

/// Along-track sigma delta / 3, cross-track sigma `sigma_cross`.
#[derive(Debug, Clone, Copy)]
pub struct MtpmAxis;

impl PriorMethod for MtpmAxis {
    fn name(&self) -> &'static str {
        "mtpm_axis"
    }

    fn describe(&self) -> &'static str {
        "MTPM with the band's axis exactly along the heading (cross-track sigma_cross)"
    }

    fn covariance(&self, obs: &Observation, p: &Params) -> Covariance {
        let along = obs.speed * p.tau_scan / 3.0;
        Covariance::along(obs.heading, along, p.sigma_cross).clamp_eigen(p.sigma_min * p.sigma_min)
    }
}
