//! `swarmsearch run`: one mission.

use super::{Failure, load};
use clap::Args;
use std::path::PathBuf;
use swarmsearch::methods::Method;
use swarmsearch::metrics::Recording;
use swarmsearch::output::{write_prior, write_run_dir};
use swarmsearch::prelude::*;

/// Arguments of `run`.
#[derive(Args, Debug)]
pub struct RunArgs {
    /// Scenario file (RON), or the name of an embedded one (paper, small, swarm8, large,
    /// swarm64).
    scenario: PathBuf,
    /// The prior: mtpm, tpm, mtpm_axis or uniform (default: the scenario's).
    #[arg(long)]
    method: Option<String>,
    /// The planner: aco_apf (the paper's), random, lawnmower, greedy or tour (default: the
    /// scenario's).
    #[arg(long)]
    planner: Option<String>,
    /// World seed (default: the scenario's).
    #[arg(long)]
    seed: Option<u64>,
    /// Output directory (default: results/<scenario>-<method>-<seed>/).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Override a field: PATH=VALUE (repeatable), e.g. uavs.count=8.
    #[arg(long = "set", value_name = "PATH=VALUE")]
    sets: Vec<String>,
    /// Do not draw the figures and report.html.
    #[arg(long)]
    no_report: bool,
}

/// Run one mission and write its directory.
pub fn run(a: RunArgs) -> Result<(), Failure> {
    let mut sets = a.sets.clone();
    if let Some(m) = &a.method {
        sets.push(format!("method={m}"));
    }
    if let Some(p) = &a.planner {
        sets.push(format!("planner={p}"));
    }
    if let Some(s) = a.seed {
        sets.push(format!("seed={s}"));
    }
    let scenario = load(&a.scenario, &sets)?;
    let method = Method::of_scenario(&scenario).map_err(Failure::Input)?;
    super::batch::check_runnable(&method, "run")?;
    let prepared = PreparedWorld::new(&scenario, scenario.seed)
        .map_err(|e| Failure::Input(format!("{}: {e}", a.scenario.display())))?;
    let out = run_mission(&prepared, &method, Recording::default());
    let dir = a.out.unwrap_or_else(|| {
        PathBuf::from("results").join(format!(
            "{}-{}-{}",
            scenario.name,
            method.name(),
            scenario.seed
        ))
    });
    write_run_dir(&dir, &prepared, &out)?;
    // Every method's initial map on this world, for the side-by-side figure; on maps above
    // 4 M cells only the run's own (each map is 4 bytes a cell on disk).
    let cells = u64::from(scenario.map.width) * u64::from(scenario.map.height);
    for m in swarmsearch::methods::METHODS {
        if cells <= 4_000_000 || m.name() == method.prior().name() {
            write_prior(&dir, m.name(), &prepared.prior(*m))?;
        }
    }
    if !method.prior().uses_sightings() {
        write_prior(&dir, method.prior().name(), &prepared.prior(method.prior()))?;
    }
    let s = &out.summary;
    println!(
        "{} {} seed {}: k = {}{}, captured {}/{}, coverage {:.1}%, r_TPM {:.1}%, landed {}/{}, lost {}, \
         min obstacle distance {:.2}, incursions {}, decisions APF {:.0}% / roulette {:.0}% / fallback {:.1}%, {:.0} ms",
        scenario.name,
        s.method,
        s.seed,
        s.steps,
        if s.timed_out { " (timed out)" } else { "" },
        s.captured,
        s.targets,
        100.0 * s.coverage,
        100.0 * s.tpm_search_rate,
        s.landed,
        s.uavs,
        s.lost,
        s.min_obstacle_distance,
        s.incursions,
        100.0 * s.apf_share,
        100.0 * s.roulette_share,
        100.0 * s.fallback_share,
        s.wall_ms
    );
    println!("wrote {}", dir.display());
    if !a.no_report {
        super::report(&dir)?;
    }
    Ok(())
}
