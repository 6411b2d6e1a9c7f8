//! The task interface: a task writes `h`, `dh/dx` and `dh/dt` for its rows; the controller turns
//! them into QP rows (docs/method.md#the-constraint-of-a-task). Tasks never build the QP themselves.

use crate::class_k::ClassK;
use crate::error::{ConfigError, EvalError, SetTargetError};

/// Whether a task may be relaxed (docs/method.md#one-qp-for-all-tasks).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Criticality {
    /// Safety-critical: no slack variable; its rows `a . u >= b` always hold (or the step falls back).
    Safety,
    /// Relaxed by one slack `delta` shared by all its rows, ranked by the prioritization `K delta <= 0`.
    Soft,
}

/// Where a task writes its rows at one step. Row `r` of the task occupies `h[r]`, `dh_dt[r]` and
/// `dh_dx[r * n_x .. (r + 1) * n_x]` (row-major, `n_x` the system's state dimension).
#[derive(Debug)]
pub struct TaskRowsMut<'a> {
    /// `h_r(sigma(x), t)` per row (units of the task's `h`).
    pub h: &'a mut [f64],
    /// `dh_r/dx = dh_r/dsigma * J` per row, row-major `n_rows x n_x`.
    pub dh_dx: &'a mut [f64],
    /// `dh_r/dt` (explicit time dependence, units of `h` per second).
    pub dh_dt: &'a mut [f64],
}

/// A task as the controller sees it: a fixed number of CBF rows evaluated at `(x, t)`.
///
/// `S` is the system type, so a task can read the system's per-step cache (for example forward
/// kinematics filled by [`crate::ControlAffine::prepare`]). `evaluate` must not allocate.
///
/// Tasks are `Send`, so that a controller can be moved into a real-time thread, a Python object
/// or a middleware callback.
pub trait Task<S: ?Sized>: Send {
    /// Number of CBF rows the task contributes (constant).
    fn n_rows(&self) -> usize;
    /// Safety-critical or soft.
    fn criticality(&self) -> Criticality;
    /// The class-K function `gamma` applied to every row's `h`.
    fn class_k(&self) -> &ClassK;
    /// Called once when the controller is configured: check the task fits `system` (dimensions,
    /// indices) and size any scratch buffers. Allocation is allowed here.
    ///
    /// # Errors
    /// A mismatch between the task and the system.
    fn setup(&mut self, system: &S) -> Result<(), ConfigError>;
    /// If row `r`'s `dh/dx` is nonzero only at state index `rows[r]`, those indices. For a
    /// kinematic system a safety task with this structure is passed to the QP as variable bounds
    /// (faster and better conditioned than general rows). Default: `None` (dense rows).
    fn single_state_rows(&self) -> Option<&[usize]> {
        None
    }
    /// Called once when the controller is configured with input limits (`|u_i| <= max_i`,
    /// [`crate::InputLimits`]; never without them): every command of every step satisfies them.
    /// A safety-critical task of a system without drift (`f = 0`, as the robot adapter's) with
    /// many rows may use them to save work: a row that holds for every such `u`
    /// (`dh/dx g u >= -(dh/dt + gamma(h))`) may then be written with `dh/dx = 0`, its `h` and
    /// `dh/dt` as usual. It still holds, and the controller leaves it out of the QP as it does
    /// every safety row its bounds imply; only [`crate::TaskReport::row_value`] then reads
    /// `dh/dt + gamma(h)` for it rather than the row's value at `u`. (A soft row,
    /// `a . u + delta >= rho b`, may bind even then; and with drift, `dh/dx f` leaves `b` with the
    /// gradient.) Default: ignored.
    fn limit_inputs(&mut self, max: &[f64]) {
        let _ = max;
    }
    /// Writes `h`, `dh/dx` and `dh/dt` of every row at state `x` (finite, length `n_x`), time `t` (s).
    ///
    /// # Errors
    /// The task cannot be evaluated there (a point behind the camera, a non-finite target, ...).
    fn evaluate(
        &mut self,
        system: &S,
        x: &[f64],
        t: f64,
        rows: TaskRowsMut<'_>,
    ) -> Result<(), EvalError>;
    /// Sets the task's target `sigma_d` and its velocity `sigma_d'` (`None`: 0) between steps (tracking
    /// tasks over a [`crate::FixedTarget`]). Must not allocate; on error nothing changes.
    ///
    /// # Errors
    /// The default: [`SetTargetError::NotSettable`] (the task has no target). Tracking tasks:
    /// a wrong length or a non-finite entry.
    fn set_target(
        &mut self,
        position: &[f64],
        velocity: Option<&[f64]>,
    ) -> Result<(), SetTargetError> {
        let _ = (position, velocity);
        Err(SetTargetError::NotSettable {
            why: "the task has no target",
        })
    }
}
