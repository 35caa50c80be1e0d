//! Output directories, alike for `run`, `batch`, `sweep` and `merge`: an absent or empty one is
//! written; an earlier output is replaced only with `--force` (whole: nothing stale is left);
//! a directory of other files is never replaced.

use std::path::Path;
use std::process::{Command, Output};

fn bin(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_swarmsearch"))
        .args(args)
        .env_remove("SLURM_ARRAY_TASK_ID")
        .env_remove("SLURM_ARRAY_TASK_COUNT")
        .output()
        .expect("the binary runs")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// The command writing `out`, for each of the four (merge merges the batch at `src`).
fn command<'a>(which: &str, out: &'a str, src: &'a str) -> Vec<&'a str> {
    let mut v: Vec<&str> = match which {
        "run" => vec!["run", "small", "--no-report"],
        "batch" => vec!["batch", "small", "--runs", "2", "--no-report"],
        "sweep" => vec!["sweep", "small", "--runs", "2", "--vary", "uavs.count=2,3"],
        "merge" => vec!["merge", src],
        _ => unreachable!(),
    };
    v.extend(["--out", out]);
    v
}

fn ok(o: &Output, what: &str) {
    assert_eq!(o.status.code(), Some(0), "{what}: {}", stderr(o));
}

#[test]
fn every_command_treats_its_output_directory_alike() {
    let t = tempfile::tempdir().unwrap();
    let src = t.path().join("src");
    ok(
        &bin(&[
            "batch",
            "small",
            "--runs",
            "2",
            "--no-report",
            "--out",
            src.to_str().unwrap(),
        ]),
        "source batch",
    );
    let src = src.to_str().unwrap();
    for which in ["run", "batch", "sweep", "merge"] {
        // An empty directory is used as if absent.
        let dir = t.path().join(format!("{which}-out"));
        std::fs::create_dir(&dir).unwrap();
        let out = dir.to_str().unwrap();
        ok(
            &bin(&command(which, out, src)),
            &format!("{which} into an empty dir"),
        );
        let first = std::fs::read_dir(&dir).unwrap().count();
        assert!(first > 0, "{which} wrote nothing");

        // An earlier output: refused without --force, untouched.
        std::fs::write(dir.join("stale.csv"), "old").unwrap();
        let o = bin(&command(which, out, src));
        assert_eq!(o.status.code(), Some(2), "{which} over an earlier output");
        assert!(stderr(&o).contains("--force"), "{which}: {}", stderr(&o));
        assert_eq!(
            std::fs::read_to_string(dir.join("stale.csv")).unwrap(),
            "old"
        );

        // With --force: replaced whole, and it says what it replaces.
        let mut args = command(which, out, src);
        args.push("--force");
        let o = bin(&args);
        ok(&o, &format!("{which} --force"));
        assert!(stderr(&o).contains("replacing"), "{which}: {}", stderr(&o));
        assert!(
            !dir.join("stale.csv").exists(),
            "{which} --force left a stale file"
        );

        // A directory of other files: refused even with --force.
        let foreign = t.path().join(format!("{which}-mine"));
        std::fs::create_dir(&foreign).unwrap();
        std::fs::write(foreign.join("notes.txt"), "mine").unwrap();
        let mut args = command(which, foreign.to_str().unwrap(), src);
        args.push("--force");
        let o = bin(&args);
        assert_eq!(o.status.code(), Some(2), "{which} over foreign files");
        assert!(
            stderr(&o).contains("did not write"),
            "{which}: {}",
            stderr(&o)
        );
        assert_eq!(
            std::fs::read_to_string(foreign.join("notes.txt")).unwrap(),
            "mine"
        );
    }
}

#[test]
fn run_does_not_overwrite_a_batch() {
    // `run small --out BATCH_DIR` used to replace the batch's summary.json and leave its stale
    // runs.csv and report.html.
    let t = tempfile::tempdir().unwrap();
    let b = t.path().join("b");
    let b = b.to_str().unwrap();
    ok(
        &bin(&["batch", "small", "--runs", "2", "--out", b]),
        "batch",
    );
    let before = std::fs::read(Path::new(b).join("summary.json")).unwrap();
    let o = bin(&["run", "small", "--out", b]);
    assert_eq!(o.status.code(), Some(2));
    assert_eq!(
        std::fs::read(Path::new(b).join("summary.json")).unwrap(),
        before
    );
    // Replaced, it is a run directory and nothing of the batch.
    ok(
        &bin(&["run", "small", "--out", b, "--force", "--no-report"]),
        "run --force",
    );
    assert!(!Path::new(b).join("runs.csv").exists());
    assert!(!Path::new(b).join("report.html").exists());
    let s: serde_json::Value =
        serde_json::from_slice(&std::fs::read(Path::new(b).join("summary.json")).unwrap()).unwrap();
    assert_eq!(s["kind"], "run");
}

#[test]
fn the_help_says_where_the_default_command_writes() {
    let o = bin(&["--help"]);
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(
        text.contains("With no command") && text.contains("./results/paper/"),
        "{text}"
    );
}

#[cfg(unix)]
#[test]
fn a_run_sweeps_away_the_stages_interrupted_runs_left() {
    // A stage of a process that has exited (as a run killed while it wrote one leaves it),
    // one of a process still running (this test's), and an unrelated hidden directory.
    let t = tempfile::tempdir().unwrap();
    let mut child = Command::new("true").spawn().expect("`true` runs");
    let dead = child.id();
    child.wait().unwrap();
    let stale = t.path().join(format!(".o.partial-{dead}"));
    let live = t.path().join(format!(".o.partial-{}", std::process::id()));
    let other = t.path().join(".o.partial-notapid");
    for d in [&stale, &live, &other] {
        std::fs::create_dir_all(d.join("priors")).unwrap();
        std::fs::write(d.join("priors").join("mtpm.f32"), b"x").unwrap();
    }
    let out = t.path().join("o");
    ok(&bin(&command("run", out.to_str().unwrap(), "")), "run");
    assert!(out.join("priors").join("mtpm.f32").is_file());
    assert!(!stale.exists(), "the exited process's stage is swept");
    assert!(live.exists(), "a running process's stage is kept");
    assert!(other.exists(), "a name that is no stage is kept");
    // Nothing of the run's own stage is left beside its output.
    let left: Vec<String> = std::fs::read_dir(t.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(left.len(), 3, "{left:?}");
}
