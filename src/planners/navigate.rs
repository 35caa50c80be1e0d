//! Flying to a point around the no-fly zones, for the planners that fly to goals (`lawnmower`,
//! `tour`): straight when the segment keeps a margin from every obstacle, else along a shortest
//! path on a coarse grid of the free space (A*), shortened to its farthest visible waypoint.
//!
//! The margin (R_safe plus a buffer) keeps the chosen moves inside eq. (2)'s S_o, so a planner
//! that follows these paths never needs the fallback near an obstacle.

use crate::world::{Obstacle, WorldSpec};
use glam::{DVec2, IVec2};
use std::cmp::Reverse;
use std::collections::BinaryHeap;

/// Side of a coarse cell, in map cells.
pub const BLOCK: i32 = 4;

/// Most cells a search on the fine (one-cell) grid expands: enough to leave a pocket round an
/// airport, small enough that a goal it cannot reach costs milliseconds, not a map's worth.
const FINE_EXPANSIONS: usize = 60_000;
/// Fixed-point costs of a coarse orthogonal and diagonal move (exact and platform independent).
const ORTHO: u32 = 1000;
const DIAG: u32 = 1414;

/// The free space at a margin from the obstacles, on a coarse grid, and exact segment checks.
#[derive(Debug, Clone)]
pub struct NavGrid {
    width: u32,
    height: u32,
    /// Cells a block is wide.
    block: i32,
    /// Most cells one search expands before it gives up (the fine grid's searches stay local).
    expansions: usize,
    /// Coarse columns and rows.
    cw: i32,
    ch: i32,
    /// Coarse cells whose whole block keeps `margin` from every obstacle boundary.
    free: Vec<bool>,
    margin: f64,
    obstacles: Vec<Obstacle>,
}

impl NavGrid {
    /// The grid of `world` at `margin` cells from every obstacle boundary.
    pub fn new(world: &WorldSpec, margin: f64) -> Self {
        Self::with_block(world, margin, BLOCK)
    }

    /// The grid of `world` at `margin`, in blocks of `block` cells (1: the cells themselves).
    pub fn with_block(world: &WorldSpec, margin: f64, block: i32) -> Self {
        let cw = (world.width as i32 + block - 1) / block;
        let ch = (world.height as i32 + block - 1) / block;
        // A block is free when its centre keeps the margin: a path through free centres keeps
        // it (up to the sagitta of the obstacle's arc between two centres, a fraction of a cell).
        let reach = margin;
        let mut free = vec![true; (cw * ch) as usize];
        for o in &world.obstacles {
            let r = o.radius + reach;
            let b = f64::from(block);
            let x0 = (((o.centre.x - r) / b).floor() as i32).clamp(0, cw - 1);
            let x1 = (((o.centre.x + r) / b).ceil() as i32).clamp(0, cw - 1);
            let y0 = (((o.centre.y - r) / b).floor() as i32).clamp(0, ch - 1);
            let y1 = (((o.centre.y + r) / b).ceil() as i32).clamp(0, ch - 1);
            for y in y0..=y1 {
                for x in x0..=x1 {
                    let c = (IVec2::new(x, y).as_dvec2() + 0.5) * f64::from(block);
                    if o.boundary_distance(c) < reach {
                        free[(y * cw + x) as usize] = false;
                    }
                }
            }
        }
        Self {
            width: world.width,
            height: world.height,
            block,
            expansions: if block >= BLOCK {
                usize::MAX
            } else {
                FINE_EXPANSIONS
            },
            cw,
            ch,
            free,
            margin,
            obstacles: world.obstacles.clone(),
        }
    }

    /// The margin kept from obstacle boundaries.
    pub fn margin(&self) -> f64 {
        self.margin
    }

    fn block_centre(&self, b: IVec2) -> DVec2 {
        (b.as_dvec2() + 0.5) * f64::from(self.block)
    }

