//! Stage 2: every flying UAV's sensor disc updates coverage, pheromone (eq. 9) and the target
//! probability map, and detects targets within R_uav (MODEL.md section 3); the detections (and
//! the false alarms) become the contacts the swarm holds (`crate::knowledge`).
//!
//! The true sensor (`sensing.detection`) detects an uncaptured target at distance d with
//! probability pd(d), drawn per (step, UAV, target) from a stream of the world's seed, and raises
//! Poisson(`sensing.false_alarms`) false alarms a step at uniform points of the disc. The map's
//! update is the one the swarm assumes (`sensing.assumed_detection`, the paper's by default),
//! applied to every cell of the disc whatever was detected: P is the intensity of the targets
//! not yet detected (see `knowledge/contact.rs`).

use crate::agents::{Target, TargetId, Uav, UavId};
use crate::fast::prefetch::PrefetchRows;
use crate::knowledge::contact::{self, Contact};
use crate::knowledge::{DiscLog, Knowledge, LocalMaps, SwarmKnowledge};
use crate::maps::{CoverageMap, PheromoneMap, ProbabilityMap, SensorKernel};
use crate::mission::Mission;
use crate::planning::moves::centre;
use crate::scenario::{Params, Tracks};
use crate::systems::order::InIdOrder;
use bevy_ecs::prelude::*;
use glam::{DVec2, IVec2};

/// False alarms drawn per UAV-step at most (the Poisson tail beyond is cut).
const MAX_FALSE_ALARMS: u32 = 32;

/// One detection of one UAV in one step.
#[derive(Debug, Clone, Copy)]
pub struct Sighting {
    /// Where the target (or the false alarm) is.
    pub pos: DVec2,
    /// The target, for a real detection (read only under persistent tracks).
    pub target: Option<u32>,
}

/// Apply each flying UAV's disc, in UAV index order, then turn its detections into contacts.
#[allow(clippy::too_many_arguments)]
pub fn sense(
    mission: Res<Mission>,
    p: Res<Params>,
    (kernel, rows_ahead): (Res<SensorKernel>, Option<Res<PrefetchRows>>),
    mut prob: ResMut<ProbabilityMap>,
    mut aco: ResMut<PheromoneMap>,
    mut cov: ResMut<CoverageMap>,
    mut local: Option<ResMut<LocalMaps>>,
    mut log: Option<ResMut<DiscLog>>,
    mut know: ResMut<SwarmKnowledge>,
    mut order: InIdOrder<UavId>,
    uavs: Query<&Uav, With<UavId>>,
    mut target_order: InIdOrder<TargetId>,
    mut targets: Query<&mut Target>,
    mut dets: Local<Vec<Sighting>>,
    mut hit_now: Local<Vec<u32>>,
) {
    let k = mission.step;
    let seed = mission.prepared.world_seed;
    let target_order = target_order.entities();
    // Persistent tracks (assumption (i)): every holder knows where its identified targets are.
    if p.tracks == Tracks::Persistent {
        for h in &mut know.holders {
            for c in &mut h.contacts {
                if let Some(j) = c.target
                    && let Some(&(_, e)) = target_order.get(j as usize)
                    && let Ok(t) = targets.get(e)
                    && t.captured.is_none()
                {
                    c.vel = t.pos - c.pos;
                    c.pos = t.pos;
                    c.seen = k;
                }
            }
        }
    }
    let (prob, aco, cov) = (&mut *prob, &mut *aco, &mut *cov);
    let disc_cells = kernel.len() as f64;
    for &(id, e) in order.entities() {
        let Ok(uav) = uavs.get(e) else {
            continue;
        };
        if !uav.mode.flying() {
            continue;
        }
        sense_disc_with(
            &kernel,
            p.width,
            p.height,
            (prob, aco, cov),
            uav.cell,
            k,
            rows_ahead.is_some(),
        );
        let holder = know.holder_of(id.0);
        if let (Some(local), Some(log)) = (local.as_deref_mut(), log.as_deref_mut()) {
            let m = &mut local.maps[id.0 as usize];
            sense_disc(
                &kernel,
                p.width,
                p.height,
                (&mut m.prob, &mut m.aco, &mut m.cov),
                uav.cell,
                k,
            );
            log.discs[id.0 as usize].push((k, uav.cell));
            know.holders[holder].clock[id.0 as usize] += 1;
        }
        let here = centre(uav.cell);
        dets.clear();
        for (j, &(_, e)) in target_order.iter().enumerate() {
            let Ok(mut t) = targets.get_mut(e) else {
                continue;
            };
            let d = t.pos.distance(here);
            if d > p.r_uav || t.captured.is_some() {
                continue;
            }
            let seen = p.detection.is_certain()
                || crate::seeds::keyed_unit(seed, b"DETC", u64::from(k), u64::from(id.0), j as u64)
                    < p.detection.pd(d, p.r_uav);
            if seen {
                t.detected = true;
                dets.push(Sighting {
                    pos: t.pos,
                    target: Some(j as u32),
                });
            }
        }
        false_alarms(&p, seed, k, id.0, here, &mut dets);
        let map: &ProbabilityMap = match local.as_deref() {
            Some(l) => &l.maps[id.0 as usize].prob,
            None => prob,
        };
        update_holder(
            &mut know,
            holder,
            &p,
            (k, here),
            &dets,
            map,
            disc_cells,
            &mut hit_now,
        );
    }
    // Contacts whose possible area has outgrown what a look covers are lost: the mass they
    // stood for goes back into the holder's map, to be searched again.
    let (r_uav, speed, r_atk) = (p.r_uav, p.contact_speed, p.r_atk);
    for (h, holder) in know.holders.iter_mut().enumerate() {
        let map: &mut ProbabilityMap = match local.as_deref_mut() {
            Some(l) => &mut l.maps[h].prob,
            None => &mut *prob,
        };
        let mut i = 0;
        while i < holder.contacts.len() {
            let c = &holder.contacts[i];
            let spread = c.spread(k, speed, r_atk);
            if spread > r_uav {
                map.add_blob(c.predicted(k), spread / 2.0, c.real);
                let id = c.id;
                holder.drop_contact(id, k);
            } else {
                i += 1;
            }
        }
    }
}

