//! The command line: outputs of `run`, exit codes and messages for bad input, `validate`.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn manifest(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(rel)
}

fn bin(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_swarmsearch"))
        .args(args)
        .output()
        .expect("the binary runs")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn small() -> String {
    manifest("scenarios/small.ron")
        .to_str()
        .unwrap()
        .to_string()
}

fn write(dir: &Path, name: &str, text: &str) -> String {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p.to_str().unwrap().to_string()
}

#[test]
fn run_writes_summary_steps_and_tracks() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("run");
    let o = bin(&["run", &small(), "--out", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));

    let summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("summary.json")).unwrap()).unwrap();
    for field in [
        "method",
        "seed",
        "steps",
        "timed_out",
        "targets",
        "captured",
        "coverage",
        "tpm_search_rate",
        "min_obstacle_distance",
        "min_uav_distance",
        "incursions",
        "uavs",
        "landed",
        "lost",
        "apf_share",
        "roulette_share",
        "fallback_share",
        "wall_ms",
        "scenario",
    ] {
        assert!(summary.get(field).is_some(), "summary.json lacks {field}");
    }
    assert_eq!(summary["method"], "mtpm");
    assert_eq!(summary["seed"], 1);
    assert_eq!(summary["targets"], 3);
    assert_eq!(summary["uavs"], 4);
    assert_eq!(summary["timed_out"], false);
    assert_eq!(summary["scenario"]["name"], "small");
    assert_eq!(summary["scenario"]["map"]["width"], 200);
    let shares = ["apf_share", "roulette_share", "fallback_share"]
        .iter()
        .map(|f| summary[f].as_f64().unwrap())
        .sum::<f64>();
    assert!(
        (shares - 1.0).abs() < 1e-9,
        "decision shares sum to {shares}"
    );
    assert_eq!(
        summary["landed"].as_u64().unwrap() + summary["lost"].as_u64().unwrap(),
        4,
        "every UAV landed or lost"
    );
    let steps = summary["steps"].as_u64().unwrap();
    assert!(steps > 0);

    // steps.csv: the header, then one row per step k = 1..=steps; its last row is the summary.
    let text = std::fs::read_to_string(out.join("steps.csv")).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next(),
        Some("k,coverage,tpm_search_rate,captured,min_obstacle_distance,min_uav_distance,flying")
    );
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len() as u64, steps);
    for (i, r) in rows.iter().enumerate() {
        assert_eq!(r.len(), 7);
        assert_eq!(r[0].parse::<u64>().unwrap(), i as u64 + 1);
    }
    let last = rows.last().unwrap();
    assert_eq!(
        last[1].parse::<f64>().unwrap(),
        summary["coverage"].as_f64().unwrap()
    );
    assert_eq!(
        last[2].parse::<f64>().unwrap(),
        summary["tpm_search_rate"].as_f64().unwrap()
    );
    assert_eq!(
        last[3].parse::<u64>().unwrap(),
        summary["captured"].as_u64().unwrap()
    );
    assert_eq!(last[6], "0", "nobody flies after the end");
    // Coverage never falls along the file.
    let cov: Vec<f64> = rows.iter().map(|r| r[1].parse().unwrap()).collect();
    assert!(cov.windows(2).all(|w| w[1] >= w[0]));

    // tracks.csv: the header, then 4 UAVs at k = 0 and at every step.
    let text = std::fs::read_to_string(out.join("tracks.csv")).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("k,uav,x,y,mode"));
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len() as u64, 4 * (steps + 1));
    // k = 0: the four corner airports' cells, searching.
    let first: Vec<(&str, &str, &str)> = rows[..4].iter().map(|r| (r[2], r[3], r[4])).collect();
    assert_eq!(
        first,
        vec![
            ("0.5", "0.5", "searching"),
            ("199.5", "0.5", "searching"),
            ("199.5", "199.5", "searching"),
            ("0.5", "199.5", "searching"),
        ]
    );
    for (j, r) in rows.iter().enumerate() {
        assert_eq!(r[0].parse::<u64>().unwrap(), j as u64 / 4);
        assert_eq!(r[1].parse::<u64>().unwrap(), j as u64 % 4);
        assert!(["searching", "returning", "landed", "lost", "waiting"].contains(&r[4]));
    }
    assert!(out.join("world.json").exists());
}

