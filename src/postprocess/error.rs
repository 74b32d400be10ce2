//! The one error type of post-processing: every message names the input at fault (architecture.md
//! "Errors that help"; postprocess.md §1.4 `file:line[:column]`).

use std::path::Path;

/// What went wrong, and where.
#[derive(Debug, thiserror::Error)]
pub enum PostError {
    /// A malformed line or field of an input file.
    #[error("{path}:{line}: {message}")]
    AtLine {
        path: String,
        line: u64,
        message: String,
    },
    /// A problem with a whole file (or a field that has no line, e.g. an MCAP message).
    #[error("{path}: {message}")]
    InFile { path: String, message: String },
    // The I/O error is part of the message and not a `#[source]`, so that `{:#}` at the CLI does not
    // print it twice.
    #[error("{path}: cannot read: {error}")]
    Read { path: String, error: std::io::Error },
    #[error("{path}: cannot write: {error}")]
    Write { path: String, error: std::io::Error },
    /// Post-processing refuses to produce a value (a gap, extrapolation, a pairing that does not hold);
    /// the message names the photo or mark, its time and the input.
    #[error("{0}")]
    Refused(String),
}

impl PostError {
    pub(crate) fn at_line(path: &Path, line: u64, message: impl Into<String>) -> Self {
        PostError::AtLine {
            path: path.display().to_string(),
            line,
            message: message.into(),
        }
    }

    pub(crate) fn in_file(path: &Path, message: impl Into<String>) -> Self {
        PostError::InFile {
            path: path.display().to_string(),
            message: message.into(),
        }
    }

    pub(crate) fn read(path: &Path, error: std::io::Error) -> Self {
        PostError::Read {
            path: path.display().to_string(),
            error,
        }
    }

    pub(crate) fn write(path: &Path, error: std::io::Error) -> Self {
        PostError::Write {
            path: path.display().to_string(),
            error,
        }
    }
}

impl From<crate::record::session::SessionError> for PostError {
    fn from(e: crate::record::session::SessionError) -> Self {
        use crate::record::session::SessionError;
        match e {
            SessionError::InFile { path, message } => PostError::InFile { path, message },
            SessionError::Read { path, error } => PostError::Read { path, error },
        }
    }
}

pub(crate) type Result<T> = std::result::Result<T, PostError>;
