//! Solver core shared by the photogrammetric adjustment and BAL mode (bundle.md §5).

pub mod cholesky;
pub mod gauge;
pub mod lm;
pub mod normals;
pub(crate) mod plan;
pub(crate) mod q22;
pub(crate) mod selinv;
pub mod sparse;
pub mod termination;