#[test]
fn syntax_error_names_file_line_and_column() {
    let tmp = tempfile::tempdir().unwrap();
    // Missing comma after `seed: 1`: the error is at `map`, line 4, column 5.
    let f = write(
        tmp.path(),
        "broken.ron",
        "Scenario(\n    name: \"x\",\n    seed: 1\n    map: (width: 50, height: 50),\n)\n",
    );
    for cmd in ["run", "validate"] {
        let o = bin(&[cmd, &f]);
        assert_eq!(o.status.code(), Some(2), "{cmd}");
        let e = stderr(&o);
        assert!(e.contains("broken.ron:4:5"), "{cmd}: {e}");
    }
}

#[test]
fn unknown_field_is_named() {
    let tmp = tempfile::tempdir().unwrap();
    let f = write(
        tmp.path(),
        "unknown.ron",
        "Scenario(\n    uavs: (count: 4, speeed: 1.0),\n)\n",
    );
    let o = bin(&["validate", &f]);
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert!(e.contains("speeed"), "{e}");
    assert!(e.contains("unknown.ron:2:22"), "{e}");
    // The valid fields are listed.
    assert!(e.contains("r_safe"), "{e}");
}

#[test]
fn invalid_value_names_the_field() {
    let tmp = tempfile::tempdir().unwrap();
    let f = write(
        tmp.path(),
        "invalid.ron",
        "Scenario(\n    map: (width: 50, height: 50),\n    uavs: (r_safe: 20.0, r_rep: 10.0),\n)\n",
    );
    for cmd in ["run", "validate"] {
        let o = bin(&[cmd, &f]);
        assert_eq!(o.status.code(), Some(2), "{cmd}");
        let e = stderr(&o);
        assert!(e.contains("uavs.r_rep"), "{cmd}: {e}");
        assert!(e.contains("invalid.ron"), "{cmd}: {e}");
        // Located at `r_rep:` on line 3, column 26.
        assert!(e.contains("invalid.ron:3:26"), "{cmd}: {e}");
    }
    // The same through --set.
    let o = bin(&["validate", &small(), "--set", "uavs.r_safe=20"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("uavs.r_rep"), "{}", stderr(&o));
}

#[test]
fn bad_set_arguments_exit_2() {
    let o = bin(&["run", &small(), "--set", "uavs.count=abc"]);
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert!(e.contains("uavs.count") && e.contains("abc"), "{e}");

    let o = bin(&["run", &small(), "--set", "nosuch.field=1"]);
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert!(e.contains("nosuch"), "{e}");
    assert!(
        e.contains("uavs") && e.contains("map"),
        "valid fields listed: {e}"
    );

    let o = bin(&["run", &small(), "--set", "uavs.count"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("PATH=VALUE"), "{}", stderr(&o));
}

#[test]
fn validate_accepts_every_shipped_scenario() {
    let mut n = 0;
    for entry in std::fs::read_dir(manifest("scenarios")).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "ron") {
            let o = bin(&["validate", path.to_str().unwrap()]);
            assert_eq!(
                o.status.code(),
                Some(0),
                "{}: {}",
                path.display(),
                stderr(&o)
            );
            n += 1;
        }
    }
    assert!(n >= 3, "found {n} scenarios");
}

#[test]
fn missing_file_exits_2() {
    let tmp = tempfile::tempdir().unwrap();
    let f = tmp.path().join("nope.ron");
    let f = f.to_str().unwrap();
    for cmd in ["run", "validate"] {
        let o = bin(&[cmd, f]);
        assert_eq!(o.status.code(), Some(2), "{cmd}");
        assert!(stderr(&o).contains("nope.ron"), "{}", stderr(&o));
    }
}

#[test]
fn unknown_method_lists_valid_ones() {
    let o = bin(&["run", &small(), "--method", "nosuch"]);
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert!(e.contains("nosuch"), "{e}");
    for m in ["mtpm", "tpm", "mtpm_axis"] {
        assert!(e.contains(m), "{m} not listed: {e}");
    }
}

#[test]
fn literal_profile_runs_on_a_small_paper_world() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("lit");
    let paper = manifest("scenarios/paper.ron");
    let o = bin(&[
        "run",
        paper.to_str().unwrap(),
        "--set",
        "profile=literal",
        "--set",
        "map.width=300",
        "--set",
        "map.height=300",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["scenario"]["profile"], "literal");
    assert_eq!(summary["switches"]["return_path"], "straight");
    assert_eq!(summary["switches"]["hard_constraints"], false);
    assert_eq!(summary["switches"]["e_reserve"], 0.0);
}

