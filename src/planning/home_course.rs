//! The shortest flight home that keeps the turn limit (MODEL.md section 2, "the core's return
//! guard"): A* over the states (cell, heading) of a Returning UAV's viability kernel, from the
//! UAV's state to any cell it lands in, with the return field's distance as the heuristic.
//!
//! The geodesic return field G counts cells, not turns: a UAV heading away from home, or along a
//! wall, or into a corridor too narrow to turn in, needs more than G to get there. The core's
//! reserve rule ([`crate::systems::reserve`]) measures this course whenever a UAV's resource
//! comes within a window of G: no move may leave a UAV less resource than the course home from
//! where it gets to, and a UAV short of it flies the course.
//!
//! The search is exact (no horizon): with G as the heuristic (a lower bound of every course) the
//! first landing state popped ends a shortest course. Lengths are summed in fixed point rounded
//! up, so a course's length is never under-counted.

use super::constraints::ANGLE_EPS;
use super::geodesic::NEIGHBOURS;
use super::moves::{angle_between, move_angle};
use super::viable::ViableSet;
use glam::{DVec2, IVec2};
use std::cmp::Reverse;
use std::collections::{BinaryHeap, HashMap};

/// States expanded before the search gives up: the course is then taken as unknown, and the
/// reserve rule treats the state as one it cannot come home from.
pub const MAX_EXPANSIONS: usize = 200_000;

/// Fixed-point scale of path lengths in the queue: the return field's own (an orthogonal move
/// 1000, a diagonal one 1414), so that on open ground every state of a shortest course has the
/// same f and the search follows one course instead of widening.
const SCALE: f64 = 1000.0;

/// A move's length in fixed point.
#[inline]
fn fixed_len(d: IVec2) -> u64 {
    if d.x != 0 && d.y != 0 { 1414 } else { 1000 }
}

/// A fixed-point length as cells, rounded up: 1414 stands for sqrt 2 * 1000 = 1414.21.
#[inline]
fn cells(g: u64) -> f64 {
    g as f64 / SCALE * (std::f64::consts::SQRT_2 / 1.414)
}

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
/// (any angle) for a Returning UAV (at least one move: the UAV lands in the first cell within
/// the landing radius that it reaches), or `None` when there is none, or none is found within
/// [`MAX_EXPANSIONS`] states.
pub fn course_home(q: &HomeQuery, cell: IVec2, heading: f64) -> Option<(IVec2, f64)> {
    let lands = |c: IVec2| super::moves::landing_airport(q.airports, q.land_radius, c).is_some();
    let h = |c: IVec2| ((q.distance)(c) - q.land_radius).max(0.0);
    let key = |c: IVec2, d: usize| (c.x, c.y, d as u8);
    // (f, longest g first, x, y, heading, first move index): among states of equal f the one
    // farthest along goes first (on an open grid many courses tie, and this follows one of them
    // instead of widening over all), then the state, so the course is the same on every machine.
    let mut open: BinaryHeap<Reverse<Entry>> = BinaryHeap::new();
    let mut best: HashMap<(i32, i32, u8), u64, BuildStateHasher> = HashMap::default();
    for (j, &d) in NEIGHBOURS.iter().enumerate() {
        if angle_between(move_angle(d), heading) > q.phi_max + ANGLE_EPS
            || !q.viable.allows(cell, d, true)
        {
            continue;
        }
        let c = cell + d;
        let g = fixed_len(d);
        let f = g + (h(c) * SCALE).round() as u64;
        if best.get(&key(c, j)).is_none_or(|&b| g < b) {
            best.insert(key(c, j), g);
            open.push(Reverse((f, Reverse(g), c.x, c.y, j as u8, j as u8)));
        }
    }
    // A state in a cell the UAV lands in is not queued: the best course to one is kept, and
    // returned once nothing queued can beat it by more than the landing radius (the return
    // field's distance falls short by up to that much at the end of a course, so every state
    // of a shortest course has an f up to that below its length: waiting for the exact one
    // would expand every tie first).
    let slack = (q.land_radius * SCALE).ceil() as u64;
    let mut found: Option<(u64, u8)> = None;
    for e in std::mem::take(&mut open).into_vec() {
        let Reverse((_, Reverse(g), x, y, _, first)) = e;
        if lands(IVec2::new(x, y)) {
            if found.is_none_or(|(b, _)| g < b) {
                found = Some((g, first));
            }
        } else {
            open.push(e);
        }
    }
    let mut expanded = 0;
    while let Some(Reverse((f, Reverse(g), x, y, hd, first))) = open.pop() {
        if let Some((gb, fb)) = found
            && f + slack >= gb
        {
            return Some((NEIGHBOURS[fb as usize], cells(gb)));
        }
        let c = IVec2::new(x, y);
        if best.get(&(x, y, hd)).is_some_and(|&b| b < g) {
            continue;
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
            let gn = g + fixed_len(d);
            if lands(n) {
                if found.is_none_or(|(b, _)| gn < b) {
                    found = Some((gn, first));
                }
                continue;
            }
            if best.get(&key(n, j)).is_none_or(|&b| gn < b) {
                best.insert(key(n, j), gn);
                let f = gn + (h(n) * SCALE).round() as u64;
                open.push(Reverse((f, Reverse(gn), n.x, n.y, j as u8, first)));
            }
        }
    }
    found.map(|(g, first)| (NEIGHBOURS[first as usize], cells(g)))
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
    use crate::planning::moves::centre;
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
