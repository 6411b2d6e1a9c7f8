//! Typed errors: [`ConfigError`] when a controller or task is set up, [`EvalError`] when a system
//! or task cannot be evaluated at a state, [`StepError`] when a control step cannot be taken.

use qp_backends::QpError;
use thiserror::Error;

/// A parameter, dimension or prioritization that cannot make a valid controller or task.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum ConfigError {
    /// Two sizes that must agree do not.
    #[error("{what}: expected {expected}, got {got}")]
    Dimension {
        /// Which quantity (for example `"tracking target length"`).
        what: &'static str,
        /// The size required.
        expected: usize,
        /// The size given.
        got: usize,
    },
    /// A parameter is NaN or infinite.
    #[error("{what}[{index}] is not finite ({value})")]
    NonFinite {
        /// Which parameter.
        what: &'static str,
        /// Index within it (0 for a scalar).
        index: usize,
        /// The value given.
        value: f64,
    },
    /// A parameter that must be strictly positive is not (for example `gamma_T <= 0`, `l <= 0`).
    #[error("{what} must be > 0, got {value}")]
    NotPositive {
        /// Which parameter.
        what: &'static str,
        /// The value given.
        value: f64,
    },
    /// A parameter outside its allowed range (for example a conflict floor above 1).
    #[error("{what} must be in {range}, got {value}")]
    OutOfRange {
        /// Which parameter.
        what: &'static str,
        /// The value given.
        value: f64,
        /// The allowed range, as text (for example `"(0, 1]"`).
        range: &'static str,
    },
    /// An interval whose lower end is not below its upper end.
    #[error("{what}[{index}]: lower end {lower} is not below upper end {upper}")]
    EmptyInterval {
        /// Which interval (for example `"joint limits"`).
        what: &'static str,
        /// Component index.
        index: usize,
        /// The lower end.
        lower: f64,
        /// The upper end.
        upper: f64,
    },
    /// An index (into the state, for example) is out of range.
    #[error("{what}: index {index} is out of range (size {size})")]
    IndexOutOfRange {
        /// What is indexed.
        what: &'static str,
        /// The index given.
        index: usize,
        /// The size of the indexed object.
        size: usize,
    },
    /// A user-supplied class-K function is not one: `gamma(0) != 0` or not increasing through 0.
    #[error("the custom class-K function is not extended class-K: gamma({at}) = {value}")]
    NotClassK {
        /// The argument that exposed it.
        at: f64,
        /// `gamma(at)`.
        value: f64,
    },
    /// Two tasks share a name.
    #[error("two tasks are named '{name}'")]
    DuplicateTaskName {
        /// The name.
        name: String,
    },
    /// A task name is empty.
    #[error("task #{index} has an empty name")]
    EmptyTaskName {
        /// Position of the task in the order given.
        index: usize,
    },
    /// A task contributes no rows.
    #[error("task '{task}' contributes no rows")]
    NoRows {
        /// The task's name.
        task: String,
    },
    /// A task does not fit the system (its Jacobian has another number of columns, ...).
    #[error("task '{task}': {source}")]
    Task {
        /// The task's name.
        task: String,
        /// What is wrong with it.
        #[source]
        source: Box<ConfigError>,
    },
    /// A robot frame or camera was made from another chain than the controller's system.
    #[error(
        "the {what} belongs to another chain than the system's (build it from system.chain())"
    )]
    ForeignChain {
        /// `"frame"` or `"camera"`.
        what: &'static str,
    },
    /// A soft task whose name the prioritization does not know: it would have no column of `K`
    /// (soft tasks are bound to the columns by name, never by position).
    #[error("soft task '{task}' is not one of the prioritization's tasks ({known})")]
    UnprioritizedTask {
        /// The task's name.
        task: String,
        /// The prioritization's task names, comma-separated.
        known: String,
    },
    /// The prioritization ranks a name that is not a soft task of the controller.
    #[error("the prioritization ranks '{name}', which is {what}")]
    NotASoftTask {
        /// The name in the prioritization.
        name: String,
        /// `"no task of the controller"` or `"a safety task (safety tasks have no slack and no
        /// priority)"`.
        what: &'static str,
    },
    /// `K(t)` admits no `d > 0` with `K d <= 0`: the QP could be infeasible (docs/method.md#priorities-the-matrix-k).
    #[error("K({t}) is not well-formed (no d > 0 with K d <= 0): {source}")]
    IllFormedK {
        /// The time at which `K` was checked.
        t: f64,
        /// The priority crate's verdict (which rows conflict).
        #[source]
        source: priority::PriorityError,
    },
    /// A strict hierarchy ([`crate::HqpController::set_levels`]) ranks a name that is not a
    /// soft task of the controller, or ranks one twice.
    #[error("the hierarchy ranks '{name}', which is {why}")]
    HierarchyTask {
        /// The name in the hierarchy.
        name: String,
        /// `"no soft task of the controller"` or `"ranked twice"`.
        why: &'static str,
    },
    /// An entry of [`crate::InputLimits`] that is not a bound: NaN, zero, negative or `-inf`
    /// (every entry must be `> 0`; `+inf` leaves its input unbounded).
    #[error("input limit [{index}] must be > 0 (+inf for none), got {value}")]
    InputLimit {
        /// The input's index.
        index: usize,
        /// The value given.
        value: f64,
    },
    /// The QP backend refused its setup.
    #[error("QP backend: {0}")]
    Solver(#[from] QpError),
}