#[test]
fn validate_reports_an_impossible_generator_at_its_world_section() {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_swarmsearch"))
        .args([
            "validate",
            "paper",
            "--set",
            "world.obstacles=900",
            "--set",
            "world.max_tries=3",
        ])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("paper:13:5: world:"), "{err}");
    assert!(
        err.contains("no world satisfying its constraints in 3 tries"),
        "{err}"
    );
    assert!(err.contains("world.max_tries"), "{err}");
}

#[test]
fn an_absurd_target_speed_is_refused_not_a_panic() {
    // Found by tests/properties.rs: a speed of 1e308 made the prior's covariance infinite.
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/scenarios/small.ron"))
        .unwrap()
        .replacen("speed: 0.5,", "speed: 1e308,", 1);
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("fast.ron");
    std::fs::write(&f, text).unwrap();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_swarmsearch"))
        .arg("run")
        .arg(&f)
        .arg("--out")
        .arg(dir.path().join("out"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("world.targets[0].speed") && err.contains("got 1e308"),
        "{err}"
    );
    assert!(!dir.path().join("out").exists());
}

/// The binary run from `dir` (an empty directory, so nothing can be read from `scenarios/`).
fn bin_in(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_swarmsearch"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("the binary runs")
}

#[test]
fn every_embedded_scenario_validates_from_an_empty_directory() {
    let tmp = tempfile::tempdir().unwrap();
    let names: Vec<&str> = swarmsearch::scenario::builtin_names().collect();
    for must in ["paper", "small", "swarm8", "large", "swarm64"] {
        assert!(names.contains(&must), "{must} is not embedded: {names:?}");
    }
    for name in &names {
        let o = bin_in(tmp.path(), &["validate", name]);
        assert_eq!(o.status.code(), Some(0), "{name}: {}", stderr(&o));
        let out = String::from_utf8_lossy(&o.stdout);
        // The scenario's own name is its file's, without the folder.
        let own = name.rsplit('/').next().unwrap();
        assert!(
            out.starts_with(&format!("{name}: valid scenario \"{own}\"")),
            "{out}"
        );
    }
    assert_eq!(std::fs::read_dir(tmp.path()).unwrap().count(), 0);
}

#[test]
fn run_large_works_from_an_empty_directory() {
    let tmp = tempfile::tempdir().unwrap();
    let o = bin_in(
        tmp.path(),
        &[
            "run",
            "large",
            "--set",
            "max_steps=3",
            "--out",
            "out",
            "--no-report",
        ],
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        stdout.starts_with("large mtpm seed 7: k = 3 (timed out), captured "),
        "{stdout}"
    );
    let summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(tmp.path().join("out/summary.json")).unwrap())
            .unwrap();
    assert_eq!(summary["scenario"]["map"]["width"], 4000);
    assert_eq!(summary["targets"], 160);
}

#[test]
fn an_unknown_scenario_name_lists_the_embedded_ones() {
    let tmp = tempfile::tempdir().unwrap();
    for cmd in ["run", "validate", "batch"] {
        let o = bin_in(tmp.path(), &[cmd, "swarm65"]);
        assert_eq!(o.status.code(), Some(2), "{cmd}");
        let e = stderr(&o);
        assert!(
            e.starts_with("error: swarm65: cannot read the scenario file"),
            "{e}"
        );
        for name in swarmsearch::scenario::builtin_names() {
            assert!(e.contains(name), "{cmd}: {name} not listed: {e}");
        }
        assert!(e.contains("did you mean `swarm64`?"), "{e}");
    }
}

#[test]
fn the_help_names_every_embedded_scenario() {
    for cmd in ["run", "validate", "batch"] {
        let o = bin(&[cmd, "--help"]);
        assert_eq!(o.status.code(), Some(0));
        let help = String::from_utf8_lossy(&o.stdout);
        for name in swarmsearch::scenario::builtin_names() {
            assert!(help.contains(name), "`{cmd} --help` does not name {name}");
        }
    }
}

