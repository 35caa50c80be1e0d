//! Reading a scenario file: RON syntax errors with line and column, then validation.

use super::Scenario;
use super::render;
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
    /// Neither a readable file nor the name of an embedded scenario
    /// ([`crate::scenario::builtin_names`]); the message lists the embedded names.
    NotFound {
        /// The path or name as given.
        path: PathBuf,
        /// Why reading it as a file failed (`None` when only embedded names were looked up).
        io: Option<std::io::Error>,
    },
    /// RON syntax, an unknown field or a wrong type, at a position.
    Syntax {
        /// The file.
        path: PathBuf,
        /// 1-based line.
        line: usize,
        /// 1-based column.
        col: usize,
        /// What ron said, with the nearest valid name when a name is unknown.
        message: String,
        /// The offending source line, for display.
        source_line: String,
        /// The field path being written at the position (e.g. `uavs.speeed`), when known.
        field: Option<String>,
        /// Characters to underline from `col`.
        len: usize,
    },
    /// The file parsed, but values are out of range or inconsistent.
    Invalid {
        /// The file.
        path: PathBuf,
        /// Every problem found, each with its field path and, where found, its position.
        problems: Vec<Problem>,
        /// The file's text, to show each problem over its source line.
        text: Option<String>,
    },
    /// Several of the above in one file, in the order found.
    Several(Vec<ScenarioError>),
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
            Self::NotFound { path, io } => {
                write!(f, "{}: ", path.display())?;
                match io {
                    Some(e) => write!(
                        f,
                        "cannot read the scenario file ({e}), and it is not an embedded scenario"
                    )?,
                    None => write!(f, "not an embedded scenario")?,
                }
                let names: Vec<&str> = super::builtin_names().collect();
                write!(f, "; the embedded scenarios are {}", names.join(", "))?;
                if let Some(near) = super::builtin::nearest_builtin(&path.to_string_lossy()) {
                    write!(f, "; did you mean `{near}`?")?;
                }
                Ok(())
            }
            Self::Syntax {
                path,
                line,
                col,
                message,
                source_line,
                field,
                len,
            } => {
                write!(f, "{}:{line}:{col}: ", path.display())?;
                if let Some(field) = field.as_ref().filter(|p| !p.is_empty()) {
                    write!(f, "{field}: ")?;
                }
                writeln!(f, "{message}")?;
                write!(
                    f,
                    "{}",
                    render::snippet_line(source_line, *line, *col, *len)
                )
            }
            Self::Invalid {
                path,
                problems,
                text,
            } => {
                write!(f, "{}: {} invalid value(s)", path.display(), problems.len())?;
                for p in problems {
                    write!(f, "\n{}", p.display_in(path))?;
                    match (p.position, text) {
                        (Some((l, c)), Some(text)) => {
                            let at = render::offset_of(text, l, c);
                            write!(
                                f,
                                "\n{}",
                                render::snippet(text, l, c, render::span_len(text, at))
                            )?;
                        }
                        (None, Some(_)) if !p.message.contains("--set") => {
                            write!(f, "\n    (not written in the file: the default value)")?;
                        }
                        _ => {}
                    }
                }
                Ok(())
            }
            Self::Several(errors) => {
                let n: usize = errors.iter().map(ScenarioError::count).sum();
                write!(f, "{n} problems")?;
                for e in errors {
                    write!(f, "\n{e}")?;
                }
                Ok(())
            }
            Self::Set { arg, message } => write!(f, "--set {arg}: {message}"),
        }
    }
}

impl ScenarioError {
    /// One error, or [`ScenarioError::Several`] (flattened).
    pub fn several(mut errors: Vec<ScenarioError>) -> Self {
        if errors.len() == 1 {
            return errors.remove(0);
        }
        let mut flat = Vec::new();
        for e in errors {
            match e {
                Self::Several(inner) => flat.extend(inner),
                e => flat.push(e),
            }
        }
        Self::Several(flat)
    }

    /// How many problems this error reports.
    pub fn count(&self) -> usize {
        match self {
            Self::Invalid { problems, .. } => problems.len(),
            Self::Several(v) => v.iter().map(Self::count).sum(),
            _ => 1,
        }
    }
}

impl std::error::Error for ScenarioError {}

/// Parse scenario text; `path` is used in messages only. Validates the result.
pub fn parse_scenario(text: &str, path: &Path) -> Result<Scenario, ScenarioError> {
    parse_with_sets(text, path, &[])
}

/// Parse scenario text (syntax, field names and types) without the range checks.
pub fn parse_unchecked(text: &str, path: &Path) -> Result<Scenario, ScenarioError> {
    match parse_recovering(text, path) {
        (Some(s), errors) if errors.is_empty() => Ok(s),
        (_, errors) => Err(ScenarioError::several(errors)),
    }
}

/// The most problems of one file reported together.
const MAX_REPORTED: usize = 50;

