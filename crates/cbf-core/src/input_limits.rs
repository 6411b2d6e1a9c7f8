//! [`InputLimits`]: hard bounds `|u_i| <= max_i` on the QP's input variables
//! (docs/method.md#input-limits), for the velocity-resolved arm its joint velocity limits.

use crate::error::ConfigError;

/// Hard bounds `-max_i <= u_i <= max_i` on every input (for the velocity-resolved arm, joint
/// velocity limits in rad/s, or m/s for a prismatic joint), given to a controller with
/// [`crate::ControllerBuilder::input_limits`].
///
/// Not a task and not a barrier: no gain, no class-K function, no slack and no row of `G`; the
/// bounds are merged with the bounds of the single-input safety rows (the joint limits) into
/// the QP's `lb <= u <= ub`:
///
/// ```text
/// lb_i = clamp(lb_i, -max_i, max_i),    ub_i = clamp(ub_i, -max_i, max_i)
/// ```
///
/// so `|u_i| <= max_i` always holds. Where a joint-limit bound asks for more than the limit
/// (`q` outside its limits, recovering) it is clipped to the limit: the joint returns at full
/// speed, the velocity limit is never broken and the clipping itself never makes the step fall
/// back. With `q` inside its limits `u = 0` meets every bound, so a QP whose other safety rows
/// hold at `u = 0` (each inside its set and not moving out of it) stays feasible with the limits;
/// one that needs `|u_i| > max_i` for a dense safety row (a collision row already violated, say)
/// may not (docs/method.md#input-limits). The solved command is clamped into
/// `[-max_i, max_i]` (a backend meets bounds to its tolerance, about 1e-9), so the limits hold
/// exactly.
///
/// An entry `+inf` leaves its input unbounded (a continuous joint whose URDF gives no velocity
/// limit: `InputLimits::new(chain.velocity_limits())` works for any chain).
#[derive(Debug, Clone, PartialEq)]
pub struct InputLimits {
    max: Vec<f64>,
}

impl InputLimits {
    /// The bounds `|u_i| <= max[i]`, one entry per input (checked against the system's input
    /// dimension when the controller is built).
    ///
    /// # Errors
    /// [`ConfigError::InputLimit`] for an entry that is NaN, `<= 0` or `-inf`.
    pub fn new(max: impl Into<Vec<f64>>) -> Result<Self, ConfigError> {
        let max = max.into();
        match max.iter().position(|&m| m.is_nan() || m <= 0.0) {
            Some(index) => Err(ConfigError::InputLimit {
                index,
                value: max[index],
            }),
            None => Ok(Self { max }),
        }
    }

    /// The same limits times `scale` in `(0, 1]` (a scenario's `velocity_limits.scale`: a
    /// fraction of the hardware's limits).
    ///
    /// # Errors
    /// [`ConfigError::OutOfRange`] for a `scale` outside `(0, 1]` (or NaN).
    pub fn scaled(&self, scale: f64) -> Result<Self, ConfigError> {
        if !(scale > 0.0 && scale <= 1.0) {
            return Err(ConfigError::OutOfRange {
                what: "input limits scale",
                value: scale,
                range: "(0, 1]",
            });
        }
        Ok(Self {
            max: self.max.iter().map(|m| m * scale).collect(),
        })
    }

    /// The limits `max_i` (units of the inputs: rad/s for a revolute joint's velocity).
    pub fn max(&self) -> &[f64] {
        &self.max
    }

    /// The smallest margin `min_i (max_i - |u_i|)` of the command `u` (units of `u`; `+inf` when
    /// every limit is `+inf`; negative if `u` breaks a limit). `u` must have one entry per limit.
    pub fn margin(&self, u: &[f64]) -> f64 {
        self.max
            .iter()
            .zip(u)
            .fold(f64::INFINITY, |margin, (m, u)| margin.min(m - u.abs()))
    }

    /// Clamps a command into `[-max_i, max_i]`: the controller's last act on a solved step, since
    /// a backend meets its bounds to its tolerance only (the active-set solver's `1e-9`
    /// relative, Clarabel's about `1e-8`).
    #[inline]
    pub(crate) fn clamp(&self, u: &mut [f64]) {
        for (u, &m) in u.iter_mut().zip(&self.max) {
            *u = u.clamp(-m, m);
        }
    }

    /// Clamps the bounds `lb`, `ub` (length of the limits) into `[-max_i, max_i]`.
    #[inline]
    pub(crate) fn clip(&self, lb: &mut [f64], ub: &mut [f64]) {
        for ((lo, hi), &m) in lb.iter_mut().zip(ub.iter_mut()).zip(&self.max) {
            *lo = lo.clamp(-m, m);
            *hi = hi.clamp(-m, m);
        }
    }
}
