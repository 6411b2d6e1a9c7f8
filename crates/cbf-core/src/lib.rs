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
//! # Conflicts and chattering
//!
//! Two soft tasks whose rows' `u`-parts turn nearly antiparallel, `a_2 = -c a_1 + e` with `|e|`
//! small, can both be met only through the small part `e` of `u` off their common direction:
//! `|u| ~ (b_2 + c b_1) / |e|`. With a dear slack the QP pays that rather than relax, so `u*(x)`
//! is continuous but nearly discontinuous where the rows align, and a sampled loop slides along
//! that surface with the command flipping sign every step. Conflicting tracking tasks that come
//! to rest end exactly there (at rest their rows balance). It is the algorithmic singularity of
//! task-priority control (Nakamura and Hanafusa 1986; Chiaverini 1997), with `1 / l` in the part
//! of the damping factor of damped least squares. The rows of `K` make it worse than `l` alone
//! suggests: relaxing a task by `delta` forces the tasks below it to relax by `kappa delta`, so
//! the slack of a task high in the stack effectively costs `l (1 + kappa^2)`.
//!
//! The cure, on by default ([`ConflictDamping::recommended`], set with
//! [`ControllerBuilder::conflict_damping`]), is a variable damping that acts only near a
//! conflict and only on the lower task of it, as Chiaverini's singularity-robust task priority
//! damps the secondary task only. For each soft task, the conflict measure `c_i` is how nearly
//! the rows of the tasks not below it (above it, on its level, or half-way through a swap with
//! it, as `K` says) can cancel its row: `1 - d^2`, with `d` the distance from its unit `u`-part,
//! negated, to the cone of theirs (for two rows, `cos^2` of their angle if they are
//! antiparallel, 0 if not; three rows at 120 degrees, no pair of which is antiparallel, measure
//! ~1), weighted by the insertion gains `rho`. Its slack weight becomes `l f_i`, `f_i` following
//! `f(1 - c_i)`, `f(s) = floor^(1 - s / onset)` below `onset`, with `ln f_i` moving at most
//! `rate` per second. The slack variables of the QP are `sigma_i = sqrt(f_i) delta_i` and `K`
//! acts on them (`K sigma <= 0`): the same matrix, so the same well-formedness, and the task
//! above a conflict keeps both its weight and its accuracy. `f_i` is continuous and Lipschitz
//! in time, the safety rows stay hard and `K` is untouched, so feasibility and continuity under
//! a rotating `K` are kept. [`TaskReport::conflict`] and [`TaskReport::slack_weight`] give each
//! step's conflict and weight ([`Controller::measure_conflicts`] with the rule off);
//! [`ChatterDetector`] counts the sign reversals of a command's changes.
//!
//! Measured on the paper's Panda scenario (`l = 1000`, `kappa = 30`, `rotate`, Euler at 1 kHz)
//! with a joint posture task and 200 seeded random 6 s schedules of 4 to 7 overlapping insert,
//! remove and swap events (the `sim` crate's `chatter` test, `cargo test --release -p sim --test
//! chatter -- --ignored --nocapture`; a run chatters when a joint reverses its change by more
//! than 0.01 rad/s per step at least 10 times; "top `|h|`" is the highest task's `|h|` at the
//! end of each run; the paper run's Panda column is its largest `|du/dt|` or `|d2u/dt2|` over
//! the Panda's limit):
//!
//! | slack weight                         | chatter   | largest `\|u\|`, rad/s | top `\|h\|` median | bottom `\|h\|` median | paper `\|h_v(19.9 s)\|`, `\|h_p(29.9 s)\|` | paper lower `\|h_p(19.9 s)\|` | paper, of Panda limits |
//! |--------------------------------------|-----------|--------------------------|----------------------|-------------------------|------------------------------------------------|--------------------------------|------------------------|
//! | `l = 1000`, no rule (the paper)      | 126 / 200 | 92                       | 1.7e-2               | 0.30                    | 1.6e-4, 7.2e-4                                 | 4.7e-3                         | 0.34                   |
//! | `l = 100`, no rule                   | 68        | 50                       | 2.2e-2               | 0.32                    | 5.6e-4, 7.4e-4                                 | 1.7e-2                         | 0.17                   |
//! | `l = 1`, no rule                     | 10        | 5.9                      | 1.8e-2               | 0.32                    | 4.8e-3, 5.7e-3                                 | 0.14                           | 0.58                   |
//! | floor 1e-2, onset 1, rate 50         | 10        | 4.2                      | 5.2e-3               | 0.34                    | 1.8e-4, 2.3e-4                                 | 3.0e-2                         | 0.33                   |
//! | floor 1e-3, onset 1, rate 50         | 1         | 1.7                      | 4.0e-3               | 0.35                    | 1.7e-4, 1.7e-4                                 | 6.4e-2                         | 0.38                   |
//! | floor 1e-6, onset 1, rate 50         | 0         | 0.80                     | 4.1e-3               | 0.38                    | 8.1e-5, 1.4e-4                                 | 0.12                           | 0.78                   |
//! | floor 1e-4, onset 0.5, rate 50       | 8         | 9.3                      | 3.7e-3               | 0.36                    | 1.7e-4, 1.3e-4                                 | 4.4e-2                         | 0.40                   |
//! | floor 1e-4, onset 1, rate unlimited  | 0         | 1.25                     | 3.9e-3               | 0.35                    | 1.3e-4, 1.6e-4                                 | 9.2e-2                         | 0.87                   |
//! | floor 1e-4, onset 1, rate 10         | 5         | 13                       | 4.0e-3               | 0.35                    | 1.3e-4, 1.6e-4                                 | 9.2e-2                         | 0.33                   |
//! | **floor 1e-4, onset 1, rate 50 (default)** | 0   | 1.25                     | 3.9e-3               | 0.34                    | 1.3e-4, 1.6e-4                                 | 9.2e-2                         | 0.51                   |
//!
//! Over 1,000 schedules the default leaves 0 chattering and 0 over the Panda's velocity limits
//! (largest `|u|` 1.43 rad/s). The floor is that of a task with nothing below it: a task's slack
//! is made dearer by the tasks below it (relaxing it by `sigma` forces them to relax by `kappa
//! sigma`, so its cost is `l A_i sigma^2` with `A_i = 1 + sum_j kappa_ij^2 A_j`, read from the
//! rows of `K`), and its floor is `floor / A_i`. Without that division a floor of 1e-6 was
//! needed for 0 chattering runs, and the lower tasks lost more.
//!
//! What the rule costs: the lower task of a conflict ends farther from its set. At rest in a
//! conflict the slacks keep the ratio `kappa` in `sigma`, so `delta_low / delta_high` grows to
//! `kappa / sqrt(f_low)`: the order becomes stricter while the conflict lasts, and the lower
//! task gives up even the part of its motion that the higher one would leave free. In the paper
//! run the position task, below the visual one from 10 to 20 s, ends that stage at `h_p =
//! -9.2e-2` (30 cm short) instead of `-4.7e-3` (7 cm); after the swap the visual task, below,
//! ends at `h = -0.23` instead of `-2.1e-2`. Over the random schedules the bottom task's median
//! `|h|` goes from 0.30 to 0.34, the top task's from 1.7e-2 to 3.9e-3. The first version of the
//! rule lowered every slack weight by one common factor: 0 of 200 chattered, but the higher
//! task of a conflict lost its accuracy (`|h_p(29.9 s)| = 2.9e-3`). A rule that would damp only
//! the conflicting direction of the lower task (as damped least squares does on a projected
//! Jacobian) is not in the slack formulation; `conflict_damping = "off"` gives the paper's QP.
//!
//! In terms of the paper, the rule replaces `K(t)` by `K(t) D(t)`, `D = diag(sqrt(f_i))`:
//! positive diagonal, so as well-formed as `K` at every instant and Lipschitz in `t`, and
//! Proposition 6 applies to it as it stands.
//!
//! # A strict hierarchy, for comparison
//!
//! [`HqpController`] runs the same tasks, rows, slack weight and backend as a strict hierarchy
//! of QPs (one QP per priority level, the levels above kept at their optimum, safety rows hard
//! at every level), the method the field uses; its priority changes switch at once
//! ([`HqpController::set_levels`]). On the paper's scenario and 1,000 variants of it, the
//! hierarchy's command jumps by 390 to 850 rad/s^2 at the switches where the slack controller
//! with `rotate` stays within 7 rad/s^2, at 1.2 times the step cost (the `sim` crate's `cbf
//! compare`, `docs/comparison.md` in the repository).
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
mod chatter;
mod class_k;
mod conflict;
mod controller;
mod error;
mod hqp;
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
pub use chatter::{ChatterDetector, ChatterError};
pub use class_k::{ClassK, CustomClassK};
pub use conflict::{Conflict, ConflictDamping};
pub use controller::{Controller, ControllerBuilder};
pub use error::{ConfigError, EvalError, SetTargetError, StepError, TargetError};
pub use hqp::HqpController;
pub use joint_limits::JointLimits;
pub use output::{AffineOutput, Output, StateSelection};
pub use report::{FallbackReason, StepInfo, StepOutcome, TaskReport};
pub use system::{ControlAffine, Structure, VelocityResolved};
pub use task::{Criticality, Task, TaskRowsMut};
