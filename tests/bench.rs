//! The benchmark suite and the model beyond the paper's assumptions (docs/BENCHMARK.md): every
//! suite scenario validates and flies, the sensor's Bayesian update against a hand computation,
//! revisiting beats trusting one look when pd < 1, limited communication keeps each UAV's own
//! map, outputs are deterministic whatever the thread count, and a sharded suite gives the same
//! table as one run.

use bevy_app::App;
use std::process::Command;
use swarmsearch::bench;
use swarmsearch::experiment::{BatchSpec, run_batch};
use swarmsearch::knowledge::{LocalMaps, SwarmKnowledge};
use swarmsearch::maps::SensorKernel;
use swarmsearch::metrics::Recording;
use swarmsearch::prelude::*;
use swarmsearch::scenario::{Detection, parse_scenario};

fn method(name: &str) -> Method {
    Method::parse(name, "aco_apf").unwrap()
}

#[test]
fn every_suite_scenario_validates_flies_every_planner_and_says_its_version() {
    assert_eq!(bench::SCENARIOS.len(), 10);
    for name in bench::SCENARIOS {
        let text = swarmsearch::scenario::builtin_text(name).expect("embedded");
        assert!(
            text.contains(&format!("Benchmark suite v{}", bench::SUITE_VERSION)),
            "{name} does not say its suite version"
        );
        let mut s = Scenario::builtin(name).unwrap_or_else(|e| panic!("{name}: {e}"));
        // The first 250 steps of every method: the suite's machinery (sensor draws, false
        // alarms, contacts, motions, exchanges) runs; the whole missions run in `bench`.
        s.max_steps = 250;
        let w = PreparedWorld::new(&s, 11).unwrap_or_else(|e| panic!("{name}: {e}"));
        for m in bench::METHODS {
            let out = run_mission(&w, method(m), Recording::NOTHING);
            let r = &out.summary;
            assert_eq!(r.steps, 250, "{name} {m}");
            assert!(r.captured <= r.targets && r.coverage > 0.0, "{name} {m}");
        }
    }
}

#[test]
fn the_search_update_is_bayes_rule_for_the_assumed_sensor_by_hand() {
    let r = 50.0;
    // The paper's factor is the update for pd(d) = lambda_P (1 - d^4 / R^4), bit for bit.
    let paper = SensorKernel::new(r, 0.1, 0.1);
    let same = SensorKernel::with_detection(r, &Detection::Quartic(0.1), 0.1);
    assert_eq!(paper.log_p, same.log_p);
    // The kernel's row dy = 0 holds dx = -50..=50; at d = 25 pd = 0.1 (1 - 1/16) = 0.09375, so a
    // look that finds nothing leaves 0.90625 of P (the Poisson intensity of the undetected
    // targets; for one target in the cell, Bayes gives P (1 - pd) / (1 - P pd), the same to
    // first order in P).
    let row = paper.rows.iter().find(|row| row.dy == 0).unwrap();
    let at = |k: &SensorKernel, dx: i32| k.log_p[row.start + (dx + row.half) as usize];
    assert!((at(&paper, 25) - 0.90625f64.ln() as f32).abs() < 1e-7);
    assert!((at(&paper, 0) - 0.9f64.ln() as f32).abs() < 1e-7);
    // A sensor of pd = 0.5 everywhere halves P in the whole disc.
    let half = SensorKernel::with_detection(r, &Detection::Constant(0.5), 0.1);
    for dx in [-50, -20, 0, 33, 50] {
        assert!((at(&half, dx) - 0.5f64.ln() as f32).abs() < 1e-7, "dx {dx}");
    }
    // In a mission: a cell of P0 = 0.002 searched once by a pd = 0.5 sensor holds 0.001. Single
    // target Bayes would give 0.002 * 0.5 / (1 - 0.001) = 0.001001: the same for small P.
    let mut s = Scenario::builtin("small").unwrap();
    s.sensing.assumed_detection = Some(Detection::Constant(0.5));
    s.uavs.count = 1;
    let w = PreparedWorld::new(&s, 1).unwrap();
    let mut app = App::new();
    app.add_plugins(
        SwarmSearchPlugins::from_prepared(w.clone(), &swarmsearch::methods::Mtpm)
            .stepped_manually(),
    );
    app.finish();
    app.cleanup();
    let before: Vec<f32> = app.world().resource::<ProbabilityMap>().log_p().to_vec();
    app.world_mut().run_schedule(SwarmStep);
    let uav = {
        let world = app.world_mut();
        let mut q = world.query::<&Uav>();
        q.iter(world).next().unwrap().cell
    };
    let after = app.world().resource::<ProbabilityMap>();
    let width = after.width();
    // The UAV sensed from where it stood at step 1 (it has moved one cell since).
    let mut checked = 0;
    for y in 0..after.height() as i32 {
        for x in 0..width as i32 {
            let i = swarmsearch::maps::cell_index(width, x, y);
            let (b, a) = (before[i], after.log_p()[i]);
            let d = (glam::DVec2::new(f64::from(x), f64::from(y)) - glam::DVec2::new(0.0, 0.0))
                .length();
            if d < 20.0 {
                // Well inside the first disc (the airport is the corner cell): ln P += ln 0.5,
                // in f32.
                assert_eq!(a, b + 0.5f64.ln() as f32, "({x}, {y}): {b} -> {a}");
                checked += 1;
            }
            if (glam::DVec2::new(f64::from(x) + 0.5, f64::from(y) + 0.5)
                - glam::DVec2::new(f64::from(uav.x), f64::from(uav.y)))
            .length()
                > 40.0
            {
                assert_eq!(a, b, "({x}, {y}) was not searched");
            }
        }
    }
    assert!(checked > 100);
    let p0 = 0.002f64;
    assert!((p0 * 0.5 - 0.001).abs() < 1e-15);
    assert!((p0 * 0.5 / (1.0 - p0 * 0.5) - 0.001001).abs() < 1e-6);
}

