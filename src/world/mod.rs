//! The world: airports, obstacles and target orbits (MODEL.md section 1), as plain data and as
//! ECS components.

mod generate;
mod orbit;

pub use generate::{GenerateError, build_world};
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
}

/// A return point.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Component)]
pub struct Airport {
    /// Index in the scenario's airport list.
    pub index: usize,
    /// Position, cells.
    pub pos: DVec2,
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
        self.obstacles
            .iter()
            .map(|o| o.boundary_distance(p))
            .fold(f64::INFINITY, f64::min)
    }
}
