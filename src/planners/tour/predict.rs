//! Where the tour expects its goals: each sighted target on its fitted orbit (eq. 1) or line, or
//! at the mean of its sightings; once detected, where it was seen, led by its velocity.

use super::orbit_fit::{FittedOrbit, LinearFit, fit, fit_linear};
use super::routing::Predict;
use crate::methods::Observation;
use crate::world::Orbit;
use glam::DVec2;

/// Points of an orbit's position table (interpolated between).
const TABLE: usize = 256;
/// A detected target this far from its prediction, cells, is flown to where it was seen rather
/// than along its prediction, and (if routed) makes the planner plan again. The value is the
/// first commit's (9c676a3), which does not record why 8.
pub(super) const SURPRISE: f64 = 8.0;
/// A contact associates with a target's prediction within this many of the fit's residuals
/// (and at least R_uav).
const GATE_RESIDUALS: f64 = 4.0;

/// How a target is predicted to move.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Model {
    /// On its fitted orbit.
    Orbit,
    /// Straight on at its fitted velocity.
    Linear,
    /// At the mean of its sightings (or at the origin without any).
    Still,
}

/// Where the planner expects a target: on its fitted orbit, on its fitted line, or at the mean
/// of its sightings.
#[derive(Debug, Clone)]
pub struct Prediction {
    /// The fitted orbit, if the sightings determine one.
    pub fit: Option<FittedOrbit>,
    /// The fitted straight-line motion, if the sightings determine one.
    pub line: Option<LinearFit>,
    /// The model used.
    pub model: Model,
    /// Whether the target was sighted at all (false under the `uniform` prior).
    pub sighted: bool,
    anchor: DVec2,
    /// Map size, to keep straight-line predictions on the map.
    bounds: DVec2,
    /// Positions at TABLE equal steps of phase (the orbit's shape), for fast evaluation.
    table: Vec<DVec2>,
}

impl Prediction {
    /// The better of the orbit and the line fitted to `sightings`, on a map of size `bounds`.
    pub(super) fn new(sightings: &[Observation], bounds: DVec2) -> Self {
        let fit = fit(sightings);
        let line = fit_linear(sightings);
        let model = match (fit, line) {
            (Some(f), Some(l)) if l.residual < f.residual => Model::Linear,
            (Some(_), _) => Model::Orbit,
            (None, Some(_)) => Model::Linear,
            (None, None) => Model::Still,
        };
        let anchor = match (model, fit, line) {
            (Model::Orbit, Some(f), _) => f.orbit.centre,
            (Model::Linear, _, Some(l)) => l.pos.clamp(DVec2::ZERO, bounds),
            _ if sightings.is_empty() => DVec2::ZERO,
            _ => sightings.iter().map(|o| o.pos).sum::<DVec2>() / sightings.len() as f64,
        };
        let table = match (model, fit) {
            (Model::Orbit, Some(f)) => {
                let o = &f.orbit;
                (0..TABLE)
                    .map(|i| {
                        let a = std::f64::consts::TAU * i as f64 / TABLE as f64;
                        DVec2::new(o.rx * libm::cos(a), o.ry * libm::sin(a)) + o.centre
                    })
                    .collect()
            }
            _ => Vec::new(),
        };
        Self {
            fit,
            line,
            model,
            sighted: !sightings.is_empty(),
            anchor,
            bounds,
            table,
        }
    }

    fn orbit(&self) -> Option<&Orbit> {
        match self.model {
            Model::Orbit => self.fit.as_ref().map(|f| &f.orbit),
            _ => None,
        }
    }

    /// How far from the prediction a contact may be and still be this target, cells.
    pub(super) fn gate(&self, r_uav: f64) -> f64 {
        let residual = match self.model {
            Model::Orbit => self.fit.map_or(0.0, |f| f.residual),
            Model::Linear => self.line.map_or(0.0, |l| l.residual),
            Model::Still => 0.0,
        };
        (GATE_RESIDUALS * residual).max(r_uav)
    }
}

impl Predict for Prediction {
    fn at(&self, t: f64) -> DVec2 {
        if self.model == Model::Linear
            && let Some(l) = &self.line
        {
            return (l.pos + l.vel * t).clamp(DVec2::ZERO, self.bounds);
        }
        let Some(o) = self.orbit() else {
            return self.anchor;
        };
        let a = (o.phase + o.omega * t).rem_euclid(std::f64::consts::TAU);
        let x = a / std::f64::consts::TAU * TABLE as f64;
        let i = (x.floor() as usize) % TABLE;
        let f = x - x.floor();
        self.table[i].lerp(self.table[(i + 1) % TABLE], f)
    }

    fn anchor(&self) -> DVec2 {
        self.anchor
    }
}

/// A detection as the plan uses it: where, how fast, and at which step; after it, straight on.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Seen {
    pub pos: DVec2,
    pub vel: DVec2,
    pub step: f64,
}