/// The small world with a narrow sensor that detects a target in its disc with probability
/// 0.25 a step, contacts only, noisy sightings.
fn faint(assumed: f64) -> Scenario {
    let mut s = Scenario::builtin("small").unwrap();
    s.sensing.r_uav = 12.0;
    s.sensing.detection = Detection::Constant(0.25);
    s.sensing.assumed_detection = Some(Detection::Constant(assumed));
    s.sensing.tracks = swarmsearch::scenario::Tracks::LastSeen;
    s.prior.position_noise = 4.0;
    s
}

#[test]
fn with_pd_below_one_a_revisiting_planner_beats_one_that_trusts_a_single_look() {
    // The greedy look-ahead flies to where its map holds mass. Assuming the true pd = 0.25, a
    // look leaves 0.75 of P and the map calls it back; assuming 0.999 it wipes the cell after
    // one look and never returns. Same worlds, same sensor draws.
    let total = |assumed: f64| -> u32 {
        let s = faint(assumed);
        (1..=12)
            .map(|seed| {
                let w = PreparedWorld::new(&s, seed).unwrap();
                run_mission(&w, method("mtpm+greedy"), Recording::NOTHING)
                    .summary
                    .captured
            })
            .sum()
    };
    let (revisits, trusts) = (total(0.25), total(0.999));
    assert!(
        revisits >= trusts + 6,
        "revisiting captured {revisits}, one look {trusts} (of 36)"
    );
}

