//! A contact: a detection the swarm holds, real or a false alarm, and the Bayesian weights that
//! decide when it is believed and when it is dropped.
//!
//! The swarm assumes a sensor with probability of detection `pd(d)` (`sensing.assumed_detection`)
//! and false alarms at rate `kappa` per UAV-step spread evenly over the disc of A cells
//! (`sensing.assumed_false_alarms`). Its probability map P is the intensity of the targets it
//! has not detected (the PHD of a Poisson target process). For a detection at a point z at
//! distance d from the UAV:
//!
//! - a new contact is real with probability r0 = pd(d) P(z) / (pd(d) P(z) + kappa / A), where
//!   P(z) is the map's value there before this look (floored at one target per map, [`BIRTH`]);
//! - a detection associated with a contact r (inside its gate of g cells) gives
//!   r <- r pd / (r pd + (1 - r) min(1, kappa g / A)): a false alarm falls in the gate with
//!   probability kappa g / A;
//! - a look that covers the whole area where the contact may be (its predicted position within
//!   R_uav - spread) and detects nothing gives r <- r (1 - pd) / (1 - r pd), Bayes' rule for
//!   a miss. Below [`DROP`] the contact is dropped.
//!
//! With the paper's assumptions (no false alarm, kappa = 0) every contact is real (r = 1), and a
//! miss leaves it at 1: only its position grows stale.

use glam::DVec2;

/// A contact below this probability of being real is dropped.
pub const DROP: f64 = 0.05;
/// A contact at or above this probability, or detected on two steps, is confirmed.
pub const CONFIRMED: f64 = 0.9;
/// The expected number of targets per map a detection far from every band is weighed against:
/// one target could be anywhere.
pub const BIRTH: f64 = 1.0;
/// The growth of a contact's spread once its velocity is estimated, as a share of the assumed
/// largest target speed.
pub const KNOWN_VELOCITY_SPREAD: f64 = 0.35;
/// Detections further apart than this many steps give no velocity estimate.
pub const VELOCITY_WINDOW: u32 = 60;

/// A detection the swarm holds: where and when it was last seen.
#[derive(Debug, Clone, PartialEq)]
pub struct Contact {
    /// Unique within the mission; assigned in UAV index order as contacts are made. Under
    /// persistent tracks a target's contact has the target's index.
    pub id: u32,
    /// Where it was last detected (under persistent tracks: where the target is).
    pub pos: DVec2,
    /// Estimated velocity, cells/step (zero until two detections a few steps apart).
    pub vel: DVec2,
    /// Step of the last detection.
    pub seen: u32,
    /// Step of the first detection.
    pub first: u32,
    /// Steps on which it was detected.
    pub hits: u32,
    /// Looks that covered it and detected nothing.
    pub misses: u32,
    /// The probability that it is a real target.
    pub real: f64,
    /// The target it is, under persistent tracks (the paper's assumption (i)); `None` otherwise.
    pub target: Option<u32>,
}

impl Contact {
    /// A new contact of a detection at `pos` at step `k`.
    pub fn new(id: u32, pos: DVec2, k: u32, real: f64, target: Option<u32>) -> Self {
        Self {
            id,
            pos,
            vel: DVec2::ZERO,
            seen: k,
            first: k,
            hits: 1,
            misses: 0,
            real,
            target,
        }
    }

    /// Where it is expected at step `k`: straight on from its last detection.
    #[inline]
    pub fn predicted(&self, k: u32) -> DVec2 {
        self.pos + self.vel * f64::from(k.saturating_sub(self.seen))
    }

    /// Radius round [`Self::predicted`] it may be in at step `k`, for a target no faster than
    /// `speed` and capture radius `r_atk`.
    #[inline]
    pub fn spread(&self, k: u32, speed: f64, r_atk: f64) -> f64 {
        let age = f64::from(k.saturating_sub(self.seen));
        let rate = if self.vel == DVec2::ZERO {
            1.0
        } else {
            KNOWN_VELOCITY_SPREAD
        };
        r_atk + rate * speed * age
    }

    /// Believed: detected on two steps, or at least [`CONFIRMED`] likely real.
    pub fn confirmed(&self) -> bool {
        self.hits >= 2 || self.real >= CONFIRMED
    }

