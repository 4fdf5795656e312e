//! Errors of the analysis core. Every error that reaches a user names the file it
//! concerns and says what is wrong with it, in one line.

use std::path::{Path, PathBuf};

/// What is wrong inside a marker file, without the file's name (the caller adds it).
#[derive(Debug, thiserror::Error)]
pub enum ReadError {
    #[error("cannot read: {0}")]
    Io(#[from] std::io::Error),
    #[error("line {line}: {}", one_line(.message))]
    Syntax { line: usize, message: String },
    #[error("truncated: {}", one_line(.0))]
    Truncated(String),
    #[error("{}", one_line(.0))]
    Invalid(String),
    #[error("not a marker file furi knows ({})", one_line(.0))]
    UnknownFormat(String),
}

/// A message quoting bytes of a damaged file on one line: control characters
/// (newlines, carriage returns, escapes) are shown as '?'.
pub fn one_line(text: &str) -> std::borrow::Cow<'_, str> {
    if text.chars().any(char::is_control) {
        text.chars()
            .map(|c| if c.is_control() { '?' } else { c })
            .collect::<String>()
            .into()
    } else {
        text.into()
    }
}

impl ReadError {
    pub fn syntax(line: usize, message: impl Into<String>) -> Self {
        ReadError::Syntax {
            line,
            message: message.into(),
        }
    }

    pub fn invalid(message: impl Into<String>) -> Self {
        ReadError::Invalid(message.into())
    }
}

/// A TOML error in one line, with the line it is on when the parser knows it.
pub fn toml_message(text: &str, e: &toml::de::Error) -> String {
    let message = one_line(e.message().trim()).into_owned();
    match e.span() {
        Some(span) => {
            let before = &text.as_bytes()[..span.start.min(text.len())];
            let line = before.iter().filter(|&&b| b == b'\n').count() + 1;
            format!("line {line}: {message}")
        }
        None => message,
    }
}

/// What makes a recording unusable for the method (missing roles, no waist frame...).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum AnalysisError {
    #[error("marker set: {0}")]
    MarkerSet(String),
    #[error("waist triangle {0}")]
    Waist(String),
    #[error("standing pose: {0}")]
    StandingPose(String),
    #[error("{0}")]
    Invalid(String),
    #[error("cancelled")]
    Cancelled,
}

/// An error with the file it concerns.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    #[error("{}: {source}", path.display())]
    Read { path: PathBuf, source: ReadError },
    #[error("{}: {source}", path.display())]
    Analysis {
        path: PathBuf,
        source: AnalysisError,
    },
    #[error("{}: {message}", path.display())]
    Config { path: PathBuf, message: String },
    #[error("{}: {source}", path.display())]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
}

impl Error {
    pub fn read(path: &Path, source: ReadError) -> Self {
        Error::Read {
            path: path.to_path_buf(),
            source,
        }
    }

    pub fn analysis(path: &Path, source: AnalysisError) -> Self {
        Error::Analysis {
            path: path.to_path_buf(),
            source,
        }
    }

    pub fn config(path: &Path, message: impl Into<String>) -> Self {
        Error::Config {
            path: path.to_path_buf(),
            message: message.into(),
        }
    }

    pub fn io(path: &Path, source: std::io::Error) -> Self {
        Error::Io {
            path: path.to_path_buf(),
            source,
        }
    }

    /// The file the error is about.
    pub fn path(&self) -> &Path {
        match self {
            Error::Read { path, .. }
            | Error::Analysis { path, .. }
            | Error::Config { path, .. }
            | Error::Io { path, .. } => path,
        }
    }
}

pub type Result<T, E = Error> = std::result::Result<T, E>;
