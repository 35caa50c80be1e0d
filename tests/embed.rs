//! Embedding the plugin in another Bevy app: its messages reach the host's own systems, one
//! `app.update()` is one step, and the counts agree with the mission's Recorder.

use bevy_app::{App, PostUpdate, Update};
use bevy_ecs::prelude::*;
use std::path::Path;
use swarmsearch::prelude::*;

/// The host's own tally of the plugin's messages.
#[derive(Resource, Default, Debug)]
struct Tally {
    captured: Vec<TargetCaptured>,
    returning: Vec<UavReturning>,
    landed: Vec<UavLanded>,
    lost: Vec<UavLost>,
    ended: Vec<MissionEnded>,
}

fn count(
    mut tally: ResMut<Tally>,
    mut captured: MessageReader<TargetCaptured>,
    mut returning: MessageReader<UavReturning>,
    mut landed: MessageReader<UavLanded>,
    mut lost: MessageReader<UavLost>,
    mut ended: MessageReader<MissionEnded>,
) {
    tally.captured.extend(captured.read().cloned());
    tally.returning.extend(returning.read().cloned());
    tally.landed.extend(landed.read().cloned());
    tally.lost.extend(lost.read().cloned());
    tally.ended.extend(ended.read().copied());
}

/// Messages seen in the same frame they were written (Update, after the plugin's step).
#[derive(Resource, Default)]
struct SameFrame {
    steps_with_news: u32,
    late: u32,
}

fn same_frame(
    mission: Res<Mission>,
    mut s: ResMut<SameFrame>,
    mut captured: MessageReader<TargetCaptured>,
    mut landed: MessageReader<UavLanded>,
) {
    for c in captured.read() {
        s.steps_with_news += 1;
        if c.step != mission.step() {
            s.late += 1;
        }
    }
    for l in landed.read() {
        s.steps_with_news += 1;
        if l.step != mission.step() {
            s.late += 1;
        }
    }
}

fn small() -> Scenario {
    load_scenario(Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/scenarios/small.ron"
    )))
    .unwrap()
}

fn host(scenario: &Scenario) -> App {
    let mut app = App::new();
    app.add_plugins(
        SwarmSearchPlugins::new(scenario)
            .expect("world generates")
            .in_schedule(Update),
    );
    app.init_resource::<Tally>().init_resource::<SameFrame>();
    app.add_systems(PostUpdate, count);
    app.add_systems(Update, same_frame.after(swarmsearch::schedule::run_step));
    app.finish();
    app.cleanup();
    app
}

#[test]
fn host_counts_match_the_recorder() {
    let scenario = small();
    let mut app = host(&scenario);
    let mut updates = 0;
    while app.world().resource::<Mission>().ended().is_none() {
        app.update();
        updates += 1;
        assert!(updates < 100_000);
    }
    // Keep updating after the end: nothing more happens, MissionEnded is not repeated.
    let end_step = app.world().resource::<Mission>().step();
    for _ in 0..5 {
        app.update();
    }
    assert_eq!(
        app.world().resource::<Mission>().step(),
        end_step,
        "steps after the end"
    );

    let rec = app.world().resource::<Recorder>();
    let tally = app.world().resource::<Tally>();
    assert_eq!(
        tally.ended.len(),
        1,
        "MissionEnded exactly once: {:?}",
        tally.ended
    );
    assert_eq!(tally.ended[0].step, end_step);
    assert!(!tally.ended[0].timed_out);
    assert_eq!(updates, end_step);

    assert_eq!(tally.captured.len(), rec.captures.len());
    for (m, e) in tally.captured.iter().zip(&rec.captures) {
        assert_eq!((m.step, m.uav, Some(m.target)), (e.k, e.uav, e.target));
        assert_eq!((m.pos.x, m.pos.y), (e.x, e.y));
    }
    assert_eq!(tally.landed.len(), rec.landings.len());
    for (m, e) in tally.landed.iter().zip(&rec.landings) {
        assert_eq!((m.step, m.uav), (e.k, e.uav));
        assert!(m.resource >= 0.0);
    }
    assert_eq!(tally.lost.len(), rec.lost.len());
    // small.ron: every target captured and every UAV home.
    assert_eq!(tally.captured.len(), 3);
    assert_eq!(tally.landed.len(), 4);
    assert!(tally.lost.is_empty());
    // Each UAV turned home exactly once, before it landed.
    let mut turned: Vec<u32> = tally.returning.iter().map(|r| r.uav).collect();
    turned.sort_unstable();
    assert_eq!(turned, vec![0, 1, 2, 3]);
    for l in &tally.landed {
        let r = tally.returning.iter().find(|r| r.uav == l.uav).unwrap();
        assert!(r.step < l.step);
        assert!(r.resource >= l.resource);
    }
    // The Update system ordered after the step sees each message in its own step.
    let s = app.world().resource::<SameFrame>();
    assert_eq!(s.steps_with_news, 7);
    assert_eq!(s.late, 0);

    // And the mission equals the library runner's on the same world (which runs the step
    // schedule directly rather than through app.update()): every step's metrics, every track
    // point, every event.
    let prepared = PreparedWorld::new(&scenario, scenario.seed).unwrap();
    let out = run_mission(&prepared, &swarmsearch::methods::Mtpm, Default::default());
    assert_eq!(out.summary.steps, end_step);
    assert_eq!(out.record.captures, rec.captures);
    assert_eq!(out.record.landings, rec.landings);
    assert_eq!(out.record.steps, rec.steps);
    assert_eq!(out.record.tracks, rec.tracks);
}

