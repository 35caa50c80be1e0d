//! `swarmsearch run`: one mission.

use super::{Failure, load};
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use std::io::IsTerminal;
use std::path::PathBuf;
use std::time::Instant;
use swarmsearch::methods::Method;
use swarmsearch::metrics::Recording;
use swarmsearch::output::{publish, staging, write_prior, write_run_dir};
use swarmsearch::prelude::*;
use swarmsearch::scenario::Override;

/// Arguments of `run`.
#[derive(Args, Debug)]
pub struct RunArgs {
    /// Scenario file (RON), or the name of an embedded one: paper, small, swarm8, large, swarm64,
    /// or the benchmark suite's bench/pd50, bench/stale, bench/noprior, bench/drift, bench/evasive,
    /// bench/comm100, bench/short, bench/crowd, bench/narrow, bench/combined.
    scenario: PathBuf,
    /// The method: a prior (mtpm, tpm, mtpm_axis, uniform; default: the scenario's), or
    /// prior+planner as batch's --methods names it (uniform+lawnmower), so that a row of a
    /// batch's runs.csv replays with its method and world_seed.
    #[arg(long)]
    method: Option<String>,
    /// The planner: aco_apf (the paper's), random, lawnmower, greedy or tour (default: the
    /// scenario's `planner`; its `external`, a host app's own planner, is not flown here).
    #[arg(long)]
    planner: Option<String>,
    /// World seed, a whole number from 0 to 2^64 - 1 (default: the scenario's).
    #[arg(long, allow_hyphen_values = true)]
    seed: Option<String>,
    /// Output directory, new or empty (default: results/<scenario>-<method>-<seed>/).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Override a field: PATH=VALUE (repeatable), e.g. uavs.count=8.
    #[arg(long = "set", value_name = "PATH=VALUE")]
    sets: Vec<String>,
    /// Replace an earlier swarmsearch output at --out.
    #[arg(long)]
    force: bool,
    /// Also write every other method's initial map of this world to priors/, for the
    /// report's side-by-side figure (each is computed, and 4 bytes a cell on disk). The run's
    /// own is written without it on maps up to 4 M cells; above (swarm64: 400 MB), only with
    /// it, and the report computes it again.
    #[arg(long)]
    all_priors: bool,
    /// Do not draw the figures and report.html.
    #[arg(long)]
    no_report: bool,
}

/// A single mission's progress, shown once it has run for a second (most take milliseconds;
/// SWARMSEARCH_PROGRESS_DELAY_MS sets another delay, for the tests):
/// the steps flown of the most it can take (every UAV takes off by (N - 1) x the take-off
/// interval and spends at least 1 of its resource a step; max_steps caps it).
struct StepProgress {
    bound: u64,
    start: Instant,
    delay_s: f64,
    bar: Option<ProgressBar>,
    terminal: bool,
    /// Next step at which a line is printed (no terminal).
    next: u64,
}

impl StepProgress {
    fn new(s: &swarmsearch::scenario::Scenario) -> Self {
        let u = &s.uavs;
        let flight = u.resource.ceil() as u64 + 1;
        let takeoffs = u64::from(u.count.saturating_sub(1)) * u64::from(u.takeoff_interval);
        Self {
            bound: (flight + takeoffs).min(u64::from(s.max_steps)).max(1),
            start: Instant::now(),
            delay_s: std::env::var("SWARMSEARCH_PROGRESS_DELAY_MS")
                .ok()
                .and_then(|v| v.parse::<f64>().ok())
                .map_or(1.0, |ms| ms / 1e3),
            bar: None,
            terminal: std::io::stderr().is_terminal(),
            next: 0,
        }
    }

    fn step(&mut self, k: u32) {
        let k = u64::from(k);
        if k < self.next || self.start.elapsed().as_secs_f64() < self.delay_s {
            return;
        }
        if self.terminal {
            let bar = self.bar.get_or_insert_with(|| {
                let b = ProgressBar::new(self.bound);
                b.set_style(
                    ProgressStyle::with_template(
                        "{bar:30} step {pos} of at most {len}, {elapsed} elapsed",
                    )
                    .expect("valid template"),
                );
                b
            });
            bar.set_position(k);
        } else {
            eprintln!(
                "[{:>6.1}s] step {k} of at most {}",
                self.start.elapsed().as_secs_f64(),
                self.bound
            );
            self.next = k + (self.bound / 10).max(1);
        }
    }

