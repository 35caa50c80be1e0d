//! placeholder
use super::environment::Environment;
use super::path::Path;
/// The lane sweep's paths.
pub fn plan(_env: &Environment, n: usize, _budget: f64) -> Vec<Path> {
    vec![Vec::new(); n]
}
