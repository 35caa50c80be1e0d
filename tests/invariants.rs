//! Invariants checked after every step of whole missions: scenarios/small.ron and three
//! generated 300 x 300 worlds, default profile.

use bevy_app::{App, Update};
use glam::{DVec2, IVec2};
use std::collections::HashMap;
use std::path::Path;
use std::sync::Arc;
use swarmsearch::agents::{Target, TargetId, Uav, UavId, UavMode};
use swarmsearch::maps::{CoverageMap, PheromoneMap, ProbabilityMap};
use swarmsearch::methods::{Method, PriorMethod};
use swarmsearch::metrics::Recorder;
use swarmsearch::mission::Mission;
use swarmsearch::planning::moves::centre;
use swarmsearch::plugin::SwarmSearchPlugins;
use swarmsearch::prepared::PreparedWorld;
use swarmsearch::scenario::{Scenario, WorldSource, load_scenario};

fn scenario(name: &str) -> Scenario {
    let path = format!("{}/scenarios/{name}", env!("CARGO_MANIFEST_DIR"));
    load_scenario(Path::new(&path)).expect("shipped scenarios are valid")
}

/// paper.ron shrunk: 300 x 300, 5 targets, 6 obstacles, resource 800.
fn generated(seed: u64) -> Scenario {
    let mut s = scenario("paper.ron");
    s.map.width = 300;
    s.map.height = 300;
    s.uavs.resource = 800.0;
    s.seed = seed;
    match &mut s.world {
        WorldSource::Generated(g) => {
            g.targets = 5;
            g.obstacles = 6;
        }
        WorldSource::Explicit(_) => panic!("paper.ron is generated"),
    }
    s
}

struct Snapshot {
    uavs: Vec<(u32, Uav)>,
    targets: Vec<(u32, Target)>,
}

fn snapshot(app: &mut App) -> Snapshot {
    let world = app.world_mut();
    let mut q = world.query::<(&UavId, &Uav)>();
    let mut uavs: Vec<_> = q.iter(world).map(|(id, u)| (id.0, u.clone())).collect();
    uavs.sort_by_key(|(id, _)| *id);
    let mut q = world.query::<(&TargetId, &Target)>();
    let mut targets: Vec<_> = q.iter(world).map(|(id, t)| (id.0, t.clone())).collect();
    targets.sort_by_key(|(id, _)| *id);
    Snapshot { uavs, targets }
}

fn recomputed_sum(prob: &ProbabilityMap) -> f64 {
    prob.log_p().iter().map(|&l| libm::exp(f64::from(l))).sum()
}

/// Fly `method` on `prepared`, checking every invariant after every update. Returns the record.
fn check_mission(prepared: &Arc<PreparedWorld>, method: &'static dyn PriorMethod) -> Recorder {
    check_method(prepared, Method::from(method), true)
}