/// The false alarms of UAV `uav` at step `k`: Poisson(`sensing.false_alarms`) of them at uniform
/// points of its disc (those off the map are not raised).
fn false_alarms(p: &Params, seed: u64, k: u32, uav: u32, here: DVec2, out: &mut Vec<Sighting>) {
    if p.false_alarms <= 0.0 {
        return;
    }
    let key = |tag: &[u8; 4], c: u64| {
        crate::seeds::keyed_unit(seed, tag, u64::from(k), u64::from(uav), c)
    };
    // Poisson by inversion.
    let u = key(b"FALM", 0);
    let (mut n, mut term) = (0u32, libm::exp(-p.false_alarms));
    let mut cdf = term;
    while u > cdf && n < MAX_FALSE_ALARMS {
        n += 1;
        term *= p.false_alarms / f64::from(n);
        cdf += term;
    }
    let (w, h) = (f64::from(p.width), f64::from(p.height));
    let mut draw = 0u64;
    for _ in 0..n {
        // Uniform in the disc by rejection from its square.
        let pos = loop {
            let x = (2.0 * key(b"FAXY", draw) - 1.0) * p.r_uav;
            let y = (2.0 * key(b"FAXY", draw + 1) - 1.0) * p.r_uav;
            draw += 2;
            if x * x + y * y <= p.r_uav * p.r_uav {
                break here + DVec2::new(x, y);
            }
        };
        if pos.x >= 0.0 && pos.y >= 0.0 && pos.x < w && pos.y < h {
            out.push(Sighting { pos, target: None });
        }
    }
}

