//! Every public entry point validates the scenario the same way, the host's clock stays the
//! host's, and a host system ordered against the step sees the step it follows (issue
//! "Safety holds whatever the planner and whatever the entry point", findings 3-5 and 7).

use bevy_app::{App, FixedUpdate, Update};
use bevy_ecs::prelude::*;
use bevy_time::{Fixed, Time, TimePlugin};
use swarmsearch::metrics::Recording;
use swarmsearch::prelude::*;

fn small() -> Scenario {
    Scenario::builtin("small").unwrap()
}

/// Zero UAVs, a NaN resource, turn limit, R_safe or step, a 1 x 1 map: `PreparedWorld::new`
/// (so `run_mission` and `from_prepared`) refuses each with the validator's message, as the
/// plugin group does, and nothing panics.
#[test]
fn prepared_world_runs_the_validator() {
    type Break = Box<dyn Fn(&mut Scenario)>;
    let cases: Vec<(&str, Break)> = vec![
        ("uavs.count", Box::new(|s| s.uavs.count = 0)),
        ("uavs.resource", Box::new(|s| s.uavs.resource = f64::NAN)),
        ("uavs.phi_max", Box::new(|s| s.uavs.phi_max = f64::NAN)),
        ("uavs.r_safe", Box::new(|s| s.uavs.r_safe = f64::NAN)),
        ("map.step_s", Box::new(|s| s.map.step_s = f64::NAN)),
        (
            "map.width",
            Box::new(|s| {
                s.map.width = 1;
                s.map.height = 1;
            }),
        ),
    ];
    for (field, break_it) in cases {
        let mut s = small();
        break_it(&mut s);
        let err = PreparedWorld::new(&s, 1).expect_err(field);
        let msg = err.to_string();
        assert!(matches!(err, SetupError::Scenario(_)), "{field}: {msg}");
        assert!(msg.contains(field), "{field} named in: {msg}");
        let plugin = SwarmSearchPlugins::new(&s).err().expect(field).to_string();
        assert_eq!(plugin, msg, "{field}: the plugin group says the same");
    }
}

/// A UAV taking off heading into a wall of no-fly zones it cannot turn away from is refused
/// before the mission, not flown through the zone.
#[test]
fn a_world_that_traps_a_uav_at_take_off_is_refused() {
    use swarmsearch::scenario::{ExplicitWorld, ObstacleSpec, WorldSource};
    let mut s = small();
    s.map.width = 60;
    s.map.height = 60;
    // The corner airport (0.5, 0.5) heads for the centre; three zones, each more than R_safe
    // from it, close the corner in: a pocket of about 3 x 3 free cells, too small for a UAV
    // under a 45-degree turn limit to turn round in.
    let zone = |x: f64, y: f64| ObstacleSpec {
        centre: (x, y),
        radius: 2.0,
    };
    s.world = WorldSource::Explicit(ExplicitWorld {
        targets: Vec::new(),
        obstacles: vec![zone(8.0, 0.5), zone(0.5, 8.0), zone(6.5, 6.5)],
    });
    match PreparedWorld::new(&s, 1) {
        Err(e @ SetupError::Trapped { .. }) => {
            let SetupError::Trapped { airport, .. } = e else {
                unreachable!()
            };
            assert_eq!(airport, 0);
            assert!(e.to_string().contains("airport 0"), "{e}");
        }
        Err(e) => panic!("expected a trapped airport, got {e}"),
        Ok(_) => panic!("expected a trapped airport, got a world"),
    }
}

/// The mission the issue found within 3.57 cells of a zone (R_safe 4) keeps R_safe now.
#[test]
fn the_tour_keeps_r_safe_on_the_world_that_broke_it() {
    let mut s = Scenario::builtin("paper").unwrap();
    s.prior.n_scan = 2;
    let w = PreparedWorld::new(&s, 7407131021828977889).unwrap();
    let m = Method::parse("mtpm", "tour").unwrap();
    let out = run_mission(&w, &m, Recording::default());
    assert_eq!(out.summary.incursions, 0);
    assert!(
        out.summary.min_obstacle_distance >= 4.0,
        "{}",
        out.summary.min_obstacle_distance
    );
}

