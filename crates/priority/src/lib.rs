//! Prioritization of soft tasks through linear constraints `K(t) delta <= 0` on their slacks
//! (Notomista et al., ICRA 2020, Section III-C to III-E; corrected math in MATH.md sections 4-6).
//!
//! The controller solves one QP per step (paper eq. (10), (12), (13)):
//!
//! ```text
//! minimize |u|^2 + l |delta|^2   s.t.   a_m . u + delta_m >= rho_m(t) b_m  (soft tasks),
//!                                       a_s . u >= b_s                     (safety tasks),
//!                                       K(t) delta <= 0                    (priorities)
//! ```
//!
//! This crate supplies `K(t)` and `rho(t)` through the [`Prioritization`] trait; it knows nothing
//! of robots or solvers. Time is in seconds; `K` is dimensionless (scaling a row by a positive
//! number does not change its constraint); `rho` is in `[0, 1]`.
//!
//! # Stacks and `K`
//!
//! A [`Stack`] is an ordered list of levels (level 0 highest), each a set of soft-task indices
//! ([`TaskSet`] gives them names). "`T_i` above `T_j`" is the row `delta_i - delta_j / kappa <= 0`,
//! `kappa > 1`: the higher task is relaxed at most `1/kappa` as much. Tasks on one level get no row.
//! [`Stack::chain_matrix`] builds the paper's rows between consecutive levels (the paper's
//! example `T_1 > T_3 > T_2` gives `[1, 0, -1/kappa; 0, -1/kappa, 1]`).
//!
//! `K` is *well-formed* when some `d > 0` has `K d <= 0`; then `delta = c d` for large `c` meets
//! any lower bounds, so the QP is feasible for any task data. [`check_well_formed`] decides it
//! with a small LP and returns a certificate `d`. [`FixedPriority`] is a constant, checked `K`.
//!
//! # Schedules: the pairwise, phase-based `K(t)` (Prop. 6)
//!
//! A [`Schedule`] gives `K(t)` one row per pair of tasks `(i, j)`, `i < j`, so the number of rows
//! `n (n - 1) / 2` never changes. Each pair has a phase `p` in `[-1, 1]`; its row is the point of
//! the *turning path* `V- -> V0 -> V+`, `V+ = [1, -1/kappa]` (p = 1: i above j), `V0 = [-1, -1]`
//! (p = 0: no relation, binds nothing because the optimal `delta` is `>= 0`), `V- = [-1/kappa, 1]`
//! (p = -1: j above i), straight between them. For `|p| <= 1/2` the row binds nothing; for
//! `1/2 < p <= 1` it reads `delta_i <= c delta_j` with `c >= 1/kappa`, never stronger than the
//! stack's relation. At rest the rows are those of the stack (equivalent to the chain matrix: the
//! rows between non-adjacent levels are implied).
//!
//! ## Events and their semantics
//!
//! An [`Event`] changes the stack (insert, remove, swap, move, replace) at a time `t_e` with a
//! transition time `tau` and a [`Profile`]. Events at one instant are composed, in list order,
//! into one transition; they must concern disjoint tasks (a replacement must be alone) and agree on
//! `tau` and profile, else the schedule is ambiguous and [`Schedule::new`] fails naming both.
//!
//! A transition *starts from the current state*, whatever it is (possibly half-way through an
//! earlier transition, which it supersedes), and goes to the resting state of the new stack:
//!
//! * `rho_m` ramps from its current value to 1 (task in the new stack) or 0 (not in it) over
//!   `tau`, for every method;
//! * [`TransitionMethod::Rotate`] moves the phases in two stages, *break before make*:
//!   1. **release**: every pair whose relation must end or change sign moves to `p = 0`;
//!   2. **engage**: every pair not yet at its target moves to it (from 0, or from a value of the
//!      target's sign).
//!
//!   All moving pairs of a stage move in step with the profile; each stage takes `tau / 2` when
//!   both are needed, `tau` when only one is. A swap is thus a turn of its pairs through `[-1, -1]`;
//!   an insertion turns the new task's pairs from `[-1, -1]` into place while its `rho` ramps up.
//! * [`TransitionMethod::Linear`] blends entrywise from the current `K` to the new stack's `K`
//!   over `tau` (for a swap it passes, half-way, through `delta_i + delta_j <= 0`: not well-formed);
//! * [`TransitionMethod::Jump`] switches `K` to the new stack's at `t_e`.
//!
//! ## Priorities changed at run time
//!
//! A [`LiveSchedule`] takes the same events one at a time while a controller reads it
//! ([`LiveSchedule::push`]), for priorities decided by an operator, a planner or a state machine.
//! The semantics are those above: each pushed event starts its transition from the state at its
//! time, whatever is under way. An event may not start before the latest time read or the latest
//! event pushed (a typed error); events at one instant compose. Reading stays allocation-free and
//! the segments that ended are dropped at each push, so memory stays bounded over any run. Fed a
//! [`Schedule`]'s events in time order, it reads the same bits.
//!
//! ## Why `Rotate` is well-formed at every instant
//!
//! Call a phase vector *consistent with* a stack `S` when every pair with `|p| > 1/2` (the only
//! ones that bind) has the sign of a strict relation of `S`. Then `d_i = kappa^level_S(i)` (1 for
//! tasks not in `S`) satisfies every row, since each binding row is at most as strong as
//! `delta_i <= delta_j / kappa`. Initially the phases are those of the initial stack. During a
//! release stage, pairs only move toward 0: the relations that bind are a subset, weakened, of
//! those of the stack the state was consistent with. After it, every non-zero phase has the sign
//! of the new stack's relation, and the engage stage only moves phases toward that stack's targets
//! on their own side: the state is consistent with the new stack. An event arriving at any moment
//! finds a state consistent with some stack, so by induction no cycle can ever form. The property
//! tests check this with an independent judge at dense times and at every breakpoint `+- eps`.
//!
//! ## Evaluation
//!
//! [`Prioritization::k_at`] and [`Prioritization::rho_at`] are pure functions of `t`: a binary
//! search over precomputed segments and a few multiply-adds, no allocation. Row `r` of `K`
//! relates the pair [`Schedule::pairs`]`()[r]` and has zeros elsewhere. Before the first event
//! (including any `t < 0`) the initial stack holds; a NaN `t` reads as "before everything", so no
//! NaN ever comes out. [`Schedule::breakpoints`] lists every segment start, so tests can probe
//! both sides of each.
//!
//! ## Smoothness
//!
//! Every entry of `K` is affine in the phase with slope at most 2 and each stage moves a phase by
//! at most 1, so `|dK/dt| <= 4 sigma'_max / tau` entrywise for `Rotate` (`2 sigma'_max / tau` for
//! `Linear`; `|d rho / dt| <= sigma'_max / tau`), with `sigma'_max` from [`Profile::max_slope`]:
//! `K` is Lipschitz with [`Profile::Linear`], C^1 with [`Profile::Smoothstep`], C^2 with
//! [`Profile::Quintic`] (until an event interrupts a transition: then it stays Lipschitz).
//! A `tau` of 0 is an instant switch.
//!
//! # Insertion forms (Prop. 7, Remark 8; MATH.md section 6)
//!
//! [`InsertionForm`] tells the controller how a row uses `rho`; the schedule supplies the same
//! `rho(t)` for both. Before an insertion the new task's pairs sit at `p = 0` (non-binding) and its
//! `rho` is 0, so with [`InsertionForm::Inert`] the task has no effect at all; with
//! [`InsertionForm::Paper`] its row still resists any decrease of `h` at the price of slack.
//!
//! ```
//! use priority::{Event, InsertionForm, Prioritization, Profile, Schedule, ScheduleSpec, Slot,
//!                TaskSet, TransitionMethod};
//! // The paper's experiment (Section IV): T_v from the start, T_p inserted at 10 s at the lowest
//! // level, the two swapped at 20 s; one-second transitions.
//! let spec = ScheduleSpec {
//!     tasks: TaskSet::new(["visual", "position"])?,
//!     initial: vec![vec!["visual".into()]],
//!     events: vec![
//!         Event::insert(10.0, 1.0, Profile::Smoothstep, "position", Slot::Bottom),
//!         Event::swap(20.0, 1.0, Profile::Smoothstep, "visual", "position"),
//!     ],
//!     kappa: 10.0,
//!     method: TransitionMethod::Rotate,
//!     insertion_form: InsertionForm::Inert,
//! };
//! let schedule = Schedule::new(&spec)?;
//! let (mut k, mut rho) = ([0.0; 2], [0.0; 2]);
//! schedule.k_at(15.0, &mut k);
//! schedule.rho_at(15.0, &mut rho);
//! assert_eq!(k, [1.0, -0.1]); // visual above position
//! assert_eq!(rho, [1.0, 1.0]);
//! schedule.k_at(25.0, &mut k);
//! assert_eq!(k, [-0.1, 1.0]); // position above visual
//! assert_eq!(schedule.breakpoints(), &[10.0, 11.0, 20.0, 20.5, 21.0]);
//! # Ok::<(), priority::PriorityError>(())
//! ```

