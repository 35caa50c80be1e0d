//! `--set PATH=VALUE`: override any scenario field by its documented path.
//!
//! The other flags that change a field (`run --method`, `run --seed`, `sweep --vary`) are
//! overrides too, each carrying the words the user typed so that a message names them.

use super::tree::{from_tree, non_finite, to_tree};
use super::{Scenario, ScenarioError};
use serde_json::Value;
use std::path::Path;

/// One field override and the command-line words it came from.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Override {
    /// Field path, e.g. `uavs.count`.
    pub path: String,
    /// The value as written (JSON or RON-like).
    pub value: String,
    /// What the user typed, for messages: `--set uavs.count=8`, `--seed 3`,
    /// `--vary uavs.count=abc`.
    pub origin: String,
}

impl Override {
    /// A `--set PATH=VALUE` argument.
    pub fn set(arg: &str) -> Result<Self, ScenarioError> {
        let (path, value) = arg.split_once('=').ok_or_else(|| ScenarioError::Set {
            origin: format!("--set {arg}"),
            message: "expected PATH=VALUE, e.g. uavs.count=8".into(),
        })?;
        Ok(Self {
            path: path.trim().into(),
            value: value.trim().into(),
            origin: format!("--set {arg}"),
        })
    }

    /// A field set by another flag, e.g. `Override::flag("--seed", "seed", "3")`.
    pub fn flag(flag: &str, path: &str, value: &str) -> Self {
        Self {
            path: path.into(),
            value: value.into(),
            origin: format!("{flag} {value}"),
        }
    }

    /// The overrides of the command line's `--method` and `--planner`, labelled with them. A
    /// method may be `prior+planner` (as `batch --methods` and `runs.csv` name it): that sets
    /// both fields, and a `--planner` naming another planner is an error.
    pub fn method_flags(method: Option<&str>, planner: Option<&str>) -> Result<Vec<Self>, String> {
        let (prior, planner) = match method.and_then(|m| m.split_once('+')) {
            Some((prior, named)) => match planner {
                Some(p) if p.trim() != named.trim() => {
                    return Err(format!(
                        "--method {} names the planner {:?} and --planner {p:?}; give one of them",
                        method.unwrap_or_default(),
                        named.trim()
                    ));
                }
                _ => (Some(prior.trim()), Some(("--method", named.trim()))),
            },
            None => (method, planner.map(|p| ("--planner", p))),
        };
        let mut out: Vec<Self> = prior
            .map(|m| Self::flag("--method", "method", m))
            .into_iter()
            .collect();
        out.extend(planner.map(|(flag, p)| Self::flag(flag, "planner", p)));
        Ok(out)
    }

    /// `--set` arguments, in order.
    pub fn sets(args: &[String]) -> Result<Vec<Self>, ScenarioError> {
        args.iter().map(|a| Self::set(a)).collect()
    }

    /// Whether the field at `path` (or a field inside it) is the one this overrides.
    pub fn covers(&self, path: &str) -> bool {
        path.strip_prefix(self.path.as_str())
            .is_some_and(|rest| rest.is_empty() || rest.starts_with(['.', '[']))
    }
}

/// Apply `PATH=VALUE` overrides in order, then validate as a file would be validated.
///
/// `PATH` is the dotted field path (`uavs.count`, `world.targets`: the variant of an enum such as
/// `world: generated(..)` is stepped through). `VALUE` is JSON or RON-like (`8`, `0.3`, `true`,
/// `(20, 50)`, `tpm`, `literal`, `inf`, a newtype variant `constant(0.5)`; a variant with fields
/// in JSON, `{"drift": {"speed": [0.1, 0.2], "noise": 0.3}}`).
pub fn apply_sets(
    scenario: Scenario,
    sets: &[String],
    file: &Path,
) -> Result<Scenario, ScenarioError> {
    apply_overrides(scenario, &Override::sets(sets)?, file)
}

/// [`apply_sets`] with overrides from any flag.
pub fn apply_overrides(
    scenario: Scenario,
    overrides: &[Override],
    file: &Path,
) -> Result<Scenario, ScenarioError> {
    let s = override_with(scenario, overrides)?;
    super::load::check_overridden(s, None, file, overrides)
}

/// Apply `PATH=VALUE` overrides in order, checking field names and types but not ranges.
pub fn override_fields(scenario: Scenario, sets: &[String]) -> Result<Scenario, ScenarioError> {
    override_with(scenario, &Override::sets(sets)?)
}

/// [`override_fields`] with overrides from any flag.
pub fn override_with(
    scenario: Scenario,
    overrides: &[Override],
) -> Result<Scenario, ScenarioError> {
    if overrides.is_empty() {
        return Ok(scenario);
    }
    // The tree keeps inf and NaN, so that a file's own non-finite value reaches validation and
    // is reported there, at its line, whatever is overridden.
    let mut root = to_tree(&scenario);
    for o in overrides {
        let err = |message: String| ScenarioError::Set {
            origin: o.origin.clone(),
            message,
        };
        let slot = navigate(&mut root, &o.path).map_err(err)?;
        *slot = parse_value(&o.value);
        if let Err(e) = from_tree::<Scenario>(root.clone()) {
            return Err(err(format!(
                "invalid value {:?} for {}: {e}",
                o.value, o.path
            )));
        }
    }
    Ok(from_tree(root).expect("checked above"))
}

fn navigate<'a>(mut at: &'a mut Value, path: &str) -> Result<&'a mut Value, String> {
    if path.is_empty() {
        return Err("empty field path".into());
    }
    for seg in path.split('.') {
        let Value::Object(map) = at else {
            return Err(format!("{seg:?} is below a value that has no fields"));
        };
        // Step through an externally tagged enum variant such as {"generated": {...}}.
        let through =
            !map.contains_key(seg) && map.len() == 1 && map.values().all(Value::is_object);
        let map = if through {
            match map.values_mut().next() {
                Some(Value::Object(inner)) => inner,
                _ => unreachable!("checked to be an object"),
            }
        } else {
            map
        };
        if !map.contains_key(seg) {
            let valid: Vec<&str> = map.keys().map(String::as_str).collect();
            let hint = super::render::nearest(seg, valid.iter().copied())
                .map(|n| format!("did you mean {n:?}? "))
                .unwrap_or_default();
            return Err(format!(
                "no field {seg:?} here; {hint}valid fields: {}",
                valid.join(", ")
            ));
        }
        at = map.get_mut(seg).expect("checked");
    }
    Ok(at)
}

fn parse_value(raw: &str) -> Value {
    if let Ok(v) = serde_json::from_str(raw) {
        return v;
    }
    let bracketed = raw.replace('(', "[").replace(')', "]");
    if let Ok(v) = serde_json::from_str(&bracketed) {
        return v;
    }
    if let Ok(x) = raw.parse::<f64>()
        && !x.is_finite()
    {
        return non_finite(x);
    }
    // A RON newtype variant, `constant(0.5)`: {"constant": 0.5}.
    if let Some((name, rest)) = raw.split_once('(')
        && let Some(inner) = rest.strip_suffix(')')
        && !name.is_empty()
        && name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
        && !inner.contains(':')
    {
        return serde_json::json!({ name: parse_value(inner.trim()) });
    }
    match raw {
        "None" | "none" => Value::Null,
        _ => Value::String(raw.trim_matches('"').to_string()),
    }
}
