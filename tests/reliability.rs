//! Issue 6: errors that point at the problem, no panics on bad input, nothing lost when a batch
//! is killed or the disk fills, and determinism across what users change.

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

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

fn write(dir: &Path, name: &str, text: &str) -> String {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p.to_str().unwrap().to_string()
}

fn small_text() -> String {
    std::fs::read_to_string(manifest("scenarios/small.ron")).unwrap()
}

/// Each bad input: the file text, and what the message must contain (`file:line:col`, path...).
const BAD: &[(&str, &str, &[&str])] = &[
    (
        "syntax",
        "Scenario(\n    seed: 1\n    map: (width: 50, height: 50),\n)\n",
        &[":3:5:", "Expected comma", "^"],
    ),
    (
        "unknown field",
        "Scenario(\n    uavs: (count: 4, r_saf: 3.0),\n)\n",
        &[":2:22:", "uavs.r_saf", "did you mean `r_safe`", "^^^^^"],
    ),
    (
        "unknown variant",
        "Scenario(\n    profile: literall,\n)\n",
        &[":2:", "did you mean `literal`"],
    ),
    (
        "wrong type",
        "Scenario(\n    uavs: (count: \"four\"),\n)\n",
        &[":2:", "uavs.count", "Expected integer"],
    ),
    (
        "negative radius",
        "Scenario(\n    sensing: (r_uav: -3.0),\n)\n",
        &[":2:15:", "sensing.r_uav", "[1, 1000]"],
    ),
    (
        "zero radius",
        "Scenario(\n    uavs: (r_safe: 0.0),\n)\n",
        &[":2:12:", "uavs.r_safe", "> 0"],
    ),
    (
        "NaN",
        "Scenario(\n    uavs: (resource: NaN),\n)\n",
        &[":2:12:", "uavs.resource", "finite"],
    ),
    (
        "infinite",
        "Scenario(\n    uavs: (lambda_e: inf),\n)\n",
        &[":2:12:", "uavs.lambda_e", "finite"],
    ),
    (
        "r_safe >= r_rep",
        "Scenario(\n    uavs: (r_safe: 20.0, r_rep: 10.0),\n)\n",
        &[":2:26:", "uavs.r_rep", "> uavs.r_safe"],
    ),
    (
        "phi_max",
        "Scenario(\n    uavs: (phi_max: 4.0),\n)\n",
        &[":2:12:", "uavs.phi_max", "(0, pi]"],
    ),
    (
        "airport outside",
        "Scenario(\n    map: (width: 50, height: 50),\n    airports: at([(1.0, 2.0), (60.0, 3.0)]),\n)\n",
        &[":3:", "airports[1]", "outside the map"],
    ),
    (
        "obstacle on airport",
        "Scenario(\n    world: explicit(obstacles: [(centre: (2.0, 2.0), radius: 3.0)]),\n)\n",
        &[":2:34:", "world.obstacles[0].centre", "covers airport 0"],
    ),
    (
        "zero UAVs",
        "Scenario(\n    uavs: (count: 0),\n)\n",
        &[":2:12:", "uavs.count", "[1, 4096]"],
    ),
    (
        "map too large",
        "Scenario(\n    map: (width: 100000, height: 100000),\n)\n",
        &["map.width", "too large"],
    ),
    (
        "orbits cannot fit",
        "Scenario(\n    map: (width: 32, height: 32),\n    world: generated(target_radius: (20.0, 30.0)),\n)\n",
        &["world.target_radius", "cannot fit"],
    ),
];

