//! Per-world work done once and shared by every method run on the world: the world itself, the
//! geodesic return field and each method's initial log-probability map.

use crate::maps::probability::initial_log_map_from;
use crate::methods::PriorMethod;
use crate::planning::geodesic::GeodesicField;
use crate::planning::viable::ViableSet;
use crate::scenario::ScenarioError;
use crate::scenario::{Params, ReturnPath, Scenario};
use crate::world::sightings::{Prehistory, prehistory};
use crate::world::{GenerateError, WorldSpec, build_world};
use std::path::PathBuf;
use std::sync::{Arc, Mutex};

/// Why a world could not be made ready to fly: every entry point (the plugin group,
/// [`PreparedWorld::new`] and so [`crate::runner::run_mission`], the driver, the batch, the
/// Python package) runs the same checks and returns this error.
#[derive(Debug, thiserror::Error)]
pub enum SetupError {
    /// The scenario is invalid: the same problems, with the same messages, as
    /// `swarmsearch validate` reports.
    #[error("{0}")]
    Scenario(ScenarioError),
    /// The world generator could not meet its constraints for the scenario's seed.
    #[error("scenario {name:?}: {source}")]
    World {
        /// The scenario's name.
        name: String,
        /// Why.
        source: GenerateError,
    },
    /// A UAV taking off from an airport would have no way to fly on within the turn limit, on
    /// the map and R_safe from every no-fly zone (docs/MODEL-NOTES.md, "the viability kernel").
    #[error(
        "scenario {name:?}: a UAV taking off from airport {airport} at ({:.1}, {:.1}) heading \
         {heading_deg:.0} degrees has no move that keeps it on the map and r_safe from every \
         no-fly zone for good within the turn limit phi_max; move the airport or the zone \
         (a corridor must leave room for a 45-degree turn: about 4 cells beside the margin)",
        pos.x, pos.y
    )]
    Trapped {
        /// The scenario's name.
        name: String,
        /// The airport's index.
        airport: usize,
        /// Its position.
        pos: glam::DVec2,
        /// The UAV's heading at take-off, degrees from +x.
        heading_deg: f64,
    },
}

