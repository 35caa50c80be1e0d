//! Run the paper's mission end to end many times, for a profiler: world generation, the geodesic
//! field, the method's initial map and the stepping, recording nothing (as a batch's worlds).
//!
//! ```sh
//! cargo build --release --example profile_mission
//! perf record --call-graph dwarf target/release/examples/profile_mission 100 mtpm
//! ```
//!
//! Arguments: the number of missions (default 50) and the method (default mtpm). Prints the
//! mean wall time a mission; `cargo bench --bench mission` is where speed is measured.

use swarmsearch::metrics::Recording;
use swarmsearch::prelude::*;
use swarmsearch::scenario::parse_scenario;

fn main() {
    let mut args = std::env::args().skip(1);
    let n: usize = match args.next().map(|a| a.parse()) {
        None => 50,
        Some(Ok(n)) => n,
        Some(Err(_)) => {
            eprintln!("usage: profile_mission [MISSIONS] [METHOD]");
            std::process::exit(2);
        }
    };
    let name = args.next().unwrap_or_else(|| "mtpm".into());
    let Some(method) = METHODS.iter().copied().find(|m| m.name() == name) else {
        let names: Vec<&str> = METHODS.iter().map(|m| m.name()).collect();
        eprintln!("unknown method {name:?}; one of {}", names.join(", "));
        std::process::exit(2);
    };
    let text = include_str!("../scenarios/paper.ron");
    let scenario = parse_scenario(text, "paper.ron".as_ref()).expect("the embedded scenario");
    let start = std::time::Instant::now();
    let mut captured = 0;
    for _ in 0..n {
        let world = PreparedWorld::new(&scenario, 7).expect("paper world 7");
        captured += run_mission(&world, method, Recording::NOTHING)
            .summary
            .captured;
    }
    let ms = start.elapsed().as_secs_f64() * 1e3 / n.max(1) as f64;
    println!("{n} missions of paper world 7 under {name}: {ms:.2} ms each ({captured} captures)");
}