/// Parse, and after an unknown field, a duplicate field or a value of the wrong type, blank that
/// `name: value` out and parse again, so that every such problem of the file is reported at once.
/// Returns the scenario parsed from the blanked text (when the rest parsed) and the errors.
fn parse_recovering(text: &str, path: &Path) -> (Option<Scenario>, Vec<ScenarioError>) {
    use ron::error::Error as E;
    let options = ron::Options::default().with_default_extension(
        ron::extensions::Extensions::IMPLICIT_SOME
            | ron::extensions::Extensions::UNWRAP_VARIANT_NEWTYPES,
    );
    let mut work = text.to_string();
    let mut errors = Vec::new();
    loop {
        let e = match options.from_str::<Scenario>(&work) {
            Ok(s) => return (Some(s), errors),
            Err(e) => e,
        };
        // A field blanked out earlier may have been required: that is not a new problem.
        if !errors.is_empty() && matches!(e.code, E::MissingStructField { .. }) {
            return (None, errors);
        }
        errors.push(syntax_error(text, &work, path, &e));
        let recoverable = matches!(
            e.code,
            E::NoSuchStructField { .. }
                | E::DuplicateStructField { .. }
                | E::ExpectedBoolean
                | E::ExpectedFloat
                | E::ExpectedInteger
                | E::ExpectedString
                | E::IntegerOutOfBounds
                | E::InvalidIntegerDigit { .. }
                | E::InvalidValueForType { .. }
                | E::ExpectedDifferentLength { .. }
                | E::NoSuchEnumVariant { .. }
        );
        if !recoverable || errors.len() >= MAX_REPORTED {
            return (None, errors);
        }
        let at = render::offset_of(&work, e.span.start.line.max(1), e.span.start.col.max(1));
        let key = if matches!(
            e.code,
            E::NoSuchStructField { .. } | E::DuplicateStructField { .. }
        ) {
            Some(at)
        } else {
            render::key_at(&work, at)
        };
        let Some(key) = key.filter(|k| *k < work.len()) else {
            return (None, errors);
        };
        let end = render::field_end(&work, key);
        if end <= key {
            return (None, errors);
        }
        work = render::blank(&work, key, end);
    }
}

/// The error `e` of parsing `work` (the file's `text`, perhaps with fields blanked out).
fn syntax_error(
    text: &str,
    work: &str,
    path: &Path,
    e: &ron::error::SpannedError,
) -> ScenarioError {
    use ron::error::Error as E;
    let line = e.span.start.line.max(1);
    let col = e.span.start.col.max(1);
    let at = render::offset_of(work, line, col);
    let mut field = render::path_at(work, at);
    let mut message = e.code.to_string();
    let mut len = 1;
    match &e.code {
        E::NoSuchStructField {
            expected, found, ..
        }
        | E::NoSuchEnumVariant {
            expected, found, ..
        } => {
            if matches!(e.code, E::NoSuchStructField { .. }) {
                if !field.is_empty() {
                    field.push('.');
                }
                field.push_str(found);
            }
            len = found.chars().count().max(1);
            if let Some(near) = render::nearest(found, expected.iter().copied()) {
                message = format!("{message}; did you mean `{near}`?");
            }
        }
        E::DuplicateStructField { field: name, .. } => {
            if !field.is_empty() {
                field.push('.');
            }
            field.push_str(name);
            len = name.len();
        }
        E::ExpectedBoolean
        | E::ExpectedFloat
        | E::ExpectedInteger
        | E::ExpectedString
        | E::IntegerOutOfBounds
        | E::InvalidIntegerDigit { .. }
        | E::InvalidValueForType { .. }
        | E::ExpectedDifferentLength { .. } => len = render::span_len(work, at),
        _ => {}
    }
    ScenarioError::Syntax {
        path: path.to_path_buf(),
        line,
        col,
        message,
        source_line: text.lines().nth(line - 1).unwrap_or("").to_string(),
        field: Some(field),
        len,
    }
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
            (None, Some(text)) => {
                p.position = super::validate::locate(text, &p.path);
                let last = p.path.rsplit('.').next().unwrap_or("");
                let last = last.split('[').next().unwrap_or(last);
                let written = p.position.is_some_and(|(l, c)| {
                    text[render::offset_of(text, l, c)..].starts_with(last) || p.path.ends_with(']')
                });
                if p.position.is_some() && !written {
                    p.message = format!(
                        "{} ({last} is not written here: its default is used)",
                        p.message
                    );
                }
            }
            (None, None) => {}
        }
    }
    // In file order; those not written in the file (defaults, --set) last.
    problems.sort_by_key(|p| p.position.unwrap_or((usize::MAX, usize::MAX)));
    Err(ScenarioError::Invalid {
        path: path.to_path_buf(),
        problems,
        text: text.map(str::to_string),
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
/// Problems of syntax, names and types are reported together with the range problems of the
/// rest of the file.
pub fn parse_with_sets(
    text: &str,
    path: &Path,
    sets: &[String],
) -> Result<Scenario, ScenarioError> {
    let (parsed, mut errors) = parse_recovering(text, path);
    let Some(s) = parsed else {
        return Err(ScenarioError::several(errors));
    };
    let s = super::set::override_fields(s, sets)?;
    match check(s, Some(text), path, sets) {
        Ok(s) if errors.is_empty() => Ok(s),
        Ok(_) => Err(ScenarioError::several(errors)),
        Err(e) => {
            errors.push(e);
            Err(ScenarioError::several(errors))
        }
    }
}
