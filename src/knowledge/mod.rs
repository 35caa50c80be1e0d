//! What the swarm knows, as opposed to what is true: its contacts (detections, real or false,
//! with where and when), the captures it has heard of, and, under limited communication, each
//! UAV's own maps and what it last heard of the others. Planners read this ([`Known`]), never
//! the targets themselves.
//!
//! With the paper's global sharing there is one holder of knowledge for the whole swarm and the
//! maps are the mission's ([`crate::maps`]). With a communication range (`comms.range`) every
//! UAV holds its own: its own probability and pheromone maps, started from the prior and updated
//! by its own sensor discs and by the discs it receives from UAVs in range. A disc is applied
//! once per UAV: each UAV keeps, for every other UAV m, how many of m's discs it has applied
//! (m's discs reach it in order, so that is all it needs), and an exchange applies the ones the
//! neighbour had and it lacked ([`DiscLog`]). The probability map's update is a product over
//! discs, so a UAV's map is exactly the prior times the factors of the discs it knows of,
//! whatever the order they came in (up to f32 rounding); the pheromone's clamped rise is not, and
//! a received disc marks its cells as searched when it arrives.

pub mod contact;
mod view;

pub use contact::Contact;
pub use view::Known;

use crate::maps::{CoverageMap, PheromoneMap, ProbabilityMap};
use bevy_ecs::prelude::Resource;
use glam::{DVec2, IVec2};

/// A capture the holder has heard of.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KnownCapture {
    /// The target (a UAV that captures a target knows which it is).
    pub target: u32,
    /// Where.
    pub pos: DVec2,
    /// When.
    pub step: u32,
}

/// What a holder last heard of a UAV.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Peer {
    /// Its cell centre then.
    pub pos: DVec2,
    /// The step it was there.
    pub step: u32,
    /// Its resource then.
    pub resource: f64,
    /// Whether it was Searching then.
    pub searching: bool,
}

/// One holder's knowledge: the whole swarm's under global sharing, one UAV's under limited
/// communication.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Knowledge {
    /// Contacts, in id order.
    pub contacts: Vec<Contact>,
    /// Captures heard of, in the order heard.
    pub captures: Vec<KnownCapture>,
    /// Contacts dropped (looked at again and not found), with the step: an exchange does not
    /// bring them back.
    pub dropped: Vec<(u32, u32)>,
    /// What it last heard of each UAV (limited communication only; empty otherwise).
    pub peers: Vec<Option<Peer>>,
    /// For each UAV m, how many of m's discs this holder's maps include (limited communication
    /// only).
    pub clock: Vec<u32>,
}

impl Knowledge {
    /// Whether it knows that `target` is captured.
    pub fn knows_captured(&self, target: u32) -> bool {
        self.captures.iter().any(|c| c.target == target)
    }

    /// The contact with id `id`.
    pub fn contact(&self, id: u32) -> Option<&Contact> {
        self.contacts.iter().find(|c| c.id == id)
    }

    /// Keep the contacts in id order (after insertions).
    pub(crate) fn sort(&mut self) {
        self.contacts.sort_by_key(|c| c.id);
    }

    /// Drop contact `id` at step `k` (it cannot come back through an exchange).
    pub(crate) fn drop_contact(&mut self, id: u32, k: u32) {
        self.contacts.retain(|c| c.id != id);
        if !self.dropped.iter().any(|d| d.0 == id) {
            self.dropped.push((id, k));
        }
    }

    /// A capture of `target` at `pos`, step `k`: recorded, and the contact it was taken off (the
    /// target's own under persistent tracks, else the nearest unidentified one within `gate` of
    /// `pos`) removed.
    pub(crate) fn record_capture(&mut self, target: u32, pos: DVec2, k: u32, gate: f64) {
        if !self.knows_captured(target) {
            self.captures.push(KnownCapture {
                target,
                pos,
                step: k,
            });
        }
        if let Some(i) = self.contacts.iter().position(|c| c.target == Some(target)) {
            let id = self.contacts[i].id;
            self.drop_contact(id, k);
            return;
        }
        let nearest = self
            .contacts
            .iter()
            .filter(|c| c.target.is_none() && c.seen <= k)
            .map(|c| (c.id, c.predicted(k).distance(pos)))
            .filter(|(_, d)| *d <= gate)
            .min_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)));
        if let Some((id, _)) = nearest {
            self.drop_contact(id, k);
        }
    }
}

/// Every holder of knowledge, and the counter that makes contact ids unique.
#[derive(Debug, Clone, Resource)]
pub struct SwarmKnowledge {
    /// One holder (global sharing) or one per UAV (limited communication).
    pub holders: Vec<Knowledge>,
    per_uav: bool,
    next_id: u32,
}

impl SwarmKnowledge {
    /// `uavs` holders when `per_uav`, else one; contact ids start at `first_id` (under
    /// persistent tracks, after the targets' indices).
    pub fn new(per_uav: bool, uavs: usize, first_id: u32) -> Self {
        let holders = if per_uav {
            (0..uavs)
                .map(|_| Knowledge {
                    peers: vec![None; uavs],
                    clock: vec![0; uavs],
                    ..Knowledge::default()
                })
                .collect()
        } else {
            vec![Knowledge::default()]
        };
        Self {
            holders,
            per_uav,
            next_id: first_id,
        }
    }

    /// Whether each UAV holds its own knowledge.
    pub fn per_uav(&self) -> bool {
        self.per_uav
    }

    /// The index of UAV `uav`'s holder.
    #[inline]
    pub fn holder_of(&self, uav: u32) -> usize {
        if self.per_uav { uav as usize } else { 0 }
    }

    /// What UAV `uav` knows.
    #[inline]
    pub fn of(&self, uav: u32) -> &Knowledge {
        &self.holders[self.holder_of(uav)]
    }

    /// A fresh contact id.
    pub(crate) fn fresh_id(&mut self) -> u32 {
        let id = self.next_id;
        self.next_id += 1;
        id
    }
}

/// One UAV's own maps under limited communication.
#[derive(Debug, Clone)]
pub struct LocalMap {
    /// Its probability map.
    pub prob: ProbabilityMap,
    /// Its pheromone map.
    pub aco: PheromoneMap,
    /// Its search steps (the pheromone's lazy rise reads them).
    pub cov: CoverageMap,
}

/// Each UAV's own maps (limited communication only).
#[derive(Debug, Clone, Resource)]
pub struct LocalMaps {
    /// UAV i's maps.
    pub maps: Vec<LocalMap>,
}

/// Every UAV's sensor discs, in order: (step, cell).
#[derive(Debug, Clone, Resource, Default)]
pub struct DiscLog {
    /// UAV m's discs.
    pub discs: Vec<Vec<(u32, IVec2)>>,
}

/// Bytes of memory the per-UAV maps of limited communication take: 12 a cell a UAV (ln P, the
/// pheromone, the search steps). See `docs/PERFORMANCE.md`.
pub fn per_uav_map_bytes(cells: u64, uavs: u64) -> u64 {
    cells * uavs * crate::scenario::PER_UAV_BYTES_PER_CELL
}

/// Where the contacts of `contacts` (a UAV's, in id order) are expected at step `k`, into `out`.
pub fn contact_positions(contacts: &[Contact], k: u32, out: &mut Vec<DVec2>) {
    out.clear();
    out.extend(contacts.iter().map(|c| c.predicted(k)));
}
