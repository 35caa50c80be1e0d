//! `--set PATH=VALUE`: override any scenario field by its documented path.

use super::{Scenario, ScenarioError};
use serde_json::Value;
use std::path::Path;

/// Apply `PATH=VALUE` overrides in order, then validate as a file would be validated.
///
/// `PATH` is the dotted field path (`uavs.count`, `world.targets`: the variant of an enum such as
/// `world: generated(..)` is stepped through). `VALUE` is JSON or RON-like (`8`, `0.3`, `true`,
/// `(20, 50)`, `tpm`, `literal`, a newtype variant `constant(0.5)`; a variant with fields in
/// JSON, `{"drift": {"speed": [0.1, 0.2], "noise": 0.3}}`).
pub fn apply_sets(
    scenario: Scenario,
    sets: &[String],
    file: &Path,
) -> Result<Scenario, ScenarioError> {
    let s = override_fields(scenario, sets)?;
    super::load::check(s, None, file, sets)
}

/// Apply `PATH=VALUE` overrides in order, checking field names and types but not ranges.
pub fn override_fields(scenario: Scenario, sets: &[String]) -> Result<Scenario, ScenarioError> {
    if sets.is_empty() {
        return Ok(scenario);
    }
    let mut root = serde_json::to_value(&scenario).expect("a scenario always serialises");
    for arg in sets {
        let err = |message: String| ScenarioError::Set {
            arg: arg.clone(),
            message,
        };
        let (path, raw) = arg
            .split_once('=')
            .ok_or_else(|| err("expected PATH=VALUE, e.g. uavs.count=8".into()))?;
        let slot = navigate(&mut root, path.trim()).map_err(err)?;
        *slot = parse_value(raw.trim());
        let attempt: Result<Scenario, _> = serde_json::from_value(root.clone());
        if let Err(e) = attempt {
            return Err(err(format!("invalid value {raw:?} for {path}: {e}")));
        }
    }
    Ok(serde_json::from_value(root).expect("checked above"))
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
