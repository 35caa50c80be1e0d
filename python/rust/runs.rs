//! `run` and `batch`: the command line's experiments, returning Python objects instead of
//! writing files (the same summaries and series as `summary.json`, `steps.csv`, `tracks.csv`,
//! `runs.csv`).

use crate::load::{self, Source, value_error};
use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;
use swarmsearch::experiment::batch::{RunResult, Sink, run_batch_with};
use swarmsearch::experiment::{BatchSpec, RunRow, summarise};
use swarmsearch::methods::Method;
use swarmsearch::metrics::{Event, Recorder, Recording};
use swarmsearch::prepared::PreparedWorld;
use swarmsearch::runner::{MissionOutput, RunSummary, run_mission};

fn column<'py, T: numpy::Element>(py: Python<'py>, v: Vec<T>) -> Bound<'py, PyArray1<T>> {
    PyArray1::from_vec(py, v)
}

fn nan(x: Option<f64>) -> f64 {
    x.unwrap_or(f64::NAN)
}

/// The per-step series (`series`), `tracks` and `events` of a record as dicts of NumPy
/// columns.
pub fn record_dict<'py>(py: Python<'py>, rec: &Recorder) -> PyResult<Bound<'py, PyDict>> {
    let out = PyDict::new(py);
    let steps = PyDict::new(py);
    let s = &rec.steps;
    steps.set_item("k", column(py, s.iter().map(|r| r.k).collect()))?;
    steps.set_item(
        "coverage",
        column(py, s.iter().map(|r| r.coverage).collect()),
    )?;
    steps.set_item(
        "tpm_search_rate",
        column(py, s.iter().map(|r| r.tpm_search_rate).collect()),
    )?;
    steps.set_item(
        "captured",
        column(py, s.iter().map(|r| r.captured).collect()),
    )?;
    steps.set_item(
        "min_obstacle_distance",
        column(py, s.iter().map(|r| nan(r.min_obstacle_distance)).collect()),
    )?;
    steps.set_item(
        "min_uav_distance",
        column(py, s.iter().map(|r| nan(r.min_uav_distance)).collect()),
    )?;
    steps.set_item("flying", column(py, s.iter().map(|r| r.flying).collect()))?;
    out.set_item("series", steps)?;
    let tracks = PyDict::new(py);
    let t = &rec.tracks;
    tracks.set_item("k", column(py, t.iter().map(|r| r.k).collect()))?;
    tracks.set_item("uav", column(py, t.iter().map(|r| r.uav).collect()))?;
    tracks.set_item("x", column(py, t.iter().map(|r| r.x).collect()))?;
    tracks.set_item("y", column(py, t.iter().map(|r| r.y).collect()))?;
    tracks.set_item("mode", PyList::new(py, t.iter().map(|r| r.mode))?)?;
    out.set_item("tracks", tracks)?;
    let events = |ev: &[Event]| -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("k", column(py, ev.iter().map(|e| e.k).collect()))?;
        d.set_item("uav", column(py, ev.iter().map(|e| e.uav).collect()))?;
        d.set_item(
            "target",
            column(
                py,
                ev.iter().map(|e| e.target.map_or(-1, i64::from)).collect(),
            ),
        )?;
        d.set_item("x", column(py, ev.iter().map(|e| e.x).collect()))?;
        d.set_item("y", column(py, ev.iter().map(|e| e.y).collect()))?;
        Ok(d)
    };
    let ev = PyDict::new(py);
    ev.set_item("captures", events(&rec.captures)?)?;
    ev.set_item("landings", events(&rec.landings)?)?;
    ev.set_item("lost", events(&rec.lost)?)?;
    out.set_item("events", ev)?;
    Ok(out)
}

/// A finished mission as a dict: the summary's fields, then `series` (the rows of `steps.csv`),
/// `tracks` and `events` (`captures`, `landings`, `lost`).
pub fn output_dict<'py>(
    py: Python<'py>,
    scenario_name: &str,
    out: &MissionOutput,
) -> PyResult<Bound<'py, PyDict>> {
    let d = pythonize::pythonize(py, &out.summary)?
        .cast_into::<PyDict>()
        .map_err(PyErr::from)?;
    d.set_item("scenario_name", scenario_name)?;
    for (k, v) in record_dict(py, &out.record)?.iter() {
        d.set_item(k, v)?;
    }
    Ok(d)
}