#[test]
fn planners_run_from_the_command_line() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("b");
    let o = bin(&[
        "batch",
        "small",
        "--runs",
        "2",
        "--methods",
        "mtpm,uniform+lawnmower,mtpm+tour,uniform+random,tpm+greedy",
        "--baseline",
        "mtpm",
        "--no-report",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let rows = std::fs::read_to_string(out.join("runs.csv")).unwrap();
    for m in [
        "mtpm",
        "uniform+lawnmower",
        "mtpm+tour",
        "uniform+random",
        "tpm+greedy",
    ] {
        assert_eq!(
            rows.lines()
                .filter(|l| l.split(',').nth(1) == Some(m))
                .count(),
            2,
            "{m}"
        );
    }
    // `run --planner` flies the same mission as the batch's world.
    let run = tmp.path().join("r");
    let o = bin(&[
        "run",
        "small",
        "--planner",
        "tour",
        "--no-report",
        "--out",
        run.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let summary = std::fs::read_to_string(run.join("summary.json")).unwrap();
    assert!(summary.contains("\"method\": \"mtpm+tour\""), "{summary}");
    assert!(summary.contains("\"planner\": \"tour\""), "{summary}");
    // A row of runs.csv replays with its method and world_seed, `prior+planner` as it is written.
    let row: Vec<&str> = rows
        .lines()
        .find(|l| l.starts_with("1,uniform+lawnmower,"))
        .expect("world 1 of uniform+lawnmower")
        .split(',')
        .collect();
    let replay = tmp.path().join("replay");
    let o = bin(&[
        "run",
        "small",
        "--method",
        "uniform+lawnmower",
        "--seed",
        row[2],
        "--no-report",
        "--out",
        replay.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let s: serde_json::Value =
        serde_json::from_slice(&std::fs::read(replay.join("summary.json")).unwrap()).unwrap();
    assert_eq!(s["method"], "uniform+lawnmower");
    assert_eq!(s["steps"].to_string(), row[3], "steps");
    assert_eq!(s["captured"].to_string(), row[6], "captured");
    // Naming the planner twice, differently, is an error.
    let o = bin(&[
        "run",
        "small",
        "--method",
        "uniform+lawnmower",
        "--planner",
        "tour",
        "--no-report",
    ]);
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert!(
        e.contains("--method uniform+lawnmower") && e.contains("--planner"),
        "{e}"
    );
}

#[test]
fn unknown_or_external_planners_are_clear_errors() {
    let o = bin(&[
        "batch",
        "small",
        "--runs",
        "1",
        "--methods",
        "mtpm+tourr",
        "--no-report",
    ]);
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert!(e.contains("tourr") && e.contains("lawnmower"), "{e}");
    let o = bin(&["run", "small", "--planner", "external", "--no-report"]);
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert!(e.contains("external") && e.contains("host app"), "{e}");
}

#[test]
fn an_override_does_not_hide_the_files_own_error() {
    // With `resource: inf` in the file, --seed, --method and --set used to fail with
    // "--set seed=1: invalid value "1" for seed: invalid type: null, expected f64" (the JSON tree
    // behind the overrides turned inf into null).
    let tmp = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(manifest("scenarios/small.ron"))
        .unwrap()
        .replacen("resource: 500.0", "resource: inf", 1);
    assert!(text.contains("resource: inf"), "small.ron changed");
    let f = write(tmp.path(), "bad.ron", &text);
    let line = text
        .lines()
        .position(|l| l.contains("resource: inf"))
        .unwrap()
        + 1;
    let col = text
        .lines()
        .nth(line - 1)
        .unwrap()
        .find("resource")
        .unwrap()
        + 1;
    let at = format!("bad.ron:{line}:{col}: uavs.resource: must be a finite number, got inf");
    for extra in [
        &[][..],
        &["--seed", "1"][..],
        &["--method", "tpm"][..],
        &["--set", "uavs.count=3"][..],
    ] {
        let mut args = vec!["run", &f];
        args.extend_from_slice(extra);
        let o = bin(&args);
        assert_eq!(o.status.code(), Some(2), "{extra:?}");
        let e = stderr(&o);
        assert!(e.contains(&at), "{extra:?}: {e}");
        assert!(!e.contains("null"), "{extra:?}: {e}");
    }
    // An override of that very field fixes it.
    let out = tmp.path().join("fixed");
    let o = bin(&[
        "run",
        &f,
        "--set",
        "uavs.resource=200",
        "--no-report",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    // A non-finite value given to --set is reported as one, from --set.
    let o = bin(&["validate", &small(), "--set", "uavs.resource=inf"]);
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert!(
        e.contains(
            "uavs.resource: must be a finite number, got inf (from --set uavs.resource=inf)"
        ),
        "{e}"
    );
}

#[test]
fn an_error_names_the_flag_the_user_typed() {
    let o = bin(&["run", "small", "--method", "tmp"]);
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert!(e.starts_with("error: --method tmp: "), "{e}");
    assert!(!e.contains("--set"), "the user typed no --set: {e}");
}

#[test]
fn a_bad_vary_value_is_reported_before_any_run() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("sw");
    let o = bin(&[
        "sweep",
        "small",
        "--vary",
        "uavs.count=2,abc",
        "--runs",
        "4",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert!(
        e.contains("--vary uavs.count=2,abc: invalid value \"abc\" for uavs.count"),
        "{e}"
    );
    assert!(!e.contains("--set"), "{e}");
    assert!(!e.contains("runs done"), "runs were made first: {e}");
    assert!(!out.exists());
}

#[test]
fn sweep_help_lists_only_what_a_sweep_takes() {
    let o = bin(&["sweep", "--help"]);
    let help = String::from_utf8_lossy(&o.stdout);
    for absent in ["--resume", "--steps", "--no-report", "--shard", "-batch/"] {
        assert!(!help.contains(absent), "{absent} in\n{help}");
    }
    assert!(help.contains("results/<scenario>-sweep/"), "{help}");
    let o = bin(&["sweep", "small", "--vary", "uavs.count=2", "--resume"]);
    assert_eq!(o.status.code(), Some(2), "--resume is not a sweep flag");
    // A sweep inside a SLURM array task is not cut into a shard.
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("sw");
    let o = Command::new(env!("CARGO_BIN_EXE_swarmsearch"))
        .args([
            "sweep",
            "small",
            "--runs",
            "3",
            "--vary",
            "uavs.count=2",
            "--out",
        ])
        .arg(&out)
        .env("SLURM_ARRAY_TASK_ID", "2")
        .env("SLURM_ARRAY_TASK_COUNT", "3")
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let csv = std::fs::read_to_string(out.join("sweep.csv")).unwrap();
    let row = csv.lines().nth(1).unwrap();
    assert!(row.starts_with("2,mtpm,3,"), "{row}");
}

#[test]
fn a_sweep_pools_base_seeds_as_a_batch_does() {
    let tmp = tempfile::tempdir().unwrap();
    let (sw, b) = (tmp.path().join("sw"), tmp.path().join("b"));
    let common = ["--runs", "2", "--seed", "4,5", "--set", "max_steps=200"];
    let mut args = vec!["sweep", "small", "--vary", "uavs.count=2,3", "--out"];
    args.push(sw.to_str().unwrap());
    args.extend(common);
    let o = bin(&args);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let mut args = vec![
        "batch",
        "small",
        "--set",
        "uavs.count=2",
        "--no-report",
        "--out",
    ];
    args.push(b.to_str().unwrap());
    args.extend(common);
    let o = bin(&args);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let csv = std::fs::read_to_string(sw.join("sweep.csv")).unwrap();
    let head: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let row: Vec<&str> = csv.lines().nth(1).unwrap().split(',').collect();
    let col = |name: &str| row[head.iter().position(|h| *h == name).unwrap()];
    assert_eq!(
        (col("uavs.count"), col("method"), col("runs")),
        ("2", "mtpm", "4")
    );
    let summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(b.join("summary.json")).unwrap()).unwrap();
    let mean = summary["methods"]["mtpm"]["coverage"]["mean"]
        .as_f64()
        .unwrap();
    assert_eq!(col("coverage_mean").parse::<f64>().unwrap(), mean);
}

#[test]
fn a_long_run_shows_its_progress() {
    // A single run printed nothing until its end (swarm64: 19 s). Shown after a delay (1 s;
    // 0 here), to stderr, as steps of the most the mission can take.
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("r");
    let o = Command::new(env!("CARGO_BIN_EXE_swarmsearch"))
        .args(["run", "small", "--no-report", "--out"])
        .arg(&out)
        .env("SWARMSEARCH_PROGRESS_DELAY_MS", "0")
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let e = stderr(&o);
    let lines: Vec<&str> = e.lines().filter(|l| l.contains("of at most")).collect();
    assert!(lines.len() >= 5, "{e}");
    // small: 4 UAVs, resource 500, take-off every 10 steps: at most 501 + 30 steps.
    assert!(lines.iter().all(|l| l.ends_with("of at most 531")), "{e}");
    // Without the delay set, a short run prints none.
    let o = bin(&[
        "run",
        "small",
        "--no-report",
        "--force",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(!stderr(&o).contains("of at most"), "{}", stderr(&o));
}

#[test]
fn a_run_writes_only_its_own_prior_unless_asked() {
    // `run --no-report` computed and wrote every method's initial map (three 4 MB maps on
    // the paper's world) for one mission.
    let tmp = tempfile::tempdir().unwrap();
    let names = |dir: &Path| -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(dir.join("priors"))
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    };
    let own = tmp.path().join("own");
    let o = bin(&[
        "run",
        "small",
        "--method",
        "tpm",
        "--no-report",
        "--out",
        own.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_eq!(names(&own), ["tpm.f32"]);
    let all = tmp.path().join("all");
    let o = bin(&[
        "run",
        "small",
        "--method",
        "tpm",
        "--all-priors",
        "--out",
        all.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_eq!(names(&all), ["mtpm.f32", "mtpm_axis.f32", "tpm.f32"]);
    // The map written is the one flown, whichever way it was kept.
    assert_eq!(
        std::fs::read(own.join("priors/tpm.f32")).unwrap(),
        std::fs::read(all.join("priors/tpm.f32")).unwrap()
    );
    // The report of a run with its own map alone still has its prior figure.
    let o = bin(&["report", own.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(own.join("figures/prior.png").exists());
}

#[test]
fn a_negative_seed_or_a_misspelt_method_says_what_was_meant() {
    for args in [
        &["run", "small", "--seed", "-1"][..],
        &["batch", "small", "--seed", "-1"][..],
        &["bench", "--seeds", "-1"][..],
    ] {
        let o = bin(args);
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        let e = stderr(&o);
        assert!(
            e.contains("a seed is") || e.contains("is not a seed"),
            "{args:?}: {e}"
        );
        assert!(!e.contains("'-- -1'"), "{args:?}: {e}");
    }
    for (args, want) in [
        (
            &["run", "small", "--method", "tmp"][..],
            "did you mean \"tpm\"?",
        ),
        (
            &["run", "small", "--method", "mtpm+tuor"][..],
            "did you mean \"tour\"?",
        ),
        (
            &["batch", "small", "--methods", "mtmp,tpm"][..],
            "did you mean \"mtpm\"?",
        ),
        (
            &["run", "small", "--planner", "lawnmover"][..],
            "did you mean \"lawnmower\"?",
        ),
    ] {
        let o = bin(args);
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        assert!(stderr(&o).contains(want), "{args:?}: {}", stderr(&o));
    }
}

#[test]
fn a_large_map_writes_no_prior_unless_asked_and_the_report_computes_it() {
    let tmp = tempfile::tempdir().unwrap();
    // 2001 x 2000 cells: above the 4 M cells whose map is written by default.
    let big = tmp.path().join("big");
    let o = bin(&[
        "run",
        "small",
        "--set",
        "map.width=2001",
        "--set",
        "map.height=2000",
        "--set",
        "max_steps=3",
        "--no-report",
        "--out",
        big.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(!big.join("priors").exists());
    // The summary's decision shares include the planned share.
    assert!(String::from_utf8_lossy(&o.stdout).contains("/ planned "));
    // A run's report computes a missing prior again: the figure is the one of the map written.
    let own = tmp.path().join("own");
    let o = bin(&["run", "small", "--out", own.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let bare = tmp.path().join("bare");
    std::fs::create_dir(&bare).unwrap();
    for f in ["summary.json", "steps.csv", "tracks.csv", "world.json"] {
        std::fs::copy(own.join(f), bare.join(f)).unwrap();
    }
    let o = bin(&["report", bare.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    for f in ["prior.png", "prior_log.svg", "replay.gif"] {
        assert_eq!(
            std::fs::read(own.join("figures").join(f)).unwrap(),
            std::fs::read(bare.join("figures").join(f)).unwrap(),
            "{f}"
        );
    }
}

#[test]
fn the_bare_command_does_not_suggest_a_flag_it_does_not_take() {
    // results/paper holding someone's files: the error said "give --out a new or empty
    // directory", and the bare command takes no --out.
    let tmp = tempfile::tempdir().unwrap();
    std::fs::create_dir_all(tmp.path().join("results/paper")).unwrap();
    std::fs::write(tmp.path().join("results/paper/notes.txt"), "mine").unwrap();
    let o = bin_in(tmp.path(), &[]);
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert!(
        e.contains("swarmsearch did not write") && e.contains("batch paper"),
        "{e}"
    );
    assert!(!e.contains("give --out"), "{e}");
    assert_eq!(
        std::fs::read_to_string(tmp.path().join("results/paper/notes.txt")).unwrap(),
        "mine"
    );
}
