//! The viability kernel of eq. (2)'s static constraints (MODEL.md section 2): the states from
//! which a UAV can fly on for ever within the turn limit S_p, on the map and R_safe from every
//! no-fly zone (S_o).
//!
//! A state is a cell and the heading of the move that led there (one of the eight neighbour
//! directions). Checking eq. (2) one step ahead is not enough: a UAV on the edge row heading
//! along a zone that overlaps the edge, or between two overlapping zones, can reach a cell from
//! which every move within the turn limit leaves the map or enters a zone, and then only a move
//! that breaks eq. (2) remains. The kernel V is the greatest set of states each of which has a
//! move within the turn limit to a state of V; a move is allowed only into V, so a UAV in V
//! always has an allowed move, for ever.
//!
//! V is computed once per world. With phi_max >= 45 degrees a UAV turning 45 degrees every step
//! flies an 8-move loop back to where it started that stays within 3 cells (Chebyshev) of it,
//! so every state of a cell whose 7 x 7 neighbourhood is on the map and free is in V. Only the
//! free cells within 3 cells of a blocked or off-map cell (the band) can hold states outside V;
//! the fixed point is computed over the band alone (a count of live successors per state,
//! decremented from the states removed: linear in the band's size). `tests` compares it with
//! the fixed point over every cell.

use super::constraints::ANGLE_EPS;
use super::geodesic::{FreeMask, NEIGHBOURS};
use super::moves::{angle_between, move_angle};
use crate::world::WorldSpec;
use glam::IVec2;

/// Cells (Chebyshev) within which a UAV at phi_max >= 45 degrees can fly a closed loop.
const LOOP_REACH: usize = 3;

/// The viability kernel of a world's static constraints (see the module docs).
#[derive(Debug, Clone)]
pub struct ViableSet {
    width: u32,
    height: u32,
    free: FreeMask,
    /// Row-aligned bits (`words` a row) of the band: free cells whose states are stored.
    band: Vec<u64>,
    words: usize,
    /// First slot of each row's band cells (`height + 1` entries).
    row_start: Vec<u32>,
    /// The x of each band cell, row by row, ascending.
    xs: Vec<u32>,
    /// The live headings of each band cell: bit i for `NEIGHBOURS[i]`.
    alive: Vec<u8>,
    /// The same for a Returning UAV, for which the cells it lands in (within the landing
    /// radius of an airport) end the flight: they are always alive.
    alive_home: Vec<u8>,
    /// Row-aligned bits of the free cells within [`crate::planning::bailout::PLAN_REACH`] cells
    /// of a blocked or off-map cell: elsewhere every bail-out plan fits.
    near: Vec<u64>,
}

/// Bit j of `turns[i]`: a UAV heading along `NEIGHBOURS[i]` may move along `NEIGHBOURS[j]`.
fn turn_masks(phi_max: f64) -> [u8; 8] {
    let mut t = [0u8; 8];
    for (i, m) in t.iter_mut().enumerate() {
        for (j, d) in NEIGHBOURS.iter().enumerate() {
            if angle_between(move_angle(*d), move_angle(NEIGHBOURS[i])) <= phi_max + ANGLE_EPS {
                *m |= 1 << j;
            }
        }
    }
    t
}

/// The index in [`NEIGHBOURS`] of a neighbour offset.
#[inline]
pub fn direction_index(d: IVec2) -> Option<usize> {
    NEIGHBOURS.iter().position(|n| *n == d)
}

impl ViableSet {
    /// The kernel of `world` for R_safe `r_safe` and turn limit `phi_max`; a Returning UAV's
    /// kernel also ends in the cells within `land_radius` of an airport.
    pub fn new(world: &WorldSpec, r_safe: f64, phi_max: f64, land_radius: f64) -> Self {
        let free = FreeMask::new(world, r_safe);
        Self::from_free(free, phi_max, &world.airports, land_radius, false)
    }

