//! The error type of the report module.

use std::path::PathBuf;

/// Everything that can go wrong while building a report.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    /// Input files are missing from the run or batch directory.
    #[error("{}: missing {what}", dir.display())]
    Missing {
        /// The directory that was read.
        dir: PathBuf,
        /// The missing file(s) and what produces them.
        what: String,
    },
    /// An input file exists but could not be parsed.
    #[error("{}{}: {message}", file.display(), line.map(|l| format!(":{l}")).unwrap_or_default())]
    Parse {
        /// The file that failed to parse.
        file: PathBuf,
        /// The 1-based line of the problem, where known.
        line: Option<usize>,
        /// What was wrong.
        message: String,
    },
    /// Reading or writing a file failed.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file or directory involved.
        path: PathBuf,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
    /// Drawing or encoding a figure failed.
    #[error("rendering {figure}: {message}")]
    Render {
        /// The figure being drawn.
        figure: String,
        /// What went wrong.
        message: String,
    },
}

impl ReportError {
    /// Wraps an I/O error with the path it concerns.
    pub(crate) fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Self::Io {
            path: path.into(),
            source,
        }
    }

    /// A rendering failure of `figure`.
    pub(crate) fn render(figure: &str, message: impl std::fmt::Display) -> Self {
        Self::Render {
            figure: figure.to_string(),
            message: message.to_string(),
        }
    }
}

/// Converts plotters (or encoder) errors into a plain message so drawing code can use `?`.
pub(crate) trait OrRender<T> {
    /// Maps the error into a `String`.
    fn rd(self) -> Result<T, String>;
}

impl<T, E: std::fmt::Debug> OrRender<T> for Result<T, E> {
    fn rd(self) -> Result<T, String> {
        self.map_err(|e| format!("{e:?}"))
    }
}
