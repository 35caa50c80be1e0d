//! The plugins in a crate outside the project, as a user's app would have them
//! (`tests/fixtures/host_app`, built here): stepped by bevy_time's fixed timestep they fly the
//! same mission as `swarmsearch run`, byte for byte; pausing shifts nothing but time; the planner
//! of `examples/custom_planner.rs` flies through the public API with the core's safety intact,
//! and a move that is not a neighbour offset is an error naming the UAV.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// Build the fixture once (into the project's target directory, which its release profile
/// shares, so only the fixture itself compiles) and return its binary.
fn host_app() -> &'static Path {
    static BIN: OnceLock<PathBuf> = OnceLock::new();
    BIN.get_or_init(|| {
        let target = std::env::var_os("CARGO_TARGET_DIR")
            .map_or_else(|| root().join("target"), PathBuf::from);
        let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
        let manifest = root().join("tests/fixtures/host_app/Cargo.toml");
        let status = Command::new(cargo)
            .args([
                "build",
                "--release",
                "--locked",
                "--quiet",
                "--manifest-path",
            ])
            .arg(&manifest)
            .env("CARGO_TARGET_DIR", &target)
            .status()
            .expect("cargo runs");
        assert!(status.success(), "the fixture crate builds");
        target
            .join("release")
            .join(format!("host_app{}", std::env::consts::EXE_SUFFIX))
    })
}

/// Run the fixture in `mode` on the embedded `small` scenario; its output directory.
fn run_host(mode: &str, seed: u64, dir: &Path) -> PathBuf {
    let out = dir.join(mode);
    let o = Command::new(host_app())
        .args([mode, "small", &seed.to_string()])
        .arg(&out)
        .output()
        .expect("the fixture runs");
    assert!(
        o.status.success(),
        "host_app {mode}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    out
}

fn read(dir: &Path, file: &str) -> Vec<u8> {
    std::fs::read(dir.join(file)).unwrap_or_else(|e| panic!("{}: {e}", dir.join(file).display()))
}

#[test]
fn fixed_update_flies_the_cli_mission_byte_for_byte_and_a_pause_changes_nothing() {
    let tmp = tempfile::tempdir().unwrap();
    let seed = 3;
    let cli = tmp.path().join("cli");
    let o = Command::new(env!("CARGO_BIN_EXE_swarmsearch"))
        .args([
            "run",
            "small",
            "--seed",
            &seed.to_string(),
            "--no-report",
            "--out",
        ])
        .arg(&cli)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let fixed = run_host("fixed", seed, tmp.path());
    let paused = run_host("paused", seed, tmp.path());
    for file in ["steps.csv", "tracks.csv"] {
        assert!(read(&cli, file).len() > 1000, "{file} has the mission");
        assert!(
            read(&fixed, file) == read(&cli, file),
            "FixedUpdate {file} differs from the CLI's"
        );
        assert!(
            read(&paused, file) == read(&fixed, file),
            "a pause changed {file}"
        );
    }
}

#[test]
fn a_planner_from_outside_the_crate_runs_with_the_safety_intact() {
    let tmp = tempfile::tempdir().unwrap();
    let custom = run_host("custom", 1, tmp.path());
    let runner = run_host("runner", 1, tmp.path());
    // The same planner flies the same mission in a host app and through run_mission.
    assert!(read(&custom, "tracks.csv") == read(&runner, "tracks.csv"));
    assert!(read(&custom, "steps.csv") == read(&runner, "steps.csv"));
    // And not the built-in planner's mission.
    let builtin = run_host("fixed", 1, tmp.path());
    assert!(read(&custom, "tracks.csv") != read(&builtin, "tracks.csv"));
    assert!(read(&custom, "errors.txt").is_empty());

    let bad = run_host("badmove", 1, tmp.path());
    let errors = String::from_utf8(read(&bad, "errors.txt")).unwrap();
    assert_eq!(
        errors.lines().count(),
        1,
        "one bad move, one report: {errors}"
    );
    assert!(
        errors.contains("UAV 1")
            && errors.contains("(3, 0)")
            && errors.contains("not a neighbour offset"),
        "{errors}"
    );
}
