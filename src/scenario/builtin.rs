//! The scenarios shipped under `scenarios/`, embedded in the library so that they work from any
//! directory: [`Scenario::builtin`] by name, [`builtin_names`] for the list.
//!
//! A scenario's name is its path under `scenarios/` without `.ron` (`paper`, or `dir/name` for a
//! file in a subfolder). A test walks `scenarios/` and fails when a file is missing from
//! [`BUILTIN`] or differs from its embedded copy.

use super::load::{ScenarioError, parse_scenario, parse_with_sets};
use super::{Scenario, render};
use std::path::Path;

/// One embedded scenario file.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct BuiltinScenario {
    /// Its name: the path under `scenarios/` without `.ron`.
    pub name: &'static str,
    /// The file's text.
    pub text: &'static str,
}

/// [`BUILTIN`] and [`SUITE`] from one list of names: the scenarios of the benchmark suite come
/// last, after `suite:`, so that their names are written once.
macro_rules! builtin {
    ($($name:literal),* ; suite: $($bench:literal),* $(,)?) => {
        /// Every file under `scenarios/`, in the order `builtin_names` lists them.
        pub const BUILTIN: &[BuiltinScenario] = &[$(BuiltinScenario {
            name: $name,
            text: include_str!(concat!("../../scenarios/", $name, ".ron")),
        }),*, $(BuiltinScenario {
            name: $bench,
            text: include_str!(concat!("../../scenarios/", $bench, ".ron")),
        }),*];

        /// The benchmark suite's scenarios, in its table order ([`crate::bench::SCENARIOS`]).
        pub const SUITE: &[&str] = &[$($bench),*];
    };
}

builtin![
    "paper",
    "small",
    "swarm8",
    "large",
    "swarm64";
    suite:
    "bench/pd50",
    "bench/stale",
    "bench/noprior",
    "bench/drift",
    "bench/evasive",
    "bench/comm100",
    "bench/short",
    "bench/crowd",
    "bench/narrow",
    "bench/combined",
];

/// The names of the embedded scenarios, in the order of [`BUILTIN`].
pub fn builtin_names() -> impl Iterator<Item = &'static str> {
    BUILTIN.iter().map(|b| b.name)
}

/// The text of the embedded scenario `name`, if there is one.
pub fn builtin_text(name: &str) -> Option<&'static str> {
    BUILTIN.iter().find(|b| b.name == name).map(|b| b.text)
}

/// The nearest embedded scenario name to `name`, for "did you mean" hints.
pub(crate) fn nearest_builtin(name: &str) -> Option<&'static str> {
    render::nearest(name, builtin_names())
}

/// The text of the scenario file at `path` or, when no such file can be read, of the embedded
/// scenario of that name (so `paper` finds the embedded copy from any directory, while a file
/// named `paper` in the working directory wins). A name that is neither is
/// [`ScenarioError::NotFound`], listing the embedded names.
pub fn read_scenario_text(path: &Path) -> Result<String, ScenarioError> {
    match std::fs::read_to_string(path) {
        Ok(t) => Ok(t),
        Err(e) => match path.to_str().and_then(builtin_text) {
            Some(t) => Ok(t.to_string()),
            None if e.kind() == std::io::ErrorKind::NotFound => Err(ScenarioError::NotFound {
                path: path.to_path_buf(),
                io: Some(e),
            }),
            None => Err(ScenarioError::Io {
                path: path.to_path_buf(),
                source: e,
            }),
        },
    }
}

/// A scenario file, or the embedded scenario of that name ([`read_scenario_text`]), with the
/// `PATH=VALUE` overrides `sets` applied, then validated (what `swarmsearch run` reads).
pub fn load_scenario_or_builtin(path: &Path, sets: &[String]) -> Result<Scenario, ScenarioError> {
    parse_with_sets(&read_scenario_text(path)?, path, sets)
}

