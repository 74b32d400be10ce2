//! The NovAtel typed logs' and commands' test binary (novatel.md §2, §5, §6): decoders and
//! encoders on the published vectors and the shared captures, decode errors, name tables and
//! encode → decode properties.

#[path = "../codec_support/mod.rs"]
mod codec_support;

mod captures;
mod commands;
mod errors;
mod ins;
mod names;
mod props;
mod vectors;