/// Why a task's target could not be set (the task is named by [`TargetError`]).
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum SetTargetError {
    /// The task has no target, or one that cannot be set from outside.
    #[error("its target cannot be set: {why}")]
    NotSettable {
        /// Why (`"the task has no target"`, `"the target is a function of time"`, ...).
        why: &'static str,
    },
    /// A value of the wrong length.
    #[error("target {what} has {got} entries, expected {expected}")]
    Dimension {
        /// `"position"` or `"velocity"`.
        what: &'static str,
        /// The target's dimension.
        expected: usize,
        /// The length given.
        got: usize,
    },
    /// A NaN or infinite entry.
    #[error("target {what}[{index}] is not finite ({value})")]
    NonFinite {
        /// `"position"` or `"velocity"`.
        what: &'static str,
        /// The entry.
        index: usize,
        /// Its value.
        value: f64,
    },
}

/// A target set through the controller that was refused; the target is left as it was.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum TargetError {
    /// No task has that name.
    #[error("no task is named '{name}' (tasks: {known})")]
    UnknownTask {
        /// The name given.
        name: String,
        /// The controller's task names, comma-separated.
        known: String,
    },
    /// The task refused the value.
    #[error("task '{task}': {source}")]
    Task {
        /// The task's name.
        task: String,
        /// What is wrong.
        #[source]
        source: SetTargetError,
    },
}

/// A system or task cannot be evaluated at the given state and time.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum EvalError {
    /// A computed quantity is NaN or infinite.
    #[error("{what}[{index}] is not finite ({value})")]
    NonFinite {
        /// Which quantity (for example `"tracking target"`).
        what: &'static str,
        /// Index within it.
        index: usize,
        /// The value.
        value: f64,
    },
    /// Kinematics failed (for example the observed point is not in front of the camera).
    #[cfg(feature = "robot")]
    #[error("kinematics: {0}")]
    Kinematics(#[from] robot_kin::KinError),
    /// The point a field of view must keep in its cone is at the camera centre (closer than
    /// `min`, m): the direction of the ray to it is undefined.
    #[cfg(feature = "robot")]
    #[error("the point is {distance} m from the camera centre (at least {min} m needed): the ray to it has no direction")]
    PointAtCamera {
        /// The distance from the camera centre to the point, m.
        distance: f64,
        /// The smallest distance allowed, m ([`crate::robot::MIN_RAY_LENGTH`]).
        min: f64,
    },
    /// The kinematics cache was read before `prepare` filled it.
    #[error("the system's kinematics were read before prepare(x) was called")]
    NotPrepared,
}

