//! [`Known`]: what a UAV knows, as a system parameter for planners.

use super::{Contact, Knowledge, LocalMaps, SwarmKnowledge};
use crate::maps::{CoverageMap, PheromoneMap, ProbabilityMap};
use bevy_ecs::prelude::Res;
use bevy_ecs::system::SystemParam;

/// The maps and contacts a UAV plans on: the swarm's (global sharing) or its own (limited
/// communication, `comms.range`).
#[derive(SystemParam)]
pub struct Known<'w> {
    prob: Res<'w, ProbabilityMap>,
    aco: Res<'w, PheromoneMap>,
    cov: Res<'w, CoverageMap>,
    local: Option<Res<'w, LocalMaps>>,
    knowledge: Res<'w, SwarmKnowledge>,
}

impl Known<'_> {
    /// UAV `uav`'s probability map.
    #[inline]
    pub fn prob(&self, uav: u32) -> &ProbabilityMap {
        match &self.local {
            Some(l) => &l.maps[uav as usize].prob,
            None => &self.prob,
        }
    }

    /// UAV `uav`'s pheromone map and the search steps its lazy rise reads.
    #[inline]
    pub fn aco(&self, uav: u32) -> (&PheromoneMap, &CoverageMap) {
        match &self.local {
            Some(l) => {
                let m = &l.maps[uav as usize];
                (&m.aco, &m.cov)
            }
            None => (&self.aco, &self.cov),
        }
    }

    /// What UAV `uav` knows.
    #[inline]
    pub fn of(&self, uav: u32) -> &Knowledge {
        self.knowledge.of(uav)
    }

    /// UAV `uav`'s contacts, in id order.
    #[inline]
    pub fn contacts(&self, uav: u32) -> &[Contact] {
        &self.knowledge.of(uav).contacts
    }

    /// Whether each UAV holds its own knowledge.
    pub fn per_uav(&self) -> bool {
        self.knowledge.per_uav()
    }

    /// The swarm's knowledge, every holder.
    pub fn swarm(&self) -> &SwarmKnowledge {
        &self.knowledge
    }
}