/// A method's initial log-probability map, cached by method name.
type CachedPrior = (&'static str, Arc<Vec<f32>>);

/// A world ready to fly: generated once, shared (behind an `Arc`) by the methods run on it.
#[derive(Debug)]
pub struct PreparedWorld {
    /// The scenario as resolved (the world seed is `world_seed`, not necessarily `scenario.seed`).
    pub scenario: Scenario,
    /// Its constants.
    pub params: Params,
    /// The seed the world and the UAV streams were derived from.
    pub world_seed: u64,
    /// Airports, obstacles and target orbits.
    pub world: WorldSpec,
    /// The return field, when `return_path` is geodesic.
    pub geodesic: Option<GeodesicField>,
    /// The viability kernel of the static constraints (S_p, the map, S_o), which every move is
    /// checked against; `None` when `decision.hard_constraints` is off.
    pub viable: Option<ViableSet>,
    /// The targets before the mission: their sightings (what the swarm knows) and where each
    /// is, and how it moves, at t = 0.
    pub prehistory: Prehistory,
    priors: Mutex<Vec<CachedPrior>>,
}

impl PreparedWorld {
    /// Build the world of `scenario` from `world_seed` and its return field.
    ///
    /// The scenario is validated first, with the checks of `swarmsearch validate`: a
    /// `PreparedWorld` always holds a valid scenario, so every mission flown on it
    /// ([`crate::runner::run_mission`], `SwarmSearchPlugins::from_prepared`, the driver) does.
    pub fn new(scenario: &Scenario, world_seed: u64) -> Result<Arc<Self>, SetupError> {
        Self::build(scenario, world_seed, None)
    }

    /// [`Self::new`], with `method`'s initial map computed alongside the return field (on
    /// rayon's threads, on maps large enough for it to pay) and cached for the first mission
    /// to take. The same world and the same map, bit for bit, as `new` then [`Self::prior`].
    pub fn with_prior(
        scenario: &Scenario,
        world_seed: u64,
        method: &dyn PriorMethod,
    ) -> Result<Arc<Self>, SetupError> {
        Self::build(scenario, world_seed, Some(method))
    }

    fn build(
        scenario: &Scenario,
        world_seed: u64,
        method: Option<&dyn PriorMethod>,
    ) -> Result<Arc<Self>, SetupError> {
        let source = PathBuf::from(format!("scenario {:?}", scenario.name));
        let scenario = &crate::scenario::check(scenario.clone(), None, &source, &[])
            .map_err(SetupError::Scenario)?;
        let params = Params::from_scenario(scenario);
        let world = build_world(scenario, world_seed).map_err(|source| SetupError::World {
            name: scenario.name.clone(),
            source,
        })?;
        let viable = params
            .switches
            .hard_constraints
            .then(|| ViableSet::new(&world, params.r_safe, params.phi_max, params.land_radius));
        if let Some(v) = &viable {
            for (i, (cell, heading)) in crate::world::launch_states(&world, params.uav_count)
                .into_iter()
                .enumerate()
            {
                if !v.has_way_on(cell, heading, params.phi_max) {
                    let airport = i % world.airports.len();
                    return Err(SetupError::Trapped {
                        name: scenario.name.clone(),
                        airport,
                        pos: world.airports[airport],
                        heading_deg: heading.to_degrees(),
                    });
                }
            }
        }
        let prehistory = prehistory(&world, &params, world_seed);
        let field = || {
            (params.switches.return_path == ReturnPath::Geodesic)
                .then(|| GeodesicField::new(&world, params.r_safe))
        };
        let prior = || {
            method.map(|m| {
                let map = initial_log_map_from(&world, &prehistory.sightings, m, &params);
                (m.name(), Arc::new(map))
            })
        };
        let cells = world.width as usize * world.height as usize;
        let (geodesic, prior) = if crate::maps::worth_threads(cells) {
            rayon::join(field, prior)
        } else {
            (field(), prior())
        };
        Ok(Arc::new(Self {
            scenario: scenario.clone(),
            params,
            world_seed,
            world,
            geodesic,
            viable,
            prehistory,
            priors: Mutex::new(prior.into_iter().collect()),
        }))
    }

    /// The initial log-probability map of `method` for a mission to own: taken out of the cache
    /// (no copy when nothing else holds it), or computed. A later [`Self::prior`] recomputes it,
    /// bit for bit; this keeps a mission's memory at one map, not two.
    pub fn take_prior(&self, method: &dyn PriorMethod) -> Vec<f32> {
        let cached = {
            let mut cache = self.priors.lock().unwrap_or_else(|e| e.into_inner());
            let at = cache.iter().position(|(n, _)| *n == method.name());
            at.map(|i| cache.swap_remove(i).1)
        };
        match cached {
            Some(map) => Arc::try_unwrap(map).unwrap_or_else(|shared| shared.as_ref().clone()),
            None => self.compute_prior(method),
        }
    }

    fn compute_prior(&self, method: &dyn PriorMethod) -> Vec<f32> {
        initial_log_map_from(
            &self.world,
            &self.prehistory.sightings,
            method,
            &self.params,
        )
    }

    /// The prior sightings the swarm flies with under `method`: the sightings, or none when the
    /// method uses none (`uniform`).
    pub fn sightings_for(&self, method: &dyn PriorMethod) -> Vec<Vec<crate::methods::Observation>> {
        if method.uses_sightings() {
            self.prehistory.sightings.clone()
        } else {
            vec![Vec::new(); self.world.targets.len()]
        }
    }

    /// The initial log-probability map of `method` on this world, computed on first use.
    ///
    /// The map is computed outside the cache's lock, so two methods' maps of one world can be
    /// computed at once; should two threads compute the same method's map, both get the same
    /// bits and the first one cached is kept.
    pub fn prior(&self, method: &dyn PriorMethod) -> Arc<Vec<f32>> {
        let cached = |cache: &[CachedPrior]| {
            cache
                .iter()
                .find(|(n, _)| *n == method.name())
                .map(|(_, m)| m.clone())
        };
        if let Some(m) = cached(&self.priors.lock().unwrap_or_else(|e| e.into_inner())) {
            return m;
        }
        let map = Arc::new(self.compute_prior(method));
        let mut cache = self.priors.lock().unwrap_or_else(|e| e.into_inner());
        if let Some(m) = cached(&cache) {
            return m;
        }
        cache.push((method.name(), map.clone()));
        map
    }
}
