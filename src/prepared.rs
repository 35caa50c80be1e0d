//! Per-world work done once and shared by every method run on the world: the world itself, the
//! geodesic return field and each method's initial log-probability map.

use crate::maps::probability::initial_log_map;
use crate::methods::PriorMethod;
use crate::planning::geodesic::GeodesicField;
use crate::scenario::{Params, ReturnPath, Scenario};
use crate::world::{GenerateError, WorldSpec, build_world};
use std::sync::{Arc, Mutex};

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
    priors: Mutex<Vec<CachedPrior>>,
}

impl PreparedWorld {
    /// Build the world of `scenario` from `world_seed` and its return field.
    pub fn new(scenario: &Scenario, world_seed: u64) -> Result<Arc<Self>, GenerateError> {
        let params = Params::from_scenario(scenario);
        let world = build_world(scenario, world_seed)?;
        let geodesic = (params.switches.return_path == ReturnPath::Geodesic)
            .then(|| GeodesicField::new(&world, params.r_safe));
        Ok(Arc::new(Self {
            scenario: scenario.clone(),
            params,
            world_seed,
            world,
            geodesic,
            priors: Mutex::new(Vec::new()),
        }))
    }

    /// The initial log-probability map of `method` on this world, computed on first use.
    pub fn prior(&self, method: &dyn PriorMethod) -> Arc<Vec<f32>> {
        let mut cache = self.priors.lock().unwrap_or_else(|e| e.into_inner());
        if let Some((_, m)) = cache.iter().find(|(n, _)| *n == method.name()) {
            return m.clone();
        }
        let map = Arc::new(initial_log_map(&self.world, method, &self.params));
        cache.push((method.name(), map.clone()));
        map
    }
}
