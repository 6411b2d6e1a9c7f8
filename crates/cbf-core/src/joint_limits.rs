//! The joint-limit task (docs/method.md#system-and-tasks): one safety row per joint,
//! `h_i = gamma_T (q_max_i - q_i)(q_i - q_min_i)`, positive strictly inside the limits.

use crate::barrier::{check_intervals, interval_row};
use crate::class_k::ClassK;
use crate::error::{check_positive, ConfigError, EvalError};
use crate::system::ControlAffine;
use crate::task::{Criticality, Task, TaskRowsMut};

/// Joint limits on the first `n` state entries (joint angles in rad, or positions in m), always
/// safety-critical. Each row depends on one joint only, so on a kinematic system the controller
/// passes them to the QP as bounds on `q'`.
#[derive(Debug, Clone)]
pub struct JointLimits {
    lower: Vec<f64>,
    upper: Vec<f64>,
    gamma_t: f64,
    gamma: ClassK,
    joints: Vec<usize>,
}

impl JointLimits {
    /// Limits `lower_i < q_i < upper_i` on state entries `0..lower.len()`, scale `gamma_t > 0`.
    ///
    /// # Errors
    /// Lengths differ, non-finite limits, `lower_i >= upper_i`, or a bad `gamma_t`.
    pub fn new(
        lower: impl Into<Vec<f64>>,
        upper: impl Into<Vec<f64>>,
        gamma_t: f64,
        gamma: ClassK,
    ) -> Result<Self, ConfigError> {
        let (lower, upper) = (lower.into(), upper.into());
        check_intervals("joint limits", &lower, &upper)?;
        check_positive("joint limits gamma_T", gamma_t)?;
        let joints = (0..lower.len()).collect();
        Ok(Self {
            lower,
            upper,
            gamma_t,
            gamma,
            joints,
        })
    }

    /// Lower limits.
    pub fn lower(&self) -> &[f64] {
        &self.lower
    }

    /// Upper limits.
    pub fn upper(&self) -> &[f64] {
        &self.upper
    }
}

impl<S: ControlAffine + ?Sized> Task<S> for JointLimits {
    fn n_rows(&self) -> usize {
        self.lower.len()
    }
    fn criticality(&self) -> Criticality {
        Criticality::Safety
    }
    fn class_k(&self) -> &ClassK {
        &self.gamma
    }
    fn setup(&mut self, system: &S) -> Result<(), ConfigError> {
        let size = system.state_dim();
        if self.lower.len() > size {
            return Err(ConfigError::Dimension {
                what: "joint limits (at most the state dimension)",
                expected: size,
                got: self.lower.len(),
            });
        }
        Ok(())
    }
    fn single_state_rows(&self) -> Option<&[usize]> {
        Some(&self.joints)
    }
    fn evaluate(
        &mut self,
        _system: &S,
        x: &[f64],
        _t: f64,
        rows: TaskRowsMut<'_>,
    ) -> Result<(), EvalError> {
        // Row i is nonzero at entry i only: on the diagonal of the row-major n x n_x block.
        let diagonal = x.len() + 1;
        rows.dh_dx.fill(0.0);
        let limits = self.lower.iter().zip(&self.upper).zip(x);
        let outputs = rows.h.iter_mut().zip(rows.dh_dt.iter_mut());
        for ((i, ((&lo, &hi), &q)), (h, dh_dt)) in limits.enumerate().zip(outputs) {
            let (value, slope) = interval_row(self.gamma_t, lo, hi, q);
            *h = value;
            *dh_dt = 0.0;
            rows.dh_dx[i * diagonal] = slope;
        }
        Ok(())
    }
}
