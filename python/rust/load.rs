//! Scenarios and methods from Python arguments: a name or path (the command line's loader,
//! with its messages), or a dict (as JSON); `PATH=VALUE` overrides; the method, planner and
//! seed as the command line's `--method`, `--planner`, `--seed`.

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use std::path::Path;
use swarmsearch::methods::Method;
use swarmsearch::scenario::{
    Override, Scenario, check_overridden, override_with, parse_with_overrides, read_scenario_text,
};

/// Where a scenario comes from.
pub enum Source {
    /// A file, or an embedded scenario's name.
    Path(String),
    /// A dict, as JSON text.
    Json(String),
}

/// A `ValueError` with the command line's message.
pub fn value_error(msg: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(msg.to_string())
}

/// The scenario of `source` with `sets` (and `method`, `planner`, `seed` as overrides), validated.
pub fn scenario(
    source: &Source,
    sets: &[String],
    method: Option<&str>,
    planner: Option<&str>,
    seed: Option<u64>,
) -> PyResult<Scenario> {
    let mut overrides = Override::sets(sets).map_err(value_error)?;
    // Labelled as the command line labels them, so that its messages are the CLI's.
    if let Some(m) = method {
        swarmsearch::methods::check_method_flag("--method", m).map_err(value_error)?;
    }
    if let Some(p) = planner {
        swarmsearch::methods::check_planner_flag("--planner", p).map_err(value_error)?;
    }
    overrides.extend(Override::method_flags(method, planner).map_err(value_error)?);
    if let Some(s) = seed {
        overrides.push(Override::flag("--seed", "seed", &s.to_string()));
    }
    match source {
        Source::Path(p) => {
            let path = Path::new(p);
            let text = read_scenario_text(path).map_err(value_error)?;
            parse_with_overrides(&text, path, &overrides).map_err(value_error)
        }
        Source::Json(text) => {
            let s: Scenario = serde_json::from_str(text)
                .map_err(|e| value_error(format!("scenario dict: {e}")))?;
            let s = override_with(s, &overrides).map_err(value_error)?;
            check_overridden(s, None, Path::new("scenario dict"), &overrides).map_err(value_error)
        }
    }
}

/// The scenario's method (its `method` prior flown by its `planner`).
pub fn method(s: &Scenario) -> PyResult<Method> {
    Method::of_scenario(s).map_err(value_error)
}

/// Refuse `external` where only a built-in planner can fly (run, batch).
pub fn runnable(m: &Method, what: &str) -> PyResult<()> {
    if m.planner().name() == swarmsearch::planners::EXTERNAL {
        return Err(value_error(format!(
            "{what}: method {:?}: planner \"external\" means the host brings its own planner; \
             {what} flies the built-in ones: {}",
            m.name(),
            swarmsearch::planners::PLANNERS
                .iter()
                .map(|p| p.name())
                .collect::<Vec<_>>()
                .join(", ")
        )));
    }
    Ok(())
}
