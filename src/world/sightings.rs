//! What the swarm sees before the mission (MODEL.md section 4) and where every target then is:
//! each target's motion run from its first sighting to t = 0, and its sightings with the
//! scenario's prior quality (`prior.position_noise`, `prior.heading_noise`, `prior.age`,
//! `prior.unsighted`).
//!
//! With the paper's defaults (orbits, no noise, age 0, every target sighted) the sightings are
//! bit for bit [`crate::maps::probability::observations`]'s.

use super::WorldSpec;
use super::motion::{Motion, MotionArea};
use crate::methods::Observation;
use crate::scenario::Params;
use glam::DVec2;
use rand::SeedableRng;
use rand_pcg::Pcg64Mcg;

/// The targets before the mission: their sightings, and their motion and position at t = 0.
#[derive(Debug, Clone)]
pub struct Prehistory {
    /// Target i's sightings, oldest first (empty for a target never sighted).
    pub sightings: Vec<Vec<Observation>>,
    /// Target i's motion as of t = 0.
    pub motions: Vec<Motion>,
    /// Target i's position at t = 0.
    pub start: Vec<DVec2>,
}

/// The area targets move in.
pub fn motion_area<'a>(world: &'a WorldSpec, p: &Params) -> MotionArea<'a> {
    MotionArea {
        width: f64::from(world.width),
        height: f64::from(world.height),
        obstacles: &world.obstacles,
        margin: p.r_safe,
    }
}

/// The times of the `n_scan` sightings, oldest first: t_j = -(N_scan - 1 - j) tau_scan - age.
pub fn sighting_times(p: &Params) -> Vec<f64> {
    (0..p.n_scan)
        .map(|j| -f64::from(p.n_scan - 1 - j) * p.tau_scan - p.prior_age)
        .collect()
}

/// Which targets were never sighted: round(unsighted N_T) of them, those with the smallest
/// draws of a stream of the world's seed.
pub fn unsighted_targets(n: usize, p: &Params, world_seed: u64) -> Vec<bool> {
    let count = (p.unsighted * n as f64).round() as usize;
    let mut order: Vec<(f64, usize)> = (0..n)
        .map(|i| {
            let u = crate::seeds::keyed_unit(world_seed, b"UNSG", i as u64, 0, 0);
            (u, i)
        })
        .collect();
    order.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    let mut out = vec![false; n];
    for &(_, i) in order.iter().take(count) {
        out[i] = true;
    }
    out
}

