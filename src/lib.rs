//! # cbf-stack
//!
//! Multi-task robot control with control barrier functions and time-varying priorities, after
//! Notomista, Mayya, Selvaggio, Santos and Secchi, *A Set-Theoretic Approach to Multi-Task Execution
//! and Prioritization*, ICRA 2020.
//!
//! This facade re-exports the workspace's crates so that one dependency gives the whole stack;
//! each crate can equally be used on its own:
//!
//! * [`qp_backends`]: dense convex QPs, the [`qp_backends::QpSolver`] trait, a hand-written dual
//!   active-set backend (feature `active-set`, default) and Clarabel (feature `clarabel`);
//! * [`priority`]: stacks, prioritization matrices `K`, schedules `K(t)`, `rho(t)` with
//!   continuous transitions;
//! * [`robot_kin`]: URDF serial chains, forward kinematics, geometric Jacobians, cameras;
//! * [`cbf_core`]: tasks as control barrier functions and the controller that solves one
//!   QP per step (the paper's eq. 10 and 12);
//! * [`sim`]: closed-loop simulation, scenarios, traces, plots, and the `cbf` program.

pub use cbf_core;
pub use priority;
pub use qp_backends;
pub use robot_kin;
pub use sim;
