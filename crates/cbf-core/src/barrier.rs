//! Control barrier functions `h(sigma, t)` on a task output, with `dh/dsigma` and `dh/dt`
//! (docs/method.md#system-and-tasks; the paper's Definition 1 and Example 2).
//!
//! Every barrier is usable both ways: from inside its set (`h > 0`) it keeps the set invariant; from
//! outside (`h < 0`) the CBF row drives `h` up to 0 (set stability).

use std::fmt;
use std::sync::Arc;

use crate::error::{
    check_finite, check_finite_eval, check_positive, first_non_finite, ConfigError, EvalError,
    SetTargetError,
};

/// A CBF `h(sigma, t)` with one or more rows over an output of dimension `sigma_dim`.
pub trait Barrier {
    /// Dimension of the output `sigma` it reads.
    fn sigma_dim(&self) -> usize;
    /// Number of rows (scalar barriers) it defines.
    fn n_rows(&self) -> usize;
    /// Writes `h` (length `n_rows`), `dh/dsigma` (row-major `n_rows x sigma_dim`) and `dh/dt`
    /// (length `n_rows`) at `(sigma, t)`. Must not allocate.
    ///
    /// # Errors
    /// A time-varying parameter (a target) is not finite at `t`.
    fn evaluate(
        &mut self,
        sigma: &[f64],
        t: f64,
        h: &mut [f64],
        dh_dsigma: &mut [f64],
        dh_dt: &mut [f64],
    ) -> Result<(), EvalError>;
    /// Sets the barrier's target `sigma_d` and its velocity `sigma_d'` (each of the target's
    /// length; no velocity is 0), for barriers that have one that can be set ([`Tracking`] over a [`FixedTarget`]).
    /// Must not allocate.
    ///
    /// # Errors
    /// The default: [`SetTargetError::NotSettable`] (the barrier has no target).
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

/// A desired output `sigma_d(t)` with its time derivative.
pub trait Target {
    /// Dimension of `sigma_d`.
    fn dim(&self) -> usize;
    /// Writes `sigma_d(t)` and `d sigma_d / dt` (each length `dim`). Must not allocate.
    fn at(&self, t: f64, position: &mut [f64], velocity: &mut [f64]);
    /// The value of a target that never moves (finite, length `dim`; its velocity is 0), which a
    /// barrier then reads in place instead of calling [`Target::at`] and checking the result at
    /// every step. Default `None` (a moving target).
    fn constant(&self) -> Option<&[f64]> {
        None
    }
    /// Sets `sigma_d` and `sigma_d'` (`None`: 0) from outside (a planner's output between
    /// control steps); both are checked (length `dim`, finite) by the caller. Must not allocate.
    ///
    /// # Errors
    /// The default: [`SetTargetError::NotSettable`] (for instance a function of time).
    fn set(&mut self, position: &[f64], velocity: Option<&[f64]>) -> Result<(), SetTargetError> {
        let _ = (position, velocity);
        Err(SetTargetError::NotSettable {
            why: "the target is a function of time",
        })
    }
}

/// A target that holds its value until it is set again: constant, or fed by a planner between
/// control steps ([`crate::Controller::set_target`]).
///
/// It holds a position `sigma_d` and a velocity `sigma_d'` (0 unless given). The velocity is
/// the feed-forward of the tracking row: [`Tracking`]'s `dh/dt = 2 gamma_T (sigma - sigma_d) .
/// sigma_d'`; the position is *not* extrapolated with it between sets (a loop that sets the
/// target every step gives the value of this step and the velocity of the planner's trajectory).
/// With a zero velocity the target reads as constant, as a [`FixedTarget::new`] one.
#[derive(Debug, Clone, PartialEq)]
pub struct FixedTarget {
    position: Vec<f64>,
    velocity: Vec<f64>,
    /// Whether some entry of `velocity` is non-zero.
    moving: bool,
}

impl FixedTarget {
    /// The constant target `sigma_d` (velocity 0).
    ///
    /// # Errors
    /// [`ConfigError::NonFinite`] for a NaN or infinite entry.
    pub fn new(sigma_d: impl Into<Vec<f64>>) -> Result<Self, ConfigError> {
        let position = sigma_d.into();
        check_finite("fixed target", &position)?;
        Ok(Self {
            velocity: vec![0.0; position.len()],
            position,
            moving: false,
        })
    }

    /// The target's position `sigma_d`.
    pub fn position(&self) -> &[f64] {
        &self.position
    }

