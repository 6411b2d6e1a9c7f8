#![doc = include_str!("../README.md")]

mod problem;
mod validate;

#[cfg(feature = "active-set")]
mod active_set;
#[cfg(any(feature = "active-set", feature = "clarabel"))]
mod backend;
#[cfg(feature = "clarabel")]
mod clarabel_backend;

#[cfg(feature = "active-set")]
pub use active_set::{ActiveSetSettings, ActiveSetSolver};
#[cfg(any(feature = "active-set", feature = "clarabel"))]
pub use backend::{available_backends, AnySettings, AnySolver, Backend, DefaultSolver};
#[cfg(feature = "clarabel")]
pub use clarabel_backend::{ClarabelSettings, ClarabelSolver, LOOSE_RHS};
pub use problem::{
    BoundState, QpDims, QpError, QpInfo, QpRef, QpSolution, QpSolver, QpStatus, RowMajor,
};
pub use validate::{check_problem, check_solution, check_symmetric};
