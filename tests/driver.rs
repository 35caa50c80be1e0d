//! `Driver`: a mission stepped from outside at the decision point. Acting with the built-in
//! planner's own moves flies the runner's mission; forbidden moves are replaced and counted.

use std::path::Path;
use swarmsearch::driver::{Driver, Returns};
use swarmsearch::methods::Method;
use swarmsearch::metrics::Recording;
use swarmsearch::planners::PLANNERS;
use swarmsearch::prelude::*;

fn small() -> Scenario {
    load_scenario(Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/scenarios/small.ron"
    )))
    .unwrap()
}

/// Fly the driver with `choose` until the end.
fn fly(mut d: Driver, mut choose: impl FnMut(&Driver) -> Vec<Option<IVec2>>) -> MissionOutput {
    let mut steps = 0;
    while !d.ended() {
        let moves = choose(&d);
        d.act(&moves);
        steps += 1;
        assert!(steps < 100_000);
    }
    d.output(0.0).expect("ended")
}

#[test]
fn the_planners_own_moves_fly_the_runners_mission() {
    let scenario = small();
    let prepared = PreparedWorld::new(&scenario, 11).unwrap();
    for planner in PLANNERS {
        for prior in ["mtpm", "uniform"] {
            let method = Method::parse(&format!("{prior}+{}", planner.name()), "aco_apf").unwrap();
            let whole = run_mission(&prepared, &method, Recording::default());
            let d = Driver::new(
                prepared.clone(),
                &method,
                Recording::default(),
                Returns::BuiltIn,
            );
            let driven = fly(d, |d| d.planner_moves());
            let name = method.name();
            assert_eq!(driven.record.tracks, whole.record.tracks, "{name}: tracks");
            assert_eq!(driven.record.steps, whole.record.steps, "{name}: steps");
            assert_eq!(driven.record.captures, whole.record.captures, "{name}");
            assert_eq!(driven.record.landings, whole.record.landings, "{name}");
            // The core checks the planner's moves again as it applies them, against the cells
            // the UAVs before it have just moved to: the driver counts what the runner counts.
            assert_eq!(
                driven.summary.overridden_share, whole.summary.overridden_share,
                "{name}"
            );
            assert!(driven.summary.custom_share > 0.0, "{name}");
        }
    }
}

#[test]
fn the_allowed_moves_are_what_the_core_accepts() {
    let scenario = small();
    let prepared = PreparedWorld::new(&scenario, 3).unwrap();
    let method = Method::parse("mtpm", "aco_apf").unwrap();
    let mut d = Driver::new(prepared, &method, Recording::NOTHING, Returns::BuiltIn);
    let (mut forbidden, mut allowed, mut relaxed) = (0u32, 0u32, 0u32);
    // Alternate: an allowed move at even steps, a forbidden one (when there is one) at odd steps.
    while !d.ended() && d.step() < 400 {
        let sets = d.allowed_moves();
        let odd = d.step() % 2 == 1;
        let moves: Vec<Option<IVec2>> = sets
            .iter()
            .map(|s| match s {
                Some(CandidateSet::Options(opts)) if odd => NEIGHBOURS
                    .iter()
                    .copied()
                    .find(|m| !opts.contains(m))
                    .or(Some(opts[0])),
                Some(CandidateSet::Options(opts)) => Some(opts[opts.len() - 1]),
                Some(CandidateSet::Fallback(m)) => Some(*m),
                None => None,
            })
            .collect();
        let first = sets.iter().position(Option::is_some).unwrap_or(0);
        let kinds = d.act(&moves);
        for (i, (s, k)) in sets.iter().zip(&kinds).enumerate() {
            match (s, k) {
                (None, k) => assert_eq!(*k, None, "UAV {i} is not the host's"),
                // The core checks the fallback again against the cells the UAVs before it have
                // just moved to: it may have become allowed.
                (Some(CandidateSet::Fallback(_)), k) => assert!(
                    matches!(k, Some(DecisionKind::Fallback | DecisionKind::Custom)),
                    "{k:?}"
                ),
                (Some(CandidateSet::Options(opts)), Some(k)) => {
                    let m = moves[i].unwrap();
                    if opts.contains(&m) {
                        // Allowed at the decision; the core checks it again as it applies it (a
                        // UAV before it in the step may have just moved too close).
                        allowed += u32::from(*k == DecisionKind::Custom);
                    } else if i == first {
                        // Replaced, by an allowed move or the fallback: the first UAV to move is
                        // checked in the very context it was offered its moves in.
                        assert!(
                            matches!(k, DecisionKind::Overridden | DecisionKind::Fallback),
                            "{k:?}"
                        );
                        forbidden += 1;
                    } else if *k == DecisionKind::Custom {
                        // Forbidden at the decision, where the UAVs before it were taken to fly
                        // on along their bail-out plans, but accepted once they had moved
                        // elsewhere: counted, and rare.
                        relaxed += 1;
                    } else {
                        forbidden += 1;
                    }
                }
                (Some(_), None) => panic!("UAV {i}: a controlled UAV without a kind"),
            }
        }
    }
    assert!(forbidden > 50 && allowed > 50, "{forbidden} {allowed}");
    assert!(relaxed * 10 < forbidden, "{relaxed} of {forbidden}");
}

