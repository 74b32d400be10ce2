//! The bundle adjustment's test binary: the engine on simulated networks with known truth (datum,
//! statistics, sparse path, DLT start, terrestrial and attitude observations, refusals) and the
//! `adjust` and `bal` commands run as processes. One module per topic; one binary, so `cargo test`
//! links it once.

#[path = "../support/mod.rs"]
mod support;

mod adjust_cli;
mod attitude;
mod cold_building;
mod dlt;
mod inner;
mod refusals;
mod sparse;
mod terrestrial;
