//! The Monte Carlo batch end to end: independence from --jobs and sharding, merge checks, and the
//! default command.

use std::path::Path;
use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_swarmsearch");
const SMALL: &[&str] = &[
    "--set",
    "map.width=240",
    "--set",
    "map.height=240",
    "--set",
    "uavs.resource=500",
    "--set",
    "world.targets=4",
    "--set",
    "world.obstacles=5",
    "--set",
    "world.target_radius=(15,30)",
    "--set",
    "world.obstacle_radius=(10,25)",
];

fn batch(out: &Path, extra: &[&str]) {
    let st = Command::new(BIN)
        .args(["batch", "paper", "--runs", "6", "--no-report", "--out"])
        .arg(out)
        .args(SMALL)
        .args(extra)
        .env_remove("SLURM_ARRAY_TASK_ID")
        .output()
        .expect("runs");
    assert!(
        st.status.success(),
        "batch failed: {}",
        String::from_utf8_lossy(&st.stderr)
    );
}

/// Every row's `capture_steps` lists `captured` steps in increasing order, the last being
/// `last_capture_step` (both empty when nothing was captured); some row has several.
fn assert_capture_steps(runs_csv: &str) {
    let mut r = csv::Reader::from_reader(runs_csv.as_bytes());
    let head = r.headers().unwrap().clone();
    let col = |name: &str| head.iter().position(|h| h == name).expect(name);
    let (captured, last, steps) = (
        col("captured"),
        col("last_capture_step"),
        col("capture_steps"),
    );
    let mut several = false;
    for row in r.records() {
        let row = row.unwrap();
        let ks: Vec<u32> = row[steps]
            .split(' ')
            .filter(|t| !t.is_empty())
            .map(|t| t.parse().unwrap())
            .collect();
        assert_eq!(ks.len(), row[captured].parse::<usize>().unwrap(), "{row:?}");
        assert!(ks.windows(2).all(|w| w[0] <= w[1]), "{row:?}");
        let want: Option<u32> = (!row[last].is_empty()).then(|| row[last].parse().unwrap());
        assert_eq!(ks.last().copied(), want, "{row:?}");
        several |= ks.len() >= 2;
    }
    assert!(
        several,
        "no run captured two targets: the test shows nothing"
    );
}

fn read(p: &Path) -> String {
    std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

#[test]
fn jobs_and_shards_do_not_change_results() {
    let t = tempfile::tempdir().unwrap();
    let (a, b) = (t.path().join("j1"), t.path().join("j2"));
    batch(&a, &["--jobs", "1"]);
    batch(&b, &["--jobs", "2"]);
    assert_eq!(read(&a.join("runs.csv")), read(&b.join("runs.csv")));
    assert_eq!(read(&a.join("summary.json")), read(&b.join("summary.json")));
    let rows = read(&a.join("runs.csv"));
    assert_eq!(rows.lines().count(), 1 + 6 * 2, "6 worlds x 2 methods");
    assert!(
        rows.lines()
            .next()
            .unwrap()
            .starts_with("world,method,world_seed,steps,timed_out,targets,captured,coverage")
    );

    assert_capture_steps(&rows);

    let shards: Vec<_> = (1..=3).map(|i| t.path().join(format!("s{i}"))).collect();
    for (i, s) in shards.iter().enumerate() {
        batch(s, &["--shard", &format!("{}/3", i + 1)]);
    }
    let merged = t.path().join("merged");
    let out = Command::new(BIN)
        .args(["merge", "--out"])
        .arg(&merged)
        .args(&shards)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(read(&a.join("runs.csv")), read(&merged.join("runs.csv")));
    assert_eq!(
        read(&a.join("summary.json")),
        read(&merged.join("summary.json"))
    );

    // Incomplete: shard 2 missing.
    let out = Command::new(BIN)
        .args(["merge", "--out"])
        .arg(t.path().join("m2"))
        .arg(&shards[0])
        .arg(&shards[2])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("2/3") && err.contains("missing"), "{err}");
    assert!(!t.path().join("m2").exists(), "nothing written on error");

    // Mismatched: a shard of another seed.
    let other = t.path().join("other");
    batch(&other, &["--shard", "2/3", "--seed", "99"]);
    let out = Command::new(BIN)
        .args(["merge", "--out"])
        .arg(t.path().join("m3"))
        .args([&shards[0], &other, &shards[2]])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(
        String::from_utf8_lossy(&out.stderr).contains("seed"),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );

    // A shard directory without runs.csv is named.
    std::fs::remove_file(shards[1].join("runs.csv")).unwrap();
    let out = Command::new(BIN)
        .args(["merge", "--out"])
        .arg(t.path().join("m4"))
        .args(&shards)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("runs.csv"));
}

