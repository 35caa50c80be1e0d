//! Bail-out plans: how the core keeps every pair of UAVs R_safe apart for good, not just for the
//! next step (MODEL.md section 2, S_u; docs/MODEL-NOTES.md, "Separation for good").
//!
//! Checking S_u one step ahead is not enough for fixed-wing UAVs: two UAVs can be R_safe apart
//! now and yet unable to stay so, as when one flies along a map edge towards an airport another
//! circles, and every move the turn limit leaves it ends within R_safe of the other.
//!
//! A plan from a state (cell, heading) flies straight on for `straight` moves (0 to
//! [`MAX_STRAIGHT`]) and then turns 45 degrees every move the same way for good: an 8-move loop
//! inside a 4 x 4 box, flown for ever. A plan is valid when every cell it visits is on the map and
//! clear of every no-fly zone's margin (for a Returning UAV, up to the first cell it lands in:
//! the plan ends there). Every flying UAV holds a valid plan, and every two held plans keep
//! their UAVs R_safe apart at every future step. A move is allowed only when, from the state it
//! leads to, some valid plan keeps R_safe from every other UAV's held plan; the UAV then holds
//! it. The next move of a UAV's held plan is always allowed (the rest of the same plan is still
//! clear of every other), so no UAV is ever left with only moves that break S_u, whatever the
//! planners do.

use super::geodesic::NEIGHBOURS;
use super::viable::ViableSet;
use glam::IVec2;

/// The most straight moves a plan flies before it turns.
pub const MAX_STRAIGHT: u8 = 4;

/// Moves of a loop (45 degrees each).
const LOOP: usize = 8;

/// Steps over which two plans are compared: both are in their loops after `MAX_STRAIGHT + 1`
/// steps, and loops repeat every 8 moves.
pub const SPAN: usize = MAX_STRAIGHT as usize + 1 + LOOP + 1;

/// Cells (Chebyshev) a plan's cells can lie from its start: the straight part and a loop.
pub const PLAN_REACH: i32 = MAX_STRAIGHT as i32 + 3;

/// A bail-out plan (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Plan {
    /// The cell it starts from.
    pub cell: IVec2,
    /// The heading it starts with (an index of [`NEIGHBOURS`]).
    pub heading: u8,
    /// Straight moves before the turn.
    pub straight: u8,
    /// The turn: +1 counter-clockwise, -1 clockwise (45 degrees a move).
    pub turn: i8,
}

/// Where a plan's UAV is at steps 0..SPAN from its start (`None` once it has landed).
pub type Track = [Option<IVec2>; SPAN];

impl Plan {
    /// The heading index after move `k` (1-based) of the plan.
    #[inline]
    fn heading_at(&self, k: usize) -> usize {
        let s = self.straight as usize;
        let turns = k.saturating_sub(s) as i64 * i64::from(self.turn);
        (i64::from(self.heading) + turns).rem_euclid(8) as usize
    }

    /// The plan's first move.
    pub fn first_move(&self) -> IVec2 {
        NEIGHBOURS[self.heading_at(1)]
    }

    /// The same plan from the state its first move leads to.
    pub fn advanced(&self) -> Plan {
        let d = self.first_move();
        Plan {
            cell: self.cell + d,
            heading: self.heading_at(1) as u8,
            straight: self.straight.saturating_sub(1),
            turn: self.turn,
        }
    }

    /// The cells of the plan at steps `from..from + SPAN` from its start, ending (`None`) after
    /// the first cell where `lands` holds (step 1 or later).
    pub fn track(&self, from: usize, lands: &dyn Fn(IVec2) -> bool) -> Track {
        let mut out = [None; SPAN];
        let mut c = self.cell;
        let mut gone = false;
        for t in 0..from + SPAN {
            if t > 0 {
                c += NEIGHBOURS[self.heading_at(t)];
            }
            if t >= from {
                out[t - from] = (!gone).then_some(c);
            }
            if t > 0 && lands(c) {
                gone = true;
            }
        }
        out
    }

    /// Whether every cell the plan visits (up to the first it lands in) is on the map and clear
    /// of every zone's margin.
    pub fn fits(&self, viable: &ViableSet, lands: &dyn Fn(IVec2) -> bool) -> bool {
        let mut c = self.cell;
        // After the straight part and one loop the plan repeats itself.
        for k in 1..=self.straight as usize + LOOP {
            c += NEIGHBOURS[self.heading_at(k)];
            if !viable.is_free(c) {
                return false;
            }
            if lands(c) {
                return true;
            }
        }
        true
    }
}

