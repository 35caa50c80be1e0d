//! The Monte Carlo world generator of section 5.1 (Table 2), with MODEL.md's rejection rules.

use super::{Obstacle, Orbit, WorldSpec};
use crate::planning::geodesic::FreeMask;
use crate::planning::reach::connected_from;
use crate::scenario::{Params, Scenario, WorldSource};
use glam::DVec2;
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64Mcg;
use std::f64::consts::TAU;

/// Draws of one obstacle or target before the whole world is drawn again.
const ITEM_TRIES: u32 = 1000;
/// Points sampled around an orbit for the distance and connectivity checks.
const ORBIT_SAMPLES: usize = 256;

/// The generator could not satisfy its constraints.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error(
    "the world generator found no world satisfying its constraints in {tries} tries ({reason}); \
     use fewer or smaller obstacles or orbits, a larger map, or raise world.max_tries"
)]
pub struct GenerateError {
    /// Whole-world draws made.
    pub tries: u32,
    /// The constraint that failed last.
    pub reason: String,
}

/// Build the world of a scenario: the listed one, or a generated one from `seed`.
pub fn build_world(s: &Scenario, seed: u64) -> Result<WorldSpec, GenerateError> {
    let airports: Vec<DVec2> = crate::scenario::airport_points(s)
        .into_iter()
        .map(|(x, y)| DVec2::new(x, y))
        .collect();
    let base = WorldSpec {
        width: s.map.width,
        height: s.map.height,
        airports,
        obstacles: vec![],
        targets: vec![],
    };
    match &s.world {
        WorldSource::Explicit(e) => Ok(WorldSpec {
            obstacles: e
                .obstacles
                .iter()
                .map(|o| Obstacle {
                    centre: DVec2::new(o.centre.0, o.centre.1),
                    radius: o.radius,
                })
                .collect(),
            targets: e
                .targets
                .iter()
                .map(|t| {
                    Orbit::with_speed(
                        DVec2::new(t.centre.0, t.centre.1),
                        t.radius.0,
                        t.radius.1,
                        t.speed,
                        t.phase,
                        t.clockwise,
                    )
                })
                .collect(),
            ..base
        }),
        WorldSource::Generated(g) => {
            let params = Params::from_scenario(s);
            let mut rng = Pcg64Mcg::seed_from_u64(crate::seeds::generator_seed(seed));
            let mut reason = String::from("no draw made");
            for _ in 0..g.max_tries {
                match draw(&base, g, &params, &mut rng) {
                    Ok(w) => return Ok(w),
                    Err(r) => reason = r,
                }
            }
            Err(GenerateError {
                tries: g.max_tries,
                reason,
            })
        }
    }
}

fn draw(
    base: &WorldSpec,
    g: &crate::scenario::GeneratorSpec,
    p: &Params,
    rng: &mut Pcg64Mcg,
) -> Result<WorldSpec, String> {
    let (w, h) = (f64::from(base.width), f64::from(base.height));
    let mut world = base.clone();
    for i in 0..g.obstacles {
        let ok = (0..ITEM_TRIES).find_map(|_| {
            let o = Obstacle {
                centre: DVec2::new(rng.random_range(0.0..w), rng.random_range(0.0..h)),
                radius: uniform(rng, g.obstacle_radius),
            };
            let clear = world
                .airports
                .iter()
                .all(|a| o.boundary_distance(*a) >= p.r_rep);
            clear.then_some(o)
        });
        world
            .obstacles
            .push(ok.ok_or(format!("obstacle {i} kept covering an airport"))?);
    }
    for i in 0..g.targets {
        let ok = (0..ITEM_TRIES).find_map(|_| {
            let rx = uniform(rng, g.target_radius);
            let ry = uniform(rng, g.target_radius);
            let speed = uniform(rng, g.target_speed);
            let phase = rng.random_range(0.0..TAU);
            let clockwise = rng.random_bool(0.5);
            if 2.0 * rx >= w || 2.0 * ry >= h {
                return None;
            }
            let centre = DVec2::new(rng.random_range(rx..w - rx), rng.random_range(ry..h - ry));
            let orbit = Orbit::with_speed(centre, rx, ry, speed, phase, clockwise);
            let clear = orbit
                .samples(ORBIT_SAMPLES)
                .all(|q| world.clearance(q) >= p.r_safe);
            clear.then_some(orbit)
        });
        world.targets.push(ok.ok_or(format!(
            "target {i} kept crossing an obstacle's R_safe margin"
        ))?);
    }
    if p.switches.connected_check {
        let free = FreeMask::new(&world, p.r_safe);
        let reached = connected_from(&free, &world.airports[..1]);
        let cell = |q: DVec2| free.index_of(q);
        for (j, a) in world.airports.iter().enumerate() {
            if !cell(*a).is_some_and(|c| reached.contains(c)) {
                return Err(format!("airport {j} is sealed off by obstacles"));
            }
        }
        for (i, t) in world.targets.iter().enumerate() {
            let sealed = t
                .samples(ORBIT_SAMPLES)
                .filter_map(cell)
                .any(|c| free.is_free(c) && !reached.contains(c));
            if sealed {
                return Err(format!(
                    "target {i}'s orbit is sealed off from the airports"
                ));
            }
        }
    }
    Ok(world)
}

fn uniform(rng: &mut Pcg64Mcg, (lo, hi): (f64, f64)) -> f64 {
    if hi > lo {
        rng.random_range(lo..hi)
    } else {
        lo
    }
}