    /// The kernel over a free mask; `every_cell` computes the fixed point over every free cell
    /// (the definition, for the tests) instead of the band alone.
    fn from_free(
        free: FreeMask,
        phi_max: f64,
        airports: &[glam::DVec2],
        land_radius: f64,
        every_cell: bool,
    ) -> Self {
        let (w, h) = (free.width as usize, free.height as usize);
        let words = w.div_ceil(64);
        // Below 45 degrees no turn is possible at all (moves are at multiples of 45 degrees):
        // the loop argument fails, so every free cell is in the band.
        let all = every_cell || phi_max + ANGLE_EPS < std::f64::consts::FRAC_PI_4;
        let free_rows = free.row_aligned();
        let band = if all {
            free_rows.clone()
        } else {
            band_rows(&free_rows, w, h, words, LOOP_REACH)
        };
        let near = band_rows(
            &free_rows,
            w,
            h,
            words,
            crate::planning::bailout::PLAN_REACH as usize,
        );
        let mut row_start = Vec::with_capacity(h + 1);
        let mut xs = Vec::new();
        for y in 0..h {
            row_start.push(xs.len() as u32);
            for k in 0..words {
                let mut b = band[y * words + k];
                while b != 0 {
                    let bit = b.trailing_zeros() as usize;
                    xs.push((k * 64 + bit) as u32);
                    b &= b - 1;
                }
            }
        }
        row_start.push(xs.len() as u32);
        let mut set = Self {
            width: free.width,
            height: free.height,
            free,
            band,
            words,
            row_start,
            xs,
            alive: Vec::new(),
            alive_home: Vec::new(),
            near,
        };
        let turns = turn_masks(phi_max);
        set.alive = set.settle(turns, &|_| false);
        let lands = |c: IVec2| {
            let p = super::moves::centre(c);
            airports.iter().any(|a| a.distance(p) <= land_radius)
        };
        set.alive_home = set.settle(turns, &lands);
        set
    }

    /// The fixed point: every band state starts alive with a count of its moves to free
    /// cells; a state whose count reaches 0 dies and decrements its predecessors'. The states
    /// of a cell where `sink` holds never die.
    fn settle(&self, turns: [u8; 8], sink: &dyn Fn(IVec2) -> bool) -> Vec<u8> {
        let n = self.xs.len();
        let mut alive = vec![0xFFu8; n];
        let mut count = vec![0u8; n * 8];
        let mut dead: Vec<(u32, u8)> = Vec::new();
        let cell_of = |s: &Self, slot: usize| -> IVec2 {
            let y = s.row_start.partition_point(|&r| r as usize <= slot) - 1;
            IVec2::new(s.xs[slot] as i32, y as i32)
        };
        let mut sinks = vec![false; n];
        for slot in 0..n {
            let c = cell_of(self, slot);
            if sink(c) {
                sinks[slot] = true;
                continue;
            }
            let free_moves: u8 = (0..8)
                .filter(|&j| self.is_free(c + NEIGHBOURS[j]))
                .fold(0, |m, j| m | 1 << j);
            for (hd, t) in turns.iter().enumerate() {
                let k = (t & free_moves).count_ones() as u8;
                count[slot * 8 + hd] = k;
                if k == 0 {
                    alive[slot] &= !(1 << hd);
                    dead.push((slot as u32, hd as u8));
                }
            }
        }
        while let Some((slot, hd)) = dead.pop() {
            let c = cell_of(self, slot as usize);
            // The states that moved along NEIGHBOURS[hd] into c: from c - d, heading hp with
            // hd within the turn limit of hp (the relation is symmetric).
            let from = c - NEIGHBOURS[hd as usize];
            let Some(ps) = self.slot(from).filter(|&ps| !sinks[ps]) else {
                continue;
            };
            for hp in 0..8u8 {
                if turns[hd as usize] >> hp & 1 == 0 || alive[ps] >> hp & 1 == 0 {
                    continue;
                }
                let k = &mut count[ps * 8 + hp as usize];
                *k -= 1;
                if *k == 0 {
                    alive[ps] &= !(1 << hp);
                    dead.push((ps as u32, hp));
                }
            }
        }
        alive
    }

    /// Whether cell `c` is on the map and satisfies S_o.
    #[inline]
    pub fn is_free(&self, c: IVec2) -> bool {
        self.on_map(c) && self.free.is_free(self.index(c))
    }

    #[inline]
    fn on_map(&self, c: IVec2) -> bool {
        c.x >= 0 && c.y >= 0 && (c.x as u32) < self.width && (c.y as u32) < self.height
    }

    #[inline]
    fn index(&self, c: IVec2) -> usize {
        c.y as usize * self.width as usize + c.x as usize
    }

    /// The band slot of cell `c`, if it is a band cell.
    fn slot(&self, c: IVec2) -> Option<usize> {
        if !self.on_map(c) {
            return None;
        }
        let (x, y) = (c.x as usize, c.y as usize);
        if self.band[y * self.words + x / 64] >> (x % 64) & 1 == 0 {
            return None;
        }
        let (lo, hi) = (self.row_start[y] as usize, self.row_start[y + 1] as usize);
        let row = &self.xs[lo..hi];
        row.binary_search(&(x as u32)).ok().map(|i| lo + i)
    }

