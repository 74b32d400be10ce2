//! The command line's test binary: malformed inputs refused cleanly, `decode` on the shared
//! captures, every command's help, the generated man pages and completions, the systemd units and the
//! demo end to end.

#[path = "../support/mod.rs"]
mod support;

mod bad_input;
mod decode;
mod demo;
mod generate_docs;
mod help;
mod systemd_units;
