//! Any bytes through the scenario parser, the `--set` path and the validator: never a panic.
#![no_main]

use libfuzzer_sys::fuzz_target;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    let path = Path::new("fuzz.ron");
    // The message must render too (positions, carets over the source line).
    match swarmsearch::scenario::parse_scenario(&text, path) {
        Ok(s) => {
            let _ = swarmsearch::scenario::apply_sets(s, &["uavs.count=3".into()], path);
        }
        Err(e) => {
            let _ = e.to_string();
        }
    }
    if let Some((a, b)) = text.split_once('\n') {
        let sets = vec![a.to_string()];
        if let Err(e) = swarmsearch::scenario::parse_with_sets(b, path, &sets) {
            let _ = e.to_string();
        }
    }
});
