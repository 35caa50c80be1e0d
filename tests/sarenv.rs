//! SAREnv: the fixture (dataset 1's medium crop), SAREnv's scores against its published table,
//! the lane sweep against the ceiling, and the `sarenv` command's files and errors.

use std::path::{Path, PathBuf};
use std::process::Command;
use swarmsearch::sarenv::environment::{MaskRule, Size, crop, load_master};
use swarmsearch::sarenv::geojson::read_paths;
use swarmsearch::sarenv::metrics::Scorer;
use swarmsearch::sarenv::npy::{Grid, to_npy_bytes};
use swarmsearch::sarenv::path::length;
use swarmsearch::sarenv::planners::Planner;
use swarmsearch::sarenv::table::ceiling;

fn fixture() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/sarenv/dataset1_medium_120.npy")
}

fn env1() -> swarmsearch::sarenv::environment::Environment {
    let m = load_master(&fixture()).unwrap();
    crop(&m, Size::Medium, MaskRule::BinIndex).unwrap()
}

/// SAREnv's published scores for dataset 1, medium, 100 km (its results CSVs): likelihood,
/// time-discounted, area km².
const PUBLISHED: [(&str, usize, f64, f64, f64); 9] = [
    (
        "Spiral",
        1,
        0.20317420338854836,
        0.00815435967171108,
        6.627888122020389,
    ),
    (
        "Spiral",
        2,
        0.1965154852672919,
        0.008186293057392123,
        6.631366877143253,
    ),
    (
        "Spiral",
        5,
        0.18888123435980742,
        0.008191468628987314,
        6.641881290759641,
    ),
    (
        "Concentric",
        1,
        0.20440390931545602,
        0.008375738218246172,
        6.582219955700275,
    ),
    (
        "Concentric",
        2,
        0.1950289823344325,
        0.008380290385453544,
        6.5901564215605495,
    ),
    (
        "Concentric",
        5,
        0.18954921595377697,
        0.00841214218805011,
        6.609348901400682,
    ),
    (
        "Pizza",
        1,
        0.20224298189498383,
        0.008084932740792522,
        6.579275799540185,
    ),
    (
        "Pizza",
        2,
        0.20237238652375558,
        0.009650811011024291,
        6.527974293216743,
    ),
    (
        "Pizza",
        5,
        0.197800450478216,
        0.010994221094487996,
        6.377864042127233,
    ),
];

#[test]
fn the_fixture_is_dataset_1s_medium_disc() {
    let e = env1();
    assert_eq!((e.heatmap.width, e.heatmap.height), (120, 120));
    assert_eq!(e.cell, (30.0, 30.0));
    assert_eq!(e.center, (1800.0, 1800.0));
    // The data README: dataset 1's ceiling for 5 UAVs and 100 km is 0.280, the whole disc.
    let c = ceiling(&e, 5, 100_000.0);
    assert!((c - 0.280).abs() < 0.001, "{c}");
    assert!((e.heatmap.sum() - c).abs() < 1e-3);
}

#[test]
fn spiral_concentric_and_pizza_match_sarenvs_published_scores_within_1_percent() {
    let e = env1();
    let s = Scorer::new(&e);
    for (name, n, lik, td, area) in PUBLISHED {
        let p = Planner::parse(name).unwrap();
        let paths = p.plan(&e, n, 100_000.0, 1);
        let got = s.score(&paths, &[]);
        for (what, ours, theirs) in [
            ("likelihood", got.likelihood, lik),
            ("time-discounted", got.time_discounted, td),
            ("area", got.area_km2, area),
        ] {
            let rel = (ours / theirs - 1.0).abs();
            assert!(rel < 0.01, "{name} n={n} {what}: {ours} vs {theirs}");
        }
        assert!(
            (got.path_km - 100.0).abs() < 1e-6,
            "{name} n={n}: {}",
            got.path_km
        );
    }
}

#[test]
fn greedys_early_walk_matches_sarenvs_time_discounted_score() {
    // Greedy is deterministic until no neighbour gains anything (then SAREnv's choice is
    // unseeded); the time-discounted score is earned in that early part.
    let e = env1();
    let s = Scorer::new(&e);
    for (n, td) in [(1, 0.012917470839393118), (2, 0.013213047279582921)] {
        let paths = Planner::Greedy.plan(&e, n, 100_000.0, 1);
        let (_, got) = s.likelihood_and_discounted(&paths);
        assert!((got / td - 1.0).abs() < 0.01, "n={n}: {got} vs {td}");
    }
}