    /// A detection at `pos` at step `k` associated with this contact: position, velocity (from
    /// the last detection when it is recent) and the count of hits.
    pub fn hit(&mut self, pos: DVec2, k: u32) {
        if k == self.seen {
            self.pos = pos;
            return;
        }
        let dt = k - self.seen;
        if dt <= VELOCITY_WINDOW {
            let v = (pos - self.pos) / f64::from(dt);
            // A running estimate: the newest displacement weighs half.
            self.vel = if self.vel == DVec2::ZERO {
                v
            } else {
                (self.vel + v) * 0.5
            };
        } else {
            self.vel = DVec2::ZERO;
        }
        self.pos = pos;
        self.seen = k;
        self.hits += 1;
    }
}

/// The probability that a new detection is real: pd P / (pd P + kappa / A), with `p_map` the
/// map's expected number of targets in the detection's cell before the look (floored at
/// [`BIRTH`] per map of `cells` cells), `kappa` the assumed false alarms per UAV-step and
/// `disc` the disc's cells.
pub fn new_contact_weight(pd: f64, p_map: f64, kappa: f64, disc: f64, cells: f64) -> f64 {
    if kappa <= 0.0 {
        return 1.0;
    }
    let lambda = pd * p_map.max(BIRTH / cells);
    lambda / (lambda + kappa / disc)
}

/// Bayes' rule for a detection inside a contact's gate of `gate` cells.
pub fn after_hit(r: f64, pd: f64, kappa: f64, gate: f64, disc: f64) -> f64 {
    let false_in_gate = (kappa * gate / disc).min(1.0);
    let num = r * pd;
    let den = num + (1.0 - r) * false_in_gate;
    if den > 0.0 { num / den } else { r }
}

/// Bayes' rule for a look with probability of detection `pd` that detected nothing.
pub fn after_miss(r: f64, pd: f64) -> f64 {
    let den = 1.0 - r * pd;
    if den > 0.0 { r * (1.0 - pd) / den } else { 0.0 }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bayes_for_hits_and_misses_by_hand() {
        // r = 0.6, pd = 0.5: P(miss | real) = 0.5, P(miss | false) = 1;
        // posterior = 0.6 * 0.5 / (0.6 * 0.5 + 0.4) = 0.3 / 0.7.
        assert!((after_miss(0.6, 0.5) - 0.3 / 0.7).abs() < 1e-15);
        // A certain contact stays certain; a look that cannot detect changes nothing.
        assert_eq!(after_miss(1.0, 0.5), 1.0);
        assert_eq!(after_miss(0.6, 0.0), 0.6);
        // kappa 0.02 a UAV-step over a 7,845-cell disc, a gate of 100 cells:
        // P(false in gate) = 0.02 * 100 / 7845; r = 0.5, pd 0.8:
        let f = 0.02 * 100.0 / 7845.0;
        let want = 0.5 * 0.8 / (0.5 * 0.8 + 0.5 * f);
        assert!((after_hit(0.5, 0.8, 0.02, 100.0, 7845.0) - want).abs() < 1e-15);
        // New contact: P = 1e-4 in the cell, pd 0.8, the same kappa:
        // 0.8e-4 / (0.8e-4 + 0.02 / 7845).
        let want = 0.8e-4 / (0.8e-4 + 0.02 / 7845.0);
        let got = new_contact_weight(0.8, 1e-4, 0.02, 7845.0, 1e6);
        assert!((got - want).abs() < 1e-15);
        // Far from every band the map's P is floored at one target per map.
        let floor = new_contact_weight(0.8, 1e-60, 0.02, 7845.0, 1e6);
        let want = 0.8e-6 / (0.8e-6 + 0.02 / 7845.0);
        assert!((floor - want).abs() < 1e-15);
        assert_eq!(new_contact_weight(0.8, 1e-60, 0.0, 7845.0, 1e6), 1.0);
    }

    #[test]
    fn a_contact_estimates_its_velocity_and_predicts_with_it() {
        let mut c = Contact::new(0, DVec2::new(10.0, 10.0), 100, 1.0, None);
        assert_eq!(c.predicted(150), DVec2::new(10.0, 10.0));
        c.hit(DVec2::new(15.0, 10.0), 110);
        assert_eq!(c.vel, DVec2::new(0.5, 0.0));
        assert_eq!(c.predicted(120), DVec2::new(20.0, 10.0));
        assert_eq!(c.hits, 2);
        assert!(c.confirmed());
        // Its spread grows more slowly once the velocity is known.
        let unknown = Contact::new(1, DVec2::ZERO, 100, 1.0, None);
        assert!(c.spread(130, 0.7, 5.0) < unknown.spread(130, 0.7, 5.0));
        assert_eq!(unknown.spread(130, 0.7, 5.0), 5.0 + 0.7 * 30.0);
    }
}
