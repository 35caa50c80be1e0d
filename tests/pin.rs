//! A pinned mission: the paper's world 7 under both methods. Optimisations must leave these
//! figures and the bytes of steps.csv unchanged; a change that moves floating-point results
//! updates the pin deliberately, in a commit that says so.

use swarmsearch::methods::{Mtpm, Tpm};
use swarmsearch::metrics::Recording;
use swarmsearch::output::csv_bytes;
use swarmsearch::prelude::*;
use swarmsearch::scenario::parse_scenario;

/// FNV-1a, 64 bits: enough to notice any changed byte.
fn fnv(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, b| {
        (h ^ u64::from(*b)).wrapping_mul(0x0100_0000_01b3)
    })
}

#[test]
fn paper_world_7_is_pinned() {
    let s = parse_scenario(include_str!("../scenarios/paper.ron"), "paper.ron".as_ref()).unwrap();
    let prepared = PreparedWorld::new(&s, 7).unwrap();
    let mut got = Vec::new();
    for m in [&Mtpm as &dyn PriorMethod, &Tpm] {
        let out = run_mission(&prepared, m, Recording::default());
        let r = &out.summary;
        got.push(format!(
            "{} k={} captured={} coverage={} r_tpm={:.9} landed={} lost={} incursions={} steps_csv={:016x} tracks_csv={:016x}",
            r.method,
            r.steps,
            r.captured,
            r.coverage,
            r.tpm_search_rate,
            r.landed,
            r.lost,
            r.incursions,
            fnv(&csv_bytes(&out.record.steps)),
            fnv(&csv_bytes(&out.record.tracks)),
        ));
    }
    let expected = [
        "mtpm k=1961 captured=4 coverage=0.164685 r_tpm=0.342658720 landed=4 lost=0 incursions=0 steps_csv=a04a16aaf20458df tracks_csv=68f056cefa5ccf04",
        "tpm k=1948 captured=6 coverage=0.307576 r_tpm=0.523242932 landed=4 lost=0 incursions=0 steps_csv=b3943c3f8cc78dca tracks_csv=d52f13b54dbcfb7e",
    ];
    assert_eq!(got, expected, "the pinned mission changed");
}