/// The detections of one UAV at `here`, step `k`, into holder `h`'s contacts: each associated
/// with the nearest contact whose gate holds it, or a new contact; then Bayes' rule for a miss on
/// every contact the disc covered whole and nothing detected (`knowledge/contact.rs`).
#[allow(clippy::too_many_arguments)]
pub fn update_holder(
    know: &mut SwarmKnowledge,
    h: usize,
    p: &Params,
    (k, here): (u32, DVec2),
    dets: &[Sighting],
    map: &ProbabilityMap,
    disc_cells: f64,
    hit_now: &mut Vec<u32>,
) {
    let (r_uav, r_atk, speed) = (p.r_uav, p.r_atk, p.contact_speed);
    let kappa = p.assumed_false_alarms;
    let cells = f64::from(p.width) * f64::from(p.height);
    let pd_at = |d: f64| p.assumed_detection.pd(d, r_uav);
    hit_now.clear();
    let mut added = false;
    for det in dets {
        let d = det.pos.distance(here);
        let pd = pd_at(d);
        if p.tracks == Tracks::Persistent
            && let Some(j) = det.target
        {
            let holder = &mut know.holders[h];
            match holder.contacts.iter().position(|c| c.target == Some(j)) {
                Some(i) => {
                    let c = &mut holder.contacts[i];
                    c.pos = det.pos;
                    c.seen = k;
                }
                None if !holder.knows_captured(j) => {
                    holder
                        .contacts
                        .push(Contact::new(j, det.pos, k, 1.0, Some(j)));
                    added = true;
                }
                None => {}
            }
            hit_now.push(j);
            continue;
        }
        let holder = &know.holders[h];
        let gate_of = |c: &Contact| (2.0 * r_atk).max(c.spread(k, speed, r_atk));
        let nearest = holder
            .contacts
            .iter()
            .filter(|c| c.target.is_none() && !hit_now.contains(&c.id))
            .map(|c| (c.id, c.predicted(k).distance(det.pos), gate_of(c)))
            .filter(|(_, dist, gate)| dist <= gate)
            .min_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)));
        match nearest {
            Some((id, _, gate)) => {
                let holder = &mut know.holders[h];
                let c = holder
                    .contacts
                    .iter_mut()
                    .find(|c| c.id == id)
                    .expect("found above");
                c.hit(det.pos, k);
                let area = std::f64::consts::PI * gate * gate;
                c.real = contact::after_hit(c.real, pd, kappa, area, disc_cells);
                hit_now.push(id);
            }
            None => {
                let cell = IVec2::new(
                    (det.pos.x.floor() as i32).clamp(0, p.width as i32 - 1),
                    (det.pos.y.floor() as i32).clamp(0, p.height as i32 - 1),
                );
                // The map's value before this look removed (1 - pd) of it.
                let after = map.probability(cell.x, cell.y).unwrap_or(0.0);
                let before = if pd < 1.0 { after / (1.0 - pd) } else { after };
                let real = contact::new_contact_weight(pd, before, kappa, disc_cells, cells);
                let id = know.fresh_id();
                let holder = &mut know.holders[h];
                holder
                    .contacts
                    .push(Contact::new(id, det.pos, k, real, None));
                hit_now.push(id);
                added = true;
            }
        }
    }
    let holder: &mut Knowledge = &mut know.holders[h];
    if added {
        holder.sort();
    }
    // Misses: a contact the disc covers whole (its predicted position within R_uav - spread).
    let mut i = 0;
    while i < holder.contacts.len() {
        let c = &mut holder.contacts[i];
        if c.real < 1.0 && c.seen != k && !hit_now.contains(&c.id) {
            let d = c.predicted(k).distance(here);
            if d + c.spread(k, speed, r_atk) <= r_uav {
                c.real = contact::after_miss(c.real, pd_at(d));
                c.misses += 1;
                if c.real < contact::DROP {
                    let id = c.id;
                    holder.drop_contact(id, k);
                    continue;
                }
            }
        }
        i += 1;
    }
}

/// Disc rows between the row being searched and the row whose cache lines are asked for.
const AHEAD: usize = 4;

/// Maps from this many cells ask for their disc rows ahead: a smaller map's three arrays
/// (12 bytes a cell) stay in the caches.
const PREFETCH_CELLS: usize = 1 << 16;

/// One UAV's disc at `cell` in step `k >= 1`: the search update of P and eq. (9) on Aco over
/// every on-map cell within R_uav, and those cells marked searched at step `k`. Runs in the
/// widest vector lanes the CPU has (`fast::lanes`); `benches/mission.rs` measures this very
/// function against its floor.
#[inline(always)]
pub fn sense_disc(
    kernel: &SensorKernel,
    width: u32,
    height: u32,
    maps: (&mut ProbabilityMap, &mut PheromoneMap, &mut CoverageMap),
    cell: IVec2,
    k: u32,
) {
    sense_disc_with(kernel, width, height, maps, cell, k, false);
}

/// [`sense_disc`], asking for each row's cache lines a few rows ahead when `rows_ahead`
/// and the map has at least 64 Ki cells ([`PrefetchRows`]): the same values.
#[inline(always)]
pub fn sense_disc_with(
    kernel: &SensorKernel,
    width: u32,
    height: u32,
    (prob, aco, cov): (&mut ProbabilityMap, &mut PheromoneMap, &mut CoverageMap),
    cell: IVec2,
    k: u32,
    rows_ahead: bool,
) {
    assert!(
        k >= 1,
        "sensing happens from step 1 (0 means never searched)"
    );
    let prefetch = rows_ahead && width as usize * height as usize >= PREFETCH_CELLS;
    crate::fast::lanes::wide(
        #[inline(always)]
        || {
            kernel.for_each_span(
                width,
                height,
                cell.x,
                cell.y,
                #[inline(always)]
                |base, x0, k0, n| {
                    let start = base + x0;
                    // The row AHEAD rows on, about as wide (fast/prefetch.rs).
                    if prefetch {
                        let ahead = start + AHEAD * width as usize;
                        crate::fast::prefetch::span(prob.log_p(), ahead, n);
                        crate::fast::prefetch::span(aco.stored(), ahead, n);
                        crate::fast::prefetch::span(cov.steps(), ahead, n);
                    }
                    // The running r_TPM sum's loss reads ln P before the search; the search's
                    // ln P += ln f then runs in the pheromone's loop, which also writes the
                    // cells' search step and counts the first searches: one loop per disc row.
                    prob.account_search(start, &kernel.removed_p[k0..k0 + n]);
                    aco.scale_span_and_search(
                        cov,
                        start,
                        &kernel.aco[k0..k0 + n],
                        k,
                        &mut prob.log_p_mut()[start..],
                        &kernel.log_p[k0..k0 + n],
                    );
                },
            )
        },
    );
}