/// [`check_mission`] for any method; `strict` also asks that no UAV is lost, every UAV lands
/// and no step ends inside R_safe of an obstacle (all but the random walk manage that).
fn check_method(prepared: &Arc<PreparedWorld>, method: Method, strict: bool) -> Recorder {
    let p = prepared.params.clone();
    let world_spec = prepared.world.clone();
    let mut app = App::new();
    app.add_plugins(
        SwarmSearchPlugins::from_prepared(prepared.clone(), method).in_schedule(Update),
    );
    app.finish();
    app.cleanup();

    let (sum0, mut last_sum, mut last_recomputed) = {
        let prob = app.world().resource::<ProbabilityMap>();
        let r = recomputed_sum(prob);
        assert!(
            (prob.initial_total() - r).abs() <= 1e-9 * r.max(1e-300),
            "sum0 {} vs {r}",
            prob.initial_total()
        );
        (prob.initial_total(), prob.running_total().unwrap(), r)
    };
    assert!(sum0 > 0.0);
    let mut last_coverage = 0u64;
    let mut landed_at: HashMap<u32, IVec2> = HashMap::new();
    let mut lost_at: HashMap<u32, IVec2> = HashMap::new();
    let mut captured_at: HashMap<u32, DVec2> = HashMap::new();
    let mut last_resource: HashMap<u32, f64> = HashMap::new();
    let sample: Vec<usize> = (0..(p.width * p.height) as usize).step_by(97).collect();
    let mut steps = 0u32;

    while app.world().resource::<Mission>().ended().is_none() {
        app.update();
        steps += 1;
        let k = app.world().resource::<Mission>().step();
        assert_eq!(k, steps, "one update, one step");

        // Probability: ln P finite, sums never rise.
        {
            let prob = app.world().resource::<ProbabilityMap>();
            if let Some(i) = prob.log_p().iter().position(|l| !l.is_finite()) {
                panic!("step {k}: ln P[{i}] = {}", prob.log_p()[i]);
            }
            assert!(
                prob.running_total().unwrap() <= last_sum,
                "step {k}: sum P rose {last_sum} -> {}",
                prob.running_total().unwrap()
            );
            let r = recomputed_sum(prob);
            assert!(
                r <= last_recomputed,
                "step {k}: recomputed sum P rose {last_recomputed} -> {r}"
            );
            assert!(
                (prob.running_total().unwrap() - r).abs() <= 1e-4 * sum0,
                "step {k}: incremental sum {} vs recomputed {r}",
                prob.running_total().unwrap()
            );
            last_sum = prob.running_total().unwrap();
            last_recomputed = r;
        }
        // Pheromone within [aco_min, aco_max].
        {
            let aco = app.world().resource::<PheromoneMap>();
            let searched = app.world().resource::<CoverageMap>();
            for &i in &sample {
                let v = aco.get(searched, i, k);
                assert!(
                    (p.aco_min as f32..=p.aco_max as f32).contains(&v),
                    "step {k}: Aco[{i}] = {v}"
                );
            }
        }
        // Coverage never falls.
        {
            let cov = app.world().resource::<CoverageMap>();
            assert!(cov.count() >= last_coverage, "step {k}: coverage fell");
            last_coverage = cov.count();
        }

        let snap = snapshot(&mut app);
        for (id, u) in &snap.uavs {
            // No flying UAV's cell centre inside an obstacle.
            if u.mode.flying() && strict {
                let c = world_spec.clearance(centre(u.cell));
                assert!(
                    c > 0.0,
                    "step {k}: UAV {id} inside an obstacle (clearance {c}) at {}",
                    u.cell
                );
                assert!(
                    u.cell.x >= 0
                        && u.cell.y >= 0
                        && (u.cell.x as u32) < p.width
                        && (u.cell.y as u32) < p.height,
                    "step {k}: UAV {id} off the map at {}",
                    u.cell
                );
            }
            // Resource never rises, never negative, and accounts for the distance flown.
            assert!(
                u.resource >= 0.0,
                "step {k}: UAV {id} resource {}",
                u.resource
            );
            assert!(
                (u.resource + u.flown - p.resource).abs() <= 1e-6,
                "step {k}: UAV {id} e + flown != E"
            );
            if let Some(&r) = last_resource.get(id) {
                assert!(u.resource <= r, "step {k}: UAV {id} resource rose");
            }
            last_resource.insert(*id, u.resource);
            // Landed UAVs stay landed, in the same cell; lost UAVs stay lost and still.
            match landed_at.get(id) {
                Some(cell) => {
                    assert_eq!(u.mode, UavMode::Landed, "step {k}: UAV {id} left Landed");
                    assert_eq!(u.cell, *cell, "step {k}: landed UAV {id} moved");
                }
                None if u.mode == UavMode::Landed => {
                    let d = world_spec
                        .airports
                        .iter()
                        .map(|a| a.distance(centre(u.cell)))
                        .fold(f64::INFINITY, f64::min);
                    assert!(
                        d <= p.land_radius,
                        "step {k}: UAV {id} landed {d} from an airport"
                    );
                    landed_at.insert(*id, u.cell);
                }
                None => {}
            }
            match lost_at.get(id) {
                Some(cell) => {
                    assert_eq!(u.mode, UavMode::Lost, "step {k}: UAV {id} left Lost");
                    assert_eq!(u.cell, *cell, "step {k}: lost UAV {id} moved");
                }
                None if u.mode == UavMode::Lost => {
                    lost_at.insert(*id, u.cell);
                }
                None => {}
            }
        }
        // A captured target never moves again.
        for (id, t) in &snap.targets {
            match (t.captured, captured_at.get(id)) {
                (Some(_), Some(pos)) => {
                    assert_eq!(t.pos, *pos, "step {k}: captured target {id} moved")
                }
                (Some(at), None) => {
                    assert_eq!(
                        at, k,
                        "target {id} captured at {at}, first seen captured at {k}"
                    );
                    captured_at.insert(*id, t.pos);
                }
                (None, Some(_)) => panic!("step {k}: target {id} uncaptured"),
                (None, None) => {}
            }
        }
        assert!(steps <= p.max_steps, "ran past max_steps");
    }

    let ended = app.world().resource::<Mission>().ended().expect("ended");
    assert!(!ended.timed_out, "mission timed out at {}", ended.step);
    let rec = app
        .world_mut()
        .remove_resource::<Recorder>()
        .expect("recorder");
    assert_eq!(rec.captures.len(), captured_at.len());
    if !strict {
        return rec;
    }
    let snap = snapshot(&mut app);
    for (id, u) in &snap.uavs {
        assert_eq!(u.mode, UavMode::Landed, "UAV {id} ended {:?}", u.mode);
        assert!(u.resource >= 0.0);
    }
    assert_eq!(rec.landings.len() as u32, p.uav_count);
    assert!(rec.lost.is_empty());
    assert_eq!(rec.incursions, 0, "incursions under the default profile");
    assert!(
        rec.min_obstacle_distance >= p.r_safe,
        "min obstacle distance {}",
        rec.min_obstacle_distance
    );
    assert_eq!(rec.separations, 0, "two UAVs closer than R_safe");
    rec
}

