//! The NovAtel framer's test binary (novatel.md §1.11, §5, §7): rules on synthetic streams, the
//! published vectors, properties and every shared capture.

#[path = "../framer_support/mod.rs"]
mod framer_support;

mod captures;
mod props;
mod rules;
mod vectors;