    fn block_of(&self, p: DVec2) -> IVec2 {
        let b = f64::from(self.block);
        IVec2::new(
            ((p.x / b).floor() as i32).clamp(0, self.cw - 1),
            ((p.y / b).floor() as i32).clamp(0, self.ch - 1),
        )
    }

    fn is_free(&self, b: IVec2) -> bool {
        b.x >= 0
            && b.y >= 0
            && b.x < self.cw
            && b.y < self.ch
            && self.free[(b.y * self.cw + b.x) as usize]
    }

    /// Whether `p` keeps the margin from every obstacle boundary.
    pub fn point_clear(&self, p: DVec2) -> bool {
        self.obstacles
            .iter()
            .all(|o| o.certainly_beyond(p, self.margin) || o.boundary_distance(p) >= self.margin)
    }

    /// Whether the segment a-b keeps the margin from every obstacle boundary (exactly: the
    /// distance from each centre to the segment against radius + margin).
    pub fn segment_clear(&self, a: DVec2, b: DVec2) -> bool {
        self.segment_clear_within(a, b, self.margin)
    }

    /// Whether the segment a-b keeps `margin` from every obstacle boundary.
    pub fn segment_clear_within(&self, a: DVec2, b: DVec2, margin: f64) -> bool {
        let (lo, hi) = (a.min(b), a.max(b));
        self.obstacles.iter().all(|o| {
            let r = o.radius + margin;
            if o.centre.x + r < lo.x
                || o.centre.x - r > hi.x
                || o.centre.y + r < lo.y
                || o.centre.y - r > hi.y
            {
                return true;
            }
            segment_distance(a, b, o.centre) >= r
        })
    }

    /// The length of the detour the obstacles force on the segment a-b, estimated as the sum
    /// over the (margin-inflated) circles it crosses of arc minus chord. Cheap; for routing.
    pub fn detour_estimate(&self, a: DVec2, b: DVec2) -> f64 {
        let mut extra = 0.0;
        for o in &self.obstacles {
            let r = o.radius + self.margin;
            let h = segment_distance(a, b, o.centre);
            if h < r {
                let alpha = libm::acos(h / r);
                extra += r * (2.0 * alpha - 2.0 * libm::sin(alpha));
            }
        }
        extra
    }

    /// `p`, or, when it lies within the margin of an obstacle boundary (a false alarm inside a
    /// no-fly zone, a straight-line prediction through one), the nearest point that keeps the
    /// margin: pushed radially out of each obstacle in turn (a few rounds for overlapping ones),
    /// else the centre of the nearest free block. A UAV sent to a goal inside a margin flies
    /// straight at it and ends pinned against the obstacle (or between it and a wall); one sent
    /// to the projection looks at the goal from outside.
    pub fn outside(&self, p: DVec2) -> DVec2 {
        let mut q = p;
        for _ in 0..4 {
            let mut moved = false;
            for o in &self.obstacles {
                let d = o.boundary_distance(q);
                if d < self.margin {
                    let out = q - o.centre;
                    let dir = if out.length() > 1e-9 {
                        out / out.length()
                    } else {
                        DVec2::X
                    };
                    q = o.centre + dir * (o.radius + self.margin + 1e-6);
                    moved = true;
                }
            }
            let inside = q.clamp(
                DVec2::splat(0.5),
                DVec2::new(f64::from(self.width) - 0.5, f64::from(self.height) - 0.5),
            );
            moved |= inside != q;
            q = inside;
            if !moved {
                return q;
            }
        }
        if crate::planning::constraints::clear_of(&self.obstacles, q, self.margin) {
            return q;
        }
        self.nearest_free(p).map_or(q, |b| self.block_centre(b))
    }