/// One mission (`swarmsearch run`, without files).
#[pyfunction]
#[pyo3(signature = (scenario, scenario_json, sets, method=None, planner=None, seed=None))]
pub fn run<'py>(
    py: Python<'py>,
    scenario: Option<String>,
    scenario_json: Option<String>,
    sets: Vec<String>,
    method: Option<String>,
    planner: Option<String>,
    seed: Option<u64>,
) -> PyResult<Bound<'py, PyDict>> {
    let source = source(scenario, scenario_json)?;
    let s = load::scenario(&source, &sets, method.as_deref(), planner.as_deref(), seed)?;
    let m = load::method(&s)?;
    load::runnable(&m, "run")?;
    let label = match &source {
        Source::Path(p) => p.clone(),
        Source::Json(_) => "scenario dict".into(),
    };
    let out = py.detach(|| {
        let prepared = PreparedWorld::with_prior(&s, s.seed, m.prior())
            .map_err(|e| format!("{}: {e}", Path::new(&label).display()))?;
        Ok::<_, String>(run_mission(&prepared, &m, Recording::default()))
    });
    let out = out.map_err(value_error)?;
    output_dict(py, &s.name, &out)
}

/// The paired batch (`swarmsearch batch`, without files): `(rows, wall_ms, summary)`, the rows
/// as a list of dicts in (world, method) order.
#[pyfunction]
#[pyo3(signature = (scenario, scenario_json, sets, methods, runs, seeds=None, planner=None, baseline=None, jobs=None))]
#[allow(clippy::too_many_arguments)]
pub fn batch<'py>(
    py: Python<'py>,
    scenario: Option<String>,
    scenario_json: Option<String>,
    sets: Vec<String>,
    methods: Vec<String>,
    runs: u32,
    seeds: Option<Vec<u64>>,
    planner: Option<String>,
    baseline: Option<String>,
    jobs: Option<usize>,
) -> PyResult<(Bound<'py, PyList>, Vec<f64>, Bound<'py, PyAny>)> {
    let source = source(scenario, scenario_json)?;
    let s = load::scenario(&source, &sets, None, planner.as_deref(), None)?;
    let mut ms: Vec<Method> = Vec::new();
    for n in &methods {
        let m = Method::parse(n, &s.planner).map_err(|e| value_error(format!("methods: {e}")))?;
        load::runnable(&m, "batch")?;
        if !ms.iter().any(|x| x.name() == m.name()) {
            ms.push(m);
        }
    }
    if ms.is_empty() {
        return Err(value_error("methods: give at least one method"));
    }
    if runs == 0 {
        return Err(value_error("runs: give at least one world"));
    }
    let names: Vec<String> = ms.iter().map(|m| m.name().to_string()).collect();
    let baseline = match baseline {
        Some(b) => {
            let m =
                Method::parse(&b, &s.planner).map_err(|e| value_error(format!("baseline: {e}")))?;
            if !names.iter().any(|n| n == m.name()) {
                return Err(value_error(format!(
                    "baseline: {:?} is not among the methods ({})",
                    m.name(),
                    names.join(", ")
                )));
            }
            m.name().to_string()
        }
        None if names.iter().any(|n| n == "tpm") => "tpm".into(),
        None => names[names.len() - 1].clone(),
    };
    let seeds = seeds.unwrap_or_else(|| vec![s.seed]);
    if seeds.is_empty() {
        return Err(value_error("seed: give at least one base seed"));
    }
    if let Some(twice) = seeds
        .iter()
        .enumerate()
        .find_map(|(i, x)| seeds[..i].contains(x).then_some(x))
    {
        return Err(value_error(format!(
            "seed: base seed {twice} is given twice (its worlds would be flown twice)"
        )));
    }
    if u64::from(runs) * seeds.len() as u64 > u64::from(u32::MAX) {
        return Err(value_error("runs: too many worlds for one batch"));
    }
    let jobs = jobs.unwrap_or_else(|| {
        std::thread::available_parallelism()
            .map(|n| n.get())
            .unwrap_or(1)
    });
    let spec = BatchSpec {
        scenario: s,
        methods: ms,
        runs,
        seeds,
        shard: None,
        jobs,
        steps: false,
        example: false,
    };
    // The worlds run on `jobs` threads with the GIL released: other Python threads go on. The
    // calling thread polls Python's signal handlers meanwhile, so that Ctrl-C stops the batch:
    // the missions under way finish, no other starts, and the handler's exception is raised.
    let stop = Interrupt(AtomicBool::new(false));
    let mut raised: Option<PyErr> = None;
    let results = py.detach(|| {
        std::thread::scope(|scope| {
            let job = scope.spawn(|| run_batch_with(&spec, &(), &|_, _| false, &stop));
            while !job.is_finished() {
                std::thread::sleep(Duration::from_millis(20));
                if raised.is_none()
                    && let Err(e) = Python::attach(|py| py.check_signals())
                {
                    stop.0.store(true, Ordering::Relaxed);
                    raised = Some(e);
                }
            }
            job.join()
                .unwrap_or_else(|panic| std::panic::resume_unwind(panic))
        })
    });
    if let Some(e) = raised {
        return Err(e);
    }
    let results = results.map_err(value_error)?;
    let rows: Vec<_> = results.iter().map(|r| r.row.clone()).collect();
    let wall: Vec<f64> = results.iter().map(|r| r.wall_ms).collect();
    let summary = summarise(&rows, &names, &baseline, spec.world_count(), &spec.seeds);
    let list = PyList::empty(py);
    for r in &rows {
        list.append(pythonize::pythonize(py, r)?)?;
    }
    Ok((list, wall, pythonize::pythonize(py, &summary)?))
}

