//! One module per subcommand; `main.rs` only parses arguments and dispatches here.

pub mod adjust;
pub mod bal;
pub mod calibrate;
pub mod decode;
pub mod demo;
pub mod export;
pub mod log;
pub(crate) mod overwrite;
pub mod pick;
pub mod plan;
pub mod postprocess;
pub mod recover;
pub mod replay;
pub mod simulate;
pub mod status;
