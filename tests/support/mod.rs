//! The one support module of the integration tests (each test binary declares `mod support;`, the
//! merged ones in `tests/AREA/main.rs` with `#[path = "../support/mod.rs"]`): the one runner of the
//! `packmap` binary ([`cli`]), temporary directories, the shared data folder and external tools
//! ([`external`]), the daemon and fake-receiver harness ([`daemon`]), the point picker's fixtures and
//! HTTP client ([`pick`]), the synthetic bundle networks ([`bundle_sim`]) and large simulated
//! projects on disk ([`facade_project`]), the simulated GNSS session solved by RTKLIB ([`gnss`]).

#![allow(dead_code)] // each test binary uses a different subset

pub mod building;
pub mod bundle_sim;
pub mod cli;
pub mod daemon;
pub mod external;
pub mod facade_project;
pub mod gnss;
pub mod pick;