impl Predict for Seen {
    fn at(&self, t: f64) -> DVec2 {
        self.pos + self.vel * (t - self.step).max(0.0)
    }
    fn anchor(&self) -> DVec2 {
        self.pos
    }
}

/// A target as the plan sees it: its prediction, or, once detected far from it, its detection.
#[derive(Debug, Clone)]
pub(super) struct Tracked<'a> {
    pub prediction: &'a Prediction,
    /// The contact taken for it, if any.
    pub seen: Option<Seen>,
}

impl Predict for Tracked<'_> {
    fn at(&self, t: f64) -> DVec2 {
        match self.seen {
            // The fitted orbit when it matches what is seen; else straight on from the last
            // shared position (a short horizon: a UAV is near).
            Some(s) if self.prediction.at(s.step).distance(s.pos) > SURPRISE => s.at(t),
            _ => self.prediction.at(t),
        }
    }
    fn anchor(&self) -> DVec2 {
        self.prediction.anchor
    }
}

/// A goal with its motion, for the routing: a sighted target, or a contact matching none.
#[derive(Debug, Clone)]
pub(super) enum Routed<'a> {
    Target(Tracked<'a>),
    Contact(Seen),
}

impl Predict for Routed<'_> {
    fn at(&self, t: f64) -> DVec2 {
        match self {
            Self::Target(k) => k.at(t),
            Self::Contact(s) => s.at(t),
        }
    }
    fn anchor(&self) -> DVec2 {
        match self {
            Self::Target(k) => k.anchor(),
            Self::Contact(s) => s.anchor(),
        }
    }
}

#[cfg(test)]
pub(super) mod tests {
    use super::*;

    /// Four noiseless sightings of `o`, 120 steps apart, the last at t = 0.
    pub fn sightings(o: &Orbit) -> Vec<Observation> {
        (0..4)
            .map(|j| {
                let t = -f64::from(3 - j) * 120.0;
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

    /// A circle of radius 40 round (100, 100) at 0.01 rad a step, on the x axis at step 40.
    pub fn circle() -> Orbit {
        Orbit {
            centre: DVec2::new(100.0, 100.0),
            rx: 40.0,
            ry: 40.0,
            omega: 0.01,
            phase: -0.4,
        }
    }

    #[test]
    fn a_prediction_from_an_orbits_sightings_follows_the_orbit() {
        let o = circle();
        let pred = Prediction::new(&sightings(&o), DVec2::splat(1000.0));
        assert_eq!(pred.model, Model::Orbit);
        assert_eq!(pred.anchor(), pred.fit.unwrap().orbit.centre);
        // The table's chords sag at most R (1 - cos(pi / TABLE)) = 0.003 cells.
        for t in [0.0, 40.0, 137.5, 1000.0] {
            let d = pred.at(t).distance(o.position(t));
            assert!(d < 4e-3, "t = {t}: {d}");
        }
    }

    #[test]
    fn a_target_seen_far_from_its_prediction_is_followed_from_where_it_was_seen() {
        let o = circle();
        let pred = Prediction::new(&sightings(&o), DVec2::splat(1000.0));
        let near = Seen {
            pos: o.position(50.0) + DVec2::new(SURPRISE - 1.0, 0.0),
            vel: DVec2::new(0.0, 1.0),
            step: 50.0,
        };
        let far = Seen {
            pos: o.position(50.0) + DVec2::new(SURPRISE + 1.0, 0.0),
            ..near
        };
        let tracked = |seen| Tracked {
            prediction: &pred,
            seen: Some(seen),
        };
        // Within SURPRISE of the orbit the orbit still predicts it ...
        assert!(tracked(near).at(60.0).distance(o.position(60.0)) < 4e-3);
        // ... beyond it, straight on from the detection: 10 steps at (0, 1).
        assert_eq!(tracked(far).at(60.0), far.pos + DVec2::new(0.0, 10.0));
        // Never behind the detection.
        assert_eq!(tracked(far).at(40.0), far.pos);
        // Detour estimates start from the orbit's centre either way.
        assert_eq!(tracked(far).anchor(), pred.anchor());
    }

    #[test]
    fn no_sighting_predicts_the_origin_and_one_predicts_where_it_was() {
        let none = Prediction::new(&[], DVec2::splat(100.0));
        assert!(!none.sighted && none.model == Model::Still);
        assert_eq!(none.at(30.0), DVec2::ZERO);
        let one = Observation {
            pos: DVec2::new(12.0, 34.0),
            speed: 0.5,
            heading: 0.0,
            t: 0.0,
        };
        let p = Prediction::new(&[one], DVec2::splat(100.0));
        assert_eq!(p.model, Model::Still);
        assert_eq!(p.at(500.0), one.pos);
    }
}