#[test]
fn a_host_that_flies_the_return_gets_the_returning_uavs() {
    let scenario = small();
    let prepared = PreparedWorld::new(&scenario, 5).unwrap();
    let method = Method::parse("mtpm", "aco_apf").unwrap();
    let whole = run_mission(&prepared, &method, Recording::default());
    let d = Driver::new(prepared, &method, Recording::default(), Returns::Host);
    // The host gives its Returning UAVs no move: each such decision (with a move allowed) is
    // replaced by the core and counted as overridden; nothing else is.
    let mut returning_decisions = 0u64;
    let out = fly(d, |d| {
        let planner = d.planner_moves();
        let allowed = d.allowed_moves();
        (0..d.uav_count())
            .map(|i| {
                if d.uav(i).mode == UavMode::Returning {
                    assert!(d.controlled(i));
                    assert_eq!(planner[i], None, "the paper's planner leaves the return");
                    if matches!(allowed[i], Some(CandidateSet::Options(_))) {
                        returning_decisions += 1;
                    }
                    None
                } else {
                    planner[i]
                }
            })
            .collect()
    });
    assert!(returning_decisions > 10);
    // Those, plus the rare Searching move the core replaced because a UAV before it in the
    // step had just moved too close.
    let overridden = out.record.decisions[DecisionKind::Overridden.index()];
    assert!(
        overridden >= returning_decisions
            && overridden <= returning_decisions + returning_decisions / 100,
        "{overridden} overridden, {returning_decisions} returning decisions"
    );
    assert_ne!(out.record.tracks, whole.record.tracks);
}

#[test]
fn drivers_step_on_other_threads() {
    let scenario = small();
    let method = Method::parse("mtpm+random", "aco_apf").unwrap();
    let worlds: Vec<_> = (0..4)
        .map(|s| PreparedWorld::new(&scenario, s).unwrap())
        .collect();
    let drivers: Vec<Driver> = worlds
        .iter()
        .map(|w| Driver::new(w.clone(), &method, Recording::default(), Returns::BuiltIn))
        .collect();
    let outs: Vec<MissionOutput> = std::thread::scope(|s| {
        let handles: Vec<_> = drivers
            .into_iter()
            .map(|d| s.spawn(move || fly(d, |d| d.planner_moves())))
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    for (w, out) in worlds.iter().zip(outs) {
        let whole = run_mission(w, &method, Recording::default());
        assert_eq!(out.record.tracks, whole.record.tracks);
    }
}

#[test]
fn asking_for_disc_rows_ahead_changes_no_value() {
    // 320 x 256 cells is above the size from which the sensing system prefetches its rows.
    let mut scenario = small();
    scenario.map.width = 320;
    scenario.map.height = 256;
    let prepared = PreparedWorld::new(&scenario, 5).unwrap();
    let method = Method::parse("mtpm", "aco_apf").unwrap();
    let whole = run_mission(&prepared, &method, Recording::default());
    let mut d = Driver::new(prepared, &method, Recording::default(), Returns::BuiltIn);
    d.prefetch_rows(true);
    assert!(
        d.world()
            .contains_resource::<swarmsearch::maps::prefetch::PrefetchRows>()
    );
    let driven = fly(d, |d| d.planner_moves());
    assert!(whole.summary.steps > 100, "a mission long enough to search");
    assert_eq!(driven.record.tracks, whole.record.tracks);
    assert_eq!(driven.record.steps, whole.record.steps);
    assert_eq!(driven.summary.captured, whole.summary.captured);
    assert_eq!(
        driven.summary.coverage.to_bits(),
        whole.summary.coverage.to_bits()
    );
    assert_eq!(
        driven.summary.tpm_search_rate.to_bits(),
        whole.summary.tpm_search_rate.to_bits()
    );
}
