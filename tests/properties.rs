//! Issue 6, properties: random small worlds keep the model's invariants, and mutated scenario
//! files never make validation or a run panic.

use bevy_app::{App, Update};
use proptest::prelude::*;
use std::path::Path;
use swarmsearch::agents::{Steering, Uav, UavId, UavMode};
use swarmsearch::maps::{CoverageMap, PheromoneMap, ProbabilityMap};
use swarmsearch::metrics::Recording;
use swarmsearch::mission::Mission;
use swarmsearch::planning::decision::DecisionKind;
use swarmsearch::planning::moves::centre;
use swarmsearch::plugin::SwarmSearchPlugins;
use swarmsearch::prepared::PreparedWorld;
use swarmsearch::runner::run_mission;
use swarmsearch::scenario::{GeneratorSpec, Scenario, WorldSource, parse_with_sets};

const CASES: u32 = 64;

/// A random small world: any map from 32 to 256 cells a side, any counts, constants in range.
fn world() -> impl Strategy<Value = Scenario> {
    (
        (
            32u32..=256,
            32u32..=256,
            1u32..=6,
            60.0f64..400.0,
            any::<u64>(),
        ),
        (0.3f64..=std::f64::consts::PI, 1.0f64..4.0, 1.0f64..8.0),
        (0u32..=4, 0u32..=4, 0.0f64..0.9, 0.0f64..0.5, 1.0f64..1.5),
        (0usize..3, any::<bool>(), 5.0f64..20.0),
    )
        .prop_map(
            |((w, h, n, e, seed), (phi, r_safe, extra), (nt, no, lp, la, land), (m, lit, ru))| {
                let mut s = Scenario {
                    name: "prop".into(),
                    seed,
                    method: ["mtpm", "tpm", "mtpm_axis"][m].into(),
                    ..Scenario::default()
                };
                if lit {
                    s.profile = swarmsearch::scenario::Profile::Literal;
                }
                s.max_steps = 600;
                s.map.width = w;
                s.map.height = h;
                s.uavs.count = n;
                s.uavs.resource = e;
                s.uavs.phi_max = phi;
                s.uavs.r_safe = r_safe;
                s.uavs.r_rep = r_safe + extra;
                s.uavs.land_radius = land;
                s.sensing.r_uav = ru;
                s.sensing.lambda_p = lp;
                s.pheromone.lambda = la;
                let side = f64::from(w.min(h));
                s.world = WorldSource::Generated(GeneratorSpec {
                    targets: nt,
                    obstacles: no,
                    target_radius: (side * 0.05 + 1.0, side * 0.15 + 1.0),
                    target_speed: (0.2, 0.6),
                    obstacle_radius: (side * 0.03 + 1.0, side * 0.08 + 1.0),
                    max_tries: 50,
                    connected_check: None,
                });
                s
            },
        )
}

