//! Every built-in planner keeps the guarantee on randomly perturbed paper worlds (fewer or more
//! sightings, a short or long resource, slow or fast targets, more or fewer UAVs, targets and
//! no-fly zones, a wider R_safe): no incursion, no UAV off the map or closer than R_safe to a
//! zone. (The paper's world scaled to 300 x 300 cells so that a case runs in milliseconds.)
//!
//! Separation between UAVs and UAVs lost for lack of resource are not yet zero on these worlds
//! for every planner (docs/EMBEDDING.md, "The guarantee"): the property test does not assert
//! them, and [`fixed_perturbed_worlds_bound_separation_and_losses`] bounds them on 100 fixed
//! worlds by the counts measured there.

use proptest::prelude::*;
use rand::{RngExt, SeedableRng};
use swarmsearch::metrics::Recording;
use swarmsearch::prelude::*;
use swarmsearch::scenario::{GeneratorSpec, WorldSource};

/// Cases (each flown by every built-in planner).
const CASES: u32 = 24;

/// The built-in planners, each with the MTPM prior (`random` and `lawnmower` read none).
const METHODS: [&str; 5] = [
    "mtpm",
    "mtpm+random",
    "mtpm+lawnmower",
    "mtpm+greedy",
    "mtpm+tour",
];

/// A perturbed paper world: `n_scan` sightings, `res` times the scaled resource, target speeds
/// `speed` times the paper's, `uavs` UAVs, `targets` targets, `zones` zones and R_safe `r_safe`.
#[allow(clippy::too_many_arguments)]
fn scenario(
    seed: u64,
    n_scan: u32,
    res: f64,
    speed: f64,
    uavs: u32,
    targets: u32,
    zones: u32,
    r_safe: f64,
) -> Scenario {
    let mut s = Scenario::builtin("paper").unwrap();
    s.name = "perturbed".into();
    s.seed = seed;
    s.map.width = 300;
    s.map.height = 300;
    s.prior.n_scan = n_scan;
    s.uavs.count = uavs;
    s.uavs.resource = 720.0 * res;
    s.uavs.r_safe = r_safe;
    s.uavs.r_rep = r_safe + 6.0;
    s.sensing.r_uav = 15.0;
    s.world = WorldSource::Generated(GeneratorSpec {
        targets,
        obstacles: zones,
        target_radius: (6.0, 15.0),
        target_speed: (0.4 * speed, 0.7 * speed),
        obstacle_radius: (6.0, 15.0),
        max_tries: 200,
        connected_check: None,
    });
    s
}

fn perturbed() -> impl Strategy<Value = Scenario> {
    (
        (1u32..=5, 0.3f64..1.5, 0.5f64..1.6, any::<u64>()),
        (2u32..=10, 3u32..=14, 3u32..=12, 4.0f64..7.0),
    )
        .prop_map(
            |((n_scan, res, speed, seed), (uavs, targets, zones, r_safe))| {
                scenario(seed, n_scan, res, speed, uavs, targets, zones, r_safe)
            },
        )
}

/// The same perturbations, drawn from a fixed seed: 100 worlds, each flown by every built-in
/// planner. No incursion; separation steps and UAVs lost, summed over the worlds, no more than
/// measured when the airports' discs and giving way came in (8 and 3: `random` 8 and 2, `tour`
/// 0 and 1; before them 66 and 5). Worlds the generator cannot draw are skipped.
#[test]
fn fixed_perturbed_worlds_bound_separation_and_losses() {
    let mut rng = rand_pcg::Pcg64::seed_from_u64(1);
    let (mut separations, mut lost, mut worlds) = (0, 0, 0);
    for _ in 0..100 {
        let seed = rng.random();
        let n_scan = rng.random_range(1..=5);
        let uavs = rng.random_range(2..=10);
        let res = rng.random_range(0.3..1.5);
        let r_safe = rng.random_range(4.0..7.0);
        let speed = rng.random_range(0.5..1.6);
        let targets = rng.random_range(3..=14);
        let zones = rng.random_range(3..=12);
        let s = scenario(seed, n_scan, res, speed, uavs, targets, zones, r_safe);
        let Ok(w) = PreparedWorld::new(&s, s.seed) else {
            continue;
        };
        worlds += 1;
        for m in METHODS {
            let method = Method::parse(m, "aco_apf").unwrap();
            let r = run_mission(&w, &method, Recording::default()).summary;
            assert_eq!(r.incursions, 0, "{m} seed {seed}: incursions");
            if r.separation_violations > 0 || r.lost > 0 {
                eprintln!(
                    "{m} seed {seed}: {} separation steps, {} lost",
                    r.separation_violations, r.lost
                );
            }
            separations += r.separation_violations;
            lost += r.lost;
        }
    }
    assert!(worlds >= 90, "only {worlds} of 100 worlds drawn");
    assert!(separations <= 8, "{separations} separation steps");
    assert!(lost <= 3, "{lost} UAVs lost");
}

proptest! {
    #![proptest_config(ProptestConfig { cases: CASES, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn built_in_planners_keep_the_guarantee_on_perturbed_worlds(s in perturbed()) {
        // A world the generator cannot draw is an error, not a case.
        let Ok(w) = PreparedWorld::new(&s, s.seed) else { return Ok(()); };
        for m in METHODS {
            let method = Method::parse(m, "aco_apf").unwrap();
            let out = run_mission(&w, &method, Recording::default());
            let r = &out.summary;
            prop_assert_eq!(r.incursions, 0, "{} seed {}: incursions", m, s.seed);
            prop_assert!(r.min_obstacle_distance >= s.uavs.r_safe, "{} seed {}: {}", m, s.seed, r.min_obstacle_distance);
            if r.separation_violations > 0 || r.lost > 0 {
                eprintln!("{m} seed {} uavs {}: {} separation steps, {} lost", s.seed, s.uavs.count, r.separation_violations, r.lost);
            }
        }
    }
}
