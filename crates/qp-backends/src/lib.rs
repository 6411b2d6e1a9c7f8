//! Dense convex quadratic programs, a solver trait, and interchangeable backends.
//!
//! (Crate documentation to be completed with the backends.)

mod problem;

pub use problem::{BoundState, QpDims, QpError, QpInfo, QpRef, QpSolution, QpSolver, QpStatus, RowMajor, WarmStart};
