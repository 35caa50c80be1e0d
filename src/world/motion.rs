//! How a target moves: its [`MotionModel`] and the state it needs, as a component of the
//! target's entity. The paper's orbit (eq. 1) is a closed form of time; the other models step
//! once per mission step from their own random stream (seeded from the world's seed and the
//! target's index, so the same world moves the same way whatever else runs).
//!
//! Every model but the orbit keeps its target inside the map and at least R_safe from every
//! obstacle boundary (where a UAV may fly, so that a target can always be captured): a step that
//! would break this is turned, by up to 150 degrees either way, to the first direction that does
//! not, or not taken.

use super::{Obstacle, Orbit};
use crate::scenario::MotionModel;
use bevy_ecs::prelude::Component;
use glam::DVec2;
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64Mcg;

/// Draws of a waypoint before the target keeps its current one.
const WAYPOINT_TRIES: u32 = 32;
/// A random-waypoint target that makes no progress for this many steps draws a new waypoint.
const STUCK_STEPS: u32 = 20;

/// What the models need of the world.
#[derive(Debug, Clone, Copy)]
pub struct MotionArea<'a> {
    /// Lx.
    pub width: f64,
    /// Ly.
    pub height: f64,
    /// The no-fly zones.
    pub obstacles: &'a [Obstacle],
    /// Distance kept from obstacle boundaries (R_safe), cells.
    pub margin: f64,
}

impl MotionArea<'_> {
    /// Whether a target may stand at `q`: inside the map, `margin` from every obstacle boundary.
    pub fn allows(&self, q: DVec2) -> bool {
        q.x >= 0.5
            && q.y >= 0.5
            && q.x <= self.width - 0.5
            && q.y <= self.height - 0.5
            && self.obstacles.iter().all(|o| {
                o.certainly_beyond(q, self.margin) || o.boundary_distance(q) >= self.margin
            })
    }

    /// From `pos`, the displacement `want` or, when it is not allowed, `want` turned by 30, 60,
    /// ... 150 degrees (left first); `pos` itself when none is allowed.
    pub fn constrained(&self, pos: DVec2, want: DVec2) -> DVec2 {
        if want == DVec2::ZERO {
            return pos;
        }
        for k in 0..=5 {
            for sign in [1.0, -1.0] {
                if k == 0 && sign < 0.0 {
                    continue;
                }
                let a = sign * f64::from(k) * std::f64::consts::PI / 6.0;
                let (s, c) = (libm::sin(a), libm::cos(a));
                let turned = DVec2::new(c * want.x - s * want.y, s * want.x + c * want.y);
                if self.allows(pos + turned) {
                    return pos + turned;
                }
            }
        }
        pos
    }
}

/// The state of a target's motion beyond its orbit.
#[derive(Debug, Clone)]
enum State {
    /// Eq. (1): position = orbit position at t.
    Orbit,
    /// Towards `goal`, then `pause` steps there.
    Waypoint {
        goal: DVec2,
        pause: u32,
        stuck: u32,
        best: f64,
    },
    /// Constant velocity, plus noise each step.
    Drift { vel: DVec2, noise: f64 },
    /// On the orbit shifted by `offset`.
    Evasive { offset: DVec2 },
}

/// A target's motion model and its state: a component of each target's entity.
#[derive(Debug, Clone, Component)]
pub struct Motion {
    /// The model.
    pub model: MotionModel,
    state: State,
    rng: Pcg64Mcg,
    /// The target's speed V_T (its orbit's nominal speed), cells/step.
    speed: f64,
    /// The displacement of the last step (the velocity a sighting reports).
    last_step: DVec2,
}

