//! The simulator and replay test binary: the simulator is deterministic, `replay` gives back what
//! `simulate` recorded, and the MCAP schemas equal their reviewed copies.

#[path = "../support/mod.rs"]
mod support;

mod ins_mcap;
mod roundtrip;
mod schemas;
mod sim_determinism;