    /// The target's velocity `sigma_d'` (the last one set; 0 unless given).
    pub fn velocity(&self) -> &[f64] {
        &self.velocity
    }
}

impl Target for FixedTarget {
    fn dim(&self) -> usize {
        self.position.len()
    }
    fn at(&self, _t: f64, position: &mut [f64], velocity: &mut [f64]) {
        position.copy_from_slice(&self.position);
        velocity.copy_from_slice(&self.velocity);
    }
    fn constant(&self) -> Option<&[f64]> {
        (!self.moving).then_some(&self.position[..])
    }
    fn set(&mut self, position: &[f64], velocity: Option<&[f64]>) -> Result<(), SetTargetError> {
        self.position.copy_from_slice(position);
        match velocity {
            Some(velocity) => self.velocity.copy_from_slice(velocity),
            None => self.velocity.fill(0.0),
        }
        self.moving = self.velocity.iter().any(|&v| v != 0.0);
        Ok(())
    }
}

/// Checks a target value for [`Target::set`]: length `dim`, finite.
pub(crate) fn check_target_value(
    what: &'static str,
    value: &[f64],
    dim: usize,
) -> Result<(), SetTargetError> {
    if value.len() != dim {
        return Err(SetTargetError::Dimension {
            what,
            expected: dim,
            got: value.len(),
        });
    }
    match first_non_finite(value) {
        Some(index) => Err(SetTargetError::NonFinite {
            what,
            index,
            value: value[index],
        }),
        None => Ok(()),
    }
}

/// The signature of a time-varying target: `f(t, sigma_d, sigma_d_dot)`.
pub type TargetFn = Arc<dyn Fn(f64, &mut [f64], &mut [f64]) + Send + Sync>;

/// A time-varying target given by a closure `f(t, sigma_d, sigma_d_dot)` that writes both.
#[derive(Clone)]
pub struct FnTarget {
    dim: usize,
    f: TargetFn,
}

impl FnTarget {
    /// A target of dimension `dim` given by `f` (which must fill both slices and not allocate).
    pub fn new(
        dim: usize,
        f: impl Fn(f64, &mut [f64], &mut [f64]) + Send + Sync + 'static,
    ) -> Self {
        Self {
            dim,
            f: Arc::new(f),
        }
    }
}

impl fmt::Debug for FnTarget {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("FnTarget")
            .field("dim", &self.dim)
            .finish_non_exhaustive()
    }
}

impl Target for FnTarget {
    fn dim(&self) -> usize {
        self.dim
    }
    fn at(&self, t: f64, position: &mut [f64], velocity: &mut [f64]) {
        (self.f)(t, position, velocity);
    }
}

/// The tracking (Jacobian-based) task of the paper's Example 2:
/// `h = -gamma_T |sigma - sigma_d(t)|^2`, so `C = {sigma = sigma_d(t)}` and `h <= 0`.
///
/// `dh/dsigma = -2 gamma_T (sigma - sigma_d)`, `dh/dt = 2 gamma_T (sigma - sigma_d) . sigma_d'`.
#[derive(Debug, Clone)]
pub struct Tracking<T> {
    gamma_t: f64,
    target: T,
    position: Vec<f64>,
    velocity: Vec<f64>,
}

impl<T: Target> Tracking<T> {
    /// Tracks `target` with gain `gamma_t > 0` (units of `h` per unit of `|sigma|^2`).
    ///
    /// # Errors
    /// [`ConfigError::NotPositive`] / [`ConfigError::NonFinite`] for `gamma_t`.
    pub fn new(gamma_t: f64, target: T) -> Result<Self, ConfigError> {
        check_positive("tracking gamma_T", gamma_t)?;
        let n = target.dim();
        Ok(Self {
            gamma_t,
            target,
            position: vec![0.0; n],
            velocity: vec![0.0; n],
        })
    }
}

impl<T: Target> Barrier for Tracking<T> {
    fn sigma_dim(&self) -> usize {
        self.target.dim()
    }
    fn n_rows(&self) -> usize {
        1
    }
    fn evaluate(
        &mut self,
        sigma: &[f64],
        t: f64,
        h: &mut [f64],
        dh_dsigma: &mut [f64],
        dh_dt: &mut [f64],
    ) -> Result<(), EvalError> {
        // e = sigma - sigma_d; along = e . sigma_d' (0 for a constant target).
        let (position, along): (&[f64], f64) = match self.target.constant() {
            Some(position) => (position, 0.0),
            None => {
                let (position, velocity) = (&mut self.position, &mut self.velocity);
                self.target.at(t, position, velocity);
                check_finite_eval("tracking target", position)?;
                check_finite_eval("tracking target velocity", velocity)?;
                let along = sigma
                    .iter()
                    .zip(&*position)
                    .zip(&*velocity)
                    .fold(0.0, |along, ((&s, &p), &v)| along + (s - p) * v);
                (position, along)
            }
        };
        let mut sq = 0.0;
        let slope = -2.0 * self.gamma_t;
        for ((&s, &p), d) in sigma.iter().zip(position).zip(dh_dsigma) {
            let e = s - p;
            sq += e * e;
            *d = slope * e;
        }
        h[0] = -self.gamma_t * sq;
        dh_dt[0] = 2.0 * self.gamma_t * along;
        Ok(())
    }