    /// The headings with which a UAV may be at cell `c` and still fly on for ever (bit i for
    /// `NEIGHBOURS[i]`): 0 off the map or in a zone's margin, all eight away from both.
    #[inline]
    pub fn headings(&self, c: IVec2) -> u8 {
        self.headings_of(c, &self.alive)
    }

    /// [`Self::headings`] for a Returning UAV: the cells it lands in end its flight.
    #[inline]
    pub fn headings_home(&self, c: IVec2) -> u8 {
        self.headings_of(c, &self.alive_home)
    }

    #[inline]
    fn headings_of(&self, c: IVec2, alive: &[u8]) -> u8 {
        if !self.is_free(c) {
            return 0;
        }
        match self.slot(c) {
            Some(s) => alive[s],
            None => 0xFF,
        }
    }

    /// Whether the move `d` from `cell` ends in the kernel (the state at `cell + d` heading
    /// along `d`), a Returning UAV's kernel when `returning`. `d` must be a neighbour offset
    /// (anything else is not allowed).
    #[inline]
    pub fn allows(&self, cell: IVec2, d: IVec2, returning: bool) -> bool {
        let h = if returning {
            self.headings_home(cell + d)
        } else {
            self.headings(cell + d)
        };
        direction_index(d).is_some_and(|j| h >> j & 1 == 1)
    }

    /// Whether a UAV at `cell` with heading `heading` (radians, any angle: a UAV that has not
    /// moved yet heads where it was spawned) has a move within `phi_max` into the (Searching)
    /// kernel.
    pub fn has_way_on(&self, cell: IVec2, heading: f64, phi_max: f64) -> bool {
        NEIGHBOURS.iter().any(|&d| {
            angle_between(move_angle(d), heading) <= phi_max + ANGLE_EPS
                && self.allows(cell, d, false)
        })
    }

    /// Whether a blocked or off-map cell lies within
    /// [`crate::planning::bailout::PLAN_REACH`] cells (Chebyshev) of cell `c` (true off the map).
    #[inline]
    pub fn near_blocked(&self, c: IVec2) -> bool {
        if !self.on_map(c) {
            return true;
        }
        let (x, y) = (c.x as usize, c.y as usize);
        self.near[y * self.words + x / 64] >> (x % 64) & 1 == 1 || !self.is_free(c)
    }

    /// Number of cells whose states are stored (the band).
    pub fn band_cells(&self) -> usize {
        self.xs.len()
    }
}

