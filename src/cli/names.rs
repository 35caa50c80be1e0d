//! What the command line checks of a method or planner name and a seed before the scenario
//! sees them, to say what was meant: `--method tmp` is "did you mean tpm?", and `--seed -1`
//! is "a seed is an integer from 0 to ...", not clap's "to pass '-1' as a value, use '-- -1'".

use super::Failure;
use swarmsearch::scenario::nearest;

/// The priors and planners a name may take.
fn priors() -> Vec<&'static str> {
    swarmsearch::methods::PRIORS
        .iter()
        .map(|m| m.name())
        .collect()
}

fn planners() -> Vec<&'static str> {
    let mut v: Vec<&str> = swarmsearch::planners::PLANNERS
        .iter()
        .map(|p| p.name())
        .collect();
    v.push(swarmsearch::planners::EXTERNAL);
    v
}

/// `flag NAME`: a method (`prior` or `prior+planner`) whose parts are known, or an error
/// naming the part that is not, what is valid, and the nearest valid name.
pub fn check_method(flag: &str, name: &str) -> Result<(), Failure> {
    let (prior, planner) = match name.split_once('+') {
        Some((a, b)) => (a.trim(), Some(b.trim())),
        None => (name.trim(), None),
    };
    check(flag, name, "prior", prior, &priors())?;
    if let Some(p) = planner {
        check(flag, name, "planner", p, &planners())?;
    }
    Ok(())
}

/// `--planner NAME`: a known planner.
pub fn check_planner(flag: &str, name: &str) -> Result<(), Failure> {
    check(flag, name, "planner", name.trim(), &planners())
}

fn check(flag: &str, given: &str, what: &str, part: &str, valid: &[&str]) -> Result<(), Failure> {
    if valid.contains(&part) {
        return Ok(());
    }
    let hint = nearest(part, valid.iter().copied())
        .map(|n| format!("; did you mean {n:?}?"))
        .unwrap_or_default();
    Err(Failure::Input(format!(
        "{flag} {given}: unknown {what} {part:?}{hint} (valid {what}s: {}; a method is a prior \
         or prior+planner, e.g. uniform+lawnmower)",
        valid.join(", ")
    )))
}

/// `flag TEXT` as a seed: a whole number from 0 to 2^64 - 1.
pub fn seed(flag: &str, text: &str) -> Result<u64, Failure> {
    text.trim().parse::<u64>().map_err(|_| {
        Failure::Input(format!(
            "{flag} {text}: a seed is a whole number from 0 to {}{}",
            u64::MAX,
            if text.trim().starts_with('-') {
                " (negative seeds are not seeds)"
            } else {
                ""
            }
        ))
    })
}
