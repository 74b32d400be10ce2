//! Post-processing: recorded session → exterior-orientation observations (postprocess.md).
//!
//! The chain of the thesis' section 5.4 (Ellum 2001): the "NovAtel Log Extractor" (the session reader,
//! `record::session`), the
//! "Photogrammetric Mark Interpolator" (5.3.3, [`interpolate`]) and the compass averaging of 6.2.2
//! ([`attitude`]). File formats are parsed at the edge ([`trajectory`], [`images`],
//! [`project`]); the numerics ([`interpolate`], [`attitude`], [`orientation`], [`matching`]) take values
//! and return values. [`pipeline`] ties them together for `packmap postprocess`, one
//! [`photo_row`] per photo.

pub mod attitude;
pub mod chain;
pub mod error;
pub mod export;
pub mod exposure_time;
pub mod exposures;
pub mod images;
pub mod interpolate;
pub mod leap;
pub mod matching;
pub mod orientation;
pub mod photo_row;
pub mod pipeline;
pub mod project;
pub mod report;
pub mod trajectory;

pub use error::PostError;
