//! The recording daemon `packmap log` (recording.md §2, §3): the serial port, the receiver set-up
//! handshake, the session files, the MCAP writer thread, status, systemd notify and shutdown.
//!
//! Async only at the edge: tokio owns the port, the timers and the signals (`daemon`, `serial`,
//! `handshake`); the MCAP writer is synchronous on its own thread behind a byte-bounded queue
//! (`queue`, `writer`, `sink`, `segment`).

pub mod daemon;
pub mod flush_policy;
pub mod fsutil;
pub mod handshake;
pub mod link;
pub mod live;
pub mod lock;
pub mod logging;
pub mod notify;
pub mod pipeline;
pub mod procstat;
pub mod queue;
pub mod recover;
pub mod salvage;
pub mod segment;
pub mod serial;
pub mod session;
pub mod session_handle;
pub mod setup_plan;
pub mod status;
pub mod status_file;
pub mod writer;