/// A control step that could not be taken; no command was produced.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum StepError {
    /// The state has the wrong length.
    #[error("state: expected {expected} entries, got {got}")]
    StateDimension {
        /// The system's state dimension.
        expected: usize,
        /// The length given.
        got: usize,
    },
    /// A state entry is NaN or infinite.
    #[error("state[{index}] is not finite ({value})")]
    NonFiniteState {
        /// Index of the entry.
        index: usize,
        /// Its value.
        value: f64,
    },
    /// The time is NaN or infinite.
    #[error("time t = {t} is not finite")]
    NonFiniteTime {
        /// The time given.
        t: f64,
    },
    /// The system (its `prepare`, drift or input matrix) failed or produced non-finite numbers.
    #[error("system: {0}")]
    System(EvalError),
    /// A task failed or produced non-finite numbers.
    #[error("task '{task}': {source}")]
    Task {
        /// The task's name.
        task: String,
        /// What went wrong.
        #[source]
        source: EvalError,
    },
    /// The prioritization produced a non-finite entry of `K(t)` or `rho(t)`.
    #[error("prioritization: {what}[{index}] at t = {t} is not finite ({value})")]
    NonFinitePriority {
        /// `"K"` or `"rho"`.
        what: &'static str,
        /// Row-major index of the entry.
        index: usize,
        /// The time.
        t: f64,
        /// The value.
        value: f64,
    },
}

/// Checks that every entry of `values` is finite.
pub(crate) fn check_finite(what: &'static str, values: &[f64]) -> Result<(), ConfigError> {
    match first_non_finite(values) {
        Some(index) => Err(ConfigError::NonFinite {
            what,
            index,
            value: values[index],
        }),
        None => Ok(()),
    }
}

/// Whether `v` is finite: `v - v == 0` holds exactly for finite `v` (a NaN or an infinity gives
/// NaN), in two vector instructions where `is_finite` takes four.
#[inline]
#[allow(clippy::eq_op)] // `v - v` is the finiteness test, not a typo.
pub(crate) fn is_finite(v: f64) -> bool {
    v - v == 0.0
}

/// Whether every entry of `values` is finite: the sum of `v - v` (0 for a finite `v`, NaN for a
/// NaN or an infinity, and NaN stays NaN in a sum) over four independent accumulators, one pass
/// without early exit or branch, which the compiler turns into packed subtractions and additions.
#[inline]
#[allow(clippy::eq_op)] // `v - v` is the finiteness test, not a typo.
pub(crate) fn all_finite(values: &[f64]) -> bool {
    let mut acc = [0.0_f64; 4];
    let mut quads = values.chunks_exact(4);
    for quad in &mut quads {
        for k in 0..4 {
            acc[k] += quad[k] - quad[k];
        }
    }
    let tail: f64 = quads.remainder().iter().map(|&v| v - v).sum();
    (acc[0] + acc[1]) + (acc[2] + acc[3]) + tail == 0.0
}

/// Index of the first NaN or infinite entry of `values`. The common all-finite case is one pass
/// of [`all_finite`]; the index is searched for only when there is one.
#[inline]
pub(crate) fn first_non_finite(values: &[f64]) -> Option<usize> {
    if all_finite(values) {
        None
    } else {
        values.iter().position(|v| !v.is_finite())
    }
}

/// Checks that `value` is finite and strictly positive.
pub(crate) fn check_positive(what: &'static str, value: f64) -> Result<(), ConfigError> {
    check_finite(what, &[value])?;
    if value > 0.0 {
        Ok(())
    } else {
        Err(ConfigError::NotPositive { what, value })
    }
}

/// Checks that every entry of `values` is finite, for data computed at step time.
pub(crate) fn check_finite_eval(what: &'static str, values: &[f64]) -> Result<(), EvalError> {
    match first_non_finite(values) {
        Some(index) => Err(EvalError::NonFinite {
            what,
            index,
            value: values[index],
        }),
        None => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::first_non_finite;

    /// The one-pass check agrees with the plain `is_finite` scan for every length up to 11, a NaN,
    /// +inf, -inf, the largest finite value or -0 at every position, and another at the end.
    #[test]
    fn first_non_finite_matches_a_plain_scan() {
        let specials = [f64::NAN, f64::INFINITY, f64::NEG_INFINITY, f64::MAX, -0.0];
        for len in 0..12 {
            let base: Vec<f64> = std::iter::successors(Some(-1.5), |x| Some(x + 0.37))
                .take(len)
                .collect();
            assert_eq!(first_non_finite(&base), None);
            for at in 0..len {
                for &s in &specials {
                    for &t in &specials {
                        let mut v = base.clone();
                        v[at] = s;
                        v[len - 1] = if at == len - 1 { s } else { t };
                        let expected = v.iter().position(|x| !x.is_finite());
                        assert_eq!(first_non_finite(&v), expected, "{v:?}");
                    }
                }
            }
        }
    }
}
