//! Benchmarks: one paper-scale mission per method and its parts (`cargo bench`).

use criterion::{BatchSize, Criterion, Throughput, criterion_group, criterion_main};
use glam::IVec2;
use std::hint::black_box;
use std::time::Duration;
use swarmsearch::experiment::{BatchSpec, run_batch};
use swarmsearch::fast::lanes::wide;
use swarmsearch::maps::{CoverageMap, PheromoneMap, ProbabilityMap, SensorKernel};
use swarmsearch::methods::{METHODS, Mtpm, Tpm};
use swarmsearch::metrics::Recording;
use swarmsearch::planning::geodesic::GeodesicField;
use swarmsearch::prelude::*;
use swarmsearch::scenario::parse_scenario;
use swarmsearch::systems::sensing::sense_disc;

fn paper() -> Scenario {
    parse_scenario(include_str!("../scenarios/paper.ron"), "paper.ron".as_ref()).expect("valid")
}

/// A ready App flying `m` on `prepared`, recording `recording` (its prior computed first).
fn mission_app(
    prepared: &std::sync::Arc<PreparedWorld>,
    m: &'static dyn PriorMethod,
    recording: Recording,
) -> bevy_app::App {
    let _ = prepared.prior(m);
    let mut app = bevy_app::App::new();
    app.add_plugins(
        SwarmSearchPlugins::from_prepared(prepared.clone(), m)
            .with_recording(recording)
            .stepped_manually(),
    );
    app.finish();
    app.cleanup();
    app
}

