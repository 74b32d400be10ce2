//! packmap: the software of a backpack mobile mapping system.
//!
//! See `README.md` and the design documents in `docs/` (architecture, CLI contract, NovAtel
//! protocol, attitude, recording, post-processing, bundle adjustment, file formats). A comment's
//! `bundle.md §5.6` means section 5.6 of `docs/bundle.md`.

#![warn(unreachable_pub)]

/// The bundle adjustment engine, the crate `packmap-bundle` (`crate::bundle::…` paths stay).
pub use packmap_bundle as bundle;
pub mod calibrate;
pub mod cli;
pub mod config;
pub mod decode;
pub mod demo;
pub mod geodesy;
pub mod imaging;
pub mod input;
pub mod measure;
pub mod pick;
pub mod planning;
pub mod postprocess;
pub mod project;
pub mod record;
pub mod recorder;
pub mod records_from_logs;
pub mod replay;
pub mod report;
pub mod sim;
