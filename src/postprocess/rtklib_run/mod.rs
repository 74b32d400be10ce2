//! `packmap gnss`: RTKLIB's `rnx2rtkp` on a rover, a base and navigation data, with a kinematic
//! configuration written beside the result (docs/postprocess.md §8).

pub(crate) mod config;
pub(crate) mod run;
