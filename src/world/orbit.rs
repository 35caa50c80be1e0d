//! The target orbit of eq. (1).

use glam::DVec2;
use serde::{Deserialize, Serialize};

/// An elliptical orbit, eq. (1): x = Rx cos(phase + w t) + Cx, y = Ry sin(phase + w t) + Cy.
///
/// `phase` is the paper's w * t0; w < 0 is clockwise. t is mission time in steps (t = 0 at the
/// last prior observation, the start of the mission).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Orbit {
    /// (C_Tx, C_Ty), cells.
    pub centre: DVec2,
    /// R_Tx, cells.
    pub rx: f64,
    /// R_Ty, cells.
    pub ry: f64,
    /// omega, radians per step.
    pub omega: f64,
    /// Phase at t = 0, radians.
    pub phase: f64,
}

impl Orbit {
    /// An orbit of nominal speed `speed` (cells/step): omega = V_T / ((Rx + Ry) / 2) (MODEL.md 1).
    pub fn with_speed(
        centre: DVec2,
        rx: f64,
        ry: f64,
        speed: f64,
        phase: f64,
        clockwise: bool,
    ) -> Self {
        let w = speed / ((rx + ry) / 2.0);
        Self {
            centre,
            rx,
            ry,
            omega: if clockwise { -w } else { w },
            phase,
        }
    }

    /// Position at time t (eq. 1).
    #[inline]
    pub fn position(&self, t: f64) -> DVec2 {
        let a = self.phase + self.omega * t;
        DVec2::new(
            self.rx * libm::cos(a) + self.centre.x,
            self.ry * libm::sin(a) + self.centre.y,
        )
    }

    /// Velocity at time t, the derivative of eq. (1).
    #[inline]
    pub fn velocity(&self, t: f64) -> DVec2 {
        let a = self.phase + self.omega * t;
        DVec2::new(
            -self.rx * self.omega * libm::sin(a),
            self.ry * self.omega * libm::cos(a),
        )
    }

    /// `n` points evenly spaced in phase around the orbit.
    pub fn samples(&self, n: usize) -> impl Iterator<Item = DVec2> + '_ {
        (0..n).map(move |i| {
            let a = std::f64::consts::TAU * i as f64 / n as f64;
            DVec2::new(
                self.rx * libm::cos(a) + self.centre.x,
                self.ry * libm::sin(a) + self.centre.y,
            )
        })
    }
}
