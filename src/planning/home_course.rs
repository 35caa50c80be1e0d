//! The shortest flight home that keeps the turn limit (MODEL.md section 2, "the core's return
//! guard"): A* over the states (cell, heading) of a Returning UAV's viability kernel, from the
//! UAV's state to any cell it lands in, with the return field's distance as the heuristic.
//!
//! The geodesic return field G counts cells, not turns: a UAV heading away from home, or along a
//! wall, needs more than G to get there. The core uses this course when a Returning UAV's
//! resource comes within a margin of G, so that the last of its reserve is spent on the
//! shortest flight the turn limit allows.

use super::constraints::ANGLE_EPS;
use super::geodesic::NEIGHBOURS;
use super::moves::{angle_between, centre, move_angle, move_length};
use super::viable::ViableSet;
use glam::{DVec2, IVec2};
use std::cmp::Reverse;
use std::collections::{BinaryHeap, HashMap};

/// States expanded before the search gives up (the UAV then descends the return field).
pub const MAX_EXPANSIONS: usize = 20_000;

/// Cells of course searched: beyond it the course is scored by the return field's distance
/// (the turn limit's cost is a U-turn or a detour round a nearby margin, both shorter).
pub const HORIZON: f64 = 32.0;

/// Fixed-point scale of path lengths in the queue.
const SCALE: f64 = 1024.0;

/// A queued state: (f, g longest first, x, y, heading index, first move index).
type Entry = (u64, Reverse<u64>, i32, i32, u8, u8);

/// Where the UAV lands and how the course is scored.
pub struct HomeQuery<'a> {
    /// The kernel (its Returning states).
    pub viable: &'a ViableSet,
    /// The airports.
    pub airports: &'a [DVec2],
    /// Landing radius.
    pub land_radius: f64,
    /// phi_max.
    pub phi_max: f64,
    /// A lower bound of the distance home from a cell (the return field).
    pub distance: &'a dyn Fn(IVec2) -> f64,
}

/// The first move and the length of the shortest course home from `cell` heading `heading`
/// (any angle), or `None` when none is found within [`MAX_EXPANSIONS`]. Courses are searched
/// [`HORIZON`] cells out; a course that reaches it is scored by its length so far plus the
/// return field's distance from where it got to.
pub fn course_home(q: &HomeQuery, cell: IVec2, heading: f64) -> Option<(IVec2, f64)> {
    let lands = |c: IVec2| {
        let p = centre(c);
        q.airports.iter().any(|a| a.distance(p) <= q.land_radius)
    };
    let h = |c: IVec2| ((q.distance)(c) - q.land_radius).max(0.0);
    let key = |c: IVec2, d: usize| (c.x, c.y, d as u8);
    // (f, longest g first, x, y, heading, first move index): among states of equal f the one
    // farthest along goes first (on an open grid many courses tie, and this follows one of them
    // instead of widening over all), then the state, so the course is the same on every machine.
    let mut open: BinaryHeap<Reverse<Entry>> = BinaryHeap::new();
    let mut best: HashMap<(i32, i32, u8), u64, BuildStateHasher> = HashMap::default();
    let horizon = (HORIZON * SCALE) as u64;
    for (j, &d) in NEIGHBOURS.iter().enumerate() {
        if angle_between(move_angle(d), heading) > q.phi_max + ANGLE_EPS
            || !q.viable.allows(cell, d, true)
        {
            continue;
        }
        let c = cell + d;
        let g = (move_length(d) * SCALE) as u64;
        let f = g + (h(c) * SCALE) as u64;
        if best.get(&key(c, j)).is_none_or(|&b| g < b) {
            best.insert(key(c, j), g);
            open.push(Reverse((f, Reverse(g), c.x, c.y, j as u8, j as u8)));
        }
    }
    let mut expanded = 0;
    while let Some(Reverse((_, Reverse(g), x, y, hd, first))) = open.pop() {
        let c = IVec2::new(x, y);
        if best.get(&(x, y, hd)).is_some_and(|&b| b < g) {
            continue;
        }
        if lands(c) {
            return Some((NEIGHBOURS[first as usize], g as f64 / SCALE));
        }
        if g >= horizon {
            return Some((NEIGHBOURS[first as usize], g as f64 / SCALE + h(c)));
        }
        expanded += 1;
        if expanded > MAX_EXPANSIONS {
            return None;
        }
        let from = move_angle(NEIGHBOURS[hd as usize]);
        for (j, &d) in NEIGHBOURS.iter().enumerate() {
            if angle_between(move_angle(d), from) > q.phi_max + ANGLE_EPS
                || !q.viable.allows(c, d, true)
            {
                continue;
            }
            let n = c + d;
            let gn = g + (move_length(d) * SCALE) as u64;
            if best.get(&key(n, j)).is_none_or(|&b| gn < b) {
                best.insert(key(n, j), gn);
                let f = gn + (h(n) * SCALE) as u64;
                open.push(Reverse((f, Reverse(gn), n.x, n.y, j as u8, first)));
            }
        }
    }
    None
}

/// A multiplicative hash of a state key (the default SipHash was a third of the search).
#[derive(Default, Clone, Copy)]
struct StateHasher(u64);

impl std::hash::Hasher for StateHasher {
    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 = (self.0.rotate_left(5) ^ u64::from(b)).wrapping_mul(0x517c_c1b7_2722_0a95);
        }
    }
    fn write_i32(&mut self, i: i32) {
        self.0 = (self.0.rotate_left(5) ^ u64::from(i as u32)).wrapping_mul(0x517c_c1b7_2722_0a95);
    }
    fn write_u8(&mut self, i: u8) {
        self.0 = (self.0.rotate_left(5) ^ u64::from(i)).wrapping_mul(0x517c_c1b7_2722_0a95);
    }
    fn finish(&self) -> u64 {
        self.0
    }
}

type BuildStateHasher = std::hash::BuildHasherDefault<StateHasher>;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::WorldSpec;

    #[test]
    fn a_uav_heading_away_turns_and_lands_by_the_shortest_course() {
        let world = WorldSpec {
            width: 40,
            height: 40,
            airports: vec![DVec2::new(20.5, 20.5)],
            obstacles: Vec::new(),
            targets: Vec::new(),
        };
        let v = ViableSet::new(&world, 2.0, std::f64::consts::FRAC_PI_4, 1.5);
        let dist = |c: IVec2| centre(c).distance(DVec2::new(20.5, 20.5));
        let q = HomeQuery {
            viable: &v,
            airports: &world.airports,
            land_radius: 1.5,
            phi_max: std::f64::consts::FRAC_PI_4,
            distance: &dist,
        };
        // Heading +x, 5 cells left of the airport: straight on, 4 moves.
        let (d, len) = course_home(&q, IVec2::new(15, 20), 0.0).unwrap();
        assert_eq!(d, IVec2::new(1, 0));
        assert!((len - 4.0).abs() < 1e-2, "{len}");
        // Heading -x, 5 cells right of the airport... heading away from it, 5 cells left: it
        // must turn round, which costs more than the 4 cells straight back.
        let (_, len) = course_home(&q, IVec2::new(15, 20), std::f64::consts::PI).unwrap();
        assert!(len > 6.0, "{len}");
    }
}
