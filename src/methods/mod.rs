//! Methods: a prior (what turns the prior sightings into the initial probability map, MODEL.md
//! section 4) times a planner ([`crate::planners`]); see [`Method`].
//!
//! Priors share everything but the initial probability map. Adding one means a new file with a
//! type implementing [`PriorMethod`] and one line in [`PRIORS`] (and in [`METHODS`] when it is
//! built from the sightings).

mod method;
mod mtpm;
mod mtpm_axis;
mod tpm;
mod uniform;

pub use method::{Method, PAPER_PLANNER, method_label};
pub use mtpm::{Mtpm, mtpm_sigmas, rho_sign};
pub use mtpm_axis::MtpmAxis;
pub use tpm::Tpm;
pub use uniform::Uniform;

use crate::scenario::Params;
use glam::DVec2;

/// One prior sighting: position and the instantaneous velocity of eq. (1), as seen (with the
/// scenario's sighting noise, `prior.position_noise` and `prior.heading_noise`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Observation {
    /// (m0, n0), cells.
    pub pos: DVec2,
    /// v_T, cells per step.
    pub speed: f64,
    /// theta_T, radians from +x.
    pub heading: f64,
    /// When it was taken, steps (t <= 0; the paper's last sighting is at t = 0).
    pub t: f64,
}

/// A 2x2 covariance matrix.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Covariance {
    /// Var(x).
    pub xx: f64,
    /// Cov(x, y).
    pub xy: f64,
    /// Var(y).
    pub yy: f64,
}

impl Covariance {
    /// The covariance of eq. (6): sigma_x, sigma_y and the correlation rho.
    pub fn from_sigmas(sx: f64, sy: f64, rho: f64) -> Self {
        Self {
            xx: sx * sx,
            xy: rho * sx * sy,
            yy: sy * sy,
        }
    }

    /// Standard deviations `along` and `cross` a principal axis at angle `theta`.
    pub fn along(theta: f64, along: f64, cross: f64) -> Self {
        let (s, c) = (libm::sin(theta), libm::cos(theta));
        let (a2, c2) = (along * along, cross * cross);
        Self {
            xx: a2 * c * c + c2 * s * s,
            xy: (a2 - c2) * s * c,
            yy: a2 * s * s + c2 * c * c,
        }
    }

    /// Eigenvalues, smaller first.
    pub fn eigenvalues(&self) -> (f64, f64) {
        let mean = (self.xx + self.yy) / 2.0;
        let r = (((self.xx - self.yy) / 2.0).powi(2) + self.xy * self.xy).sqrt();
        (mean - r, mean + r)
    }

    /// Raise any eigenvalue below `floor` to it, keeping the eigenvectors (MODEL.md section 4).
    pub fn clamp_eigen(self, floor: f64) -> Self {
        let (l1, l2) = self.eigenvalues();
        if l1 >= floor {
            return self;
        }
        let l2c = l2.max(floor);
        // Unit eigenvector of the larger eigenvalue.
        let (vx, vy) = if self.xy.abs() > 1e-300 {
            let (x, y) = (self.xy, l2 - self.xx);
            let n = (x * x + y * y).sqrt();
            (x / n, y / n)
        } else if self.xx >= self.yy {
            (1.0, 0.0)
        } else {
            (0.0, 1.0)
        };
        let (ux, uy) = (-vy, vx);
        Self {
            xx: l2c * vx * vx + floor * ux * ux,
            xy: l2c * vx * vy + floor * ux * uy,
            yy: l2c * vy * vy + floor * uy * uy,
        }
    }
}

/// A way of making the initial map: the density of one observation.
pub trait PriorMethod: Sync + Send {
    /// The name used in scenarios and on the command line.
    fn name(&self) -> &'static str;
    /// One line for `--help` and reports.
    fn describe(&self) -> &'static str;
    /// Whether the map is built from the sightings, and the swarm knows them (planners read
    /// them from [`crate::planners::Sightings`]). `false` for [`Uniform`], whose map is
    /// N_T / (Lx Ly) in every cell and whose [`Self::covariance`] is never called.
    fn uses_sightings(&self) -> bool {
        true
    }
    /// The covariance of the normal density centred at the observation, sigma_min applied.
    fn covariance(&self, obs: &Observation, p: &Params) -> Covariance;
}

/// The priors built from the sightings (the paper's two and MODEL.md's variant), in the order
/// they are listed to users.
pub static METHODS: &[&dyn PriorMethod] = &[&Mtpm, &Tpm, &MtpmAxis];

/// Every prior: [`METHODS`] and [`Uniform`].
pub static PRIORS: &[&dyn PriorMethod] = &[&Mtpm, &Tpm, &MtpmAxis, &Uniform];

/// The prior called `name`.
pub fn find(name: &str) -> Option<&'static dyn PriorMethod> {
    PRIORS.iter().copied().find(|m| m.name() == name)
}

/// The valid prior names, comma separated.
pub fn names() -> String {
    PRIORS
        .iter()
        .map(|m| m.name())
        .collect::<Vec<_>>()
        .join(", ")
}

fn planner_names() -> Vec<&'static str> {
    let mut v: Vec<&str> = crate::planners::PLANNERS.iter().map(|p| p.name()).collect();
    v.push(crate::planners::EXTERNAL);
    v
}

/// A method named by a flag (`--method NAME`, or Python's `method=`): its prior and planner are
/// known, or the message names the part that is not, what is valid, and the nearest valid name
/// (`--method tmp` is "did you mean \"tpm\"?"). The command line and the Python package say the
/// same.
pub fn check_method_flag(flag: &str, name: &str) -> Result<(), String> {
    let (prior, planner) = match name.split_once('+') {
        Some((a, b)) => (a.trim(), Some(b.trim())),
        None => (name.trim(), None),
    };
    let priors: Vec<&str> = PRIORS.iter().map(|m| m.name()).collect();
    check_name(flag, name, "prior", prior, &priors)?;
    if let Some(p) = planner {
        check_name(flag, name, "planner", p, &planner_names())?;
    }
    Ok(())
}

/// A planner named by a flag (`--planner NAME`, Python's `planner=`), as [`check_method_flag`].
pub fn check_planner_flag(flag: &str, name: &str) -> Result<(), String> {
    check_name(flag, name, "planner", name.trim(), &planner_names())
}

fn check_name(
    flag: &str,
    given: &str,
    what: &str,
    part: &str,
    valid: &[&str],
) -> Result<(), String> {
    if valid.contains(&part) {
        return Ok(());
    }
    let hint = crate::scenario::nearest(part, valid.iter().copied())
        .map(|n| format!("; did you mean {n:?}?"))
        .unwrap_or_default();
    Err(format!(
        "{flag} {given}: unknown {what} {part:?}{hint} (valid {what}s: {}; a method is a prior \
         or prior+planner, e.g. uniform+lawnmower)",
        valid.join(", ")
    ))
}
