//! The bundle adjustment engine (bundle.md): parameters, camera model, rotations, observation kinds,
//! solver (LM/Gauss–Newton, Schur complement, Cholesky), datum, initial values, statistics, BAL.
//! Pure numerics: values in, values out; file formats are parsed at the edge.

// The numeric kernels index several arrays with one subscript, as the formulas they implement do.
#![allow(clippy::needless_range_loop)]

pub mod adjust;
pub mod bal;
pub mod camera;
pub(crate) mod cascade;
pub mod datum;
pub mod frames;
pub mod initial;
pub mod observations;
pub mod params;
pub mod problem;
pub mod rotation;
pub mod solver;
pub mod stats;