/// The free cells within `r` cells (Chebyshev) of a blocked or off-map cell.
fn band_rows(free: &[u64], w: usize, h: usize, words: usize, r: usize) -> Vec<u64> {
    let valid = |k: usize| {
        let n = (w - 64 * k).min(64);
        if n == 64 { u64::MAX } else { (1u64 << n) - 1 }
    };
    // Blocked cells of each row, with the cells beyond the row's end set (off the map).
    let blocked: Vec<u64> = (0..h * words)
        .map(|i| !free[i] | !valid(i % words))
        .collect();
    // Horizontal dilation by r, the cells left of x = 0 counting as blocked.
    let mut near_h = vec![0u64; h * words];
    for y in 0..h {
        let row = &blocked[y * words..(y + 1) * words];
        for k in 0..words {
            let mut v = row[k];
            for s in 1..=r as u32 {
                // Cell x is near a blocked cell at x - s (shift up) or x + s (shift down).
                let lower = if k > 0 { row[k - 1] } else { u64::MAX };
                let upper = if k + 1 < words { row[k + 1] } else { u64::MAX };
                v |= row[k] << s | lower >> (64 - s);
                v |= row[k] >> s | upper << (64 - s);
            }
            near_h[y * words + k] = v;
        }
    }
    let mut band = vec![0u64; h * words];
    for y in 0..h {
        for k in 0..words {
            let mut v = 0u64;
            for dy in -(r as i64)..=r as i64 {
                let yy = y as i64 + dy;
                v |= if yy < 0 || yy >= h as i64 {
                    u64::MAX
                } else {
                    near_h[yy as usize * words + k]
                };
            }
            band[y * words + k] = v & free[y * words + k];
        }
    }
    band
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::Obstacle;
    use glam::DVec2;
    use rand::{RngExt, SeedableRng};

    fn world(w: u32, h: u32, obstacles: Vec<Obstacle>) -> WorldSpec {
        WorldSpec {
            width: w,
            height: h,
            airports: vec![DVec2::new(0.5, 0.5)],
            obstacles,
            targets: Vec::new(),
        }
    }

    #[test]
    fn the_band_fixed_point_is_the_fixed_point_over_every_cell() {
        let mut rng = rand_pcg::Pcg64::seed_from_u64(5);
        let mut removed = 0;
        for case in 0..60 {
            let (w, h) = (rng.random_range(8..150), rng.random_range(8..90));
            // Obstacles overlapping each other and the edges.
            let n = rng.random_range(0..25);
            let obstacles: Vec<Obstacle> = (0..n)
                .map(|_| Obstacle {
                    centre: DVec2::new(
                        rng.random_range(-5.0..f64::from(w) + 5.0),
                        rng.random_range(-5.0..f64::from(h) + 5.0),
                    ),
                    radius: rng.random_range(1.0..12.0),
                })
                .collect();
            let r_safe = rng.random_range(0.5..6.0);
            let phi = [
                std::f64::consts::FRAC_PI_4,
                std::f64::consts::FRAC_PI_2,
                2.4,
                std::f64::consts::PI,
                0.5,
            ][case % 5];
            let wd = world(w, h, obstacles);
            let airports = [DVec2::new(0.5, 0.5), DVec2::new(f64::from(w) - 0.5, 0.5)];
            let band = ViableSet::from_free(FreeMask::new(&wd, r_safe), phi, &airports, 1.5, false);
            let full = ViableSet::from_free(FreeMask::new(&wd, r_safe), phi, &airports, 1.5, true);
            for y in -1..=h as i32 {
                for x in -1..=w as i32 {
                    let c = IVec2::new(x, y);
                    assert_eq!(band.headings(c), full.headings(c), "case {case} at {c}");
                    assert_eq!(
                        band.headings_home(c),
                        full.headings_home(c),
                        "case {case} at {c}"
                    );
                    assert_eq!(band.headings(c) & !band.headings_home(c), 0, "V in V_home");
                    if full.is_free(c) && full.headings(c) != 0xFF {
                        removed += 1;
                    }
                }
            }
        }
        assert!(removed > 1000, "the worlds must remove states ({removed})");
    }

    /// Every state of the kernel has a move within the turn limit to a state of the kernel,
    /// and every removed free state has none (checked directly from the definition).
    #[test]
    fn the_kernel_is_closed_and_maximal() {
        let obstacles = vec![
            Obstacle {
                centre: DVec2::new(20.0, -3.0),
                radius: 8.0,
            },
            Obstacle {
                centre: DVec2::new(30.0, 20.0),
                radius: 6.0,
            },
            Obstacle {
                centre: DVec2::new(38.0, 24.0),
                radius: 5.0,
            },
        ];
        let phi = std::f64::consts::FRAC_PI_4;
        let v = ViableSet::new(&world(60, 40, obstacles), 4.0, phi, 1.5);
        let turns = turn_masks(phi);
        for y in 0..40 {
            for x in 0..60 {
                let c = IVec2::new(x, y);
                for (hd, t) in turns.iter().enumerate() {
                    let has_successor = (0..8)
                        .any(|j| t >> j & 1 == 1 && v.headings(c + NEIGHBOURS[j]) >> j & 1 == 1);
                    let alive = v.headings(c) >> hd & 1 == 1;
                    if alive {
                        assert!(has_successor, "{c} heading {hd} alive without a way on");
                    } else if v.is_free(c) {
                        assert!(!has_successor, "{c} heading {hd} removed with a way on");
                    }
                }
            }
        }
        // On the edge row heading straight at the wall nothing is viable; along it, it is.
        assert_eq!(
            v.headings(IVec2::new(50, 0)) >> 6 & 1,
            0,
            "heading -y at y = 0"
        );
        assert_eq!(
            v.headings(IVec2::new(50, 0)) & 1,
            1,
            "heading +x along the edge"
        );
        // One row up heading at the wall: a 45-degree turn onto the edge row, then along it.
        assert_eq!(v.headings(IVec2::new(50, 1)) >> 6 & 1, 1);
        // The corner airport's cell is a dead end, except for a Returning UAV, which lands.
        assert_eq!(v.headings(IVec2::new(0, 0)) >> 5 & 1, 0, "into the corner");
        assert_eq!(
            v.headings_home(IVec2::new(0, 0)),
            0xFF,
            "landing in the corner"
        );
    }

    #[test]
    fn below_45_degrees_nothing_is_viable() {
        let v = ViableSet::new(&world(30, 30, Vec::new()), 2.0, 0.5, 1.5);
        for y in 0..30 {
            for x in 0..30 {
                assert_eq!(v.headings(IVec2::new(x, y)), 0);
            }
        }
    }
}