    fn finish(&self) {
        if let Some(b) = &self.bar {
            b.finish_and_clear();
        }
    }
}

/// Run one mission and write its directory.
pub fn run(a: RunArgs) -> Result<(), Failure> {
    if let Some(m) = &a.method {
        super::names::check_method("--method", m)?;
    }
    if let Some(p) = &a.planner {
        super::names::check_planner("--planner", p)?;
    }
    let seed = a
        .seed
        .as_deref()
        .map(|s| super::names::seed("--seed", s))
        .transpose()?;
    let mut overrides = Override::sets(&a.sets)?;
    overrides.extend(
        Override::method_flags(a.method.as_deref(), a.planner.as_deref())
            .map_err(Failure::Input)?,
    );
    if let Some(s) = seed {
        overrides.push(Override::flag("--seed", "seed", &s.to_string()));
    }
    let scenario = load(&a.scenario, &overrides)?;
    let method = Method::of_scenario(&scenario).map_err(Failure::Input)?;
    super::batch::check_runnable(&method, "run")?;
    let dir = a.out.clone().unwrap_or_else(|| {
        PathBuf::from("results").join(format!(
            "{}-{}-{}",
            scenario.name,
            method.name(),
            scenario.seed
        ))
    });
    super::claim_out(&dir, a.force)?;
    let setting_up = super::progress::Spinner::new(&format!(
        "setting up the world ({} x {} cells: its map and return field)",
        scenario.map.width, scenario.map.height
    ));
    let prepared = PreparedWorld::with_prior(&scenario, scenario.seed, method.prior())
        .map_err(|e| Failure::Input(format!("{}: {e}", a.scenario.display())))?;
    setting_up.finish();
    // The run's own initial map, held so that the mission copies it rather than taking it
    // (4 bytes a cell, copied in about a millisecond on the paper's map), and is not computed
    // again to be written; on maps above 4 M cells it is not written unless asked
    // (--all-priors: then recomputed, to keep one copy in memory).
    let held = swarmsearch::output::writes_prior(scenario.map.width, scenario.map.height)
        .then(|| prepared.prior(method.prior()));
    // Written beside the destination and moved into place whole, from the mission's start on
    // (the prior below).
    let stage = staging(&dir);
    let mut progress = StepProgress::new(&scenario);
    // A held map is written on a second thread while the mission flies (on one): about 10 ms
    // of the paper's run off its wall time.
    let (out, own_written) = std::thread::scope(|s| {
        let writer = held
            .as_ref()
            .map(|own| s.spawn(|| write_prior(&stage, method.prior().name(), own)));
        let out = swarmsearch::runner::run_mission_observed(
            &prepared,
            &method,
            Recording::default(),
            &mut |k| progress.step(k),
        );
        let written = writer.map(|w| w.join().unwrap_or_else(|p| std::panic::resume_unwind(p)));
        (out, written)
    });
    progress.finish();
    let written = (|| {
        write_run_dir(&stage, &prepared, &out)?;
        match own_written {
            Some(written) => written?,
            // Above 4 M cells, only when asked (the report computes it again).
            None if a.all_priors => write_prior(
                &stage,
                method.prior().name(),
                &prepared.prior(method.prior()),
            )?,
            None => {}
        }
        drop(held);
        if a.all_priors {
            for m in swarmsearch::methods::METHODS {
                if m.name() != method.prior().name() {
                    write_prior(&stage, m.name(), &prepared.prior(*m))?;
                }
            }
        }
        publish(&stage, &dir, a.force)
    })();
    if written.is_err() {
        let _ = std::fs::remove_dir_all(&stage);
    }
    written?;
    let s = &out.summary;
    println!(
        "{} {} seed {}: k = {}{}, captured {}/{}, coverage {:.1}%, r_TPM {:.1}%, landed {}/{}, lost {}, \
         min obstacle distance {:.2}, incursions {}, decisions APF {:.0}% / roulette {:.0}% / planned {:.0}% / fallback {:.1}%, {:.0} ms",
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
        100.0 * s.planned_share,
        100.0 * s.fallback_share,
        s.wall_ms
    );
    println!("wrote {}", dir.display());
    if !a.no_report {
        super::report(&dir)?;
    }
    Ok(())
}
