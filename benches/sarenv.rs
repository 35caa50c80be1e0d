//! Benchmarks of SAREnv scoring and planning on the dataset-1 fixture (`cargo bench --bench
//! sarenv`): scoring one 5-UAV, 100 km plan set (all five scores, and likelihood plus
//! time-discounted alone), and planning each planner.

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use swarmsearch::sarenv::environment::{MaskRule, Size, crop, load_master};
use swarmsearch::sarenv::metrics::{AREA_STEP_M, Scorer, buffered_area, sensor_radius};
use swarmsearch::sarenv::planners::Planner;
use swarmsearch::sarenv::victims;

fn bench(c: &mut Criterion) {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures/sarenv/dataset1_medium_120.npy");
    let env = crop(
        &load_master(&path).expect("fixture"),
        Size::Medium,
        MaskRule::BinIndex,
    )
    .expect("crop");
    let scorer = Scorer::new(&env);
    let people = victims::draw(&env, 100, 1);
    for p in [
        Planner::Greedy,
        Planner::Spiral,
        Planner::Pizza,
        Planner::LaneSweep,
    ] {
        let paths = p.plan(&env, 5, 100_000.0, 1);
        c.bench_function(&format!("sarenv/score_all/{}", p.name()), |b| {
            b.iter(|| black_box(scorer.score(black_box(&paths), &people)))
        });
        let refs: Vec<&Vec<(f64, f64)>> = paths.iter().collect();
        c.bench_function(&format!("sarenv/score_area/{}", p.name()), |b| {
            b.iter(|| {
                black_box(buffered_area(
                    black_box(&refs),
                    sensor_radius(),
                    AREA_STEP_M,
                ))
            })
        });
        c.bench_function(&format!("sarenv/score_victims/{}", p.name()), |b| {
            b.iter(|| black_box(scorer.victims_found_pct(black_box(&paths), &people)))
        });
        c.bench_function(&format!("sarenv/score_likelihood/{}", p.name()), |b| {
            b.iter(|| black_box(scorer.likelihood_and_discounted(black_box(&paths))))
        });
    }
    let mut g = c.benchmark_group("sarenv/plan");
    g.sample_size(10);
    for p in Planner::ALL {
        g.bench_function(p.name(), |b| {
            b.iter(|| black_box(p.plan(&env, 5, 100_000.0, 1)))
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
