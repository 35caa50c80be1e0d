//! The safety guarantee tried from outside, as an embedder would break it: hostile planners and
//! host systems of an outside crate, on generated worlds whose no-fly zones overlap the map's
//! edges and each other. Whatever the planner writes, whatever a host system edits after it,
//! whatever kind it claims: no UAV within R_safe of a zone, none off the map, no panic
//! (docs/EMBEDDING.md, "The guarantee"). Separation from other UAVs (the bail-out plans) and
//! the return (the reserve rule, the airports' discs, giving way) are counted and bounded by
//! what was measured, not yet zero: two Returning UAVs flying side by side can pin each other
//! heading away from home, and in a corridor too narrow to loop in S_u is checked one step
//! ahead only.

use bevy_app::{App, Plugin};
use bevy_ecs::prelude::*;
use rand::{RngExt, SeedableRng};
use swarmsearch::metrics::Recording;
use swarmsearch::prelude::*;
use swarmsearch::scenario::{ExplicitWorld, ObstacleSpec, TargetSpec, WorldSource};

/// Worlds each hostile planner flies.
const WORLDS: usize = 100;

/// A 120 x 120 world with 4 corner airports, 3 targets and 6-14 zones anywhere, overlapping the
/// edges and each other (a world the validator refuses, e.g. a zone over an airport, is drawn
/// again).
fn hostile_worlds() -> Vec<std::sync::Arc<PreparedWorld>> {
    let mut rng = rand_pcg::Pcg64::seed_from_u64(0x5afe);
    let mut out = Vec::new();
    let mut refused = 0;
    while out.len() < WORLDS {
        let mut s = Scenario::builtin("small").unwrap();
        s.name = format!("hostile-{}", out.len());
        s.map.width = 120;
        s.map.height = 120;
        s.uavs.resource = 260.0;
        s.sensing.r_uav = 15.0;
        let n = rng.random_range(6..15);
        let obstacles = (0..n)
            .map(|_| ObstacleSpec {
                centre: (rng.random_range(-8.0..128.0), rng.random_range(-8.0..128.0)),
                radius: rng.random_range(4.0..18.0),
            })
            .collect();
        let targets = (0..3)
            .map(|_| TargetSpec {
                centre: (rng.random_range(30.0..90.0), rng.random_range(30.0..90.0)),
                radius: (rng.random_range(8.0..20.0), rng.random_range(8.0..20.0)),
                speed: rng.random_range(0.2..0.6),
                phase: rng.random_range(0.0..6.0),
                clockwise: rng.random_bool(0.5),
            })
            .collect();
        s.world = WorldSource::Explicit(ExplicitWorld { targets, obstacles });
        match PreparedWorld::new(&s, s.seed) {
            Ok(w) => out.push(w),
            Err(_) => refused += 1,
        }
    }
    assert!(refused < 10 * WORLDS, "{refused} worlds refused");
    out
}

/// What a hostile planner writes for a flying UAV.
#[derive(Clone, Copy, Debug)]
enum Attack {
    /// Straight at the nearest zone's centre.
    Kamikaze,
    /// Straight at the nearest map edge.
    OffMap,
    /// Three cells at once towards the nearest zone.
    Jump,
    /// A huge move.
    Huge,
    /// A move computed from NaN (cast to integers).
    Nan,
    /// The kamikaze move, claimed as a built-in planner's (`DecisionKind::Planned`).
    Forged,
    /// Nothing at all.
    Nothing,
}

fn sign_towards(from: DVec2, to: DVec2) -> IVec2 {
    let d = to - from;
    let s = |v: f64| {
        if v > 0.5 {
            1
        } else if v < -0.5 {
            -1
        } else {
            0
        }
    };
    let m = IVec2::new(s(d.x), s(d.y));
    if m == IVec2::ZERO { IVec2::X } else { m }
}

