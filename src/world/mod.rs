//! The world: airports, obstacles and target orbits (MODEL.md section 1), as plain data and as
//! ECS components.

mod generate;
pub mod motion;
mod orbit;
pub mod sightings;

pub use generate::{GenerateError, build_world};
pub use motion::{Motion, MotionArea};
pub use orbit::Orbit;

use bevy_ecs::prelude::Component;
use glam::DVec2;
use serde::{Deserialize, Serialize};

/// A circular no-fly zone.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Component)]
pub struct Obstacle {
    /// (C_Ox, C_Oy), cells.
    pub centre: DVec2,
    /// R_O, cells.
    pub radius: f64,
}

impl Obstacle {
    /// Distance from `p` to the boundary (negative inside).
    #[inline]
    pub fn boundary_distance(&self, p: DVec2) -> f64 {
        p.distance(self.centre) - self.radius
    }

    /// Whether `p` is certainly more than `reach` from the boundary: a bounding-box test, true
    /// only when `p` is outside the box a cell wider than radius + reach, so that
    /// [`Self::boundary_distance`] (at least the box's half side minus the radius) exceeds
    /// `reach` by far more than its rounding. Lets a loop skip the square root of an obstacle
    /// that cannot matter; false for a NaN, so such a distance is still computed.
    #[inline]
    pub fn certainly_beyond(&self, p: DVec2, reach: f64) -> bool {
        let d = (p - self.centre).abs();
        d.x.max(d.y) > self.radius + reach + 1.0
    }
}

/// A return point.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Component)]
pub struct Airport {
    /// Index in the scenario's airport list.
    pub index: usize,
    /// Position, cells.
    pub pos: DVec2,
}

/// The cell and heading each of `uav_count` UAVs takes off with: UAV i from airport
/// i mod N_airports, in the airport's cell, heading for the map's centre.
pub fn launch_states(world: &WorldSpec, uav_count: u32) -> Vec<(glam::IVec2, f64)> {
    let centre = DVec2::new(f64::from(world.width), f64::from(world.height)) / 2.0;
    let n = world.airports.len().max(1);
    (0..uav_count as usize)
        .filter_map(|i| world.airports.get(i % n))
        .map(|&pos| {
            let cell = glam::IVec2::new(
                (pos.x.floor() as i32).clamp(0, world.width as i32 - 1),
                (pos.y.floor() as i32).clamp(0, world.height as i32 - 1),
            );
            let to_centre = centre - pos;
            (cell, libm::atan2(to_centre.y, to_centre.x))
        })
        .collect()
}

/// A resolved world: what the generator produced or the file listed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct WorldSpec {
    /// Lx, cells.
    pub width: u32,
    /// Ly, cells.
    pub height: u32,
    /// Return points.
    pub airports: Vec<DVec2>,
    /// No-fly zones.
    pub obstacles: Vec<Obstacle>,
    /// Target orbits.
    pub targets: Vec<Orbit>,
}

impl WorldSpec {
    /// Smallest distance from `p` to any obstacle boundary (infinite with no obstacles).
    pub fn clearance(&self, p: DVec2) -> f64 {
        crate::planning::constraints::clearance(&self.obstacles, p)
    }
}