mod error;
mod event;
mod fixed;
mod kappa;
mod live;
mod names;
mod pairs;
mod plan;
mod profile;
mod redundant;
mod schedule;
mod stack;
mod timeline;
mod well_formed;

pub use error::{EventKind, Origin, PriorityError};
pub use event::{Change, Event};
pub use fixed::FixedPriority;
pub use kappa::MAX_CHAIN_RATIO;
pub use live::LiveSchedule;
pub use names::UnknownName;
pub use profile::Profile;
pub use redundant::RedundantRows;
pub use schedule::{Schedule, ScheduleSpec};
pub use stack::{Slot, Stack, TaskSet};
pub use well_formed::check_well_formed;

use std::ops::Range;

/// How a task's CBF row uses its insertion gain `rho(t)` (MATH.md section 6; paper Prop. 7).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum InsertionForm {
    /// The paper's form: `a . u + delta >= rho * b`. At `rho = 0` the row still resists any
    /// decrease of `h` (it costs slack), so it is *not* inert before insertion.
    Paper,
    /// No effect at all before insertion, still continuous: `rho * (a . u) + delta >= rho * b`,
    /// which reads `delta >= 0` at `rho = 0`.
    #[default]
    Inert,
}

/// How a priority change moves `K` (MATH.md section 5).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum TransitionMethod {
    /// `K` changes at once: the discontinuous baseline.
    Jump,
    /// The naive blend `(1 - s) K_before + s K_after`.
    Linear,
    /// Each pairwise row turns through the directions where it binds nothing (well-formed at every t).
    #[default]
    Rotate,
}