fn parts(c: &mut Criterion) {
    let s = paper();
    let prepared = PreparedWorld::new(&s, 7).expect("world");
    let p = &prepared.params;
    let cells = (p.width * p.height) as usize;
    let kernel = SensorKernel::new(p.r_uav, p.lambda_p, p.lambda_aco);
    // The discs a real mission senses: every flying UAV-step of paper world 7 under MTPM, in
    // order. Both benchmarks below replay them all from the start of the mission, so the floor
    // and the update touch the same cells in the same order; criterion reports discs per second.
    let flown = run_mission(
        &prepared,
        &Mtpm,
        Recording {
            tracks: true,
            ..Recording::NOTHING
        },
    );
    let discs: Vec<(u32, i32, i32)> = flown
        .record
        .tracks
        .iter()
        .filter(|t| t.mode != "landed")
        .map(|t| (t.k.max(1), t.x.floor() as i32, t.y.floor() as i32))
        .collect();
    let mut sg = c.benchmark_group("sensing");
    sg.measurement_time(Duration::from_secs(5)).sample_size(20);
    sg.throughput(Throughput::Elements(discs.len() as u64));

    // The floor: multiply each disc's cells in two f32 maps, nothing else, in the same wide
    // lanes the sensing system runs in.
    sg.bench_function("floor (two f32 maps, a mission's discs)", |bch| {
        bch.iter_batched_ref(
            || (vec![0.5f32; cells], vec![0.5f32; cells]),
            |(a, b)| {
                for &(_, x, y) in &discs {
                    wide(
                        #[inline(always)]
                        || {
                            kernel.for_each_span(
                                p.width,
                                p.height,
                                x,
                                y,
                                #[inline(always)]
                                |base, x0, k0, n| {
                                    let s = base + x0;
                                    for (v, f) in
                                        a[s..s + n].iter_mut().zip(&kernel.aco[k0..k0 + n])
                                    {
                                        *v *= f;
                                    }
                                    for (v, f) in
                                        b[s..s + n].iter_mut().zip(&kernel.removed_p[k0..k0 + n])
                                    {
                                        *v *= f;
                                    }
                                },
                            )
                        },
                    );
                }
                black_box(a[500_500] + b[500_500])
            },
            BatchSize::LargeInput,
        )
    });
    let prior = prepared.prior(&Mtpm);
    // With the running sum behind r_TPM (an exp per searched cell above the negligible share;
    // what a recorded mission does) and without it (a batch's unrecorded worlds).
    for (name, track) in [
        ("update (P, Aco, coverage, a mission's discs)", true),
        ("update without the r_TPM running sum", false),
    ] {
        sg.bench_function(name, |bch| {
            bch.iter_batched_ref(
                || {
                    let mut prob = ProbabilityMap::new(p.width, p.height, prior.as_ref().clone());
                    prob.track_sum(track);
                    (
                        prob,
                        PheromoneMap::new(cells, p.aco_min, p.aco_max, p.aco_rise),
                        CoverageMap::new(cells),
                    )
                },
                |(prob, aco, cov)| {
                    for &(k, x, y) in &discs {
                        sense_disc(
                            &kernel,
                            p.width,
                            p.height,
                            (prob, aco, cov),
                            IVec2::new(x, y),
                            k,
                        );
                    }
                    black_box(prob.log_p()[500_500] + prob.running_total().unwrap() as f32)
                },
                BatchSize::LargeInput,
            )
        });
    }
    sg.finish();

    let mut g = c.benchmark_group("parts");
    g.sample_size(10);
    for m in METHODS {
        g.bench_function(format!("initial map {}", m.name()), |bch| {
            bch.iter(|| {
                black_box(swarmsearch::maps::probability::initial_log_map(
                    &prepared.world,
                    *m,
                    p,
                ))
            })
        });
    }
    g.bench_function("geodesic field", |bch| {
        bch.iter(|| black_box(GeodesicField::new(&prepared.world, p.r_safe)))
    });
    g.bench_function("world generation", |bch| {
        bch.iter(|| black_box(swarmsearch::world::build_world(&s, 7)))
    });
    // What `run` prepares before its mission: the world with its return field, then the
    // method's initial map; on one thread (a pool of one), and with the map's bands and the
    // field beside it on rayon's threads (PreparedWorld::with_prior, as run, batch and the
    // Python environments' resets do).
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    g.bench_function("prepared world and MTPM map, one thread", |bch| {
        bch.iter(|| {
            one.install(|| {
                let w = PreparedWorld::new(&s, 7).expect("world");
                black_box(w.prior(&Mtpm));
            })
        })
    });
    g.bench_function(
        "prepared world and MTPM map, with_prior on every core",
        |bch| bch.iter(|| black_box(PreparedWorld::with_prior(&s, 7, &Mtpm).expect("world"))),
    );
    // The decision step of the 4 UAVs mid-mission (step 1000 of paper world 7 under MTPM):
    // the APF forces (eqs. 10-12), then eq. (2)'s candidates and eq. (13) or eq. (14)'s
    // roulette, as the step's Forces and Decision sets run them. Repeating it draws new roulette
    // numbers on the same maps, so every iteration does the same work.
    let mut app = mission_app(&prepared, &Mtpm, Recording::NOTHING);
    for _ in 0..1000 {
        app.world_mut().run_schedule(SwarmStep);
    }
    let flying = app
        .world_mut()
        .query::<&swarmsearch::agents::Uav>()
        .iter(app.world())
        .filter(|u| u.mode.flying())
        .count();
    assert_eq!(flying, 4, "all four UAVs fly at step 1000");
    use bevy_ecs::schedule::IntoScheduleConfigs;
    let mut decide = bevy_ecs::schedule::Schedule::default();
    decide.add_systems(
        (
            swarmsearch::planners::aco_apf::compute_forces,
            swarmsearch::planners::aco_apf::decide,
        )
            .chain(),
    );
    g.throughput(Throughput::Elements(flying as u64));
    g.bench_function(
        "decision step (forces and decide, 4 UAVs at step 1000)",
        |bch| bch.iter(|| decide.run(app.world_mut())),
    );
    g.finish();
}