    /// The nearest free coarse cell to `p` (ring by ring), if any.
    fn nearest_free(&self, p: DVec2) -> Option<IVec2> {
        let b = self.block_of(p);
        if self.is_free(b) {
            return Some(b);
        }
        for r in 1..self.cw.max(self.ch) {
            let mut best: Option<(f64, IVec2)> = None;
            for y in b.y - r..=b.y + r {
                for x in b.x - r..=b.x + r {
                    if (x - b.x).abs() != r && (y - b.y).abs() != r {
                        continue;
                    }
                    let c = IVec2::new(x, y);
                    if self.is_free(c) {
                        let d = self.block_centre(c).distance_squared(p);
                        if best.is_none_or(|(bd, _)| d < bd) {
                            best = Some((d, c));
                        }
                    }
                }
            }
            if let Some((_, c)) = best {
                return Some(c);
            }
        }
        None
    }

    /// A shortest path from `from` to `to` through the free coarse cells (A*, octile costs),
    /// as waypoints ending at `to`; `None` when no free path joins them.
    pub fn path(&self, from: DVec2, to: DVec2) -> Option<Vec<DVec2>> {
        let start = self.nearest_free(from)?;
        let goal = self.nearest_free(to)?;
        let n = (self.cw * self.ch) as usize;
        let idx = |b: IVec2| (b.y * self.cw + b.x) as usize;
        let h = |b: IVec2| {
            let d = (b - goal).abs();
            let (mx, mn) = (d.x.max(d.y) as u32, d.x.min(d.y) as u32);
            (mx - mn) * ORTHO + mn * DIAG
        };
        let mut g = vec![u32::MAX; n];
        let mut parent = vec![u32::MAX; n];
        let mut open = BinaryHeap::new();
        g[idx(start)] = 0;
        open.push(Reverse((h(start), 0u32, idx(start) as u32)));
        let mut expanded = 0usize;
        while let Some(Reverse((_, gc, i))) = open.pop() {
            let i = i as usize;
            if gc > g[i] {
                continue;
            }
            expanded += 1;
            if expanded > self.expansions {
                return None;
            }
            let b = IVec2::new(i as i32 % self.cw, i as i32 / self.cw);
            if b == goal {
                break;
            }
            for d in crate::planning::moves::NEIGHBOURS {
                let nb = b + d;
                if !self.is_free(nb) {
                    continue;
                }
                // No corner cutting between blocked cells.
                if d.x != 0
                    && d.y != 0
                    && (!self.is_free(IVec2::new(b.x + d.x, b.y))
                        || !self.is_free(IVec2::new(b.x, b.y + d.y)))
                {
                    continue;
                }
                let cost = gc + if d.x != 0 && d.y != 0 { DIAG } else { ORTHO };
                let j = idx(nb);
                if cost < g[j] {
                    g[j] = cost;
                    parent[j] = i as u32;
                    open.push(Reverse((cost + h(nb), cost, j as u32)));
                }
            }
        }
        if g[idx(goal)] == u32::MAX {
            return None;
        }
        let mut blocks = vec![goal];
        let mut i = idx(goal);
        while parent[i] != u32::MAX {
            i = parent[i] as usize;
            blocks.push(IVec2::new(i as i32 % self.cw, i as i32 / self.cw));
        }
        blocks.reverse();
        let mut path: Vec<DVec2> = blocks
            .into_iter()
            .skip(1)
            .map(|b| self.block_centre(b))
            .collect();
        path.push(to);
        Some(path)
    }

    /// Lx, Ly.
    pub fn size(&self) -> (u32, u32) {
        (self.width, self.height)
    }
}

