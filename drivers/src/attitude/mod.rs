//! Compass record decoders (Leica DMC, Honeywell HMR3000) and pass-through re-assembly.
//!
//! Reference: the project's `attitude.md`, whose sections the comments cite. The pipeline per source port
//! is chunk re-assembly (`reassembly`) → record framing (`framer`) → decoding (`decoder` trait: `dmc`,
//! `dmc_table`, `hmr3000`) → time assignment (`timing`); [`port::CompassPort`] and [`ports::CompassPorts`]
//! put them together for a caller that has decoded PASS* or OEM3 COMnB logs. The angle formulas (`tilt`,
//! `circular`, `angles`, `rotation`, `propagation`) are pure functions, degrees at the interface.

pub mod angles;
pub mod circular;
pub mod config;
pub mod counters;
pub mod decoder;
pub mod dmc;
pub mod dmc_command;
pub mod dmc_encode;
pub mod dmc_table;
pub mod dmc_table_encode;
pub mod framer;
mod hex;
pub mod hmr3000;
pub mod hmr_command;
pub mod line;
pub mod measurement;
pub mod port;
pub mod ports;
pub mod propagation;
pub mod reassembly;
pub mod record;
pub mod rotation;
pub mod send;
pub mod sources;
pub mod tilt;
pub mod timing;
