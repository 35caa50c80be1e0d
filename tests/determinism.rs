//! Same seed, same bytes; different seed, different run; threads do not change results.

use std::path::{Path, PathBuf};
use std::process::Command;
use swarmsearch::metrics::Recording;
use swarmsearch::prepared::PreparedWorld;
use swarmsearch::runner::{MissionOutput, run_mission};
use swarmsearch::scenario::load_scenario;

fn manifest(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(rel)
}

fn run_bin(args: &[&str], out: &Path) {
    let o = Command::new(env!("CARGO_BIN_EXE_swarmsearch"))
        .arg("run")
        .args(args)
        .arg("--out")
        .arg(out)
        .output()
        .expect("the binary runs");
    assert!(
        o.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
}

fn read(dir: &Path, name: &str) -> Vec<u8> {
    std::fs::read(dir.join(name)).unwrap_or_else(|e| panic!("{}: {e}", dir.join(name).display()))
}

#[test]
fn same_seed_gives_identical_files() {
    let tmp = tempfile::tempdir().unwrap();
    let (a, b) = (tmp.path().join("a"), tmp.path().join("b"));
    let small = manifest("scenarios/small.ron");
    let small = small.to_str().unwrap();
    run_bin(&[small, "--seed", "11"], &a);
    run_bin(&[small, "--seed", "11"], &b);
    for f in ["steps.csv", "tracks.csv", "world.json", "priors/mtpm.f32"] {
        let (x, y) = (read(&a, f), read(&b, f));
        assert!(!x.is_empty(), "{f} is empty");
        assert!(x == y, "{f} differs between two runs with the same seed");
    }
    // summary.json differs only in wall_ms.
    let strip = |d: &Path| {
        let mut v: serde_json::Value = serde_json::from_slice(&read(d, "summary.json")).unwrap();
        assert!(v["wall_ms"].as_f64().unwrap() >= 0.0);
        v["wall_ms"] = serde_json::Value::Null;
        v
    };
    assert_eq!(strip(&a), strip(&b));
    assert_eq!(strip(&a)["seed"], 11);
}

#[test]
fn different_seed_gives_a_different_run() {
    let tmp = tempfile::tempdir().unwrap();
    let (a, b) = (tmp.path().join("a"), tmp.path().join("b"));
    let paper = manifest("scenarios/paper.ron");
    let paper = paper.to_str().unwrap();
    let common = [
        "--set",
        "map.width=300",
        "--set",
        "map.height=300",
        "--set",
        "uavs.resource=600",
    ];
    let mut args_a = vec![paper, "--seed", "1"];
    args_a.extend(common);
    let mut args_b = vec![paper, "--seed", "2"];
    args_b.extend(common);
    run_bin(&args_a, &a);
    run_bin(&args_b, &b);
    assert_ne!(
        read(&a, "world.json"),
        read(&b, "world.json"),
        "different seeds drew the same world"
    );
    assert_ne!(read(&a, "steps.csv"), read(&b, "steps.csv"));
    assert_ne!(read(&a, "tracks.csv"), read(&b, "tracks.csv"));
    // Both runs kept the overrides.
    for d in [&a, &b] {
        let v: serde_json::Value = serde_json::from_slice(&read(d, "summary.json")).unwrap();
        assert_eq!(v["scenario"]["map"]["width"], 300);
        assert_eq!(v["scenario"]["uavs"]["resource"], 600.0);
    }
}

fn comparable(mut o: MissionOutput) -> MissionOutput {
    o.summary.wall_ms = 0.0;
    o
}

#[test]
fn library_runs_in_two_threads_agree() {
    let s = load_scenario(&manifest("scenarios/small.ron")).unwrap();
    let shared = PreparedWorld::new(&s, 21).unwrap();
    let (x, y, z) = std::thread::scope(|sc| {
        let h1 =
            sc.spawn(|| run_mission(&shared, &swarmsearch::methods::Mtpm, Recording::default()));
        let h2 =
            sc.spawn(|| run_mission(&shared, &swarmsearch::methods::Mtpm, Recording::default()));
        // A third on its own freshly prepared copy of the world.
        let h3 = sc.spawn(|| {
            let own = PreparedWorld::new(&s, 21).unwrap();
            run_mission(&own, &swarmsearch::methods::Mtpm, Recording::default())
        });
        (h1.join().unwrap(), h2.join().unwrap(), h3.join().unwrap())
    });
    let (x, y, z) = (comparable(x), comparable(y), comparable(z));
    assert_eq!(x.summary, y.summary);
    assert_eq!(x.summary, z.summary);
    assert_eq!(x.record.tracks, y.record.tracks);
    assert_eq!(x.record.tracks, z.record.tracks);
    assert_eq!(x.record.steps, z.record.steps);
    assert_eq!(x.record.captures, z.record.captures);
    assert_eq!(x.summary.seed, 21);
    assert!(x.summary.steps > 0);
    // And a sequential run agrees with them.
    let seq = comparable(run_mission(
        &shared,
        &swarmsearch::methods::Mtpm,
        Recording::default(),
    ));
    assert_eq!(seq.summary, x.summary);
    // A different method on the same world is a different run.
    let tpm = comparable(run_mission(
        &shared,
        &swarmsearch::methods::Tpm,
        Recording::default(),
    ));
    assert_ne!(tpm.record.tracks, x.record.tracks);
}

#[test]
fn every_vector_width_gives_the_same_bits() {
    // The hot loops run in the widest lanes the CPU has (src/maps/lanes.rs: AVX-512, AVX2 or the
    // baseline); every width must give the same geodesic field, priors, step metrics and tracks.
    use swarmsearch::maps::lanes::{Lanes, set_max_lanes};
    let s = load_scenario(&manifest("scenarios/paper.ron")).unwrap();
    let recording = Recording::default();
    let run = |lanes: Lanes| {
        set_max_lanes(lanes);
        let w = PreparedWorld::new(&s, 3).unwrap();
        let field: Vec<u32> = w
            .geodesic
            .as_ref()
            .unwrap()
            .dist
            .iter()
            .map(|v| v.to_bits())
            .collect();
        let out: Vec<_> = swarmsearch::methods::METHODS
            .iter()
            .map(|&m| {
                let prior: Vec<u32> = w.prior(m).iter().map(|v| v.to_bits()).collect();
                let o = comparable(run_mission(&w, m, recording));
                (
                    prior,
                    format!("{:?} {:?} {:?}", o.summary, o.record.steps, o.record.tracks),
                )
            })
            .collect();
        set_max_lanes(Lanes::Avx512);
        (field, out)
    };
    let widths = Lanes::available();
    let reference = run(widths[0]);
    for &l in &widths[1..] {
        let (field, out) = run(l);
        assert!(field == reference.0, "the geodesic field differs in {l:?}");
        for ((p, r), (pr, rr)) in out.iter().zip(&reference.1) {
            assert!(p == pr, "a prior differs in {l:?}");
            assert!(r == rr, "a mission differs in {l:?}");
        }
    }
    eprintln!("compared {widths:?}");
}

#[test]
fn keeping_r_tpm_each_step_changes_nothing_but_the_per_step_series() {
    // A batch's unrecorded worlds keep no running sum behind r_TPM: the mission must fly the
    // same, end with the same exactly computed r_TPM, and only its per-step r_TPM be NaN.
    let s = load_scenario(&manifest("scenarios/paper.ron")).unwrap();
    let w = PreparedWorld::new(&s, 5).unwrap();
    let kept = comparable(run_mission(
        &w,
        &swarmsearch::methods::Tpm,
        Recording::default(),
    ));
    let bare = comparable(run_mission(
        &w,
        &swarmsearch::methods::Tpm,
        Recording {
            search_rate_each_step: false,
            ..Recording::default()
        },
    ));
    assert_eq!(format!("{:?}", kept.summary), format!("{:?}", bare.summary));
    assert_eq!(kept.record.tracks, bare.record.tracks);
    let (k, b) = (&kept.record.steps, &bare.record.steps);
    assert_eq!(k.len(), b.len());
    let n = k.len();
    for (x, y) in k.iter().zip(b) {
        assert_eq!((x.k, x.coverage, x.captured), (y.k, y.coverage, y.captured));
    }
    assert!(b[..n - 1].iter().all(|r| r.tpm_search_rate.is_nan()));
    assert!(k.iter().all(|r| r.tpm_search_rate.is_finite()));
    let exact = b[n - 1].tpm_search_rate;
    assert_eq!(k[n - 1].tpm_search_rate.to_bits(), exact.to_bits());
    assert_eq!(kept.summary.tpm_search_rate.to_bits(), exact.to_bits());
    // The running sum ends close to the exact value (the last step searches nothing: every
    // UAV has landed) and well inside the worst-case bound of its cut-off.
    assert_eq!(k[n - 1].flying, 0);
    let drift = (k[n - 2].tpm_search_rate - exact).abs();
    assert!(
        drift < 1e-5,
        "running r_TPM drifted {drift} from the exact value"
    );
    assert!(exact > 0.1, "the mission searched: r_TPM {exact}");
}
