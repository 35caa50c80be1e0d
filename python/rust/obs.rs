//! What an environment shows its agents at the decision point: an egocentric crop of the maps
//! per UAV, downsampled to `size` x `size` pixels, the UAV's own state, and the action mask of
//! eq. (2). Everything is read from the mission's world through the crate's accessors: nothing
//! of the model is recomputed here but the sampling.

use glam::{DVec2, IVec2};
use swarmsearch::agents::UavMode;
use swarmsearch::driver::Driver;
use swarmsearch::fast::prefetch;
use swarmsearch::maps::{CoverageMap, PheromoneMap, ProbabilityMap, cell_index};
use swarmsearch::mission::Mission;
use swarmsearch::planning::constraints::CandidateSet;
use swarmsearch::planning::moves::{NEIGHBOURS, centre, on_map};
use swarmsearch::scenario::Params;
use swarmsearch::systems::mission_state::distance_home;
use swarmsearch::systems::return_home::home_direction;

/// The map channels, in order.
pub const CHANNELS: [&str; 6] = [
    "log_p",
    "pheromone",
    "searched",
    "obstacle",
    "uavs",
    "targets",
];

/// Length of the own-state vector.
pub const STATE_LEN: usize = 14;

/// The own-state entries, in order.
pub const STATE: [&str; STATE_LEN] = [
    "resource",
    "heading_cos",
    "heading_sin",
    "distance_home",
    "home_dx",
    "home_dy",
    "x",
    "y",
    "waiting",
    "searching",
    "returning",
    "landed",
    "lost",
    "time",
];

/// How the crop is taken.
#[derive(Debug, Clone, Copy)]
pub struct ObsConfig {
    /// Pixels per side.
    pub size: usize,
    /// Cells per side of the crop.
    pub view: f64,
    /// ln P below this shows as this (and off-map cells show it).
    pub log_floor: f32,
    /// Upper bound of the log_p channel (ln of the number of targets, plus one).
    pub log_ceil: f32,
    /// Whether to ask for every crop's cache lines before reading them (and, for the mission,
    /// its disc rows' ahead: `Driver::prefetch_rows`): for a vectorised env that steps more
    /// worlds than threads, whose lines are gone from the caches by a world's next step (a
    /// single env's are mostly still there, and the requests cost it time).
    pub prefetch: bool,
}

/// Lengths of the flat observation buffers of `uavs` UAVs: maps (uav, channel, y, x), state
/// (uav, entry), mask (uav, move).
pub fn lengths(uavs: usize, cfg: &ObsConfig) -> (usize, usize, usize) {
    (
        uavs * CHANNELS.len() * cfg.size * cfg.size,
        uavs * STATE_LEN,
        uavs * NEIGHBOURS.len(),
    )
}

/// Index of a neighbour offset in [`NEIGHBOURS`].
pub fn move_index(d: IVec2) -> Option<usize> {
    NEIGHBOURS.iter().position(|&n| n == d)
}