    /// Checks both values (length, finite), then hands them to the target.
    fn set_target(
        &mut self,
        position: &[f64],
        velocity: Option<&[f64]>,
    ) -> Result<(), SetTargetError> {
        let dim = self.target.dim();
        check_target_value("position", position, dim)?;
        if let Some(velocity) = velocity {
            check_target_value("velocity", velocity, dim)?;
        }
        self.target.set(position, velocity)
    }
}

/// One row per component: `h_i = gamma_T (hi_i - s_i)(s_i - lo_i)`, positive strictly inside
/// `lo_i < s_i < hi_i`. Returns `(h_i, dh_i/ds_i)`.
#[inline]
pub(crate) fn interval_row(gamma_t: f64, lo: f64, hi: f64, s: f64) -> (f64, f64) {
    (gamma_t * (hi - s) * (s - lo), gamma_t * (hi + lo - 2.0 * s))
}

/// Checks interval bounds: finite and `lo < hi` per component.
pub(crate) fn check_intervals(
    what: &'static str,
    lo: &[f64],
    hi: &[f64],
) -> Result<(), ConfigError> {
    if lo.len() != hi.len() {
        return Err(ConfigError::Dimension {
            what,
            expected: lo.len(),
            got: hi.len(),
        });
    }
    check_finite(what, lo)?;
    check_finite(what, hi)?;
    match lo.iter().zip(hi).position(|(l, h)| l >= h) {
        Some(index) => Err(ConfigError::EmptyInterval {
            what,
            index,
            lower: lo[index],
            upper: hi[index],
        }),
        None => Ok(()),
    }
}

/// An axis-aligned box `lo <= sigma <= hi`, one row per component:
/// `h_i = gamma_T (hi_i - sigma_i)(sigma_i - lo_i)` (for example the image's field of view in
/// normalised coordinates, or a workspace box in metres).
#[derive(Debug, Clone, PartialEq)]
pub struct BoxSet {
    lo: Vec<f64>,
    hi: Vec<f64>,
    gamma_t: f64,
}

impl BoxSet {
    /// The box `lo <= sigma <= hi` with scale `gamma_t > 0`.
    ///
    /// # Errors
    /// Lengths differ, non-finite bounds, `lo_i >= hi_i`, or a bad `gamma_t`.
    pub fn new(
        lo: impl Into<Vec<f64>>,
        hi: impl Into<Vec<f64>>,
        gamma_t: f64,
    ) -> Result<Self, ConfigError> {
        let (lo, hi) = (lo.into(), hi.into());
        check_intervals("box set bounds", &lo, &hi)?;
        check_positive("box set gamma_T", gamma_t)?;
        Ok(Self { lo, hi, gamma_t })
    }
}

impl Barrier for BoxSet {
    fn sigma_dim(&self) -> usize {
        self.lo.len()
    }
    fn n_rows(&self) -> usize {
        self.lo.len()
    }
    fn evaluate(
        &mut self,
        sigma: &[f64],
        _t: f64,
        h: &mut [f64],
        dh_dsigma: &mut [f64],
        dh_dt: &mut [f64],
    ) -> Result<(), EvalError> {
        let n = sigma.len();
        dh_dsigma.fill(0.0);
        for i in 0..n {
            let (hi, di) = interval_row(self.gamma_t, self.lo[i], self.hi[i], sigma[i]);
            h[i] = hi;
            dh_dsigma[i * n + i] = di;
        }
        dh_dt.fill(0.0);
        Ok(())
    }
}

/// A ball `|sigma - c| <= r`, one row: `h = gamma_T (r^2 - |sigma - c|^2)`.
#[derive(Debug, Clone, PartialEq)]
pub struct BallSet {
    center: Vec<f64>,
    radius: f64,
    gamma_t: f64,
}

impl BallSet {
    /// The ball of `center` and `radius > 0`, scale `gamma_t > 0`.
    ///
    /// # Errors
    /// Non-finite centre, `radius <= 0` or a bad `gamma_t`.
    pub fn new(
        center: impl Into<Vec<f64>>,
        radius: f64,
        gamma_t: f64,
    ) -> Result<Self, ConfigError> {
        let center = center.into();
        check_finite("ball set centre", &center)?;
        check_positive("ball set radius", radius)?;
        check_positive("ball set gamma_T", gamma_t)?;
        Ok(Self {
            center,
            radius,
            gamma_t,
        })
    }
}

impl Barrier for BallSet {
    fn sigma_dim(&self) -> usize {
        self.center.len()
    }
    fn n_rows(&self) -> usize {
        1
    }
    fn evaluate(
        &mut self,
        sigma: &[f64],
        _t: f64,
        h: &mut [f64],
        dh_dsigma: &mut [f64],
        dh_dt: &mut [f64],
    ) -> Result<(), EvalError> {
        let mut sq = 0.0;
        for k in 0..sigma.len() {
            let e = sigma[k] - self.center[k];
            sq += e * e;
            dh_dsigma[k] = -2.0 * self.gamma_t * e;
        }
        h[0] = self.gamma_t * (self.radius * self.radius - sq);
        dh_dt[0] = 0.0;
        Ok(())
    }
}
