#![doc = include_str!("../README.md")]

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

/// How a task's CBF row uses its insertion gain `rho(t)` (docs/method.md#inserting-and-removing-a-task; paper Prop. 7).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Deserialize),
    serde(rename_all = "snake_case")
)]
pub enum InsertionForm {
    /// The paper's form: `a . u + delta >= rho * b`. At `rho = 0` the row still resists any
    /// decrease of `h` (it costs slack), so it is *not* inert before insertion.
    Paper,
    /// No effect at all before insertion, still continuous: `rho * (a . u) + delta >= rho * b`,
    /// which reads `delta >= 0` at `rho = 0`.
    #[default]
    Inert,
}

/// How a priority change moves `K` (docs/method.md#time-varying-priorities).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Deserialize),
    serde(rename_all = "snake_case")
)]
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