/// Whether two tracks keep their UAVs at least `r_safe` apart at every step both fly.
pub fn apart(a: &Track, b: &Track, r_safe: f64) -> bool {
    a.iter().zip(b).all(|(p, q)| match (p, q) {
        (Some(p), Some(q)) => (*p - *q).as_dvec2().length() >= r_safe,
        _ => true,
    })
}

/// The plans from a state, in the order they are tried: the turn `prefer` first, straight 0
/// first.
pub fn plans_from(cell: IVec2, heading: u8, prefer: i8) -> impl Iterator<Item = Plan> {
    let turns = [prefer, -prefer];
    (0..=MAX_STRAIGHT).flat_map(move |straight| {
        turns.into_iter().map(move |turn| Plan {
            cell,
            heading,
            straight,
            turn,
        })
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::WorldSpec;

    fn open(w: u32, h: u32) -> ViableSet {
        let world = WorldSpec {
            width: w,
            height: h,
            airports: vec![glam::DVec2::new(0.5, 0.5)],
            obstacles: Vec::new(),
            targets: Vec::new(),
        };
        ViableSet::new(&world, 4.0, std::f64::consts::FRAC_PI_4, 1.5)
    }

    #[test]
    fn a_loop_comes_back_to_its_start_every_eight_moves_and_its_rest_is_the_same_plan() {
        let never = |_: IVec2| false;
        for heading in 0..8u8 {
            for turn in [1i8, -1] {
                for straight in 0..=MAX_STRAIGHT {
                    let p = Plan {
                        cell: IVec2::new(20, 20),
                        heading,
                        straight,
                        turn,
                    };
                    let t = p.track(0, &never);
                    let s = straight as usize;
                    assert_eq!(t[s + 1 + LOOP - 1], t[s], "{p:?}");
                    // The advanced plan's track is this one's, one step on.
                    let a = p.advanced().track(0, &never);
                    assert_eq!(&a[..SPAN - 1], &t[1..], "{p:?}");
                    // A loop stays within 3 cells of where it starts turning.
                    let start = t[s].unwrap();
                    for c in t[s..].iter().flatten() {
                        let d = (*c - start).abs();
                        assert!(d.x <= 3 && d.y <= 3, "{p:?}: {c}");
                    }
                    // Every move is within 45 degrees of the one before.
                    let mut h = heading as i32;
                    for k in 1..SPAN {
                        let d = t[k].unwrap() - t[k - 1].unwrap();
                        let j = NEIGHBOURS.iter().position(|n| *n == d).unwrap() as i32;
                        assert!(matches!((j - h).rem_euclid(8), 0 | 1 | 7), "{p:?}");
                        h = j;
                    }
                }
            }
        }
    }

    #[test]
    fn plans_that_leave_the_map_do_not_fit_and_a_landing_ends_a_plan() {
        let v = open(40, 40);
        let never = |_: IVec2| false;
        // In the corner, heading into it: no plan without a straight part... none at all.
        let corner = |turn| Plan {
            cell: IVec2::new(0, 0),
            heading: 5,
            straight: 0,
            turn,
        };
        assert!(!corner(1).fits(&v, &never) && !corner(-1).fits(&v, &never));
        // On the bottom edge heading +x, the loop turning up (+y) fits, the other does not.
        let edge = |turn| Plan {
            cell: IVec2::new(10, 0),
            heading: 0,
            straight: 0,
            turn,
        };
        assert!(edge(1).fits(&v, &never) && !edge(-1).fits(&v, &never));
        // A plan that reaches a landing cell ends there: it fits though its loop would not.
        let lands = |c: IVec2| c == IVec2::new(1, 1);
        let home = Plan {
            cell: IVec2::new(3, 3),
            heading: 5,
            straight: 2,
            turn: 1,
        };
        assert!(home.fits(&v, &lands));
        let t = home.track(0, &lands);
        assert_eq!(t[2], Some(IVec2::new(1, 1)));
        assert!(t[3..].iter().all(Option::is_none));
    }

    #[test]
    fn two_plans_are_apart_only_if_every_step_is() {
        let never = |_: IVec2| false;
        let a = Plan {
            cell: IVec2::new(10, 10),
            heading: 0,
            straight: 0,
            turn: 1,
        }
        .track(0, &never);
        // The same loop 8 cells to the side: at least 8 - 0 apart at every step.
        let b = Plan {
            cell: IVec2::new(10, 18),
            heading: 0,
            straight: 0,
            turn: 1,
        }
        .track(0, &never);
        assert!(apart(&a, &b, 4.0));
        // Heading at each other 6 cells apart, straight on: they meet.
        let c = Plan {
            cell: IVec2::new(16, 10),
            heading: 4,
            straight: 4,
            turn: 1,
        }
        .track(0, &never);
        assert!(!apart(&a, &c, 4.0));
    }
}