/// By default the plugins never touch the host's fixed timestep; driving it is asked for.
#[test]
fn the_hosts_fixed_timestep_is_the_hosts() {
    let mut app = App::new();
    app.add_plugins(TimePlugin)
        .add_plugins(SwarmSearchPlugins::new(&small()).unwrap());
    app.finish();
    app.cleanup();
    let before = app.world().resource::<Time<Fixed>>().timestep();
    for _ in 0..3 {
        app.update();
    }
    assert_eq!(app.world().resource::<Time<Fixed>>().timestep(), before);

    // Asked for, it drives it, and a tiny speed does not panic.
    let mut app = App::new();
    app.add_plugins(TimePlugin)
        .add_plugins(SwarmSearchPlugins::new(&small()).unwrap());
    app.insert_resource(SimulationControl::driving(100.0).unwrap());
    app.finish();
    app.cleanup();
    app.update();
    assert_eq!(
        app.world().resource::<Time<Fixed>>().timestep(),
        std::time::Duration::from_millis(50)
    );
    app.world_mut()
        .resource_mut::<SimulationControl>()
        .set_speed(1e-20)
        .unwrap();
    app.update();
    assert_eq!(
        app.world().resource::<Time<Fixed>>().timestep(),
        std::time::Duration::MAX
    );
}

#[test]
fn speed_is_validated_and_zero_pauses() {
    let mut c = SimulationControl::default();
    assert!(c.set_speed(-1.0).is_err());
    assert!(c.set_speed(f64::NAN).is_err());
    assert_eq!(c.speed, 1.0, "a refused speed leaves it as it was");
    assert!(SimulationControl::driving(f64::NAN).is_err());
    c.set_speed(0.0).unwrap();
    let mut app = App::new();
    app.add_plugins(
        SwarmSearchPlugins::new(&small())
            .unwrap()
            .in_schedule(Update),
    );
    app.insert_resource(c);
    app.finish();
    app.cleanup();
    for _ in 0..5 {
        app.update();
    }
    assert_eq!(
        app.world().resource::<Mission>().step(),
        0,
        "speed 0 pauses"
    );
    // A negative speed written directly pauses too (it never runs at some default rate).
    app.world_mut().resource_mut::<SimulationControl>().speed = -1.0;
    app.update();
    assert_eq!(app.world().resource::<Mission>().step(), 0);
    app.world_mut().resource_mut::<SimulationControl>().speed = 1.0;
    app.update();
    assert_eq!(app.world().resource::<Mission>().step(), 1);
}

#[derive(Resource, Default)]
struct Seen(Vec<(u32, u32)>);

fn see(metrics: Res<StepMetrics>, mission: Res<Mission>, mut seen: ResMut<Seen>) {
    seen.0.push((metrics.k, mission.step()));
}

/// `.after(SwarmStepSystems)` and `.after(SwarmSystems::Metrics)` in the host's schedule order
/// a host system after the step of the same update: it sees this step's metrics, not the last.
#[test]
fn a_host_system_after_the_step_sees_the_step() {
    for after_metrics in [false, true] {
        for schedule in [0, 1] {
            let mut app = App::new();
            let plugins = SwarmSearchPlugins::new(&small()).unwrap();
            if schedule == 0 {
                app.add_plugins(plugins.in_schedule(Update));
                if after_metrics {
                    app.add_systems(Update, see.after(SwarmSystems::Metrics));
                } else {
                    app.add_systems(Update, see.after(SwarmStepSystems));
                }
            } else {
                app.add_plugins(TimePlugin)
                    .insert_resource(bevy_time::TimeUpdateStrategy::FixedTimesteps(1))
                    .add_plugins(plugins);
                if after_metrics {
                    app.add_systems(FixedUpdate, see.after(SwarmSystems::Metrics));
                } else {
                    app.add_systems(FixedUpdate, see.after(SwarmStepSystems));
                }
            }
            app.init_resource::<Seen>();
            app.finish();
            app.cleanup();
            for _ in 0..20 {
                app.update();
            }
            let seen = &app.world().resource::<Seen>().0;
            assert!(seen.len() >= 10, "{seen:?}");
            for &(k, step) in seen {
                assert_eq!(k, step, "the host system saw step {step}'s metrics as {k}");
            }
            assert!(seen.iter().any(|&(k, _)| k > 0));
        }
    }
}