#[test]
fn every_bad_input_is_pointed_at_with_exit_2_and_nothing_written() {
    let tmp = tempfile::tempdir().unwrap();
    for (name, text, wants) in BAD {
        let f = write(tmp.path(), "bad.ron", text);
        let out = tmp.path().join("out");
        for cmd in ["validate", "run"] {
            let mut args = vec![cmd, f.as_str()];
            if cmd == "run" {
                args.extend(["--out", out.to_str().unwrap(), "--no-report"]);
            }
            let o = bin(&args);
            assert_eq!(o.status.code(), Some(2), "{name} / {cmd}: {}", stderr(&o));
            let e = stderr(&o);
            assert!(e.contains("bad.ron"), "{name}: file not named: {e}");
            for w in *wants {
                assert!(e.contains(w), "{name} / {cmd}: {w:?} missing in:\n{e}");
            }
            assert!(!out.exists(), "{name}: something was written");
        }
    }
}

#[test]
fn several_problems_are_reported_together_each_over_its_line() {
    let tmp = tempfile::tempdir().unwrap();
    let f = write(
        tmp.path(),
        "many.ron",
        "Scenario(\n    uavs: (count: \"four\", speeed: 1.0, r_safe: 20.0),\n    mapp: (width: 50),\n    sensing: (r_uav: -3.0),\n)\n",
    );
    let o = bin(&["validate", &f]);
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    for w in [
        "many.ron:2:",
        "uavs.count",
        "uavs.speeed",
        "many.ron:3:5: mapp",
        "did you mean `map`",
        "uavs.r_rep",
        "many.ron:4:15: sensing.r_uav",
    ] {
        assert!(e.contains(w), "{w:?} missing in:\n{e}");
    }
    // One caret line per problem: 5 problems.
    let carets = e
        .lines()
        .filter(|l| l.trim_start().starts_with("| ") && l.contains('^'))
        .count();
    assert_eq!(carets, 5, "{e}");
}

#[test]
fn set_values_get_the_same_checks_and_suggestions() {
    let small = manifest("scenarios/small.ron");
    let small = small.to_str().unwrap();
    for (set, wants) in [
        (
            "uavs.phi_max=4",
            &["uavs.phi_max", "(0, pi]", "--set uavs.phi_max=4"][..],
        ),
        ("uavs.count=0", &["uavs.count", "[1, 4096]"][..]),
        ("uavs.r_safe=NaN", &["uavs.r_safe"][..]),
        ("uavs.r_saf=3", &["r_saf", "did you mean \"r_safe\""][..]),
        ("map.width=1000000", &["map.width"][..]),
    ] {
        let o = bin(&["validate", small, "--set", set]);
        assert_eq!(o.status.code(), Some(2), "{set}");
        let e = stderr(&o);
        for w in wants {
            assert!(e.contains(w), "{set}: {w:?} missing in {e}");
        }
    }
}

/// Deterministic mutations of small.ron: truncations, byte flips, swapped and huge numbers.
fn mutations(text: &str) -> Vec<String> {
    let b = text.as_bytes();
    let mut out = Vec::new();
    for i in (0..b.len()).step_by(b.len() / 12 + 1) {
        out.push(String::from_utf8_lossy(&b[..i]).into_owned());
        let mut m = b.to_vec();
        m[i] ^= 0x5a;
        out.push(String::from_utf8_lossy(&m).into_owned());
    }
    for huge in [
        "1e308",
        "-1e308",
        "18446744073709551615",
        "0",
        "-0.0",
        "inf",
        "NaN",
    ] {
        for field in [
            "count: 4",
            "resource: 500.0",
            "r_uav: 30.0",
            "radius: 22.0",
            "width: 200",
        ] {
            let (name, _) = field.split_once(':').unwrap();
            out.push(text.replacen(field, &format!("{name}: {huge}"), 1));
        }
    }
    out.push(text.replace("200", "30"));
    out.push(text.replacen("(60.0, 140.0)", "(140.0, 60.0, 1.0)", 1));
    out
}