/// Fill the buffers (of [`lengths`]) with the observation at the driver's decision point.
pub fn observe(d: &Driver, cfg: &ObsConfig, maps: &mut [f32], state: &mut [f32], mask: &mut [i8]) {
    let world = d.world();
    let p = world.resource::<Params>();
    let mission = world.resource::<Mission>();
    let prob = world.resource::<ProbabilityMap>();
    let aco = world.resource::<PheromoneMap>();
    let cov = world.resource::<CoverageMap>();
    let spec = &mission.prepared().world;
    let (w, h) = (spec.width, spec.height);
    let n = d.uav_count();
    let s = cfg.size;
    let plane = s * s;
    let per_uav = CHANNELS.len() * plane;
    let stride = cfg.view / s as f64;
    let half = (s as f64 - 1.0) / 2.0;
    let k = mission.step();
    let max_steps = mission.prepared().scenario.max_steps.max(1);
    let uavs: Vec<_> = (0..n).map(|i| d.uav(i).clone()).collect();
    let targets: Vec<DVec2> = (0..d.target_count())
        .map(|j| d.target(j))
        .filter(|t| t.detected && t.captured.is_none())
        .map(|t| t.pos)
        .collect();
    // The pixel offsets along one axis (cells from the UAV), the same for both axes.
    let offsets: Vec<i32> = (0..s)
        .map(|j| ((j as f64 - half) * stride).round() as i32)
        .collect();
    // The on-map pixels of each UAV's crop, (pixel, cell), every UAV's in one list.
    let mut cells: Vec<(usize, usize)> = Vec::with_capacity(n * plane);
    let mut spans = Vec::with_capacity(n);
    for u in &uavs {
        let start = cells.len();
        for (r, &oy) in offsets.iter().enumerate() {
            for (c, &ox) in offsets.iter().enumerate() {
                let cell = u.cell + IVec2::new(ox, oy);
                if on_map(cell, w, h) {
                    cells.push((r * s + c, cell_index(w, cell.x, cell.y)));
                }
            }
        }
        spans.push(start..cells.len());
    }
    // A crop's pixels lie a stride of cells apart, mostly a cache line each, and with many
    // worlds stepped in turn those lines come from memory: every line of every UAV's crop is
    // asked for first, so that they are fetched together rather than a few at a time.
    // The pheromone of a cell never searched needs no read of its own (it is still the
    // initial value, risen), so its line in the pheromone map is asked for only for the
    // searched pixels, once their search steps have been read.
    let (log_p, stored, steps) = (prob.log_p(), aco.stored(), cov.steps());
    if cfg.prefetch {
        for &(_, idx) in &cells {
            prefetch::cell(log_p, idx);
            prefetch::cell(steps, idx);
        }
    }
    let unsearched = aco.unsearched(k);
    for (i, u) in uavs.iter().enumerate() {
        let maps = &mut maps[i * per_uav..(i + 1) * per_uav];
        let here = centre(u.cell);
        let reach = cfg.view / 2.0 + p.r_safe + 1.0;
        let near: Vec<_> = spec
            .obstacles
            .iter()
            .filter(|o| !o.certainly_beyond(here, reach))
            .collect();
        // Off the map: the floor, no pheromone, searched, obstacle; the UAV and target planes
        // are drawn below.
        maps[..plane].fill(cfg.log_floor);
        maps[plane..2 * plane].fill(0.0);
        maps[2 * plane..4 * plane].fill(1.0);
        maps[4 * plane..].fill(0.0);
        let cells = &cells[spans[i].clone()];
        // One map at a time, in loops of loads alone: the search steps first, then the
        // pheromone lines of the searched pixels are asked for while ln P is read.
        for &(px, idx) in cells {
            maps[2 * plane + px] = if steps[idx] != 0 { 1.0 } else { 0.0 };
        }
        if cfg.prefetch {
            for &(_, idx) in cells {
                if steps[idx] != 0 {
                    prefetch::cell(stored, idx);
                }
            }
        }
        for &(px, idx) in cells {
            maps[px] = log_p[idx].clamp(cfg.log_floor, cfg.log_ceil);
        }
        for &(px, idx) in cells {
            maps[plane + px] = if steps[idx] != 0 {
                aco.get(cov, idx, k)
            } else {
                unsearched
            };
        }
        for &(px, _) in cells {
            let (r, c) = (px / s, px % s);
            let q = centre(u.cell + IVec2::new(offsets[c], offsets[r]));
            // An obstacle certainly more than R_safe from the pixel cannot change its class
            // (its distance is above R_safe, as the minimum's would have to be): no square root.
            let clearance = near
                .iter()
                .filter(|o| !o.certainly_beyond(q, p.r_safe))
                .map(|o| o.boundary_distance(q))
                .fold(f64::INFINITY, f64::min);
            maps[3 * plane + px] = if clearance <= 0.0 {
                1.0
            } else if clearance < p.r_safe {
                0.5
            } else {
                0.0
            };
        }
        let pixel = |q: DVec2| -> Option<usize> {
            let c = ((q.x - here.x) / stride + half).round();
            let r = ((q.y - here.y) / stride + half).round();
            (c >= 0.0 && r >= 0.0 && (c as usize) < s && (r as usize) < s)
                .then(|| r as usize * s + c as usize)
        };
        for (j, v) in uavs.iter().enumerate() {
            if j != i
                && v.mode.flying()
                && let Some(px) = pixel(centre(v.cell))
            {
                maps[4 * plane + px] = 1.0;
            }
        }
        for t in &targets {
            if let Some(px) = pixel(*t) {
                maps[5 * plane + px] = 1.0;
            }
        }
        let st = &mut state[i * STATE_LEN..(i + 1) * STATE_LEN];
        let e = p.resource.max(1e-9);
        let home = home_direction(mission, p, u.cell);
        let mode = match u.mode {
            UavMode::Waiting => 0,
            UavMode::Searching => 1,
            UavMode::Returning => 2,
            UavMode::Landed => 3,
            UavMode::Lost => 4,
        };
        st[0] = (u.resource / e).clamp(0.0, 1.0) as f32;
        st[1] = libm::cos(u.heading) as f32;
        st[2] = libm::sin(u.heading) as f32;
        st[3] = (distance_home(mission, p, u.cell) / e).min(10.0) as f32;
        st[4] = home.x as f32;
        st[5] = home.y as f32;
        st[6] = here.x as f32 / w as f32;
        st[7] = here.y as f32 / h as f32;
        for (m, v) in st[8..13].iter_mut().enumerate() {
            *v = if m == mode { 1.0 } else { 0.0 };
        }
        st[13] = (f64::from(k) / f64::from(max_steps)).min(1.0) as f32;
    }
    mask.fill(0);
    for (i, set) in d.allowed_moves().iter().enumerate() {
        let m = &mut mask[i * NEIGHBOURS.len()..(i + 1) * NEIGHBOURS.len()];
        match set {
            Some(CandidateSet::Options(opts)) => {
                for o in opts {
                    if let Some(j) = move_index(*o) {
                        m[j] = 1;
                    }
                }
            }
            Some(CandidateSet::Fallback(f)) => {
                if let Some(j) = move_index(*f) {
                    m[j] = 1;
                }
            }
            None => {}
        }
    }
}