/// Run every target from its first sighting to t = 0 and take its sightings.
pub fn prehistory(world: &WorldSpec, p: &Params, world_seed: u64) -> Prehistory {
    let area = motion_area(world, p);
    let times = sighting_times(p);
    let unsighted = unsighted_targets(world.targets.len(), p, world_seed);
    let first = times.first().copied().unwrap_or(0.0).min(0.0);
    let mut out = Prehistory {
        sightings: Vec::with_capacity(world.targets.len()),
        motions: Vec::with_capacity(world.targets.len()),
        start: Vec::with_capacity(world.targets.len()),
    };
    for (i, orbit) in world.targets.iter().enumerate() {
        let model = p.motion_of(i);
        let mut seen: Vec<(DVec2, DVec2, f64)> = Vec::with_capacity(times.len());
        let (motion, start) = if model == crate::scenario::MotionModel::Orbit {
            for &t in &times {
                seen.push((orbit.position(t), orbit.velocity(t), t));
            }
            let (m, _) = Motion::new(model, orbit, world_seed, i, 0.0, &area);
            (m, orbit.position(0.0))
        } else {
            // Step from the first sighting's step to 0, taking each sighting at its step.
            let t0 = first.floor();
            let (mut m, mut pos) = Motion::new(model, orbit, world_seed, i, t0, &area);
            let mut next = 0;
            let mut t = t0;
            while next < times.len() && times[next].round() <= t {
                seen.push((pos, m.last_velocity(), times[next]));
                next += 1;
            }
            while t < 0.0 {
                t += 1.0;
                pos = m.advance(orbit, pos, t, &area, &[]);
                while next < times.len() && times[next].round() <= t {
                    seen.push((pos, m.last_velocity(), times[next]));
                    next += 1;
                }
            }
            (m, pos)
        };
        let sightings = if unsighted[i] {
            Vec::new()
        } else {
            let mut rng =
                Pcg64Mcg::seed_from_u64(crate::seeds::stream_seed(world_seed, b"SGHT", i as u64));
            seen.iter()
                .map(|&(pos, v, t)| {
                    let mut o = Observation {
                        pos,
                        speed: v.length(),
                        heading: libm::atan2(v.y, v.x),
                        t,
                    };
                    if p.position_noise > 0.0 {
                        o.pos += DVec2::new(
                            crate::seeds::normal(&mut rng),
                            crate::seeds::normal(&mut rng),
                        ) * p.position_noise;
                    }
                    if p.heading_noise > 0.0 {
                        o.heading = (o.heading
                            + crate::seeds::normal(&mut rng) * p.heading_noise
                            + std::f64::consts::PI)
                            .rem_euclid(std::f64::consts::TAU)
                            - std::f64::consts::PI;
                    }
                    o
                })
                .collect()
        };
        out.sightings.push(sightings);
        out.motions.push(motion);
        out.start.push(start);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::{MotionModel, Scenario};

    fn paper() -> (Scenario, crate::world::WorldSpec) {
        let s = Scenario::builtin("paper").unwrap();
        let w = crate::world::build_world(&s, 7).unwrap();
        (s, w)
    }

    #[test]
    fn the_papers_defaults_give_the_papers_sightings_bit_for_bit() {
        let (s, w) = paper();
        let p = Params::from_scenario(&s);
        let h = prehistory(&w, &p, 7);
        assert_eq!(h.sightings, crate::maps::probability::observations(&w, &p));
        for (t, q) in w.targets.iter().zip(&h.start) {
            assert_eq!(*q, t.position(0.0));
        }
    }

    #[test]
    fn noise_age_and_unsighted_targets_are_as_asked() {
        let (mut s, w) = paper();
        s.prior.age = 300.0;
        s.prior.unsighted = 0.3;
        s.prior.position_noise = 5.0;
        let p = Params::from_scenario(&s);
        let h = prehistory(&w, &p, 7);
        let empty = h.sightings.iter().filter(|v| v.is_empty()).count();
        assert_eq!(empty, 3);
        let clean = crate::maps::probability::observations(&w, &p);
        let mut errors = Vec::new();
        for (i, obs) in h.sightings.iter().enumerate() {
            for (j, o) in obs.iter().enumerate() {
                assert_eq!(o.t, -f64::from(3 - j as u32) * 120.0 - 300.0);
                let truth = w.targets[i].position(o.t);
                errors.push(o.pos.distance(truth));
                // The noise is added to the truth at the sighting's time, not at t = 0 - age.
                assert_ne!(o.pos, clean[i][j].pos);
            }
        }
        let rms = (errors.iter().map(|e| e * e).sum::<f64>() / errors.len() as f64).sqrt();
        // Two axes of sigma 5: the RMS distance is about 5 sqrt 2 = 7.1.
        assert!((4.0..10.0).contains(&rms), "rms {rms}");
        assert_eq!(h.sightings, prehistory(&w, &p, 7).sightings);
        assert_ne!(
            unsighted_targets(10, &p, 7),
            unsighted_targets(10, &p, 8),
            "another world, other targets unsighted"
        );
    }

    #[test]
    fn other_motions_are_sighted_on_their_own_paths() {
        let (mut s, w) = paper();
        s.motion = vec![MotionModel::Drift {
            speed: (0.2, 0.3),
            noise: 0.0,
        }];
        let p = Params::from_scenario(&s);
        let h = prehistory(&w, &p, 7);
        for (obs, start) in h.sightings.iter().zip(&h.start) {
            // No noise: a straight line at 0.2-0.3 cells a step, unless an obstacle or edge
            // turned it; the last sighting is where the target starts.
            let last = obs.last().unwrap();
            assert_eq!(last.pos, *start);
            assert!((0.0..=0.3 + 1e-9).contains(&last.speed), "{}", last.speed);
            let span = obs[0].pos.distance(last.pos);
            assert!(span <= 0.3 * 360.0 + 1e-6, "{span}");
        }
    }
}