#[test]
fn one_update_is_one_step() {
    let mut app = host(&small());
    assert_eq!(app.world().resource::<Mission>().step(), 0);
    for k in 1..=25 {
        app.update();
        assert_eq!(app.world().resource::<Mission>().step(), k);
        assert_eq!(app.world().resource::<StepMetrics>().k, k);
    }
    // The simulation clock advances tau_k = 5 s per step.
    let t = app
        .world()
        .resource::<bevy_time::Time<SimTime>>()
        .elapsed_secs_f64();
    assert!((t - 125.0).abs() < 1e-9, "sim time {t}");
}

/// A step run as its two halves (the decision point in between, as the Python environments
/// drive it) is the whole step: same steps, tracks and events as the runner's mission, and
/// between the halves every Searching UAV holds the planner's move.
#[test]
fn a_step_in_two_halves_is_the_whole_step() {
    use swarmsearch::schedule::StepPhase;
    let scenario = small();
    let prepared = PreparedWorld::new(&scenario, scenario.seed).unwrap();
    let whole = run_mission(&prepared, &swarmsearch::methods::Mtpm, Default::default());
    let mut app = App::new();
    app.add_plugins(
        SwarmSearchPlugins::from_prepared(prepared, &swarmsearch::methods::Mtpm).stepped_manually(),
    );
    app.finish();
    app.cleanup();
    let mut halves = 0;
    while app.world().resource::<Mission>().ended().is_none() {
        app.world_mut().insert_resource(StepPhase::Decide);
        app.world_mut().run_schedule(SwarmStep);
        let k = app.world().resource::<Mission>().step();
        let mut q = app.world_mut().query::<(&Uav, &Steering)>();
        for (u, s) in q.iter(app.world()) {
            if u.mode == UavMode::Searching {
                assert!(s.next.is_some(), "step {k}: a Searching UAV without a move");
            }
        }
        // Metrics are not recorded before the acting half.
        assert_eq!(
            app.world().resource::<Recorder>().steps.len(),
            k as usize - 1
        );
        app.world_mut().insert_resource(StepPhase::Act);
        app.world_mut().run_schedule(SwarmStep);
        halves += 1;
    }
    let rec = app.world().resource::<Recorder>();
    assert_eq!(halves, whole.summary.steps);
    assert_eq!(rec.steps, whole.record.steps);
    assert_eq!(rec.tracks, whole.record.tracks);
    assert_eq!(rec.captures, whole.record.captures);
}

/// A scenario built in code is checked as `swarmsearch validate` checks a file: an unknown method
/// or planner, zero UAVs or a NaN field is the same error, never a silent default.
#[test]
fn the_plugins_validate_a_scenario_as_the_cli_does() {
    let tmp = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/scenarios/small.ron"))
        .unwrap();
    type Edit = Box<dyn Fn(&mut Scenario)>;
    // (field, the change in code, the same change in the file's text)
    let cases: Vec<(&str, Edit, (&str, &str))> = vec![
        (
            "method",
            Box::new(|s| s.method = "foo".into()),
            ("name: \"small\",", "name: \"small\", method: \"foo\","),
        ),
        (
            "planner",
            Box::new(|s| s.planner = "tourr".into()),
            ("name: \"small\",", "name: \"small\", planner: \"tourr\","),
        ),
        (
            "uavs.count",
            Box::new(|s| s.uavs.count = 0),
            ("count: 4,", "count: 0,"),
        ),
        (
            "sensing.r_uav",
            Box::new(|s| s.sensing.r_uav = f64::NAN),
            ("r_uav: 30.0", "r_uav: NaN"),
        ),
    ];
    for (field, edit, (from, to)) in cases {
        let mut s = small();
        edit(&mut s);
        let Err(e) = SwarmSearchPlugins::new(&s) else {
            panic!("{field}: the plugins accepted an invalid scenario");
        };
        let plugin = e.to_string();
        assert!(text.contains(from), "{from}");
        let file = tmp.path().join(format!("{field}.ron"));
        std::fs::write(&file, text.replacen(from, to, 1)).unwrap();
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_swarmsearch"))
            .arg("validate")
            .arg(&file)
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(2), "{field}");
        let cli = String::from_utf8_lossy(&o.stderr);
        // The problem line of the plugins' error is the CLI's, less the file's position.
        let lines: Vec<&str> = plugin.lines().filter(|l| l.starts_with(field)).collect();
        assert_eq!(lines.len(), 1, "{field}: {plugin}");
        assert!(
            cli.lines().any(|l| l.ends_with(lines[0])),
            "{field}: the plugins say\n{plugin}\nthe CLI says\n{cli}"
        );
    }
}