/// Stops a batch once set: the next run to finish reports an error, and no other starts.
struct Interrupt(AtomicBool);

impl Sink for Interrupt {
    fn finished(&self, _: &RunResult) -> Result<(), swarmsearch::output::OutputError> {
        if self.0.load(Ordering::Relaxed) {
            return Err(swarmsearch::output::OutputError {
                path: "batch".into(),
                source: std::io::Error::new(std::io::ErrorKind::Interrupted, "interrupted"),
            });
        }
        Ok(())
    }
}

/// A finished mission as a row of `runs.csv`: world `world`, method `label`.
pub fn row_of(world: u32, label: &str, s: &RunSummary) -> PyResult<RunRow> {
    let mut v = serde_json::to_value(s).map_err(value_error)?;
    let o = v
        .as_object_mut()
        .ok_or_else(|| value_error("a summary is an object"))?;
    o.insert("world".into(), world.into());
    o.insert("method".into(), label.into());
    o.insert("world_seed".into(), s.seed.into());
    let steps: Vec<String> = s.capture_steps.iter().map(u32::to_string).collect();
    o.insert("capture_steps".into(), steps.join(" ").into());
    serde_json::from_value(v).map_err(value_error)
}

/// The batch summary (`summary.json`) of `rows` (dicts of `runs.csv`'s fields, any order):
/// the command line's statistics, `runs` worlds of the base seeds `seeds`, every method against
/// `baseline`.
#[pyfunction]
pub fn summarise_rows<'py>(
    py: Python<'py>,
    rows: Bound<'py, PyList>,
    methods: Vec<String>,
    baseline: String,
    runs: u32,
    seeds: Vec<u64>,
) -> PyResult<Bound<'py, PyAny>> {
    let rows: Vec<RunRow> = rows
        .iter()
        .map(|r| pythonize::depythonize(&r).map_err(|e| value_error(format!("rows: {e}"))))
        .collect::<PyResult<_>>()?;
    if !methods.contains(&baseline) {
        return Err(value_error(format!(
            "baseline: {baseline:?} is not among the methods ({})",
            methods.join(", ")
        )));
    }
    let summary = summarise(&rows, &methods, &baseline, runs, &seeds);
    Ok(pythonize::pythonize(py, &summary)?)
}

/// The source named by the Python arguments.
pub fn source(path: Option<String>, json: Option<String>) -> PyResult<Source> {
    match (path, json) {
        (_, Some(j)) => Ok(Source::Json(j)),
        (Some(p), None) => Ok(Source::Path(p)),
        (None, None) => Err(value_error("scenario: give a name, a path or a dict")),
    }
}
