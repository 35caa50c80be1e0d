//! The planners: the paper's method keeps its name and its flight, the others fly what their
//! files say, and the core keeps its rules whatever a planner of your own asks for.

use bevy_app::{App, Update};
use bevy_ecs::prelude::*;
use swarmsearch::prelude::*;

fn small() -> Scenario {
    Scenario::builtin("small").unwrap()
}

#[test]
fn a_method_is_a_prior_and_a_planner() {
    let m = Method::parse("mtpm", "aco_apf").unwrap();
    assert_eq!(
        (m.name(), m.prior().name(), m.planner().name()),
        ("mtpm", "mtpm", "aco_apf")
    );
    let m = Method::parse("uniform+lawnmower", "aco_apf").unwrap();
    assert_eq!(
        (m.name(), m.prior().name(), m.planner().name()),
        ("uniform+lawnmower", "uniform", "lawnmower")
    );
    // A bare prior takes the default planner, and the paper's planner keeps the bare name.
    assert_eq!(Method::parse("tpm", "tour").unwrap().name(), "tpm+tour");
    assert_eq!(Method::parse("tpm+aco_apf", "tour").unwrap().name(), "tpm");
    let e = Method::parse("mtpm+tourr", "aco_apf").unwrap_err();
    assert!(
        e.contains("tourr") && e.contains("lawnmower") && e.contains("tour"),
        "{e}"
    );
    let e = Method::parse("tmp", "aco_apf").unwrap_err();
    assert!(
        e.contains("tmp") && e.contains("mtpm_axis") && e.contains("uniform"),
        "{e}"
    );
}

#[test]
fn the_paper_method_is_the_prior_with_aco_apf() {
    let s = small();
    let w = PreparedWorld::new(&s, s.seed).unwrap();
    let a = run_mission(&w, &swarmsearch::methods::Mtpm, Recording::default());
    let b = run_mission(
        &w,
        Method::parse("mtpm+aco_apf", "tour").unwrap(),
        Recording::default(),
    );
    assert_eq!(a.record.tracks, b.record.tracks);
    assert_eq!(a.summary.method, "mtpm");
    assert_eq!(
        (a.summary.prior.as_str(), a.summary.planner.as_str()),
        ("mtpm", "aco_apf")
    );
}

/// The tour on the paper's world 7 (a world it was developed on): every target, the last of
/// them well before the paper's planner has flown half its mission, every UAV home, no step
/// inside R_safe of an obstacle or of another UAV.
#[test]
fn tour_captures_every_target_of_paper_world_7() {
    let s = Scenario::builtin("paper").unwrap();
    let w = PreparedWorld::new(&s, 7).unwrap();
    let out = run_mission(
        &w,
        Method::parse("mtpm+tour", "aco_apf").unwrap(),
        Recording::default(),
    );
    let r = &out.summary;
    assert_eq!(r.captured, 10);
    assert!(
        r.last_capture_step.unwrap() <= 800,
        "last capture at {:?}",
        r.last_capture_step
    );
    assert_eq!(
        (r.landed, r.lost, r.incursions, r.separation_violations),
        (4, 0, 0, 0)
    );
    assert!(r.planned_share > 0.3 && r.fallback_share == 0.0, "{r:?}");
    // Without sightings (the uniform prior) it can only search: far fewer captures.
    let blind = run_mission(
        &w,
        Method::parse("uniform+tour", "aco_apf").unwrap(),
        Recording::NOTHING,
    );
    assert!(blind.summary.captured < 10, "{:?}", blind.summary);
}

/// A planner of your own that asks for the move behind the UAV (outside the turn limit of
/// eq. 2) every step, and for none at all every fifth step.
fn backwards(mission: Res<Mission>, mut uavs: Query<(&Uav, &mut Steering)>) {
    for (uav, mut steer) in &mut uavs {
        if uav.mode == UavMode::Searching {
            let ahead = IVec2::new(
                uav.heading.cos().round() as i32,
                uav.heading.sin().round() as i32,
            );
            steer.next = (!mission.step().is_multiple_of(5)).then_some(-ahead);
        }
    }
}

#[test]
fn the_core_replaces_the_moves_eq_2_forbids_and_counts_them() {
    let s = small();
    let mut app = App::new();
    app.add_plugins(
        SwarmSearchPlugins::new(&s)
            .unwrap()
            .in_schedule(Update)
            .build()
            .disable::<PlannerPlugin>(),
    )
    .add_systems(SwarmStep, backwards.in_set(SwarmSystems::Decision));
    app.finish();
    app.cleanup();
    let mut last: Vec<(u32, IVec2, f64)> = Vec::new();
    while app.world().resource::<Mission>().ended().is_none() {
        app.update();
        let world = app.world_mut();
        let mut q = world.query::<(&UavId, &Uav, &Steering)>();
        for (id, u, st) in q.iter(world) {
            if let Some(&(_, cell, heading)) = last.iter().find(|(i, ..)| *i == id.0)
                && u.cell != cell
                && matches!(st.kind, DecisionKind::Overridden | DecisionKind::Custom)
            {
                // Every move a Searching UAV made is within the turn limit of its heading.
                let d = u.cell - cell;
                let turn = swarmsearch::planning::moves::angle_between(
                    swarmsearch::planning::moves::move_angle(d),
                    heading,
                );
                assert!(
                    turn <= std::f64::consts::FRAC_PI_4 + 1e-9,
                    "UAV {} turned {turn}",
                    id.0
                );
                assert_eq!(
                    st.kind,
                    DecisionKind::Overridden,
                    "a backward move was never allowed"
                );
            }
        }
        last = q
            .iter(world)
            .map(|(id, u, _)| (id.0, u.cell, u.heading))
            .collect();
    }
    let rec = app.world().resource::<Recorder>();
    let over = rec.decisions[DecisionKind::Overridden.index()];
    assert!(over > 50, "overridden {over}");
    assert_eq!(rec.decisions[DecisionKind::Custom.index()], 0);
    assert_eq!(rec.incursions, 0);
}