fn missions(c: &mut Criterion) {
    let s = paper();
    let prepared = PreparedWorld::new(&s, 7).expect("world");
    let mut g = c.benchmark_group("mission");
    g.measurement_time(Duration::from_secs(10)).sample_size(10);
    // The stepping alone (world, maps and App built outside the timing), recording nothing as
    // a batch's worlds do, and for MTPM also with r_TPM kept each step as a recorded run does.
    let cases = [
        (&Mtpm as &dyn PriorMethod, Recording::NOTHING, ""),
        (&Tpm, Recording::NOTHING, ""),
        (
            &Mtpm,
            Recording {
                search_rate_each_step: true,
                ..Recording::NOTHING
            },
            ", r_TPM each step",
        ),
    ];
    for (m, recording, what) in cases {
        g.bench_function(
            format!("paper mission {} (stepping only{what})", m.name()),
            |bch| {
                bch.iter_batched(
                    || mission_app(&prepared, m, recording),
                    |mut app| {
                        while app.world().resource::<Mission>().ended().is_none() {
                            app.world_mut().run_schedule(SwarmStep); // as the runner steps
                        }
                        app
                    },
                    criterion::BatchSize::PerIteration,
                )
            },
        );
    }
    for m in METHODS {
        g.bench_function(
            format!(
                "paper mission {} end to end (world, maps, geodesic)",
                m.name()
            ),
            |bch| {
                bch.iter(|| {
                    let w = PreparedWorld::new(&s, 7).expect("world");
                    black_box(run_mission(&w, *m, Recording::NOTHING).summary.captured)
                })
            },
        );
    }
    let spec = BatchSpec {
        scenario: s.clone(),
        methods: vec![(&Mtpm).into(), (&Tpm).into()],
        runs: 16,
        seeds: vec![1],
        shard: None,
        jobs: 2,
        steps: false,
        example: false,
    };
    g.bench_function("batch of 16 worlds x 2 methods, 2 jobs", |bch| {
        bch.iter(|| black_box(run_batch(&spec, &()).expect("runs").len()))
    });
    g.finish();
}

/// Each planner's mission end to end on paper world 7 (world, maps, geodesic field, planner
/// state and stepping), with the prior it is usually flown with; compare with `aco_apf`.
fn planners(c: &mut Criterion) {
    let s = paper();
    let mut g = c.benchmark_group("planners");
    g.measurement_time(Duration::from_secs(10)).sample_size(10);
    for spec in [
        "mtpm",
        "mtpm+tour",
        "mtpm+greedy",
        "uniform+lawnmower",
        "uniform+random",
    ] {
        let method = Method::parse(spec, "aco_apf").expect("a built-in method");
        g.bench_function(format!("paper mission {spec} end to end"), |bch| {
            bch.iter(|| {
                let w = PreparedWorld::new(&s, 7).expect("world");
                black_box(
                    run_mission(&w, &method, Recording::NOTHING)
                        .summary
                        .captured,
                )
            })
        });
    }
    g.finish();
}

/// The benchmark suite's cost of limited communication: the same world and sensor (`bench/pd50`,
/// global sharing) against `bench/comm100` (every UAV keeps and merges its own maps), per
/// planner.
fn suite(c: &mut Criterion) {
    let mut g = c.benchmark_group("suite");
    g.measurement_time(Duration::from_secs(10)).sample_size(10);
    for name in ["bench/pd50", "bench/comm100"] {
        let s = Scenario::builtin(name).expect("an embedded scenario");
        for spec in ["mtpm", "mtpm+tour"] {
            let method = Method::parse(spec, "aco_apf").expect("a built-in method");
            g.bench_function(format!("{name} mission {spec} end to end"), |bch| {
                bch.iter(|| {
                    let w = PreparedWorld::new(&s, 101).expect("world");
                    black_box(
                        run_mission(&w, &method, Recording::NOTHING)
                            .summary
                            .captured,
                    )
                })
            });
        }
    }
    g.finish();
}

