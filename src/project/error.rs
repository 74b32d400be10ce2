//! The error of reading a project's files: the file, and what is wrong with it.

use std::path::{Path, PathBuf};

/// A bad input: the file and what is wrong with it.
#[derive(Debug, thiserror::Error)]
pub enum LoadError {
    // The I/O error is part of the message and not a `source`, so that `{:#}` at the CLI does not
    // print it twice ("(os error 2): No such file or directory (os error 2)").
    #[error("{path}: {error}")]
    Io {
        path: PathBuf,
        error: std::io::Error,
    },
    #[error("{path}: {message}")]
    Invalid { path: PathBuf, message: String },
}

pub(crate) fn invalid(path: &Path, message: impl std::fmt::Display) -> LoadError {
    LoadError::Invalid {
        path: path.to_path_buf(),
        message: message.to_string(),
    }
}