impl Scenario {
    /// The embedded scenario `name` (one of [`builtin_names`]: `paper`, `small`, `swarm8`,
    /// `large`, `swarm64`, ...), parsed and validated. Messages name the scenario by `name`.
    ///
    /// An unknown name is [`ScenarioError::NotFound`], whose message lists the valid names.
    ///
    /// ```no_run
    /// use swarmsearch::prelude::*;
    /// let small = Scenario::builtin("small")?;
    /// assert_eq!(small.map.width, 200);
    /// # Ok::<(), ScenarioError>(())
    /// ```
    pub fn builtin(name: &str) -> Result<Scenario, ScenarioError> {
        match builtin_text(name) {
            Some(text) => parse_scenario(text, Path::new(name)),
            None => Err(ScenarioError::NotFound {
                path: name.into(),
                io: None,
            }),
        }
    }

    /// The names [`Scenario::builtin`] accepts.
    pub fn builtin_names() -> impl Iterator<Item = &'static str> {
        builtin_names()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::PathBuf;

    /// Every `.ron` file under `dir`, as its path relative to `root` without the extension.
    fn ron_files(root: &Path, dir: &Path, out: &mut Vec<(String, PathBuf)>) {
        for entry in std::fs::read_dir(dir).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                ron_files(root, &path, out);
            } else if path.extension().is_some_and(|e| e == "ron") {
                let rel = path.strip_prefix(root).unwrap().with_extension("");
                let name = rel
                    .components()
                    .map(|c| c.as_os_str().to_string_lossy().into_owned())
                    .collect::<Vec<_>>()
                    .join("/");
                out.push((name, path));
            }
        }
    }

    #[test]
    fn every_file_under_scenarios_is_embedded_verbatim() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios");
        let mut files = Vec::new();
        ron_files(&root, &root, &mut files);
        assert!(files.len() >= 5, "found {files:?}");
        for (name, path) in &files {
            let text = std::fs::read_to_string(path).unwrap();
            assert_eq!(
                builtin_text(name),
                Some(text.as_str()),
                "{}: add \"{name}\" to BUILTIN in src/scenario/builtin.rs",
                path.display()
            );
        }
        assert_eq!(
            files.len(),
            BUILTIN.len(),
            "BUILTIN lists a name with no file under scenarios/"
        );
    }

    #[test]
    fn every_builtin_parses_and_validates_under_its_name() {
        for name in builtin_names() {
            let s = Scenario::builtin(name).unwrap_or_else(|e| panic!("{name}: {e}"));
            let stem = name.rsplit('/').next().expect("non-empty");
            assert_eq!(
                s.name, stem,
                "the file's `name` field should be its file name (without folder and .ron)"
            );
        }
    }

    #[test]
    fn a_file_wins_over_the_embedded_scenario_of_its_name() {
        let dir = tempfile::tempdir().unwrap();
        let file = dir.path().join("small");
        std::fs::write(
            &file,
            builtin_text("small")
                .unwrap()
                .replace("seed: 1,", "seed: 99,"),
        )
        .unwrap();
        let s = load_scenario_or_builtin(&file, &[]).unwrap();
        assert_eq!(s.seed, 99);
        // No file of that name: the embedded copy, with the overrides applied.
        let s = load_scenario_or_builtin(Path::new("small"), &["seed=5".into()]).unwrap();
        assert_eq!((s.name.as_str(), s.seed), ("small", 5));
    }

    #[test]
    fn an_unknown_name_lists_the_valid_ones_and_the_nearest() {
        let e = Scenario::builtin("smal").unwrap_err();
        assert!(matches!(e, ScenarioError::NotFound { io: None, .. }));
        let msg = e.to_string();
        assert!(msg.starts_with("smal: "), "{msg}");
        for name in builtin_names() {
            assert!(msg.contains(name), "{name} not listed: {msg}");
        }
        assert!(msg.contains("did you mean `small`?"), "{msg}");
    }
}