fn scaling(c: &mut Criterion) {
    let mut g = c.benchmark_group("scaling");
    g.measurement_time(Duration::from_secs(10)).sample_size(10);
    let counts = [
        "world.targets=10".to_string(),
        "world.obstacles=20".to_string(),
    ];
    for (name, text, sets) in [
        (
            "paper 1000x1000",
            include_str!("../scenarios/paper.ron"),
            &[][..],
        ),
        (
            "large 4000x4000",
            include_str!("../scenarios/large.ron"),
            &[][..],
        ),
        (
            "large 4000x4000 with the paper's 10 targets, 20 obstacles",
            include_str!("../scenarios/large.ron"),
            &counts[..],
        ),
    ] {
        let s = swarmsearch::scenario::parse_with_sets(text, "bench.ron".as_ref(), sets)
            .expect("valid");
        let prepared = PreparedWorld::new(&s, 7).expect("world");
        let _ = prepared.prior(&Mtpm);
        // 200 steps of 4 UAVs from take-off, the App built outside the timing.
        g.bench_function(format!("200 steps, {name}"), |bch| {
            bch.iter_batched(
                || mission_app(&prepared, &Mtpm, Recording::NOTHING),
                |mut app| {
                    for _ in 0..200 {
                        app.world_mut().run_schedule(SwarmStep); // as the runner steps
                    }
                    app
                },
                criterion::BatchSize::PerIteration,
            )
        });
    }
    g.finish();

    // The large swarm: swarm64 (10000 x 10000, 64 UAVs, 100 targets, 200 obstacles), 100 steps
    // once all 64 have taken off (steps 161-260), recording nothing; criterion reports
    // UAV-steps per second. Each sample builds its 1e8-cell App (about a second) outside the
    // timing, so the samples are few and flat. The world (seconds, 2.5 GB) is prepared only
    // when this benchmark runs, not when a filter leaves it out.
    let swarm = std::cell::OnceCell::new();
    let prepare = || {
        let s = swarmsearch::scenario::parse_with_sets(
            include_str!("../scenarios/swarm64.ron"),
            "swarm64.ron".as_ref(),
            &[],
        )
        .expect("valid");
        let prepared = PreparedWorld::new(&s, 7).expect("world");
        let flying = |app: &mut bevy_app::App| {
            let w = app.world_mut();
            let mut q = w.query::<&swarmsearch::agents::Uav>();
            q.iter(w).filter(|u| u.mode.flying()).count()
        };
        let mut probe = airborne(&prepared);
        assert_eq!(flying(&mut probe), 64, "all 64 UAVs fly after 160 steps");
        for _ in 0..100 {
            probe.world_mut().run_schedule(SwarmStep);
        }
        assert_eq!(flying(&mut probe), 64, "and still fly 100 steps later");
        prepared
    };
    let mut g = c.benchmark_group("swarm");
    g.sample_size(10)
        .sampling_mode(criterion::SamplingMode::Flat)
        .warm_up_time(Duration::from_millis(1))
        .measurement_time(Duration::from_secs(8))
        .throughput(Throughput::Elements(64 * 100));
    g.bench_function("swarm64 10000x10000, 64 UAVs, 100 steps", |bch| {
        let prepared = swarm.get_or_init(prepare);
        bch.iter_batched(
            || airborne(prepared),
            |mut app| {
                for _ in 0..100 {
                    app.world_mut().run_schedule(SwarmStep);
                }
                app
            },
            BatchSize::PerIteration,
        )
    });
    g.finish();
}

/// A swarm64 App 160 steps in: every UAV has taken off.
fn airborne(prepared: &std::sync::Arc<PreparedWorld>) -> bevy_app::App {
    let mut app = mission_app(prepared, &Mtpm, Recording::NOTHING);
    for _ in 0..160 {
        app.world_mut().run_schedule(SwarmStep);
    }
    app
}

criterion_group!(benches, parts, missions, planners, suite, scaling);
criterion_main!(benches);