impl Motion {
    /// Target `index`'s motion, of the world with seed `world_seed`, for a target whose orbit
    /// (drawn by the generator or listed) is `orbit`, starting at time `t0` at `orbit`'s position
    /// then. Returns the motion and that position.
    pub fn new(
        model: MotionModel,
        orbit: &Orbit,
        world_seed: u64,
        index: usize,
        t0: f64,
        area: &MotionArea,
    ) -> (Self, DVec2) {
        let mut rng =
            Pcg64Mcg::seed_from_u64(crate::seeds::stream_seed(world_seed, b"MOTN", index as u64));
        let start = orbit.position(t0);
        let speed = orbit.omega.abs() * (orbit.rx + orbit.ry) / 2.0;
        let state = match model {
            MotionModel::Orbit => State::Orbit,
            MotionModel::RandomWaypoint { region, .. } => State::Waypoint {
                goal: draw_waypoint(&mut rng, orbit.centre, region, area).unwrap_or(start),
                pause: 0,
                stuck: 0,
                best: f64::INFINITY,
            },
            MotionModel::Drift {
                speed: (lo, hi),
                noise,
            } => {
                let v = if hi > lo {
                    rng.random_range(lo..hi)
                } else {
                    lo
                };
                let a = rng.random_range(0.0..std::f64::consts::TAU);
                State::Drift {
                    vel: DVec2::new(libm::cos(a), libm::sin(a)) * v,
                    noise,
                }
            }
            MotionModel::Evasive { .. } => State::Evasive {
                offset: DVec2::ZERO,
            },
        };
        let last_step = match &state {
            State::Orbit | State::Evasive { .. } => orbit.velocity(t0),
            State::Waypoint { goal, .. } => (*goal - start).normalize_or_zero() * speed,
            State::Drift { vel, .. } => *vel,
        };
        let motion = Self {
            model,
            state,
            rng,
            speed,
            last_step,
        };
        (motion, start)
    }

    /// Whether the position is eq. (1)'s closed form of time (the paper's orbit).
    pub fn is_orbit(&self) -> bool {
        matches!(self.state, State::Orbit)
    }

    /// The displacement of the last step, cells/step.
    pub fn last_velocity(&self) -> DVec2 {
        self.last_step
    }

    /// The position at time `t` (one step after `pos`), given the flying UAVs' positions
    /// `uavs` (read by the evasive model only).
    pub fn advance(
        &mut self,
        orbit: &Orbit,
        pos: DVec2,
        t: f64,
        area: &MotionArea,
        uavs: &[DVec2],
    ) -> DVec2 {
        let next = match &mut self.state {
            State::Orbit => orbit.position(t),
            State::Waypoint {
                goal,
                pause,
                stuck,
                best,
            } => {
                let MotionModel::RandomWaypoint { region, pause: p } = self.model else {
                    unreachable!("a waypoint state comes from the random-waypoint model")
                };
                let to_goal = *goal - pos;
                let dist = to_goal.length();
                if *pause > 0 {
                    *pause -= 1;
                    pos
                } else if dist <= self.speed {
                    *pause = p;
                    let reached = area.constrained(pos, to_goal);
                    *goal =
                        draw_waypoint(&mut self.rng, orbit.centre, region, area).unwrap_or(reached);
                    (*stuck, *best) = (0, f64::INFINITY);
                    reached
                } else {
                    let next = area.constrained(pos, to_goal / dist * self.speed);
                    let left = goal.distance(next);
                    if left + 1e-9 < *best {
                        (*best, *stuck) = (left, 0);
                    } else {
                        *stuck += 1;
                    }
                    if *stuck >= STUCK_STEPS {
                        *goal =
                            draw_waypoint(&mut self.rng, orbit.centre, region, area).unwrap_or(pos);
                        (*stuck, *best) = (0, f64::INFINITY);
                    }
                    next
                }
            }
            State::Drift { vel, noise } => {
                let n = DVec2::new(
                    crate::seeds::normal(&mut self.rng),
                    crate::seeds::normal(&mut self.rng),
                ) * *noise;
                let mut want = *vel + n;
                // Reflect at the map's edges.
                let q = pos + want;
                if q.x < 0.5 || q.x > area.width - 0.5 {
                    vel.x = -vel.x;
                    want.x = -want.x;
                }
                if q.y < 0.5 || q.y > area.height - 0.5 {
                    vel.y = -vel.y;
                    want.y = -want.y;
                }
                area.constrained(pos, want)
            }
            State::Evasive { offset } => {
                let MotionModel::Evasive { radius, speed } = self.model else {
                    unreachable!("an evasive state comes from the evasive model")
                };
                let nearest = uavs
                    .iter()
                    .copied()
                    .filter(|u| u.distance(pos) <= radius)
                    .min_by(|a, b| a.distance(pos).total_cmp(&b.distance(pos)));
                let next = match nearest {
                    Some(u) => {
                        let away = (pos - u).normalize_or(DVec2::X);
                        area.constrained(pos, away * speed)
                    }
                    None => {
                        let want = orbit.position(t) + *offset - pos;
                        let len = want.length();
                        let cap = speed.max(self.speed) * 1.5;
                        let want = if len > cap { want / len * cap } else { want };
                        area.constrained(pos, want)
                    }
                };
                *offset = next - orbit.position(t);
                next
            }
        };
        self.last_step = next - pos;
        next
    }
}