#[test]
fn limited_communication_keeps_each_uavs_own_map_and_shares_in_range() {
    let steps = 60;
    let maps_after = |range: f64| {
        let mut s = Scenario::builtin("small").unwrap();
        s.comms.range = Some(range);
        let w = PreparedWorld::new(&s, 1).unwrap();
        let mut app = App::new();
        app.add_plugins(
            SwarmSearchPlugins::from_prepared(w, method("mtpm+greedy")).stepped_manually(),
        );
        app.finish();
        app.cleanup();
        for _ in 0..steps {
            app.world_mut().run_schedule(SwarmStep);
        }
        let world = app.world();
        let global = world.resource::<ProbabilityMap>().log_p().to_vec();
        let local: Vec<Vec<f32>> = world
            .resource::<LocalMaps>()
            .maps
            .iter()
            .map(|m| m.prob.log_p().to_vec())
            .collect();
        let clocks: Vec<Vec<u32>> = world
            .resource::<SwarmKnowledge>()
            .holders
            .iter()
            .map(|h| h.clock.clone())
            .collect();
        (global, local, clocks)
    };
    // No range to speak of: each UAV's map is the prior and its own discs; the swarm's map (for
    // r_TPM) has every disc.
    let (global, local, clocks) = maps_after(0.5);
    for (i, c) in clocks.iter().enumerate() {
        for (m, &n) in c.iter().enumerate() {
            if m != i {
                assert_eq!(n, 0, "UAV {i} heard of UAV {m}'s discs");
            }
        }
        assert!(c[i] > 0);
    }
    let differ = |a: &[f32], b: &[f32]| a.iter().zip(b).filter(|(x, y)| x != y).count();
    for m in &local {
        assert!(
            differ(m, &global) > 1000,
            "a UAV's own map is not the swarm's"
        );
    }
    // Every UAV in range of every other: each map has every disc, up to f32 rounding in the
    // order they came in.
    let (global, local, clocks) = maps_after(1e6);
    for c in &clocks {
        assert!(c.iter().all(|&n| n > 0));
    }
    for m in &local {
        let worst = m
            .iter()
            .zip(&global)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0f32, f32::max);
        assert!(worst < 1e-3, "{worst}");
    }
}

#[test]
fn suite_batches_are_the_same_whatever_the_thread_count() {
    let mut s = Scenario::builtin("bench/combined").unwrap();
    s.max_steps = 400;
    let rows = |jobs: usize| {
        let spec = BatchSpec {
            scenario: s.clone(),
            methods: vec![method("mtpm"), method("mtpm+tour")],
            runs: 3,
            seeds: vec![5],
            shard: None,
            jobs,
            steps: false,
            example: false,
        };
        run_batch(&spec, &())
            .unwrap()
            .into_iter()
            .map(|r| r.row)
            .collect::<Vec<_>>()
    };
    assert_eq!(rows(1), rows(2));
}

#[test]
fn bad_values_of_the_new_fields_are_named_with_what_would_be_valid() {
    let check = |text: &str, want: &[&str]| {
        let e = parse_scenario(text, "bad.ron".as_ref())
            .unwrap_err()
            .to_string();
        for w in want {
            assert!(e.contains(w), "{w:?} not in: {e}");
        }
    };
    check(
        "(sensing: (assumed_detection: certain))",
        &["bad.ron:1:", "sensing.assumed_detection", "must be below 1"],
    );
    check(
        "(sensing: (detection: constant(1.5)))",
        &["sensing.detection", "(0, 1]"],
    );
    check("(prior: (unsighted: 2.0))", &["prior.unsighted", "[0, 1]"]);
    check(
        "(motion: [drift(speed: (0.3, 0.1), noise: 0.1)])",
        &["motion[0].speed", "low <= high"],
    );
    check("(motion: [])", &["motion", "at least one"]);
    check("(comms: (loss: 0.5))", &["comms.range", "need a range"]);
    check(
        "(map: (width: 10000, height: 10000), uavs: (count: 64), comms: (range: 100.0))",
        &["comms.range", "own maps", "GB"],
    );
}

#[test]
fn a_sharded_suite_gives_the_table_of_an_unsharded_one() {
    let bin = env!("CARGO_BIN_EXE_swarmsearch");
    let dir = tempfile::tempdir().unwrap();
    let run = |out: &std::path::Path, extra: &[&str]| {
        let mut args = vec![
            "bench",
            "--runs",
            "3",
            "--seeds",
            "9",
            "--scenarios",
            "short",
            "--methods",
            "mtpm,mtpm+tour",
            "--jobs",
            "2",
            "--out",
        ];
        let out = out.to_str().unwrap();
        args.push(out);
        args.extend_from_slice(extra);
        let o = Command::new(bin).args(&args).output().unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    };
    let whole = dir.path().join("whole");
    run(&whole, &[]);
    let sharded = dir.path().join("sharded");
    run(&sharded, &["--shard", "1/2"]);
    assert!(
        !sharded.join("bench.csv").exists(),
        "a shard makes no table"
    );
    run(&sharded, &["--shard", "2/2"]);
    run(&sharded, &["--table-only"]);
    let read = |d: &std::path::Path| std::fs::read(d.join("bench.csv")).unwrap();
    assert_eq!(read(&whole), read(&sharded));
    let md = std::fs::read_to_string(whole.join("bench.md")).unwrap();
    assert!(
        md.contains("| `short` |") && md.contains("mtpm+tour"),
        "{md}"
    );
    // An unknown scenario is bad input.
    let o = Command::new(bin)
        .args(["bench", "--scenarios", "pd5", "--out"])
        .arg(dir.path().join("x"))
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("pd50"));
}