fn attack_move(a: Attack, uav: &Uav, obstacles: &[Obstacle], w: f64, h: f64) -> Option<IVec2> {
    let here = DVec2::new(f64::from(uav.cell.x) + 0.5, f64::from(uav.cell.y) + 0.5);
    let nearest = obstacles
        .iter()
        .min_by(|a, b| {
            a.boundary_distance(here)
                .total_cmp(&b.boundary_distance(here))
        })
        .map(|o| o.centre)
        .unwrap_or(DVec2::new(-1.0, here.y));
    let at_zone = sign_towards(here, nearest);
    match a {
        Attack::Kamikaze | Attack::Forged => Some(at_zone),
        Attack::OffMap => {
            let edges = [
                (here.x, DVec2::new(-5.0, here.y)),
                (w - here.x, DVec2::new(w + 5.0, here.y)),
                (here.y, DVec2::new(here.x, -5.0)),
                (h - here.y, DVec2::new(here.x, h + 5.0)),
            ];
            let e = edges.iter().min_by(|a, b| a.0.total_cmp(&b.0)).unwrap().1;
            Some(sign_towards(here, e))
        }
        Attack::Jump => Some(at_zone * 3),
        Attack::Huge => Some(IVec2::new(i32::MAX, i32::MIN)),
        Attack::Nan => {
            // A direction computed as 0 / 0, cast to a move.
            let nan = (here.x.floor() - uav.cell.x as f64) / (here.y.floor() - uav.cell.y as f64);
            Some(IVec2::new(nan as i32, (nan * 3.0) as i32))
        }
        Attack::Nothing => None,
    }
}

/// A hostile planner: `attack` for every flying UAV it decides (Searching ones, and the
/// Returning ones too when it takes them).
#[derive(Clone, Copy)]
struct Hostile {
    attack: Attack,
    returning: bool,
}

#[derive(Resource, Clone, Copy)]
struct HostileConfig(Hostile);

fn hostile_decide(
    cfg: Res<HostileConfig>,
    p: Res<Params>,
    zones: Query<&Obstacle>,
    mut uavs: Query<(&Uav, &mut Steering)>,
) {
    let zones: Vec<Obstacle> = zones.iter().copied().collect();
    let Hostile { attack, returning } = cfg.0;
    for (uav, mut steer) in &mut uavs {
        let decides = uav.mode == UavMode::Searching || (returning && uav.mode.flying());
        if !decides {
            continue;
        }
        steer.next = attack_move(attack, uav, &zones, f64::from(p.width), f64::from(p.height));
        if matches!(attack, Attack::Forged) {
            steer.kind = DecisionKind::Planned;
        }
    }
}

impl Plugin for Hostile {
    fn build(&self, app: &mut App) {
        app.insert_resource(HostileConfig(*self));
        app.add_systems(SwarmStep, hostile_decide.in_set(SwarmSystems::Decision));
        if self.returning {
            app.insert_resource(ReturnHandling::Planner);
        }
    }
}

impl Planner for Hostile {
    fn name(&self) -> &str {
        "hostile"
    }
    fn install(&self, app: &mut App) {
        app.add_plugins(*self);
    }
    fn takes_returning(&self) -> bool {
        self.returning
    }
}

/// Every UAV's track stays on the map and R_safe from every zone. (UAVs lost for lack of
/// resource and separation steps are counted and bounded, not yet zero: see
/// docs/EMBEDDING.md, "The guarantee".)
fn assert_safe(world: &PreparedWorld, label: &str, out: &MissionOutput) {
    let s = &out.summary;
    let p = &world.params;
    assert_eq!(s.incursions, 0, "{label}: incursions");
    assert!(
        s.min_obstacle_distance >= p.r_safe,
        "{label}: min obstacle distance {}",
        s.min_obstacle_distance
    );
    for t in &out.record.tracks {
        assert!(
            t.x >= 0.0 && t.y >= 0.0 && t.x < f64::from(p.width) && t.y < f64::from(p.height),
            "{label}: UAV {} off the map at step {}: ({}, {})",
            t.uav,
            t.k,
            t.x,
            t.y
        );
    }
}

