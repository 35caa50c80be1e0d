//! The scenarios compiled into the crate, so that a name (`paper`, `small`, `swarm8`) works
//! from any directory, for the command line and for hosts such as the Python package.

use super::{Scenario, ScenarioError, parse_with_sets};
use std::path::Path;

/// (name, RON text) of every embedded scenario.
pub const EMBEDDED: &[(&str, &str)] = &[
    ("paper", include_str!("../../scenarios/paper.ron")),
    ("small", include_str!("../../scenarios/small.ron")),
    ("swarm8", include_str!("../../scenarios/swarm8.ron")),
];

/// The text of the scenario file at `path`, or of the embedded scenario of that name when no
/// such file exists.
pub fn scenario_text(path: &Path) -> Result<String, ScenarioError> {
    match std::fs::read_to_string(path) {
        Ok(t) => Ok(t),
        Err(e) => {
            let name = path.to_string_lossy();
            EMBEDDED
                .iter()
                .find(|(n, _)| *n == name)
                .map(|(_, t)| t.to_string())
                .ok_or(ScenarioError::Io {
                    path: path.to_path_buf(),
                    source: e,
                })
        }
    }
}

/// Read a scenario from a file, or from the embedded copies by name, apply `PATH=VALUE`
/// overrides and validate it: what `swarmsearch run SCENARIO --set ...` loads, with the same
/// messages.
pub fn load_with_sets(path: &Path, sets: &[String]) -> Result<Scenario, ScenarioError> {
    parse_with_sets(&scenario_text(path)?, path, sets)
}