/// The prioritization the controller reads: `K(t)` and `rho(t)` as pure functions of t, at every
/// step or, where [`Prioritization::steady_span`] says they hold still, once per span.
///
/// Tasks are the controller's *soft* tasks, named by [`Prioritization::tasks`] and indexed
/// `0..n_tasks()` in that order; `K` has a constant number of rows `n_rows()` and is written
/// row-major (`n_rows x n_tasks`) as the constraint `K delta <= 0`. A controller binds each of
/// its soft tasks to the column of the same name (never by position). Implementations must not
/// allocate in `k_at` / `rho_at`.
pub trait Prioritization {
    /// The soft tasks by name, in column order.
    fn tasks(&self) -> &TaskSet;
    /// Number of soft tasks (columns of `K`).
    fn n_tasks(&self) -> usize {
        self.tasks().len()
    }
    /// Number of rows of `K` (constant over time).
    fn n_rows(&self) -> usize;
    /// Writes `K(t)` row-major into `k` (length `n_rows * n_tasks`).
    fn k_at(&self, t: f64, k: &mut [f64]);
    /// Writes `rho_m(t)` in `[0, 1]` for every task into `rho` (length `n_tasks`).
    fn rho_at(&self, t: f64, rho: &mut [f64]);
    /// How rows use `rho`.
    fn insertion_form(&self) -> InsertionForm;
    /// For a finite `t`: an interval `[start, end)` that contains `t` and over which `K` and
    /// `rho` are, bit for bit, what [`Prioritization::k_at`] and [`Prioritization::rho_at`]
    /// write at `t`: a controller that read them at `t` may skip reading them again while its
    /// steps' times stay in it (a [`crate::Schedule`] between two transitions, a
    /// [`crate::FixedPriority`] for all time). The default, `None`, promises nothing and is
    /// always correct. Nothing is promised for a NaN or infinite `t`.
    fn steady_span(&self, t: f64) -> Option<Range<f64>> {
        let _ = t;
        None
    }
}
