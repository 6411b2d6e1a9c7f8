//! Per-step diagnostics, as data: what the step did and how every task fared.

use std::time::Duration;

use qp_backends::{QpError, QpStatus};

use crate::task::Criticality;

/// Why a step fell back to the system's safe input instead of the QP's solution.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum FallbackReason {
    /// The backend finished with this status (not `Optimal`).
    Status(QpStatus),
    /// The backend refused the problem.
    Solver(QpError),
    /// The backend said `Optimal` but returned a non-finite entry.
    NonFiniteSolution,
    /// Safety rows on input `input` cannot all hold (`lb > ub`, or a zero coefficient with `b > 0`).
    InfeasibleSafetyBound {
        /// Index of the input.
        input: usize,
    },
}

/// What a step produced.
#[derive(Debug, Clone, PartialEq)]
pub enum StepOutcome {
    /// The QP was solved; `u` and the slacks are its solution.
    Solved,
    /// The QP failed; `u` is the system's fallback input (zero velocity for kinematic systems) and
    /// the slacks read 0.
    Fallback(FallbackReason),
}

/// Summary of one step.
#[derive(Debug, Clone, PartialEq)]
pub struct StepInfo {
    /// Solved, or fell back (and why).
    pub outcome: StepOutcome,
    /// Iterations the backend reported.
    pub iterations: u32,
    /// Wall-clock time of the QP solve alone when the controller was built with
    /// [`ControllerBuilder::time_solves`]`(true)`, else zero.
    ///
    /// [`ControllerBuilder::time_solves`]: crate::ControllerBuilder::time_solves
    pub solve_time: Duration,
}

impl StepInfo {
    /// True when the command is the QP's solution.
    pub fn is_solved(&self) -> bool {
        self.outcome == StepOutcome::Solved
    }
}

/// Diagnostics of one task at the last step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TaskReport<'a> {
    /// The task's name.
    pub name: &'a str,
    /// Safety or soft.
    pub criticality: Criticality,
    /// Its column in `K` and its position in the slacks (soft tasks).
    pub slack_index: Option<usize>,
    /// `h` per row.
    pub h: &'a [f64],
    /// `a . u - b` per row at the command `u`: `>= 0` means the unrelaxed CBF condition holds.
    pub row_value: &'a [f64],
    /// Whether each row binds at the command: its QP constraint holds with equality (relative
    /// tolerance 1e-7) and it involves `u` (a row that reduces to `delta >= 0`, such as a
    /// degenerate row on target or an Inert row at `rho = 0`, is never active).
    pub active: &'a [bool],
    /// The task's slack (0 for safety tasks).
    pub delta: f64,
    /// Its insertion gain `rho(t)` (1 for safety tasks).
    pub rho: f64,
}

impl TaskReport<'_> {
    /// The smallest `h` over the task's rows (the CLI's `h_NAME` column).
    pub fn h_min(&self) -> f64 {
        self.h.iter().copied().fold(f64::INFINITY, f64::min)
    }

    /// The smallest row value `a . u - b`.
    pub fn row_value_min(&self) -> f64 {
        self.row_value.iter().copied().fold(f64::INFINITY, f64::min)
    }

    /// Whether any row binds.
    pub fn any_active(&self) -> bool {
        self.active.iter().any(|&a| a)
    }
}