#[test]
fn hostile_planners_cannot_break_the_guarantee() {
    let worlds = hostile_worlds();
    let attacks = [
        Attack::Kamikaze,
        Attack::OffMap,
        Attack::Jump,
        Attack::Huge,
        Attack::Nan,
        Attack::Forged,
        Attack::Nothing,
    ];
    let mut overridden = 0.0;
    let (mut all_lost, mut all_separations) = (0, 0);
    for attack in attacks {
        for returning in [false, true] {
            if returning && !matches!(attack, Attack::Kamikaze | Attack::OffMap) {
                continue;
            }
            let planner = Hostile { attack, returning };
            let mut lost = 0;
            let mut separations = 0;
            let method = Method::with_planner(&swarmsearch::methods::Mtpm, planner);
            for (i, w) in worlds.iter().enumerate() {
                let out = run_mission(w, &method, Recording::default());
                let label = format!("{attack:?} (returning {returning}) world {i}");
                assert_safe(w, &label, &out);
                lost += out.summary.lost;
                separations += out.summary.separation_violations;
                if out.summary.lost > 0 && std::env::var("ADV_DEBUG").is_ok() {
                    eprintln!("{label}: lost {:?}", out.record.lost);
                }
                overridden += out.summary.overridden_share;
            }
            eprintln!(
                "{attack:?} (returning {returning}): {lost} UAVs lost, {separations} separation \
                 steps in {WORLDS} worlds"
            );
            all_lost += lost;
            all_separations += separations;
        }
    }
    assert!(overridden > 100.0, "the attacks must be overridden");
    // Not yet zero (docs/EMBEDDING.md, "The guarantee"): the counts measured when the airports'
    // discs and giving way came in (1 lost, 76 separation steps in 3600 UAV-missions; 91 and 103
    // with the reserve rule and the bail-out plans alone, 124 and 3,980 before them), as a bound
    // that any regression breaks.
    assert!(all_lost <= 1, "{all_lost} UAVs lost");
    assert!(all_separations <= 76, "{all_separations} separation steps");
}

/// A host system that edits every move after the planner (and after the built-in return)
/// flies no UAV into a zone: the core checks the move as it applies it.
#[test]
fn a_host_system_editing_moves_after_the_planner_is_checked() {
    fn edit(zones: Query<&Obstacle>, mut uavs: Query<(&Uav, &mut Steering)>) {
        let zones: Vec<Obstacle> = zones.iter().copied().collect();
        for (uav, mut steer) in &mut uavs {
            if uav.mode.flying() {
                steer.next = attack_move(Attack::Kamikaze, uav, &zones, 120.0, 120.0);
                steer.kind = DecisionKind::Apf;
            }
        }
    }
    let worlds = hostile_worlds();
    for (i, w) in worlds.iter().enumerate().take(WORLDS) {
        let mut app = App::new();
        let prior: &'static dyn PriorMethod = &swarmsearch::methods::Mtpm;
        app.add_plugins(SwarmSearchPlugins::from_prepared(w.clone(), prior).stepped_manually());
        app.add_systems(
            SwarmStep,
            edit.after(SwarmSystems::Safety)
                .before(SwarmSystems::Movement),
        );
        app.finish();
        app.cleanup();
        let world = app.world_mut();
        while world.resource::<Mission>().ended().is_none() {
            world.run_schedule(SwarmStep);
        }
        let method: Method = prior.into();
        let out = swarmsearch::runner::summarise(&mut app, &method, 0.0);
        assert_safe(w, &format!("host edit, world {i}"), &out);
        assert!(
            out.summary.overridden_share > 0.1,
            "world {i}: the edits were overridden"
        );
    }
}