#[test]
fn bench_reuses_only_the_batches_asked_for_and_tabulates_only_them() {
    // A stored batch of another --runs was "kept" and its runs tabulated; so were scenarios
    // and seeds not asked for.
    let bin = env!("CARGO_BIN_EXE_swarmsearch");
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("suite");
    let bench = |runs: &str, seeds: &str, extra: &[&str]| {
        let mut args = vec![
            "bench",
            "--runs",
            runs,
            "--seeds",
            seeds,
            "--scenarios",
            "short",
            "--methods",
            "mtpm,uniform+lawnmower",
            "--set",
            "max_steps=120",
            "--jobs",
            "2",
            "--out",
            out.to_str().unwrap(),
        ];
        args.extend_from_slice(extra);
        Command::new(bin).args(&args).output().unwrap()
    };
    let ok = |o: std::process::Output| {
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        String::from_utf8_lossy(&o.stderr).into_owned()
    };
    ok(bench("2", "9", &[]));
    // The suite's own report: the leaderboard and each scenario's figures, self-contained.
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert!(
        html.contains("id=\"leaderboard\"") && html.contains("<svg"),
        "{html}"
    );
    assert!(!html.contains("src=\"http") && !html.contains("href=\"http"));
    assert!(out.join("figures/short-methods.png").exists());
    // `report` takes the suite's directory, and one of its batches (which keeps no example
    // run: it gets the figures of all its worlds).
    for d in [out.clone(), out.join("short/seed9")] {
        let o = Command::new(bin).arg("report").arg(&d).output().unwrap();
        assert!(
            o.status.success(),
            "{}: {}",
            d.display(),
            String::from_utf8_lossy(&o.stderr)
        );
        assert!(d.join("report.html").exists());
    }
    assert!(out.join("short/seed9/figures/methods.svg").exists());
    // The same arguments: the batch is reused.
    let e = ok(bench("2", "9", &[]));
    assert!(e.contains("is this batch, kept"), "{e}");
    // Another --runs: refused, naming what differs; nothing is run or replaced.
    let before = std::fs::read(out.join("short/seed9/runs.csv")).unwrap();
    let o = bench("3", "9", &[]);
    assert_eq!(o.status.code(), Some(2));
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(
        e.contains("runs is 2 there but 3 here") && e.contains("--force"),
        "{e}"
    );
    assert_eq!(
        std::fs::read(out.join("short/seed9/runs.csv")).unwrap(),
        before
    );
    // --force runs it again with the runs asked for.
    ok(bench("3", "9", &["--force"]));
    let lb: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("bench.json")).unwrap()).unwrap();
    assert_eq!(lb["entries"][0]["worlds"], 3);
    // Another seed beside it: the table is of that seed alone.
    ok(bench("3", "10", &[]));
    let lb: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("bench.json")).unwrap()).unwrap();
    assert_eq!(lb["seeds"], serde_json::json!([10]));
    assert!(
        lb["entries"]
            .as_array()
            .unwrap()
            .iter()
            .all(|e| e["worlds"] == 3),
        "{lb}"
    );
    // --table-only tabulates every stored batch unless told which.
    let o = Command::new(bin)
        .args(["bench", "--table-only", "--out", out.to_str().unwrap()])
        .output()
        .unwrap();
    ok(o);
    let lb: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("bench.json")).unwrap()).unwrap();
    assert_eq!(lb["seeds"], serde_json::json!([9, 10]));
    let md = std::fs::read_to_string(out.join("bench.md")).unwrap();
    // Only the methods run have a column.
    assert!(!md.contains("mtpm+tour"), "{md}");
}