/// Every built-in planner keeps the invariants, and all but the random walk the hard
/// constraints too, on the small world and two generated ones, with a prior that has
/// sightings and one that has none.
#[test]
fn every_planner_keeps_the_invariants() {
    let small = scenario("small.ron");
    let worlds = [
        PreparedWorld::new(&small, small.seed).expect("explicit world"),
        PreparedWorld::new(&generated(1), 1).expect("world generates"),
        PreparedWorld::new(&generated(2), 2).expect("world generates"),
    ];
    for w in &worlds {
        for spec in [
            "mtpm+lawnmower",
            "uniform+lawnmower",
            "mtpm+greedy",
            "uniform+greedy",
            "mtpm+tour",
            "tpm+tour",
            "uniform+tour",
        ] {
            let rec = check_method(w, Method::parse(spec, "aco_apf").unwrap(), true);
            if spec.ends_with("tour") && !spec.starts_with("uniform") {
                assert_eq!(
                    rec.captures.len(),
                    w.world.targets.len(),
                    "{spec}: every target"
                );
            }
        }
        check_method(
            w,
            Method::parse("uniform+random", "aco_apf").unwrap(),
            false,
        );
    }
}

#[test]
fn small_ron_invariants_mtpm() {
    let s = scenario("small.ron");
    let prepared = PreparedWorld::new(&s, s.seed).expect("explicit world");
    let rec = check_mission(&prepared, &swarmsearch::methods::Mtpm);
    assert_eq!(rec.steps.len(), rec.steps.last().unwrap().k as usize);
}

#[test]
fn small_ron_invariants_tpm_and_axis() {
    let s = scenario("small.ron");
    let prepared = PreparedWorld::new(&s, s.seed).expect("explicit world");
    check_mission(&prepared, &swarmsearch::methods::Tpm);
    check_mission(&prepared, &swarmsearch::methods::MtpmAxis);
}

#[test]
fn generated_world_1() {
    let s = generated(1);
    let prepared = PreparedWorld::new(&s, s.seed).expect("world generates");
    assert_eq!(prepared.world.obstacles.len(), 6);
    assert_eq!(prepared.world.targets.len(), 5);
    check_mission(&prepared, &swarmsearch::methods::Mtpm);
}

#[test]
fn generated_world_2() {
    let s = generated(2);
    let prepared = PreparedWorld::new(&s, s.seed).expect("world generates");
    check_mission(&prepared, &swarmsearch::methods::Mtpm);
}

#[test]
fn generated_world_3_tpm() {
    let s = generated(3);
    let prepared = PreparedWorld::new(&s, s.seed).expect("world generates");
    check_mission(&prepared, &swarmsearch::methods::Tpm);
}

#[test]
fn generated_worlds_respect_the_generator_constraints() {
    for seed in 1..=3 {
        let s = generated(seed);
        let prepared = PreparedWorld::new(&s, s.seed).expect("world generates");
        let w = &prepared.world;
        let p = &prepared.params;
        for (i, o) in w.obstacles.iter().enumerate() {
            assert!(
                (20.0..50.0).contains(&o.radius),
                "obstacle {i} radius {}",
                o.radius
            );
            assert!(
                o.centre.x >= 0.0 && o.centre.x < 300.0 && o.centre.y >= 0.0 && o.centre.y < 300.0
            );
            for a in &w.airports {
                assert!(
                    o.boundary_distance(*a) >= p.r_rep,
                    "obstacle {i} within R_rep of an airport"
                );
            }
        }
        for (i, t) in w.targets.iter().enumerate() {
            assert!((20.0..50.0).contains(&t.rx) && (20.0..50.0).contains(&t.ry));
            let v = t.omega.abs() * (t.rx + t.ry) / 2.0;
            assert!((0.4..0.7).contains(&v), "target {i} speed {v}");
            for q in t.samples(512) {
                assert!(
                    q.x >= 0.0 && q.x <= 300.0 && q.y >= 0.0 && q.y <= 300.0,
                    "orbit {i} leaves the map"
                );
                // The generator checks 256 samples; allow a sliver between them.
                assert!(
                    w.clearance(q) >= p.r_safe - 0.5,
                    "orbit {i} within R_safe of an obstacle"
                );
            }
        }
    }
}