proptest! {
    #![proptest_config(ProptestConfig { cases: CASES, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn random_worlds_keep_the_invariants(s in world()) {
        let valid = swarmsearch::scenario::apply_sets(s.clone(), &[], Path::new("prop"));
        prop_assume!(valid.is_ok());
        // A world whose generator constraints cannot be met is an error, not a panic.
        let Ok(prepared) = PreparedWorld::new(&s, s.seed) else { return Ok(()); };
        let method = swarmsearch::methods::find(&s.method).unwrap();
        let p = prepared.params.clone();
        let hard = p.switches.hard_constraints;
        let mut app = App::new();
        app.add_plugins(SwarmSearchPlugins::from_prepared(prepared.clone(), method).in_schedule(Update));
        app.finish();
        app.cleanup();
        let mut last_sum = app.world().resource::<ProbabilityMap>().running_total().unwrap();
        let mut last_cov = 0u64;
        let mut steps = 0u32;
        let mut inside = Vec::new();
        while app.world().resource::<Mission>().ended().is_none() {
            app.update();
            steps += 1;
            prop_assert!(steps <= p.max_steps, "no hang: past max_steps");
            let k = app.world().resource::<Mission>().step();
            let prob = app.world().resource::<ProbabilityMap>();
            prop_assert!(prob.log_p().iter().all(|l| !l.is_nan() && *l < f32::INFINITY), "step {k}: log P not finite");
            prop_assert!(prob.running_total().unwrap().is_finite() && prob.running_total().unwrap() <= last_sum * (1.0 + 1e-12), "step {k}: sum P rose");
            last_sum = prob.running_total().unwrap();
            let aco = app.world().resource::<PheromoneMap>();
            let searched = app.world().resource::<CoverageMap>();
            for i in (0..(p.width * p.height) as usize).step_by(31) {
                let v = aco.get(searched, i, k);
                prop_assert!((p.aco_min as f32..=p.aco_max as f32).contains(&v), "step {k}: Aco {v}");
            }
            let cov = app.world().resource::<CoverageMap>().count();
            prop_assert!(cov >= last_cov, "step {k}: coverage fell");
            last_cov = cov;
            let world = app.world_mut();
            let mut q = world.query::<(&UavId, &Uav, &Steering)>();
            for (id, u, steer) in q.iter(world) {
                prop_assert!(u.resource >= 0.0, "UAV {} resource {}", id.0, u.resource);
                // A UAV lost for lack of resource has the rest (less than one move) written off.
                if u.mode == UavMode::Lost {
                    prop_assert!(u.resource == 0.0 && u.flown <= p.resource + 1e-6);
                } else {
                    prop_assert!((u.resource + u.flown - p.resource).abs() <= 1e-6, "UAV {}: e + flown != E", id.0);
                }
                // Within R_safe of an obstacle only by the fallback, i.e. when no candidate of
                // eq. (2) was safe this very step.
                if hard && u.mode.flying() && prepared.world.clearance(centre(u.cell)) < p.r_safe {
                    prop_assert!(
                        steer.kind == DecisionKind::Fallback,
                        "step {k}: UAV {} within R_safe of an obstacle after a {:?} decision",
                        id.0,
                        steer.kind
                    );
                    inside.push((k, id.0));
                }
            }
        }
        let ended = app.world().resource::<Mission>().ended().unwrap();
        prop_assert!(ended.step <= p.max_steps);
        // Same seed, same bytes.
        let a = run_mission(&prepared, method, Recording::default());
        let again = PreparedWorld::new(&s, s.seed).unwrap();
        let b = run_mission(&again, method, Recording::default());
        let bytes = |o: &swarmsearch::runner::MissionOutput| (
            swarmsearch::output::csv_bytes(&o.record.steps),
            swarmsearch::output::csv_bytes(&o.record.tracks),
        );
        prop_assert!(bytes(&a) == bytes(&b));
        prop_assert_eq!(a.summary.steps, ended.step);
        prop_assert!(inside.is_empty() || a.summary.fallback_share > 0.0, "within R_safe at {:?} with no fallback decision", inside);
        prop_assert!(a.summary.timed_out || a.summary.landed + a.summary.lost == a.summary.uavs, "ended without every UAV landed or lost");
    }

    #[test]
    fn mutated_scenario_files_never_panic(
        cut in 0usize..2000,
        flips in proptest::collection::vec((0usize..2000, any::<u8>()), 0..4),
        swap in any::<bool>(),
        huge in prop::sample::select(vec!["", "1e308", "-1e308", "4294967296", "0", "-0.0", "inf", "NaN", "1e-320"]),
        which in 0usize..8,
    ) {
        let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/scenarios/small.ron")).unwrap();
        let mut b = text.clone().into_bytes();
        for (i, x) in &flips {
            let n = b.len();
            b[i % n] ^= x;
        }
        let mut t = String::from_utf8_lossy(&b).into_owned();
        if swap {
            t = t.replacen("(60.0, 140.0)", "(140.0, 60.0)", 1).replacen("resource: 500.0", "resource: 0.5", 1);
        }
        if !huge.is_empty() {
            let field = ["count: 4", "resource: 500.0", "r_uav: 30.0", "radius: 22.0", "width: 200", "speed: 0.5", "seed: 1", "phase: 2.0"][which];
            let (name, _) = field.split_once(':').unwrap();
            t = t.replacen(field, &format!("{name}: {huge}"), 1);
        }
        if cut < t.len() && t.is_char_boundary(cut) && cut % 3 == 0 {
            t.truncate(cut);
        }
        match parse_with_sets(&t, Path::new("m.ron"), &[]) {
            Err(e) => { let _ = e.to_string(); }
            Ok(mut s) => {
                // Bound the run's cost; the point is that whatever validates also runs.
                s.max_steps = s.max_steps.min(300);
                s.uavs.count = s.uavs.count.min(8);
                if u64::from(s.map.width) * u64::from(s.map.height) <= 300 * 300
                    && let Ok(prepared) = PreparedWorld::new(&s, s.seed)
                {
                    {
                        let m = swarmsearch::methods::find(&s.method).unwrap();
                        let out = run_mission(&prepared, m, Recording::default());
                        prop_assert!(out.summary.steps <= s.max_steps);
                    }
                }
            }
        }
    }
}
