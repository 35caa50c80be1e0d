//! `swarmsearch._native`: the Python package's extension module, a thin layer over the
//! `swarmsearch` crate (no model code of its own): experiments (`run`, `batch`) and the
//! environments' missions ([`env::Env`], [`env::VecEnv`]), stepped through
//! `swarmsearch::driver::Driver`.

mod env;
mod load;
mod obs;
mod render;
mod runs;
mod sim;
mod spin_pool;
mod workers;

use pyo3::prelude::*;

/// mimalloc for the extension's Rust allocations: a mission step allocates and frees small
/// vectors by the dozen, and the vectorised env's threads do so at once; glibc's malloc took
/// 12% of a 40 x 40 env's step and contends between threads (docs/PERFORMANCE.md).
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

/// The names the package needs from the crate.
#[pyfunction]
fn names() -> (Vec<&'static str>, Vec<&'static str>, Vec<&'static str>) {
    (
        swarmsearch::methods::PRIORS
            .iter()
            .map(|m| m.name())
            .collect(),
        swarmsearch::planners::PLANNERS
            .iter()
            .map(|p| p.name())
            .chain([swarmsearch::planners::EXTERNAL])
            .collect(),
        swarmsearch::scenario::builtin_names().collect(),
    )
}

/// The neighbour moves in action order, as (dx, dy).
#[pyfunction]
fn moves() -> Vec<(i32, i32)> {
    swarmsearch::planning::moves::NEIGHBOURS
        .iter()
        .map(|d| (d.x, d.y))
        .collect()
}

/// The benchmark suite: (scenarios, methods, report seeds, runs per seed).
#[pyfunction]
fn bench_suite() -> (Vec<&'static str>, Vec<&'static str>, Vec<u64>, u32) {
    use swarmsearch::bench;
    (
        bench::SCENARIOS.to_vec(),
        bench::METHODS.to_vec(),
        bench::REPORT_SEEDS.to_vec(),
        bench::RUNS_PER_SEED,
    )
}

/// The benchmark suite's leaderboard of `rows`, `(scenario, base seed, row)` with the row a
/// dict of `runs.csv`'s fields (its `world` the index within its base seed's batch): the
/// leaderboard as a dict and as the command line's Markdown table.
#[pyfunction]
fn leaderboard<'py>(
    py: Python<'py>,
    rows: Vec<(String, u64, Bound<'py, PyAny>)>,
) -> PyResult<(Bound<'py, PyAny>, String)> {
    let rows = rows
        .into_iter()
        .map(|(scenario, seed, row)| {
            let row = pythonize::depythonize(&row)
                .map_err(|e| crate::load::value_error(format!("rows: {e}")))?;
            Ok(swarmsearch::bench::SuiteRow {
                scenario: scenario.trim_start_matches("bench/").to_string(),
                seed,
                row,
            })
        })
        .collect::<PyResult<Vec<_>>>()?;
    let board = swarmsearch::bench::leaderboard(&rows);
    Ok((pythonize::pythonize(py, &board)?, board.markdown()))
}

/// Seed of world `index` of a batch with base seed `base` (the `world_seed` of `runs.csv`).
#[pyfunction]
fn world_seed(base: u64, index: u64) -> u64 {
    swarmsearch::seeds::world_seed(base, index)
}

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(runs::run, m)?)?;
    m.add_function(wrap_pyfunction!(runs::batch, m)?)?;
    m.add_function(wrap_pyfunction!(runs::summarise_rows, m)?)?;
    m.add_function(wrap_pyfunction!(bench_suite, m)?)?;
    m.add_function(wrap_pyfunction!(leaderboard, m)?)?;
    m.add_function(wrap_pyfunction!(names, m)?)?;
    m.add_function(wrap_pyfunction!(moves, m)?)?;
    m.add_function(wrap_pyfunction!(world_seed, m)?)?;
    m.add_function(wrap_pyfunction!(env::layout, m)?)?;
    m.add_class::<env::Env>()?;
    m.add_class::<env::VecEnv>()?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
