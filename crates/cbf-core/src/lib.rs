//! Tasks as control barrier functions, executed together by one QP per control step
//! (Notomista, Mayya, Selvaggio, Santos, Secchi, ICRA 2020; the corrected math is the workspace's
//! `MATH.md`).
//!
//! # The math
//!
//! A control-affine system ([`ControlAffine`]) `x' = f(x) + g(x) u` carries tasks. Task `m` has an
//! output `sigma = k_m(x)` with Jacobian `J_m = dk_m/dx` ([`Output`]) and a CBF `h_m(sigma, t)`
//! ([`Barrier`]; paper Definition 1, eq. 1): the task is satisfied on `C_m = {h_m >= 0}`. With an
//! extended class-K function `gamma` ([`ClassK`]; Definition 3, eq. 6) it adds the row
//!
//! ```text
//! dh/dt + dh/dsigma J (f + g u) + gamma(h) >= -delta_m      i.e.   a_m . u + delta_m >= b_m,
//! a_m = dh/dsigma J g,    b_m = -(dh/dt + dh/dsigma J f + gamma(h))
//! ```
//!
//! A safety-critical task ([`Criticality::Safety`]) has no slack. All tasks go into one QP
//! (eq. 10 / 12), `z = (u, delta)`:
//!
//! ```text
//! minimize |u|_W^2 + l |delta|^2   s.t.  a_m . u + delta_m >= b_m (soft),  a_s . u >= b_s (safety),
//!                                        K(t) delta <= 0 (priorities, T_i above T_j: delta_i - delta_j / kappa <= 0)
//! ```
//!
//! Insertion (Prop. 7, eq. 13) scales a soft row by `rho(t)`: [`priority::InsertionForm::Paper`]
//! `a . u + delta >= rho b`, or [`priority::InsertionForm::Inert`] `rho a . u + delta >= rho b`,
//! which is `delta >= 0` (no effect at all) at `rho = 0`.
//! `K(t)` and `rho(t)` come from any [`priority::Prioritization`]; each soft task is bound to
//! the column of the same name (never by position). At the optimum `delta >= 0` holds without
//! being imposed.
//!
//! # A live loop
//!
//! Between steps a loop may set a tracking task's target ([`Controller::set_target`], with the
//! target's velocity as feed-forward or none) and, with a [`priority::LiveSchedule`], change
//! priorities at times no one knew in advance ([`Controller::push_event`]); neither allocates
//! per step, and `Controller` is `Send` for every shipped system, task and backend, so it can be
//! moved into a real-time thread.
//!
//! Built-in tasks: [`Tracking`] (paper Example 2, `h = -gamma_T |sigma - sigma_d(t)|^2`),
//! [`JointLimits`] (`h_i = gamma_T (q_max_i - q_i)(q_i - q_min_i)`), and keep-inside sets
//! [`BoxSet`] / [`BallSet`] for any output (a field of view, a workspace region), all composed
//! with an [`Output`] through [`CbfTask`]. The `robot` feature adds the robot-kin adapter
//! ([`robot`]): end-effector position and image point features.
//!
//! Units: SI (m, rad, s); `h` carries the task's units, `gamma(h)` those of `h` per second,
//! `u` those of `x` per second for the kinematic system ([`VelocityResolved`], `u = q'` in rad/s).
//!
//! # Example
//!
//! A point on a line (`x' = u`), driven to `x = 1` (soft) while kept in `[-2, 0.5]` (safety):
//! the safety task wins, the tracking task is relaxed.
//!
//! ```
//! use cbf_core::{BoxSet, CbfTask, ClassK, ControllerBuilder, FixedTarget, StateSelection, Tracking, VelocityResolved};
//! use priority::{FixedPriority, InsertionForm, TaskSet};
//!
//! // One soft task, alone on its level: no priority rows.
//! let prio = FixedPriority::new(TaskSet::new(["reach"])?, &[["reach"]], 10.0, InsertionForm::Inert)?;
//! let gamma = ClassK::linear(1.0)?;
//! let reach = CbfTask::soft(StateSelection::new([0]), Tracking::new(1.0, FixedTarget::new([1.0])?)?, gamma.clone());
//! let stay = CbfTask::safety(StateSelection::new([0]), BoxSet::new([-2.0], [0.5], 1.0)?, gamma);
//! let mut ctl = ControllerBuilder::new(VelocityResolved::new(1))
//!     .task("reach", reach)
//!     .task("stay", stay)
//!     .slack_weight(10.0)
//!     .build::<qp_backends::ActiveSetSolver, _>(prio, Default::default())?;
//! let mut x = [0.0];
//! for k in 0..2000 {
//!     let info = ctl.step(&x, k as f64 * 1e-3)?;
//!     assert!(info.is_solved());
//!     x[0] += 1e-3 * ctl.u()[0];
//! }
//! assert!(x[0] < 0.5 && x[0] > 0.3);
//! assert!(ctl.report(0).unwrap().delta > 0.0);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod barrier;
mod cbf_task;
mod class_k;
mod controller;
mod error;
mod joint_limits;
mod output;
mod report;
#[cfg(feature = "robot")]
pub mod robot;
mod system;
mod task;
mod well_formed;

pub use barrier::{BallSet, Barrier, BoxSet, FixedTarget, FnTarget, Target, TargetFn, Tracking};
pub use cbf_task::CbfTask;
pub use class_k::{ClassK, CustomClassK};
pub use controller::{Controller, ControllerBuilder};
pub use error::{ConfigError, EvalError, SetTargetError, StepError, TargetError};
pub use joint_limits::JointLimits;
pub use output::{AffineOutput, Output, StateSelection};
pub use report::{FallbackReason, StepInfo, StepOutcome, TaskReport};
pub use system::{ControlAffine, Structure, VelocityResolved};
pub use task::{Criticality, Task, TaskRowsMut};