/// A point uniform in the square of half side `region` round `centre`, clipped to the map,
/// where a target may stand; `None` after [`WAYPOINT_TRIES`] draws.
fn draw_waypoint(
    rng: &mut Pcg64Mcg,
    centre: DVec2,
    region: f64,
    area: &MotionArea,
) -> Option<DVec2> {
    let (x0, x1) = (
        (centre.x - region).max(0.5),
        (centre.x + region).min(area.width - 0.5),
    );
    let (y0, y1) = (
        (centre.y - region).max(0.5),
        (centre.y + region).min(area.height - 0.5),
    );
    if x1 <= x0 || y1 <= y0 {
        return None;
    }
    (0..WAYPOINT_TRIES).find_map(|_| {
        let q = DVec2::new(rng.random_range(x0..x1), rng.random_range(y0..y1));
        area.allows(q).then_some(q)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn area(obstacles: &[Obstacle]) -> MotionArea<'_> {
        MotionArea {
            width: 200.0,
            height: 200.0,
            obstacles,
            margin: 4.0,
        }
    }

    fn orbit() -> Orbit {
        Orbit::with_speed(DVec2::new(100.0, 100.0), 30.0, 20.0, 0.5, 0.3, false)
    }

    #[test]
    fn the_orbit_model_is_eq_1() {
        let o = orbit();
        let a = area(&[]);
        let (mut m, p0) = Motion::new(MotionModel::Orbit, &o, 5, 0, 0.0, &a);
        assert_eq!(p0, o.position(0.0));
        let mut pos = p0;
        for k in 1..50 {
            pos = m.advance(&o, pos, f64::from(k), &a, &[]);
            assert_eq!(pos, o.position(f64::from(k)));
        }
    }

    #[test]
    fn movers_keep_out_of_obstacles_and_in_the_map_and_are_deterministic() {
        let obstacles = [Obstacle {
            centre: DVec2::new(120.0, 100.0),
            radius: 15.0,
        }];
        let a = area(&obstacles);
        let o = orbit();
        for model in [
            MotionModel::RandomWaypoint {
                region: 80.0,
                pause: 3,
            },
            MotionModel::Drift {
                speed: (0.3, 0.6),
                noise: 0.2,
            },
            MotionModel::Evasive {
                radius: 30.0,
                speed: 0.8,
            },
        ] {
            let run = || {
                let (mut m, mut pos) = Motion::new(model, &o, 9, 3, -100.0, &a);
                let mut path = vec![pos];
                for k in -99..400 {
                    // A UAV sweeping across the target's orbit, for the evasive one.
                    let uav = DVec2::new(40.0 + f64::from(k + 99) * 0.4, 100.0);
                    pos = m.advance(&o, pos, f64::from(k), &a, &[uav]);
                    path.push(pos);
                }
                path
            };
            let path = run();
            assert_eq!(path, run(), "{}: same seed, same path", model.name());
            for (i, q) in path.iter().enumerate().skip(1) {
                assert!(a.allows(*q) || *q == path[i - 1], "{}: {q}", model.name());
                assert!(obstacles[0].boundary_distance(*q) >= 4.0 - 1e-9);
            }
            let moved = path.first().unwrap().distance(*path.last().unwrap());
            assert!(moved > 1.0, "{} does move", model.name());
        }
    }

    #[test]
    fn an_evasive_target_runs_from_a_near_uav() {
        let a = area(&[]);
        let o = orbit();
        let model = MotionModel::Evasive {
            radius: 30.0,
            speed: 0.9,
        };
        let (mut m, pos) = Motion::new(model, &o, 1, 0, 0.0, &a);
        let uav = pos + DVec2::new(-10.0, 0.0);
        let next = m.advance(&o, pos, 1.0, &a, &[uav]);
        assert!((next - pos - DVec2::new(0.9, 0.0)).length() < 1e-9);
        // With no UAV near it goes back to its (now shifted) orbit's motion.
        let far = DVec2::new(-500.0, -500.0);
        let after = m.advance(&o, next, 2.0, &a, &[far]);
        let shift = next - o.position(1.0);
        assert!((after - (o.position(2.0) + shift)).length() < 1e-9);
    }
}