#[test]
fn a_batch_row_reruns_alone_byte_for_byte() {
    let t = tempfile::tempdir().unwrap();
    let dir = t.path().join("b");
    batch(&dir, &["--methods", "tpm,mtpm"]);
    let rows = read(&dir.join("runs.csv"));
    let row: Vec<&str> = rows.lines().nth(3).unwrap().split(',').collect();
    let (method, seed) = (row[1], row[2]);
    let run = t.path().join("r");
    let out = Command::new(BIN)
        .args([
            "run",
            "paper",
            "--no-report",
            "--method",
            method,
            "--seed",
            seed,
            "--out",
        ])
        .arg(&run)
        .args(SMALL)
        .output()
        .unwrap();
    assert!(out.status.success());
    let summary: serde_json::Value =
        serde_json::from_str(&read(&run.join("summary.json"))).unwrap();
    assert_eq!(summary["steps"].to_string(), row[3]);
    assert_eq!(summary["captured"].to_string(), row[6]);
    assert_eq!(summary["coverage"].to_string(), row[7]);
}

#[test]
fn existing_output_is_not_overwritten_without_force() {
    let t = tempfile::tempdir().unwrap();
    let dir = t.path().join("b");
    std::fs::create_dir(&dir).unwrap();
    std::fs::write(dir.join("keep.txt"), "mine").unwrap();
    let out = Command::new(BIN)
        .args(["batch", "paper", "--runs", "1", "--out"])
        .arg(&dir)
        .args(SMALL)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--force"));
    assert_eq!(read(&dir.join("keep.txt")), "mine");
}

#[test]
fn the_default_command_runs_the_paper_comparison() {
    let t = tempfile::tempdir().unwrap();
    let out = Command::new(BIN)
        .current_dir(t.path())
        .env("SWARMSEARCH_PAPER_RUNS", "2")
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        stdout.contains("9.63") && stdout.contains("mtpm vs tpm"),
        "{stdout}"
    );
    let dir = t.path().join("results/paper");
    for f in [
        "runs.csv",
        "summary.json",
        "manifest.json",
        "report.html",
        "example/mtpm/tracks.csv",
        "example/tpm/steps.csv",
    ] {
        assert!(dir.join(f).exists(), "missing {f}");
    }
    let s: serde_json::Value = serde_json::from_str(&read(&dir.join("summary.json"))).unwrap();
    assert_eq!(s["runs"], 2);
    for m in ["mtpm", "tpm"] {
        for metric in [
            "captured",
            "coverage",
            "tpm_search_rate",
            "steps",
            "min_obstacle_distance",
            "incursions",
            "landed",
            "lost",
        ] {
            let st = &s["methods"][m][metric];
            assert!(
                st["mean"].is_number() && st["ci95"].is_array() && st["median"].is_number(),
                "{m}.{metric}: {st}"
            );
        }
    }
    let c = &s["comparisons"]["mtpm"]["captured"];
    assert!(c["p_value"].is_number() && c["test"].as_str().unwrap().contains("wilcoxon"));
    // A rerun says what it replaces.
    let again = Command::new(BIN)
        .current_dir(t.path())
        .env("SWARMSEARCH_PAPER_RUNS", "2")
        .output()
        .unwrap();
    assert!(again.status.success());
    let err = String::from_utf8_lossy(&again.stderr);
    assert!(
        err.contains("replacing results/paper: a batch (") && err.contains("runs.csv"),
        "{err}"
    );
}