#[test]
fn the_binary_exits_0_or_2_on_mutated_files_never_101() {
    let tmp = tempfile::tempdir().unwrap();
    let mut counts = [0usize; 2];
    for (i, m) in mutations(&small_text()).iter().enumerate() {
        let f = write(tmp.path(), &format!("m{i}.ron"), m);
        let o = bin(&["validate", &f]);
        match o.status.code() {
            Some(0) => counts[0] += 1,
            Some(2) => counts[1] += 1,
            c => panic!("mutation {i} exited {c:?}:\n{m}\n{}", stderr(&o)),
        }
        assert!(!stderr(&o).contains("panicked"), "mutation {i}");
    }
    assert!(counts[1] > 20, "{counts:?}");
}

fn batch_args<'a>(out: &'a str, extra: &[&'a str]) -> Vec<&'a str> {
    let mut v = vec!["batch", "small", "--out", out, "--no-report"];
    if !extra.contains(&"--runs") {
        v.extend(["--runs", "10"]);
    }
    v.extend_from_slice(extra);
    v
}

fn read(p: &Path) -> Vec<u8> {
    std::fs::read(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

fn partial_rows(dir: &Path) -> usize {
    let p = dir.with_file_name(format!(
        ".{}.partial",
        dir.file_name().unwrap().to_string_lossy()
    ));
    std::fs::read_to_string(p.join("runs.partial.csv"))
        .map(|t| t.lines().count())
        .unwrap_or(0)
}

#[test]
fn a_batch_killed_with_sigkill_resumes_to_the_unbroken_result() {
    let tmp = tempfile::tempdir().unwrap();
    let full = tmp.path().join("full");
    let o = bin(&batch_args(
        full.to_str().unwrap(),
        &["--jobs", "2", "--steps"],
    ));
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));

    let cut = tmp.path().join("cut");
    let cut_s = cut.to_str().unwrap();
    let mut killed_at = Vec::new();
    // Kill it twice, at different points, then resume to the end.
    for wait_rows in [2, 9] {
        let mut args = batch_args(cut_s, &["--jobs", "2", "--steps"]);
        if wait_rows > 2 {
            args.push("--resume");
        }
        let mut child = Command::new(env!("CARGO_BIN_EXE_swarmsearch"))
            .args(&args)
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        let start = Instant::now();
        while partial_rows(&cut) < wait_rows && start.elapsed() < Duration::from_secs(60) {
            if child.try_wait().unwrap().is_some() {
                break;
            }
            std::thread::sleep(Duration::from_millis(5));
        }
        child.kill().unwrap(); // SIGKILL
        child.wait().unwrap();
        killed_at.push(partial_rows(&cut));
    }
    assert!(!cut.exists() || killed_at[1] == 20, "{killed_at:?}");
    // Without --resume it refuses to throw the finished runs away.
    if !cut.exists() {
        let o = bin(&batch_args(cut_s, &["--steps"]));
        assert_eq!(o.status.code(), Some(2));
        assert!(stderr(&o).contains("--resume"), "{}", stderr(&o));
    }
    let o = bin(&batch_args(cut_s, &["--jobs", "1", "--steps", "--resume"]));
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    for f in ["runs.csv", "summary.json", "steps.csv"] {
        assert!(
            read(&full.join(f)) == read(&cut.join(f)),
            "{f} differs (killed at {killed_at:?})"
        );
    }
    assert!(cut.join("example/mtpm/summary.json").exists());
    assert!(!cut.join("runs.partial.csv").exists());
    // Resuming a finished batch does nothing and says so.
    let o = bin(&batch_args(cut_s, &["--steps", "--resume"]));
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(String::from_utf8_lossy(&o.stdout).contains("complete already"));
}

#[test]
fn a_pooled_batch_killed_resumes_to_the_unbroken_result() {
    let tmp = tempfile::tempdir().unwrap();
    let pooled = ["--runs", "5", "--seed", "3,1"];
    let full = tmp.path().join("full");
    let o = bin(&batch_args(full.to_str().unwrap(), &pooled));
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let cut = tmp.path().join("cut");
    let cut_s = cut.to_str().unwrap();
    let mut args = batch_args(cut_s, &pooled);
    args.extend(["--jobs", "1"]);
    let mut child = Command::new(env!("CARGO_BIN_EXE_swarmsearch"))
        .args(&args)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let start = Instant::now();
    while partial_rows(&cut) < 4 && start.elapsed() < Duration::from_secs(60) {
        if child.try_wait().unwrap().is_some() {
            break;
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    child.kill().unwrap(); // SIGKILL
    child.wait().unwrap();
    let killed_at = partial_rows(&cut);
    // Another seed list is another batch.
    if !cut.exists() {
        let o = bin(&batch_args(
            cut_s,
            &["--runs", "5", "--seed", "3,2", "--resume"],
        ));
        assert_eq!(o.status.code(), Some(2));
        assert!(
            stderr(&o).contains("seeds is [3,1] there but [3,2] here"),
            "{}",
            stderr(&o)
        );
    }
    let mut args = batch_args(cut_s, &pooled);
    args.push("--resume");
    let o = bin(&args);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    for f in ["runs.csv", "summary.json"] {
        assert!(
            read(&full.join(f)) == read(&cut.join(f)),
            "{f} differs (killed at {killed_at})"
        );
    }
}

#[test]
fn resume_with_a_different_batch_refuses_and_says_what_differs() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("b");
    let s = out.to_str().unwrap();
    let o = bin(&batch_args(s, &["--runs", "2"]));
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    for (extra, want) in [
        (&["--seed", "9"][..], "seed is 1 there but 9 here"),
        (
            &["--seed", "1,9"][..],
            "seeds is absent there but [1,9] here",
        ),
        (&["--methods", "mtpm,tpm,mtpm_axis"][..], "methods"),
        (
            &["--set", "uavs.count=3"][..],
            "scenario.uavs.count is 4 there but 3 here",
        ),
    ] {
        let mut args = batch_args(s, &["--runs", "2", "--resume"]);
        args.extend_from_slice(extra);
        let o = bin(&args);
        assert_eq!(o.status.code(), Some(2), "{extra:?}");
        assert!(stderr(&o).contains(want), "{extra:?}: {}", stderr(&o));
    }
    // An existing directory is never overwritten without --force.
    let before = read(&out.join("runs.csv"));
    let o = bin(&batch_args(s, &["--runs", "3"]));
    assert_eq!(o.status.code(), Some(2));
    assert_eq!(read(&out.join("runs.csv")), before);
}

#[test]
fn an_unwritable_output_path_is_a_clear_error() {
    let tmp = tempfile::tempdir().unwrap();
    let file = write(tmp.path(), "plain", "x");
    let below = format!("{file}/sub");
    let o = bin(&["run", "small", "--out", &below, "--no-report"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("cannot write"), "{}", stderr(&o));
    let o = bin(&batch_args(&below, &["--runs", "1"]));
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(!stderr(&o).contains("panicked"));
}

/// A full disk: the child may write at most `limit` bytes per file (RLIMIT_FSIZE, with SIGXFSZ
/// ignored, writes past it fail with EFBIG like ENOSPC would).
#[cfg(unix)]
#[test]
fn a_full_disk_is_a_clear_error_and_keeps_what_was_written() {
    use std::os::unix::process::CommandExt;
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("b");
    let s = out.to_str().unwrap();
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_swarmsearch"));
    cmd.args(batch_args(s, &["--jobs", "1"]));
    // SAFETY: only async-signal-safe calls between fork and exec.
    unsafe {
        cmd.pre_exec(|| {
            libc::signal(libc::SIGXFSZ, libc::SIG_IGN);
            let lim = libc::rlimit {
                rlim_cur: 3000,
                rlim_max: 3000,
            };
            libc::setrlimit(libc::RLIMIT_FSIZE, &lim);
            Ok(())
        });
    }
    let o = cmd.output().unwrap();
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(e.contains("cannot write"), "{e}");
    assert!(!e.contains("panicked"), "{e}");
    assert!(!out.exists());
    let kept = partial_rows(&out);
    // Room again: resuming finishes it, identical to an unbroken batch.
    let o = bin(&batch_args(s, &["--resume"]));
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let full = tmp.path().join("full");
    let o = bin(&batch_args(full.to_str().unwrap(), &[]));
    assert_eq!(o.status.code(), Some(0));
    assert_eq!(
        read(&out.join("runs.csv")),
        read(&full.join("runs.csv")),
        "kept {kept}"
    );
}

#[test]
fn field_order_in_the_file_does_not_change_the_run() {
    let tmp = tempfile::tempdir().unwrap();
    let reordered = "// small.ron with its fields in another order\nScenario(\n    world: explicit(\n        obstacles: [\n            (radius: 22.0, centre: (100.0, 100.0)),\n            (radius: 15.0, centre: (55.0, 60.0)),\n            (radius: 12.0, centre: (95.0, 175.0)),\n        ],\n        targets: [\n            (phase: 0.0, speed: 0.5, radius: (25.0, 20.0), centre: (60.0, 140.0)),\n            (clockwise: true, phase: 2.0, speed: 0.6, radius: (30.0, 22.0), centre: (140.0, 60.0)),\n            (phase: 4.0, speed: 0.45, radius: (20.0, 28.0), centre: (150.0, 150.0)),\n        ],\n    ),\n    sensing: (r_uav: 30.0),\n    uavs: (resource: 500.0, count: 4),\n    map: (height: 200, width: 200),\n    seed: 1,\n    name: \"small\",\n)\n";
    let f = write(tmp.path(), "small.ron", reordered);
    let a = tmp.path().join("a");
    let b = tmp.path().join("b");
    let small = manifest("scenarios/small.ron");
    for (src, out) in [(small.to_str().unwrap(), &a), (f.as_str(), &b)] {
        let o = bin(&["run", src, "--out", out.to_str().unwrap(), "--no-report"]);
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    }
    for name in ["steps.csv", "tracks.csv", "world.json"] {
        assert!(read(&a.join(name)) == read(&b.join(name)), "{name} differs");
    }
    // And in a batch.
    let (ba, bb) = (tmp.path().join("ba"), tmp.path().join("bb"));
    for (src, out) in [(small.to_str().unwrap(), &ba), (f.as_str(), &bb)] {
        let o = bin(&[
            "batch",
            src,
            "--runs",
            "3",
            "--jobs",
            "2",
            "--out",
            out.to_str().unwrap(),
            "--no-report",
        ]);
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    }
    assert!(read(&ba.join("runs.csv")) == read(&bb.join("runs.csv")));
}

#[test]
fn rows_are_the_same_whatever_the_jobs_and_shards() {
    let tmp = tempfile::tempdir().unwrap();
    let one = tmp.path().join("one");
    let o = bin(&batch_args(
        one.to_str().unwrap(),
        &["--runs", "6", "--jobs", "1"],
    ));
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let three = tmp.path().join("three");
    let o = bin(&batch_args(
        three.to_str().unwrap(),
        &["--runs", "6", "--jobs", "3"],
    ));
    assert_eq!(o.status.code(), Some(0));
    assert!(read(&one.join("runs.csv")) == read(&three.join("runs.csv")));
    let mut shards = Vec::new();
    for i in 1..=2 {
        let d = tmp.path().join(format!("s{i}"));
        let sh = format!("{i}/2");
        let o = bin(&batch_args(
            d.to_str().unwrap(),
            &["--runs", "6", "--shard", &sh],
        ));
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
        shards.push(d);
    }
    let merged = tmp.path().join("merged");
    let o = bin(&[
        "merge",
        "--out",
        merged.to_str().unwrap(),
        shards[0].to_str().unwrap(),
        shards[1].to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(read(&one.join("runs.csv")) == read(&merged.join("runs.csv")));
    assert!(read(&one.join("summary.json")) == read(&merged.join("summary.json")));
}
