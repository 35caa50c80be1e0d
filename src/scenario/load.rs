//! Reading a scenario file: RON syntax errors with line and column, then validation.

use super::Scenario;
use super::validate::{Problem, validate};
use std::fmt;
use std::path::{Path, PathBuf};

/// Why a scenario could not be used. Every variant names the file (or the `--set` argument).
#[derive(Debug)]
pub enum ScenarioError {
    /// The file could not be read.
    Io {
        /// The file.
        path: PathBuf,
        /// What the OS said.
        source: std::io::Error,
    },
    /// RON syntax, an unknown field or a wrong type, at a position.
    Syntax {
        /// The file.
        path: PathBuf,
        /// 1-based line.
        line: usize,
        /// 1-based column.
        col: usize,
        /// What ron said.
        message: String,
        /// The offending source line, for display.
        source_line: String,
    },
    /// The file parsed, but values are out of range or inconsistent.
    Invalid {
        /// The file.
        path: PathBuf,
        /// Every problem found, each with its field path and, where found, its position.
        problems: Vec<Problem>,
    },
    /// A `--set PATH=VALUE` override could not be applied.
    Set {
        /// The argument as given.
        arg: String,
        /// What is wrong and what would be valid.
        message: String,
    },
}

impl fmt::Display for ScenarioError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Io { path, source } => {
                write!(
                    f,
                    "{}: cannot read the scenario file: {source}",
                    path.display()
                )
            }
            Self::Syntax {
                path,
                line,
                col,
                message,
                source_line,
            } => {
                writeln!(f, "{}:{line}:{col}: {message}", path.display())?;
                writeln!(f, "{line:>5} | {source_line}")?;
                write!(f, "      | {}^", " ".repeat(col.saturating_sub(1)))
            }
            Self::Invalid { path, problems } => {
                write!(f, "{}: {} invalid value(s)", path.display(), problems.len())?;
                for p in problems {
                    write!(f, "\n  {}", p.display_in(path))?;
                }
                Ok(())
            }
            Self::Set { arg, message } => write!(f, "--set {arg}: {message}"),
        }
    }
}

impl std::error::Error for ScenarioError {}

/// Parse scenario text; `path` is used in messages only. Validates the result.
pub fn parse_scenario(text: &str, path: &Path) -> Result<Scenario, ScenarioError> {
    check(parse_unchecked(text, path)?, Some(text), path, &[])
}

/// Parse scenario text (syntax, field names and types) without the range checks.
pub fn parse_unchecked(text: &str, path: &Path) -> Result<Scenario, ScenarioError> {
    let options = ron::Options::default().with_default_extension(
        ron::extensions::Extensions::IMPLICIT_SOME
            | ron::extensions::Extensions::UNWRAP_VARIANT_NEWTYPES,
    );
    let scenario: Scenario = options.from_str(text).map_err(|e| {
        let line = e.span.start.line.max(1);
        let col = e.span.start.col.max(1);
        ScenarioError::Syntax {
            path: path.to_path_buf(),
            line,
            col,
            message: e.code.to_string(),
            source_line: text.lines().nth(line - 1).unwrap_or("").to_string(),
        }
    })?;
    Ok(scenario)
}

/// Validate a scenario, locating each problem in `text` when it is given. Problems in fields
/// that `sets` (`PATH=VALUE` overrides) changed are marked as coming from `--set`.
pub fn check(
    scenario: Scenario,
    text: Option<&str>,
    path: &Path,
    sets: &[String],
) -> Result<Scenario, ScenarioError> {
    let mut problems = validate(&scenario);
    if problems.is_empty() {
        return Ok(scenario);
    }
    for p in &mut problems {
        let set = sets.iter().find(|s| {
            s.split_once('=')
                .is_some_and(|(k, _)| p.path.starts_with(k.trim()))
        });
        match (set, text) {
            (Some(s), _) => p.message = format!("{} (from --set {s})", p.message),
            (None, Some(text)) => p.position = super::validate::locate(text, &p.path),
            (None, None) => {}
        }
    }
    Err(ScenarioError::Invalid {
        path: path.to_path_buf(),
        problems,
    })
}

/// Read, parse and validate a scenario file.
pub fn load_scenario(path: &Path) -> Result<Scenario, ScenarioError> {
    let text = std::fs::read_to_string(path).map_err(|source| ScenarioError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    parse_scenario(&text, path)
}

/// Parse `text`, apply `--set` overrides, then validate the result once (so an override can fix
/// a value the file got wrong, and every problem is reported with its position or its `--set`).
pub fn parse_with_sets(
    text: &str,
    path: &Path,
    sets: &[String],
) -> Result<Scenario, ScenarioError> {
    let s = parse_unchecked(text, path)?;
    let s = super::set::override_fields(s, sets)?;
    check(s, Some(text), path, sets)
}
