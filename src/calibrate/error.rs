//! Errors of the calibrations. Every message names the input (file, line or field, period, exposure)
//! and what was expected, so the CLI can print it as is.

/// Why a calibration cannot be computed or its input cannot be read.
#[derive(Debug, thiserror::Error)]
pub enum CalibrateError {
    /// A malformed line or field of an input file.
    #[error("{path}:{line}: {message}")]
    AtLine {
        path: String,
        line: usize,
        message: String,
    },
    /// A problem with a whole file (or a value without a line, e.g. an MCAP message).
    #[error("{path}: {message}")]
    InFile { path: String, message: String },
    #[error("{path}: cannot read")]
    Read {
        path: String,
        #[source]
        source: std::io::Error,
    },
    #[error("{path}: cannot write")]
    Write {
        path: String,
        #[source]
        source: std::io::Error,
    },
    /// The data do not support the calibration (missing positions, no convergence, too few exposures).
    #[error("{0}")]
    Data(String),
}

impl CalibrateError {
    pub(crate) fn at_line(path: &std::path::Path, line: usize, message: impl Into<String>) -> Self {
        CalibrateError::AtLine {
            path: path.display().to_string(),
            line,
            message: message.into(),
        }
    }

    pub(crate) fn in_file(path: &std::path::Path, message: impl Into<String>) -> Self {
        CalibrateError::InFile {
            path: path.display().to_string(),
            message: message.into(),
        }
    }

    pub(crate) fn read(path: &std::path::Path, source: std::io::Error) -> Self {
        CalibrateError::Read {
            path: path.display().to_string(),
            source,
        }
    }

    pub(crate) fn write(path: &std::path::Path, source: std::io::Error) -> Self {
        CalibrateError::Write {
            path: path.display().to_string(),
            source,
        }
    }
}

/// A session that cannot be read is bad calibration data; its message names the file.
impl From<crate::record::session::SessionError> for CalibrateError {
    fn from(e: crate::record::session::SessionError) -> Self {
        CalibrateError::Data(e.to_string())
    }
}

pub(crate) type Result<T> = std::result::Result<T, CalibrateError>;