fn run_ok(args: &[&str], dirs: &[&Path]) -> String {
    let out = Command::new(BIN)
        .args(args)
        .args(dirs)
        .args(SMALL)
        .env_remove("SLURM_ARRAY_TASK_ID")
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

#[test]
fn every_shard_and_the_merged_batch_are_reported() {
    // Shard 2/3 used to write its results and then exit 2 drawing its report (no example/ of
    // world 0); the merged batch could not be reported either, and a shard claimed the whole
    // batch's worlds.
    let t = tempfile::tempdir().unwrap();
    let shards: Vec<_> = (1..=3).map(|i| t.path().join(format!("s{i}"))).collect();
    for (i, s) in shards.iter().enumerate() {
        let shard = format!("{}/3", i + 1);
        let stdout = run_ok(
            &[
                "batch", "paper", "--runs", "6", "--steps", "--shard", &shard, "--out",
            ],
            &[s],
        );
        assert!(
            stdout.contains(&format!("2 worlds (shard {shard} of a batch of 6)")),
            "{stdout}"
        );
        let html = read(&s.join("report.html"));
        assert!(
            html.contains("2 runs (worlds) per method, <strong>shard"),
            "shard {shard}'s report does not say it is one"
        );
        let sum: serde_json::Value = serde_json::from_str(&read(&s.join("summary.json"))).unwrap();
        assert_eq!(sum["runs"], 2);
        assert_eq!(sum["batch_runs"], 6);
        assert_eq!(sum["shard"]["index"], i + 1);
        assert_eq!(sum["methods"]["mtpm"]["captured"]["n"], 2);
    }
    let merged = t.path().join("m");
    let mut args = vec![
        "merge".to_string(),
        "--out".into(),
        merged.display().to_string(),
    ];
    args.extend(shards.iter().map(|s| s.display().to_string()));
    let out = Command::new(BIN).args(&args).output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let out = Command::new(BIN)
        .arg("report")
        .arg(&merged)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "report of a merge: {}",
        String::from_utf8_lossy(&out.stderr)
    );

    // The merged batch is the unsharded one: rows, summary, series, example and timings' order.
    let whole = t.path().join("whole");
    run_ok(
        &[
            "batch",
            "paper",
            "--runs",
            "6",
            "--steps",
            "--no-report",
            "--out",
        ],
        &[&whole],
    );
    for f in [
        "runs.csv",
        "summary.json",
        "steps.csv",
        "example/mtpm/steps.csv",
        "example/tpm/tracks.csv",
        "example/tpm/world.json",
    ] {
        assert_eq!(read(&whole.join(f)), read(&merged.join(f)), "{f}");
    }
    let keys = |p: &Path| -> Vec<String> {
        read(p)
            .lines()
            .map(|l| l.rsplit_once(',').unwrap().0.to_string())
            .collect()
    };
    assert_eq!(
        keys(&whole.join("timings.csv")),
        keys(&merged.join("timings.csv"))
    );
    let sum: serde_json::Value = serde_json::from_str(&read(&merged.join("summary.json"))).unwrap();
    assert_eq!(
        (sum["runs"].as_u64(), sum["shard"].is_null()),
        (Some(6), true)
    );

    // A shard with no world is refused before anything runs.
    let out = Command::new(BIN)
        .args(["batch", "paper", "--runs", "2", "--shard", "3/3", "--out"])
        .arg(t.path().join("none"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("has no world"));
}

#[test]
fn a_baseline_outside_the_methods_is_an_error() {
    // `batch small --baseline mtpm_axis` printed no comparison and exited 0.
    let t = tempfile::tempdir().unwrap();
    let out = Command::new(BIN)
        .args([
            "batch",
            "small",
            "--runs",
            "2",
            "--baseline",
            "mtpm_axis",
            "--out",
        ])
        .arg(t.path().join("b"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("--baseline mtpm_axis: not among --methods (mtpm, tpm)"),
        "{err}"
    );
    assert!(!t.path().join("b").exists());
    // Without --baseline and without tpm, the last method is the baseline.
    let dir = t.path().join("c");
    let out = Command::new(BIN)
        .args([
            "batch",
            "small",
            "--runs",
            "2",
            "--no-report",
            "--methods",
            "mtpm,mtpm_axis",
            "--out",
        ])
        .arg(&dir)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let s: serde_json::Value = serde_json::from_str(&read(&dir.join("summary.json"))).unwrap();
    assert_eq!(s["baseline"], "mtpm_axis");
    assert!(s["comparisons"]["mtpm"]["captured"]["p_value"].is_number());
}

fn bin_ok(args: &[&str]) -> String {
    let out = Command::new(BIN)
        .args(args)
        .env_remove("SLURM_ARRAY_TASK_ID")
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

fn json(p: &Path) -> serde_json::Value {
    serde_json::from_str(&read(p)).unwrap()
}

#[test]
fn only_the_paper_scenario_shows_the_papers_numbers() {
    // A 200 x 200 world with 3 targets was compared with "9.63" and "43.3%".
    let t = tempfile::tempdir().unwrap();
    let b = t.path().join("b");
    let stdout = bin_ok(&[
        "batch",
        "small",
        "--runs",
        "3",
        "--out",
        b.to_str().unwrap(),
    ]);
    for needle in ["paper", "9.63", "43.30", "14.6%"] {
        assert!(!stdout.contains(needle), "{needle} in\n{stdout}");
    }
    assert!(
        json(&b.join("summary.json"))["paper"]
            .as_object()
            .unwrap()
            .is_empty()
    );
    let html = read(&b.join("report.html"));
    for needle in ["9.63", "43.3%", "class=\"paper\"", "+14.6%"] {
        assert!(!html.contains(needle), "{needle} in the report of small");
    }
    let r = t.path().join("r");
    bin_ok(&["run", "small", "--out", r.to_str().unwrap()]);
    assert!(json(&r.join("summary.json")).get("paper").is_none());
    assert!(!read(&r.join("report.html")).contains("paper (single run)"));
    // The paper's setup, any seed and method, has them.
    let p = t.path().join("p");
    bin_ok(&[
        "run",
        "paper",
        "--seed",
        "3",
        "--method",
        "tpm",
        "--no-report",
        "--out",
        p.to_str().unwrap(),
    ]);
    assert_eq!(json(&p.join("summary.json"))["paper"]["steps"], 1686);
    // ... but not with a changed constant.
    let q = t.path().join("q");
    bin_ok(&[
        "run",
        "paper",
        "--set",
        "uavs.count=3",
        "--no-report",
        "--out",
        q.to_str().unwrap(),
    ]);
    assert!(json(&q.join("summary.json")).get("paper").is_none());
}

#[test]
fn statistics_are_printed_as_a_person_reads_them() {
    let t = tempfile::tempdir().unwrap();
    // Intervals stay within the metric's range: coverage's t interval over these 3 worlds
    // reaches past 100% (it printed [36.4%, 100.7%]) and is clipped to it.
    let b = t.path().join("b");
    let stdout = bin_ok(&[
        "batch",
        "small",
        "--runs",
        "3",
        "--no-report",
        "--out",
        b.to_str().unwrap(),
    ]);
    assert!(
        stdout.contains("clipped to each metric's range"),
        "{stdout}"
    );
    let s = json(&b.join("summary.json"));
    for m in ["mtpm", "tpm"] {
        for metric in ["coverage", "tpm_search_rate"] {
            let ci = &s["methods"][m][metric]["ci95"];
            let (lo, hi) = (ci[0].as_f64().unwrap(), ci[1].as_f64().unwrap());
            assert!(
                (0.0..=1.0).contains(&lo) && (0.0..=1.0).contains(&hi),
                "{m} {metric} {ci}"
            );
        }
    }
    assert_eq!(s["methods"]["tpm"]["coverage"]["ci95"][1], 1.0);
    assert!(s["intervals"].as_str().unwrap().contains("clipped"));
    // One world: no interval, n = 1.
    let one = t.path().join("one");
    let stdout = bin_ok(&[
        "batch",
        "small",
        "--runs",
        "1",
        "--out",
        one.to_str().unwrap(),
    ]);
    assert!(
        stdout.contains("(n = 1)") && !stdout.contains("[3.00, 3.00]"),
        "{stdout}"
    );
    assert!(json(&one.join("summary.json"))["methods"]["mtpm"]["captured"]["ci95"][0].is_null());
    assert!(read(&one.join("report.html")).contains("n = 1"));
    // A world with no targets: the change in captured is undefined, not NaN%.
    let empty = t.path().join("empty");
    let stdout = bin_ok(&[
        "batch",
        "small",
        "--runs",
        "2",
        "--set",
        "world.targets=[]",
        "--out",
        empty.to_str().unwrap(),
    ]);
    assert!(!stdout.contains("NaN"), "{stdout}");
    assert!(stdout.contains("n/a"), "{stdout}");
    let html = read(&empty.join("report.html"));
    assert!(!html.contains("NaN"), "NaN in the report");
}

#[test]
fn the_progress_line_shows_each_methods_mean() {
    // It showed one running mean pooling both methods ("mean captured 4.72" when they were
    // 4.30 and 5.13).
    let t = tempfile::tempdir().unwrap();
    let dir = t.path().join("b");
    let out = Command::new(BIN)
        .args(["batch", "small", "--runs", "4", "--no-report", "--out"])
        .arg(&dir)
        .env_remove("SLURM_ARRAY_TASK_ID")
        .output()
        .unwrap();
    assert!(out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    let last = err
        .lines()
        .rfind(|l| l.contains("runs done"))
        .expect("progress lines");
    assert!(last.contains("8/8 runs done"), "{last}");
    let s = json(&dir.join("summary.json"));
    for m in ["mtpm", "tpm"] {
        let st = &s["methods"][m];
        let want = format!(
            "{m} captured {:.2}, coverage {:.1}%",
            st["captured"]["mean"].as_f64().unwrap(),
            100.0 * st["coverage"]["mean"].as_f64().unwrap()
        );
        assert!(last.contains(&want), "{want:?} not in {last:?}");
    }
}

/// `batch small` with short missions, `--runs 2` worlds per base seed, mtpm vs tpm; its stdout.
fn pooled(out: &Path, seeds: &str, extra: &[&str]) -> String {
    let mut args = vec![
        "batch",
        "small",
        "--runs",
        "2",
        "--methods",
        "mtpm,tpm",
        "--set",
        "max_steps=200",
        "--no-report",
        "--seed",
        seeds,
        "--out",
    ];
    args.push(out.to_str().unwrap());
    args.extend_from_slice(extra);
    bin_ok(&args)
}

/// The rows of runs.csv without their world index, and the world indexes.
fn rows_without_world(text: &str) -> (Vec<u32>, Vec<String>) {
    text.lines()
        .skip(1)
        .map(|l| {
            let (w, rest) = l.split_once(',').unwrap();
            (w.parse::<u32>().unwrap(), rest.to_string())
        })
        .unzip()
}

#[test]
fn pooled_seeds_fly_each_seeds_own_worlds() {
    let t = tempfile::tempdir().unwrap();
    let all = t.path().join("all");
    let stdout = pooled(&all, "11,4242,31337", &[]);
    assert!(
        stdout.starts_with(
            "6 runs of the scenario's one world, base seeds 11, 4242, 31337 (2 runs each); "
        ),
        "{stdout}"
    );
    let (worlds, rows) = rows_without_world(&read(&all.join("runs.csv")));
    assert_eq!(worlds, [0, 0, 1, 1, 2, 2, 3, 3, 4, 4, 5, 5]);
    // Each base seed's rows are byte for byte those of a batch of it alone, but for the world
    // index: worlds 2 and 3 are worlds 0 and 1 of seed 4242.
    let mut world_seeds = Vec::new();
    for (i, seed) in ["11", "4242", "31337"].into_iter().enumerate() {
        let alone = t.path().join(seed);
        let stdout = pooled(&alone, seed, &[]);
        assert!(
            stdout.starts_with(&format!(
                "2 runs of the scenario's one world, seed {seed}; "
            )),
            "{stdout}"
        );
        let text = read(&alone.join("runs.csv"));
        let (w, r) = rows_without_world(&text);
        assert_eq!(w, [0, 0, 1, 1]);
        assert_eq!(r, rows[4 * i..4 * i + 4], "base seed {seed}");
        if i == 0 {
            // The first seed's rows keep their world indexes too.
            assert!(read(&all.join("runs.csv")).starts_with(&text));
        }
        world_seeds.extend(
            json(&alone.join("manifest.json"))["world_seeds"]
                .as_array()
                .cloned()
                .unwrap(),
        );
        // A one-seed batch's files say nothing of a seed list.
        for f in ["manifest.json", "summary.json"] {
            assert!(json(&alone.join(f)).get("seeds").is_none(), "{f}");
        }
    }
    let m = json(&all.join("manifest.json"));
    assert_eq!(m["seeds"], serde_json::json!([11, 4242, 31337]));
    assert_eq!(
        (m["seed"].as_u64(), m["runs"].as_u64()),
        (Some(11), Some(6))
    );
    assert_eq!(m["world_seeds"].as_array().unwrap(), &world_seeds);
    let s = json(&all.join("summary.json"));
    assert_eq!(s["seeds"], serde_json::json!([11, 4242, 31337]));
    assert_eq!(
        (s["runs"].as_u64(), s["batch_runs"].as_u64()),
        (Some(6), Some(6))
    );
    assert_eq!(s["methods"]["mtpm"]["captured"]["n"], 6);
    // The report says the seeds.
    bin_ok(&["report", all.to_str().unwrap()]);
    let html = read(&all.join("report.html"));
    assert!(html.contains("base seeds 11, 4242, 31337 (2 worlds each)"));
    assert!(html.contains("<li>batch base seeds: 11, 4242, 31337 (2 worlds each)</li>"));
}

#[test]
fn a_pooled_batch_sharded_and_merged_is_the_unsharded_batch() {
    let t = tempfile::tempdir().unwrap();
    let whole = t.path().join("whole");
    pooled(&whole, "5,6", &["--jobs", "2"]);
    let shards: Vec<_> = (1..=2).map(|i| t.path().join(format!("s{i}"))).collect();
    for (i, dir) in shards.iter().enumerate() {
        let stdout = pooled(
            dir,
            "5,6",
            &["--jobs", "1", "--shard", &format!("{}/2", i + 1)],
        );
        assert!(
            stdout.starts_with(&format!(
                "2 runs of the scenario's one world (shard {}/2 of a batch of 4), base seeds 5, 6 \
                 (2 runs each); ",
                i + 1
            )),
            "{stdout}"
        );
        let m = json(&dir.join("manifest.json"));
        let want: Vec<u32> = (0..4).filter(|w| w % 2 == i as u32).collect();
        assert_eq!(m["worlds"], serde_json::json!(want));
    }
    let merged = t.path().join("merged");
    let stdout = bin_ok(&[
        "merge",
        "--out",
        merged.to_str().unwrap(),
        shards[1].to_str().unwrap(),
        shards[0].to_str().unwrap(),
    ]);
    assert!(
        stdout.starts_with("4 runs of the scenario's one world, base seeds 5, 6 (2 runs each); "),
        "{stdout}"
    );
    for f in ["runs.csv", "summary.json"] {
        assert_eq!(read(&whole.join(f)), read(&merged.join(f)), "{f}");
    }
    let strip = |p: &Path| {
        let mut m = json(p);
        m.as_object_mut().unwrap().remove("command");
        m
    };
    assert_eq!(
        strip(&whole.join("manifest.json")),
        strip(&merged.join("manifest.json"))
    );
    // Shards of other base seeds are not of this batch.
    let other = t.path().join("other");
    pooled(&other, "5,7", &["--shard", "2/2"]);
    let out = Command::new(BIN)
        .args(["merge", "--out"])
        .arg(t.path().join("bad"))
        .args([&shards[0], &other])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let e = String::from_utf8_lossy(&out.stderr);
    assert!(e.contains("the base seed(s) differs"), "{e}");
}

#[test]
fn a_bad_seed_list_is_an_error_naming_it() {
    let t = tempfile::tempdir().unwrap();
    let out = t.path().join("b");
    for (seeds, want) in [
        ("11,,x", "--seed 11,,x: an empty seed"),
        ("11,x", "--seed 11,x: \"x\" is not a seed"),
        ("11,4242,11", "--seed 11,4242,11: seed 11 is given twice"),
        ("", "--seed : an empty seed"),
        (
            "18446744073709551616",
            "is not a seed (an integer from 0 to",
        ),
    ] {
        let o = Command::new(BIN)
            .args([
                "batch",
                "small",
                "--runs",
                "1",
                "--no-report",
                "--seed",
                seeds,
                "--out",
            ])
            .arg(&out)
            .env_remove("SLURM_ARRAY_TASK_ID")
            .output()
            .unwrap();
        let e = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{seeds}: {e}");
        assert!(e.contains(want), "{seeds}: {e}");
        assert!(!e.contains("panicked"), "{e}");
        assert!(!out.exists());
    }
    // `run` flies one world: one seed.
    let o = Command::new(BIN)
        .args(["run", "small", "--seed", "1,2", "--no-report", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(!out.exists());
}

#[test]
fn a_batch_that_fails_leaves_nothing_and_the_next_try_says_why_again() {
    // A world the generator cannot make failed the batch but left `.OUT.partial/`, and the
    // next try called it "an interrupted batch".
    let t = tempfile::tempdir().unwrap();
    let out = t.path().join("b");
    let args = [
        "batch",
        "paper",
        "--runs",
        "2",
        "--no-report",
        "--set",
        "world.obstacles=900",
        "--set",
        "world.max_tries=3",
        "--out",
        out.to_str().unwrap(),
    ];
    for attempt in 0..2 {
        let o = Command::new(BIN)
            .args(args)
            .env_remove("SLURM_ARRAY_TASK_ID")
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(2), "attempt {attempt}");
        let e = String::from_utf8_lossy(&o.stderr);
        assert!(e.contains("no world satisfying its constraints"), "{e}");
        assert!(!e.contains("interrupted"), "attempt {attempt}: {e}");
        let left: Vec<String> = std::fs::read_dir(t.path())
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        assert!(left.is_empty(), "attempt {attempt} left {left:?}");
    }
}

#[test]
fn a_batch_over_an_explicit_world_says_it_is_one_world() {
    // `small` lists its targets and obstacles: its "worlds" are one world, flown with other
    // seeds. The summary says so and what the seeds vary; a planner that draws nothing flies
    // the same mission every time.
    let t = tempfile::tempdir().unwrap();
    let out = t.path().join("b");
    let stdout = bin_ok(&[
        "batch",
        "small",
        "--runs",
        "3",
        "--methods",
        "mtpm,uniform+lawnmower",
        "--set",
        "max_steps=200",
        "--no-report",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(
        stdout.starts_with("3 runs of the scenario's one world, seed 1; "),
        "{stdout}"
    );
    assert!(
        stdout.contains("note: the scenario lists its world"),
        "{stdout}"
    );
    let s = json(&out.join("summary.json"));
    let e = &s["explicit_world"];
    let varies: Vec<&str> = e["varies"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap())
        .collect();
    assert_eq!(varies.len(), 1, "{varies:?}");
    assert!(
        varies[0].contains("UAVs' random decision streams"),
        "{varies:?}"
    );
    // The lawnmower draws no random number: its three rows are one mission; the ACO-APF
    // roulette's are not.
    assert_eq!(e["identical"], serde_json::json!(["uniform+lawnmower"]));
    let runs = read(&out.join("runs.csv"));
    let lawn: Vec<&str> = runs
        .lines()
        .filter(|l| l.contains(",uniform+lawnmower,"))
        .map(|l| l.splitn(4, ',').nth(3).unwrap())
        .collect();
    assert!(
        lawn.len() == 3 && lawn.iter().all(|l| *l == lawn[0]),
        "{runs}"
    );
    // The report says it too.
    let o = Command::new(BIN)
        .args(["report", out.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let html = read(&out.join("report.html"));
    assert!(
        html.contains("id=\"explicit-world\""),
        "no note in the report"
    );
    // A generated world's batch has no such note.
    let generated = t.path().join("g");
    let stdout = bin_ok(&[
        "batch",
        "paper",
        "--runs",
        "2",
        "--set",
        "max_steps=100",
        "--no-report",
        "--out",
        generated.to_str().unwrap(),
    ]);
    assert!(stdout.starts_with("2 worlds, seed "), "{stdout}");
    assert!(
        json(&generated.join("summary.json"))
            .get("explicit_world")
            .is_none()
    );
}

#[cfg(unix)]
#[test]
fn ctrl_c_on_a_batch_says_how_to_finish_it() {
    use std::process::Stdio;
    let t = tempfile::tempdir().unwrap();
    let out = t.path().join("b");
    let mut child = Command::new(BIN)
        .args([
            "batch",
            "paper",
            "--runs",
            "200",
            "--jobs",
            "1",
            "--no-report",
            "--out",
        ])
        .arg(&out)
        .args(SMALL)
        .env_remove("SLURM_ARRAY_TASK_ID")
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // Once a run is saved (or the batch has ended, which the status below catches).
    let rows = t.path().join(".b.partial/runs.partial.csv");
    while std::fs::read(&rows).map_or(true, |b| b.is_empty()) {
        if child.try_wait().unwrap().is_some() {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    // SAFETY: signals the child this test started.
    unsafe { libc::kill(child.id() as libc::pid_t, libc::SIGINT) };
    let o = child.wait_with_output().unwrap();
    use std::os::unix::process::ExitStatusExt;
    assert_eq!(o.status.signal(), Some(libc::SIGINT), "{o:?}");
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(
        e.contains("interrupted: the finished runs are kept in"),
        "{e}"
    );
    assert!(e.contains(" --resume` finishes the batch"), "{e}");
    assert!(!e.contains("--force"), "{e}");
}