/// Distance from `p` to the segment a-b.
pub fn segment_distance(a: DVec2, b: DVec2, p: DVec2) -> f64 {
    let ab = b - a;
    let len2 = ab.length_squared();
    let t = if len2 > 0.0 {
        ((p - a).dot(ab) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    p.distance(a + ab * t)
}

/// Two grids: paths keep the wide margin (R_safe plus the planners' clearance) where the free
/// space allows, and only R_safe plus a cell through passages narrower than that.
#[derive(Debug, Clone)]
pub struct Navigator {
    /// The preferred margin.
    pub wide: NavGrid,
    /// The fallback margin.
    pub tight: NavGrid,
    /// R_safe exactly, cell by cell: built the first time neither coarse grid has a path (a
    /// pocket between a map corner and a no-fly zone whose gaps are narrower than the coarse
    /// grids' margins at their resolution), and searched only near the UAV.
    legal: std::sync::OnceLock<NavGrid>,
    world: WorldSpec,
    r_safe: f64,
}

impl Navigator {
    /// The navigator of `world` for UAVs keeping `r_safe`, with `clearance` more where they can.
    pub fn new(world: &WorldSpec, r_safe: f64, clearance: f64) -> Self {
        Self {
            wide: NavGrid::new(world, r_safe + clearance),
            tight: NavGrid::new(world, r_safe + 1.0),
            legal: std::sync::OnceLock::new(),
            world: world.clone(),
            r_safe,
        }
    }

    /// The cell-by-cell grid at R_safe (see `legal`).
    pub fn legal(&self) -> &NavGrid {
        self.legal
            .get_or_init(|| NavGrid::with_block(&self.world, self.r_safe, 1))
    }

    /// Grid `i` of [`GRIDS`], from the widest margin: `wide`, `tight`, [`Self::legal`].
    fn grid(&self, i: usize) -> &NavGrid {
        match i {
            0 => &self.wide,
            1 => &self.tight,
            _ => self.legal(),
        }
    }
}

/// How many grids a [`Navigator`] plans on.
const GRIDS: usize = 3;

/// One UAV's way to its current goal: the path it follows while the straight line is blocked.
#[derive(Debug, Clone, Default)]
pub struct Course {
    goal: Option<DVec2>,
    path: Vec<DVec2>,
    /// The step the path was planned, to refresh it now and then.
    planned: u32,
    /// The grid the path needed ([`Navigator::grid`]: 0 wide, 1 tight, 2 cell by cell at R_safe).
    grid: usize,
}

impl Course {
    /// Forget the path (the goal changed for good).
    pub fn reset(&mut self) {
        self.goal = None;
        self.path.clear();
    }

    /// The direction to fly from `pos` towards `goal` at step `k`: straight when the segment is
    /// clear, else towards the farthest visible waypoint of a shortest path (planned anew when
    /// the goal has moved more than `replan` cells, or every 50 steps), on the wide grid where
    /// it has a path, else on the tight one. `None` at the goal.
    pub fn direction(
        &mut self,
        nav: &Navigator,
        pos: DVec2,
        goal: DVec2,
        k: u32,
        replan: f64,
    ) -> Option<DVec2> {
        if pos.distance(goal) < 0.5 {
            return None;
        }
        // From inside a margin (after a chase, say) no segment is clear: the path's first
        // waypoint, the nearest free block, leads out of it.
        let clear = |grid: &NavGrid, a: DVec2, b: DVec2| grid.segment_clear(a, b);
        if clear(&nav.wide, pos, goal) {
            self.path.clear();
            self.goal = Some(goal);
            return Some(goal - pos);
        }
        let stale = match self.goal {
            Some(g) => g.distance(goal) > replan || self.path.is_empty() || k >= self.planned + 50,
            None => true,
        };
        self.follow(nav, pos, goal, k, stale)
    }

    /// Follow the path (planned anew first when `stale`); a path with nothing in sight is
    /// planned anew once.
    fn follow(
        &mut self,
        nav: &Navigator,
        pos: DVec2,
        goal: DVec2,
        k: u32,
        stale: bool,
    ) -> Option<DVec2> {
        let clear = |grid: &NavGrid, a: DVec2, b: DVec2| grid.segment_clear(a, b);
        if stale {
            // The first grid with a path: wide, tight, then cell by cell.
            let found = (0..GRIDS).find_map(|i| nav.grid(i).path(pos, goal).map(|p| (i, p)));
            (self.grid, self.path) = found.unwrap_or((GRIDS - 1, Vec::new()));
            self.goal = Some(goal);
            self.planned = k;
        }
        // The farthest waypoint in sight at the widest margin any is (up to the one the path
        // needed); waypoints behind it are done.
        let seen = (0..=self.grid)
            .find_map(|i| self.path.iter().rposition(|w| clear(nav.grid(i), pos, *w)));
        match seen {
            Some(i) => {
                self.path.drain(..i);
                Some(self.path[0] - pos)
            }
            // Nothing in sight: the path is lost (the goal moved, the UAV was pushed off it),
            // so plan it again; on a fresh path, the UAV is inside the margin, and its first
            // waypoint, the nearest free block, leads out.
            None if !stale => self.follow(nav, pos, goal, k, true),
            None => Some(self.path.first().copied().unwrap_or(goal) - pos),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn world() -> WorldSpec {
        WorldSpec {
            width: 200,
            height: 200,
            airports: vec![],
            obstacles: vec![Obstacle {
                centre: DVec2::new(100.0, 100.0),
                radius: 20.0,
            }],
            targets: vec![],
        }
    }

    #[test]
    fn a_goal_inside_a_margin_is_moved_to_its_edge_and_one_outside_is_kept() {
        let g = NavGrid::new(&world(), 5.0);
        // Inside the obstacle, 10 cells right of its centre: out along +x to 20 + 5.
        let q = g.outside(DVec2::new(110.0, 100.0));
        assert!((q - DVec2::new(125.0, 100.0)).length() < 1e-5, "{q}");
        // Within the margin (boundary distance 2): pushed to 5.
        let q = g.outside(DVec2::new(100.0, 122.0));
        assert!((q - DVec2::new(100.0, 125.0)).length() < 1e-5, "{q}");
        // Outside the margin: unchanged.
        let p = DVec2::new(130.0, 100.0);
        assert_eq!(g.outside(p), p);
    }

    #[test]
    fn a_goal_pushed_off_the_map_is_brought_back_onto_it_clear_of_the_margin() {
        // An obstacle touching the bottom edge: a point inside it, below its centre, would be
        // pushed off the map; it ends on the map, keeping the margin.
        let mut w = world();
        w.obstacles[0].centre = DVec2::new(100.0, 10.0);
        let g = NavGrid::new(&w, 5.0);
        let q = g.outside(DVec2::new(100.0, 5.0));
        assert!(
            q.y >= 0.5 && q.x >= 0.5 && q.x <= 199.5 && q.y <= 199.5,
            "{q}"
        );
        assert!(w.obstacles[0].boundary_distance(q) >= 5.0 - 1e-6, "{q}");
    }
    #[test]
    fn a_pocket_the_coarse_grids_close_is_left_on_the_cell_grid_at_r_safe() {
        // An airport corner (199.5, 0.5) boxed in by a no-fly zone whose gaps to the two edges
        // are 3.1 cells (east, below R_safe = 4: closed) and 5.4 cells (south: open at R_safe
        // for the bottom row of cells only). The 4-cell grids at R_safe + 3 and R_safe + 1 have
        // no way out; the cell grid at R_safe has, and every waypoint keeps R_safe.
        let mut w = world();
        w.obstacles[0] = Obstacle {
            centre: DVec2::new(172.8, 29.4),
            radius: 24.0,
        };
        let nav = Navigator::new(&w, 4.0, 3.0);
        let (from, to) = (DVec2::new(199.5, 0.5), DVec2::new(176.0, 123.0));
        assert!(nav.wide.path(from, to).is_none());
        assert!(nav.tight.path(from, to).is_none());
        let path = nav
            .legal()
            .path(from, to)
            .expect("a way out along the bottom row");
        assert!(path.iter().all(|p| nav.legal().point_clear(*p)));
        // A course from the corner takes it, instead of flying straight at the goal.
        let mut course = Course::default();
        let dir = course.direction(&nav, from, to, 1, 10.0).unwrap();
        assert!(dir.x < 0.0 && dir.y.abs() < dir.x.abs(), "{dir}");
    }
}
