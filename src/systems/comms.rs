//! Stage 2, after sensing, under limited communication only (`comms.range`): every flying UAV
//! sends what it knows to every flying UAV within range, and merges what it receives (see
//! `crate::knowledge`). A message sent at step k arrives at step k + `comms.delay` and is lost
//! with probability `comms.loss` (one draw per direction and step, from a stream of the world's
//! seed). Each UAV merges the knowledge its neighbours had when they sent it, not what they
//! merged in the same step: information travels one hop a step.

use crate::agents::{Uav, UavId};
use crate::knowledge::{Contact, DiscLog, Knowledge, LocalMap, LocalMaps, Peer, SwarmKnowledge};
use crate::maps::SensorKernel;
use crate::mission::Mission;
use crate::planning::moves::centre;
use crate::scenario::Params;
use crate::systems::order::InIdOrder;
use bevy_ecs::prelude::*;
use glam::DVec2;
use std::collections::VecDeque;

/// What each UAV sent at one step: its position then and its knowledge (`None`: not flying).
type Sent = Vec<Option<(DVec2, Knowledge)>>;

/// The messages in flight, oldest first: (step sent, what each UAV sent).
#[derive(Debug, Default, Resource)]
pub struct Outbox {
    steps: VecDeque<(u32, Sent)>,
}

/// Send, and merge what arrives, for every UAV in index order.
#[allow(clippy::too_many_arguments)]
pub fn exchange(
    mission: Res<Mission>,
    p: Res<Params>,
    kernel: Res<SensorKernel>,
    mut know: ResMut<SwarmKnowledge>,
    mut local: Option<ResMut<LocalMaps>>,
    log: Option<Res<DiscLog>>,
    mut outbox: ResMut<Outbox>,
    mut order: InIdOrder<UavId>,
    uavs: Query<&Uav, With<UavId>>,
) {
    let (Some(range), Some(local), Some(log)) = (p.comm_range, local.as_deref_mut(), log) else {
        return;
    };
    let k = mission.step;
    let n = know.holders.len();
    let mut flying_now = vec![false; n];
    let mut sent: Sent = vec![None; n];
    for &(id, e) in order.entities() {
        let Ok(u) = uavs.get(e) else { continue };
        let i = id.0 as usize;
        if i >= n || !u.mode.flying() {
            continue;
        }
        flying_now[i] = true;
        let pos = centre(u.cell);
        know.holders[i].peers[i] = Some(Peer {
            pos,
            step: k,
            resource: u.resource,
            searching: u.mode == crate::agents::UavMode::Searching,
        });
        sent[i] = Some((pos, know.holders[i].clone()));
    }
    outbox.steps.push_back((k, sent));
    while outbox.steps.len() > p.comm_delay as usize + 1 {
        outbox.steps.pop_front();
    }
    let Some((ks, arriving)) = outbox.steps.front() else {
        return;
    };
    if *ks + p.comm_delay != k {
        return;
    }
    let seed = mission.prepared.world_seed;
    let gate = 2.0 * p.r_atk;
    for i in 0..n {
        let Some((at, _)) = &arriving[i] else {
            continue;
        };
        if !flying_now[i] {
            continue;
        }
        for (j, msg) in arriving.iter().enumerate() {
            let Some((from, theirs)) = msg else { continue };
            if j == i || at.distance(*from) > range {
                continue;
            }
            if p.comm_loss > 0.0
                && crate::seeds::keyed_unit(seed, b"LOSS", u64::from(*ks), j as u64, i as u64)
                    < p.comm_loss
            {
                continue;
            }
            merge(
                &mut know.holders[i],
                &mut local.maps[i],
                theirs,
                (&log, &kernel, &p),
                k,
                gate,
            );
        }
    }
}

/// Merge `theirs` into `mine` (and `mine`'s maps) at step `k`.
pub fn merge(
    mine: &mut Knowledge,
    maps: &mut LocalMap,
    theirs: &Knowledge,
    (log, kernel, p): (&DiscLog, &SensorKernel, &Params),
    k: u32,
    gate: f64,
) {
    // The discs they know of and this UAV does not, applied now.
    for m in 0..mine.clock.len().min(theirs.clock.len()) {
        let (have, want) = (mine.clock[m] as usize, theirs.clock[m] as usize);
        if want > have {
            for &(_, cell) in &log.discs[m][have..want] {
                super::sensing::sense_disc(
                    kernel,
                    p.width,
                    p.height,
                    (&mut maps.prob, &mut maps.aco, &mut maps.cov),
                    cell,
                    k,
                );
            }
            mine.clock[m] = want as u32;
        }
    }
    for c in &theirs.captures {
        if !mine.knows_captured(c.target) {
            mine.record_capture(c.target, c.pos, c.step, gate);
        }
    }
    for &(id, step) in &theirs.dropped {
        if mine.contact(id).is_some_and(|c| c.seen <= step) {
            mine.drop_contact(id, step);
        } else if !mine.dropped.iter().any(|d| d.0 == id) {
            mine.dropped.push((id, step));
        }
    }
    let mut added = false;
    for c in &theirs.contacts {
        if mine
            .dropped
            .iter()
            .any(|&(id, step)| id == c.id && step >= c.seen)
            || c.target.is_some_and(|j| mine.knows_captured(j))
        {
            continue;
        }
        if let Some(own) = mine.contacts.iter_mut().find(|o| o.id == c.id) {
            fuse(own, c);
            continue;
        }
        let near = mine
            .contacts
            .iter_mut()
            .filter(|o| o.target.is_none() && c.target.is_none())
            .map(|o| {
                let d = o.predicted(k).distance(c.predicted(k));
                (d, o)
            })
            .filter(|(d, _)| *d <= gate)
            .min_by(|a, b| a.0.total_cmp(&b.0).then(a.1.id.cmp(&b.1.id)));
        match near {
            Some((_, own)) => fuse(own, c),
            None => {
                mine.contacts.push(c.clone());
                added = true;
            }
        }
    }
    if added {
        mine.sort();
    }
    for (m, peer) in theirs.peers.iter().enumerate() {
        if let Some(pe) = peer
            && mine.peers[m].is_none_or(|own| own.step < pe.step)
        {
            mine.peers[m] = Some(*pe);
        }
    }
}

/// Two holders' versions of one contact: the more recent detection wins; hits add up to the
/// larger count.
fn fuse(own: &mut Contact, other: &Contact) {
    let hits = own.hits.max(other.hits);
    let misses = own.misses.max(other.misses);
    if other.seen > own.seen || (other.seen == own.seen && other.real < own.real) {
        let id = own.id;
        *own = other.clone();
        own.id = id;
    }
    own.hits = hits;
    own.misses = misses;
}
