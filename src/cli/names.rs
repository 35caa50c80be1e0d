//! What the command line checks of a method or planner name and a seed before the scenario
//! sees them, to say what was meant: `--method tmp` is "did you mean tpm?", and `--seed -1`
//! is "a seed is an integer from 0 to ...", not clap's "to pass '-1' as a value, use '-- -1'".

use super::Failure;

/// `flag NAME`: a method (`prior` or `prior+planner`) whose parts are known, or an error
/// naming the part that is not, what is valid, and the nearest valid name
/// ([`swarmsearch::methods::check_method_flag`], which the Python package shares).
pub fn check_method(flag: &str, name: &str) -> Result<(), Failure> {
    swarmsearch::methods::check_method_flag(flag, name).map_err(Failure::Input)
}

/// `--planner NAME`: a known planner.
pub fn check_planner(flag: &str, name: &str) -> Result<(), Failure> {
    swarmsearch::methods::check_planner_flag(flag, name).map_err(Failure::Input)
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