#[test]
fn lane_sweep_beats_the_best_baseline_and_closes_half_the_gap_to_the_ceiling() {
    let e = env1();
    let s = Scorer::new(&e);
    let paths = Planner::LaneSweep.plan(&e, 5, 100_000.0, 1);
    assert_eq!(paths.len(), 5);
    for p in &paths {
        assert!(length(p) <= 20_000.0 + 1e-6, "{}", length(p));
        assert_eq!(
            p[0], e.center,
            "every UAV launches from the last known point"
        );
    }
    let got = s.score(&paths, &[]);
    // Best published baseline on dataset 1 (5 UAVs): Greedy 0.2001; ceiling 0.280.
    let (best, ceil) = (0.20006179574244654, ceiling(&e, 5, 100_000.0));
    assert!(
        got.likelihood >= best + 0.5 * (ceil - best),
        "{}",
        got.likelihood
    );
    // Time-discounted: at least published Greedy's (0.012385).
    assert!(
        got.time_discounted >= 0.012385164285952389,
        "{}",
        got.time_discounted
    );
}

fn run(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_swarmsearch"))
        .arg("sarenv")
        .args(args)
        .output()
        .unwrap()
}

#[test]
fn the_command_writes_sarenvs_columns_and_plans_it_can_rescore() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let f = fixture();
    let o = run(&[
        f.to_str().unwrap(),
        "--planners",
        "Pizza,LaneSweep",
        "--victims",
        "50",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let csv = std::fs::read_to_string(out.join("sarenv.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(
        lines.next().unwrap(),
        "Dataset,Algorithm,Environment Type,Climate,Environment Size,n_agents,Budget (m),\
         Likelihood Score,Time-Discounted Score,Victims Found (%),Area Covered (km²),\
         Total Path Length (km)"
    );
    let pizza: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(
        &pizza[..7],
        &[
            "dataset1_medium_120",
            "Pizza",
            "flat",
            "temperate",
            "medium",
            "5",
            "100000"
        ]
    );
    let lik: f64 = pizza[7].parse().unwrap();
    assert!((lik / 0.197800450478216 - 1.0).abs() < 0.01);
    // The GeoJSON plan, scored again, gives the CSV's likelihood.
    let gj: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(out.join("dataset1_medium_120/Pizza/paths.geojson")).unwrap(),
    )
    .unwrap();
    let paths = read_paths(&gj).unwrap();
    assert_eq!(paths.len(), 5);
    let e = env1();
    let again = Scorer::new(&e).likelihood_and_discounted(&paths).0;
    assert!((again - lik).abs() < 1e-6, "{again} vs {lik}");
    assert!(
        std::fs::read_to_string(out.join("sarenv.md"))
            .unwrap()
            .contains("| LaneSweep |")
    );

    // Same seed, another thread count: the same bytes.
    let out2 = dir.path().join("out2");
    let o = run(&[
        f.to_str().unwrap(),
        "--planners",
        "Pizza,LaneSweep",
        "--victims",
        "50",
        "--jobs",
        "1",
        "--out",
        out2.to_str().unwrap(),
    ]);
    assert!(o.status.success());
    assert_eq!(
        std::fs::read(out.join("sarenv.csv")).unwrap(),
        std::fs::read(out2.join("sarenv.csv")).unwrap()
    );
    // The dataset's figure: a PNG of the size its two planners take, the same bytes on one
    // thread.
    let png = std::fs::read(out.join("dataset1_medium_120/figure.png")).unwrap();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    let (w, h) = swarmsearch::report::sarenv_fig::size(2);
    let k = swarmsearch::report::raster::PNG_SCALE;
    let dims = |b: &[u8]| {
        let be = |i: usize| u32::from_be_bytes([b[i], b[i + 1], b[i + 2], b[i + 3]]);
        (be(16), be(20))
    };
    assert_eq!(dims(&png), (w * k, h * k));
    assert_eq!(
        png,
        std::fs::read(out2.join("dataset1_medium_120/figure.png")).unwrap()
    );

    // --no-figures draws none.
    let out3 = dir.path().join("out3");
    let o = run(&[
        f.to_str().unwrap(),
        "--planners",
        "Pizza",
        "--no-figures",
        "--out",
        out3.to_str().unwrap(),
    ]);
    assert!(o.status.success());
    assert!(
        out3.join("dataset1_medium_120/Pizza/paths.geojson")
            .exists()
    );
    assert!(!out3.join("dataset1_medium_120/figure.png").exists());
}

#[test]
fn bad_datasets_and_planners_exit_2_and_write_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let bad = dir.path().join("bad.npy");
    let g = Grid {
        width: 4,
        height: 4,
        data: vec![0.0625; 16],
    };
    let mut bytes = to_npy_bytes(&g, false);
    bytes.truncate(bytes.len() - 8);
    std::fs::write(&bad, &bytes).unwrap();
    let empty = dir.path().join("folder");
    std::fs::create_dir(&empty).unwrap();
    let f = fixture();
    let cases: Vec<(Vec<String>, &str)> = vec![
        (
            vec![dir.path().join("nope").display().to_string()],
            "no such dataset",
        ),
        (vec![bad.display().to_string()], "truncated"),
        (vec![empty.display().to_string()], "has no heatmap.npy"),
        (
            vec![
                f.display().to_string(),
                "--planners".into(),
                "Zigzag".into(),
            ],
            "unknown planner \"Zigzag\"",
        ),
        (
            vec![f.display().to_string(), "--size".into(), "huge".into()],
            "--size",
        ),
    ];
    for (args, want) in cases {
        let mut a: Vec<&str> = args.iter().map(String::as_str).collect();
        a.extend(["--out", out.to_str().unwrap()]);
        let o = run(&a);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(want), "{args:?}: {err}");
        assert!(!out.exists(), "{args:?} wrote output");
    }
}

