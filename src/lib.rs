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
//!   [`qp_backends::DefaultSolver`] is the active-set solver when it is compiled in, else
//!   Clarabel's;
//! * [`priority`]: stacks, prioritization matrices `K`, schedules `K(t)`, `rho(t)` with
//!   continuous transitions;
//! * [`robot_kin`]: URDF serial chains, forward kinematics, geometric Jacobians, cameras;
//! * [`cbf_core`]: tasks as control barrier functions and the controller that solves one
//!   QP per step (the paper's eq. 10 and 12);
//! * `sim` (feature `sim`, default): closed-loop simulation, scenarios, traces, plots, and the
//!   library of the `cbf` program.
//!
//! # Features
//!
//! * `active-set` (default) and `clarabel` pick the QP backends compiled in, for the whole
//!   stack: with only `clarabel`, no active-set code (and no faer) is built, `sim` included, and
//!   Clarabel is the default backend; with only `active-set`, Clarabel is not built.
//! * `sim` (default) adds the simulation crate, and with it clap, plotters, indicatif and toml.
//!   Without it (`default-features = false, features = ["active-set"]`) the facade is the
//!   control stack alone: `qp_backends`, `priority`, `robot_kin` and `cbf_core`.

pub use cbf_core;
pub use priority;
pub use qp_backends;
pub use robot_kin;
#[cfg(feature = "sim")]
pub use sim;
