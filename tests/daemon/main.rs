//! The recording daemon's test binary: the real binary as the fake receiver and as the daemon on real
//! pseudo-terminals (tests/support/daemon.rs), through disconnects, a full disk, SIGKILL, systemd
//! notification and set-up errors, and the MiLLennium (OEM3) backpack end to end.

#[path = "../support/mod.rs"]
mod support;

mod disconnect;
mod disk_full;
mod fake_receiver;
mod kill9;
mod notify;
mod oem3_backpack;
mod setup_errors;
mod survey;