#[test]
fn a_dataset_folder_takes_its_frame_type_and_climate_from_features_geojson() {
    let dir = tempfile::tempdir().unwrap();
    let ds = dir.path().join("17");
    std::fs::create_dir(&ds).unwrap();
    let g = Grid {
        width: 200,
        height: 200,
        data: vec![1.0 / 40000.0; 40000],
    };
    std::fs::write(ds.join("heatmap.npy"), to_npy_bytes(&g, true)).unwrap();
    std::fs::write(
        ds.join("features.geojson"),
        r#"{"type": "FeatureCollection", "center_point": [10.4, 55.4], "meter_per_bin": 30,
            "bounds": [500000.0, 6100000.0, 506000.0, 6106000.0],
            "environment_type": "flat", "climate": "dry", "features": []}"#,
    )
    .unwrap();
    let m = load_master(&ds).unwrap();
    assert_eq!(m.name, "17");
    assert_eq!(m.center, (503000.0, 6103000.0));
    let e = crop(&m, Size::Medium, MaskRule::BinIndex).unwrap();
    // Flat dry medium: 2.1 km, 140 bins across.
    assert_eq!(e.radius, 2100.0);
    assert_eq!(e.extent, [500900.0, 6100900.0, 505100.0, 6105100.0]);
    assert_eq!((e.heatmap.width, e.heatmap.height), (140, 140));
    let paths = Planner::Spiral.plan(&e, 2, 10_000.0, 1);
    assert!((paths[0][0].0 - 503000.0).abs() < 1e-9);
}

#[test]
fn the_area_at_the_default_scanline_step_is_within_0_02_percent_of_a_fine_one() {
    use swarmsearch::sarenv::metrics::{AREA_STEP_M, buffered_area, sensor_radius};
    let e = env1();
    for p in [Planner::Greedy, Planner::Spiral, Planner::LaneSweep] {
        let paths = p.plan(&e, 5, 100_000.0, 1);
        let refs: Vec<&Vec<(f64, f64)>> = paths.iter().collect();
        let coarse = buffered_area(&refs, sensor_radius(), AREA_STEP_M);
        let fine = buffered_area(&refs, sensor_radius(), 0.25);
        assert!(
            (coarse / fine - 1.0).abs() < 5e-4,
            "{}: {coarse} vs {fine}",
            p.name()
        );
    }
}
