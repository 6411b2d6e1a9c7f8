//! Per-step diagnostics, as data: what the step did and how every task fared.

use std::time::Duration;

use qp_backends::{QpError, QpStatus};

use crate::conflict::Conflict;
use crate::task::Criticality;

/// Relative tolerance under which a row counts as active (binding) in the diagnostics.
const ACTIVE_TOLERANCE: f64 = 1e-7;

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
///
/// `h`, `delta` and `rho` are stored by the step; the per-row values `a . u - b` and the active
/// flags are computed from the step's rows when asked for ([`TaskReport::row_value`],
/// [`TaskReport::is_active`]), so a control loop that never reads them does not pay for them.
/// After a step that returned `Err`, the report mixes that step's partial values with the last
/// complete step's and is not meaningful.
#[derive(Debug, Clone, Copy)]
pub struct TaskReport<'a> {
    /// The task's name.
    pub name: &'a str,
    /// Safety or soft.
    pub criticality: Criticality,
    /// Its column in `K` and its position in the slacks (soft tasks).
    pub slack_index: Option<usize>,
    /// `h` per row.
    pub h: &'a [f64],
    /// The task's slack (0 for safety tasks).
    pub delta: f64,
    /// Its insertion gain `rho(t)` (1 for safety tasks).
    pub rho: f64,
    /// The weight `l_i` of its slack in the step's cost, after the conflict rule
    /// ([`crate::ConflictDamping`]); 0 for safety tasks.
    pub slack_weight: f64,
    /// The other soft task whose row is the most antiparallel to this task's at the step, with
    /// the cosine between the rows' `u`-parts (`None`: no antiparallel row, or a safety task).
    /// A `cos` near `-1` on a task that is being met through a large command is the conflict
    /// that makes a command chatter.
    pub conflict: Option<Conflict<'a>>,
    pub(crate) rows: RowsView<'a>,
}

/// What a [`TaskReport`] needs to evaluate its rows at the step's command.
#[derive(Debug, Clone, Copy)]
pub(crate) struct RowsView<'a> {
    /// The rows' `a_r` (`dh_r/dx g`), `n_u` per row.
    pub(crate) a: &'a [f64],
    /// The rows' `b_r`.
    pub(crate) b: &'a [f64],
    /// Per row, the input it bounds when the QP sees it as a bound (`a_r` then counts only
    /// through that entry).
    pub(crate) bound_input: &'a [Option<usize>],
    /// The command `u` of the step.
    pub(crate) u: &'a [f64],
    /// The factor on `a . u` in the QP row (`rho` for soft rows in the Inert form, else 1).
    pub(crate) scale: f64,
    /// The factor on `b` in the QP row (`rho` for soft rows, 1 for safety rows).
    pub(crate) rhs_gain: f64,
}

impl TaskReport<'_> {
    /// Number of rows of the task.
    pub fn n_rows(&self) -> usize {
        self.h.len()
    }

    /// `a_r . u - b_r` of row `r` at the command `u` (`None` if `r >= n_rows()`): `>= 0` means
    /// the row's unrelaxed CBF condition (paper eq. 10) holds. A row that a task wrote with
    /// `a_r = 0` because it holds within the input limits ([`crate::Task::limit_inputs`]) reads
    /// `-b_r`, its margin at `u = 0`.
    pub fn row_value(&self, r: usize) -> Option<f64> {
        (r < self.n_rows()).then(|| self.rows.a_dot_u(r) - self.rows.b[r])
    }

    /// [`TaskReport::row_value`] of every row, in order.
    pub fn row_values(&self) -> impl ExactSizeIterator<Item = f64> + '_ {
        (0..self.n_rows()).map(|r| self.rows.a_dot_u(r) - self.rows.b[r])
    }

    /// Whether row `r` binds at the command (`None` if `r >= n_rows()`): its QP constraint holds
    /// with equality (relative tolerance 1e-7) and it involves `u`. A row that reduces to
    /// `delta >= 0` (a degenerate row on target, an Inert row at `rho = 0`) is never active.
    pub fn is_active(&self, r: usize) -> Option<bool> {
        (r < self.n_rows()).then(|| self.row_is_active(r))
    }

    /// [`TaskReport::is_active`] of every row, in order.
    pub fn active(&self) -> impl ExactSizeIterator<Item = bool> + '_ {
        (0..self.n_rows()).map(|r| self.row_is_active(r))
    }

    /// The smallest `h` over the task's rows (the CLI's `h_NAME` column).
    pub fn h_min(&self) -> f64 {
        self.h.iter().copied().fold(f64::INFINITY, f64::min)
    }

    /// The smallest row value `a . u - b`.
    pub fn row_value_min(&self) -> f64 {
        self.row_values().fold(f64::INFINITY, f64::min)
    }

    /// Whether any row binds.
    pub fn any_active(&self) -> bool {
        (0..self.n_rows()).any(|r| self.row_is_active(r))
    }

    fn row_is_active(&self, r: usize) -> bool {
        let rows = &self.rows;
        let rhs = rows.rhs_gain * rows.b[r];
        // The QP row reads scale a . u + delta >= rhs (delta = 0 for safety rows).
        let margin = rows.scale * rows.a_dot_u(r) + self.delta - rhs;
        let binding = margin <= ACTIVE_TOLERANCE * (1.0 + rhs.abs());
        binding && rows.scale != 0.0 && rows.coefficients(r).any(|a| a != 0.0)
    }
}

impl RowsView<'_> {
    /// The entries of `a_r` the QP sees (only the bounded input's for a row passed as a bound).
    fn coefficients(&self, r: usize) -> impl Iterator<Item = f64> + '_ {
        let n_u = self.u.len();
        let a = &self.a[r * n_u..(r + 1) * n_u];
        let (first, len) = match self.bound_input[r] {
            Some(j) => (j, 1),
            None => (0, n_u),
        };
        a[first..first + len].iter().copied()
    }

    /// `a_r . u` as the QP sees it.
    fn a_dot_u(&self, r: usize) -> f64 {
        let n_u = self.u.len();
        let a = &self.a[r * n_u..(r + 1) * n_u];
        match self.bound_input[r] {
            Some(j) => a[j] * self.u[j],
            None => a.iter().zip(self.u).map(|(a, u)| a * u).sum(),
        }
    }
}
