//! Orientation and pose tasks of any frame of the chain (feature `robot`):
//! [`FrameOrientation`] and [`FramePose`], one row each
//! (docs/method.md#orientation-pose-and-field-of-view).
//!
//! Both read the frame's pose `(p, R)` (base frame: `R` maps the frame's axes to the base axes,
//! `p` its origin, m) and its 6 x n geometric Jacobian `J = (J_v; J_w)` (base axes) from the
//! system's per-step kinematics cache, and compare the orientation with a target given as roll,
//! pitch and yaw (rad) in the URDF convention `R_d = Rz(yaw) Ry(pitch) Rx(roll)`, base frame.
//!
//! The orientation error is `theta`, the angle of `R_d^T R` in `[0, pi]`, with
//! `e = log(R_d^T R) = theta n` (`n` its unit axis, in the target's axes). `R e = R_d e`
//! (`R_d^T R` leaves its own axis fixed), the axis in base coordinates. With `omega` the
//! frame's angular velocity and `omega_d` the target's (both base frame, rad/s),
//! `d(theta^2)/dt = 2 (R e) . (omega - omega_d)`.

use nalgebra::{Matrix3, Matrix6xX, Vector3};
use robot_kin::Frame;

use crate::barrier::{check_target_value, Target};
use crate::class_k::ClassK;
use crate::error::{check_finite_eval, check_positive, ConfigError, EvalError, SetTargetError};
use crate::robot::RobotSystem;
use crate::system::ControlAffine;
use crate::task::{Criticality, Task, TaskRowsMut};

/// The rotation `Rz(yaw) Ry(pitch) Rx(roll)` of the URDF's `rpy` (rad), mapping the rotated
/// frame's axes to the base axes.
pub fn rpy_matrix(rpy: [f64; 3]) -> Matrix3<f64> {
    let (sr, cr) = rpy[0].sin_cos();
    let (sp, cp) = rpy[1].sin_cos();
    let (sy, cy) = rpy[2].sin_cos();
    Matrix3::new(
        cy * cp,
        cy * sp * sr - sy * cr,
        cy * sp * cr + sy * sr,
        sy * cp,
        sy * sp * sr + cy * cr,
        sy * sp * cr - cy * sr,
        -sp,
        cp * sr,
        cp * cr,
    )
}

/// The base-frame angular velocity (rad/s) of `R = Rz(yaw) Ry(pitch) Rx(roll)` when its angles
/// move at `rates = (roll', pitch', yaw')` (rad/s):
/// `omega = yaw' z + pitch' Rz(yaw) y + roll' Rz(yaw) Ry(pitch) x`, that is
/// `(cy cp roll' - sy pitch', sy cp roll' + cy pitch', -sp roll' + yaw')`.
pub fn rpy_rates_to_omega(rpy: [f64; 3], rates: [f64; 3]) -> Vector3<f64> {
    let (sp, cp) = rpy[1].sin_cos();
    let (sy, cy) = rpy[2].sin_cos();
    let [dr, dp, dy] = rates;
    Vector3::new(
        cy * cp * dr - sy * dp,
        sy * cp * dr + cy * dp,
        -sp * dr + dy,
    )
}

/// The orientation error of `r` from `r_d` (both mapping a frame's axes to the base axes):
/// `(theta, R_d e)`, `theta` the angle of `R_d^T R` in `[0, pi]` and `e = log(R_d^T R) = theta n`
/// (rad), returned in base coordinates (`R_d e = R e`).
///
/// `theta = atan2(|v|, (tr(R_d^T R) - 1) / 2)`, `v` the axial vector of the antisymmetric part
/// (`v = sin(theta) n`): accurate near 0 and near pi, where `acos` is not. For `theta <= pi/2`
/// the axis is `v / |v|` (`e = v` at `theta = 0`); above, it is read from the symmetric part,
/// `n n^T = (sym(R_d^T R) - cos(theta) I) / (1 - cos(theta))` (its largest diagonal entry's
/// column, normalised), with the sign of `v`. At `theta = pi` exactly (`v = 0`) both signs are
/// rotations by pi and one of them is returned: never NaN.
pub fn orientation_error(r: &Matrix3<f64>, r_d: &Matrix3<f64>) -> (f64, Vector3<f64>) {
    let re = r_d.transpose() * r;
    let v = 0.5
        * Vector3::new(
            re[(2, 1)] - re[(1, 2)],
            re[(0, 2)] - re[(2, 0)],
            re[(1, 0)] - re[(0, 1)],
        );
    let s = v.norm();
    let c = 0.5 * (re[(0, 0)] + re[(1, 1)] + re[(2, 2)] - 1.0);
    let theta = s.atan2(c);
    let e = if c >= 0.0 {
        // theta / sin(theta) in [1, pi/2]; 1 at theta = 0 (where v = 0 too).
        if s > 0.0 {
            v * (theta / s)
        } else {
            v
        }
    } else {
        let one_minus_c = 1.0 - c; // >= 1
        let sym = |i: usize, j: usize| {
            let diagonal = if i == j { c } else { 0.0 };
            (0.5 * (re[(i, j)] + re[(j, i)]) - diagonal) / one_minus_c
        };
        let mut k = 0;
        for i in 1..3 {
            if sym(i, i) > sym(k, k) {
                k = i;
            }
        }
        // Column k of n n^T is n_k n, with n_k^2 >= 1/3.
        let mut n = Vector3::new(sym(0, k), sym(1, k), sym(2, k));
        n /= n.norm();
        if n.dot(&v) < 0.0 {
            n = -n;
        }
        n * theta
    };
    (theta, r_d * e)
}

/// Reads a target's value and velocity at `t` into fixed arrays (no allocation): its constant
/// value (velocity 0, `moving = false`) or, for a moving target, `Target::at` checked finite.
fn read_target<const D: usize>(
    target: &impl Target,
    t: f64,
    what: &'static str,
) -> Result<([f64; D], [f64; D], bool), EvalError> {
    let (mut position, mut velocity) = ([0.0; D], [0.0; D]);
    match target.constant() {
        Some(value) => {
            position.copy_from_slice(value);
            Ok((position, velocity, false))
        }
        None => {
            target.at(t, &mut position, &mut velocity);
            check_finite_eval(what, &position)?;
            check_finite_eval(what, &velocity)?;
            Ok((position, velocity, true))
        }
    }
}

/// `R_d` of the last target value seen, recomputed only when the value changes (a constant
/// target pays three comparisons per step).
#[derive(Debug, Clone)]
struct RpyCache {
    rpy: [f64; 3],
    rotation: Matrix3<f64>,
}

impl RpyCache {
    fn new() -> Self {
        Self {
            rpy: [0.0; 3],
            rotation: Matrix3::identity(),
        }
    }

    fn rotation(&mut self, rpy: [f64; 3]) -> &Matrix3<f64> {
        if rpy != self.rpy {
            self.rpy = rpy;
            self.rotation = rpy_matrix(rpy);
        }
        &self.rotation
    }
}

/// Checks a target's dimension at construction.
fn check_dim(what: &'static str, target: &impl Target, expected: usize) -> Result<(), ConfigError> {
    if target.dim() == expected {
        Ok(())
    } else {
        Err(ConfigError::Dimension {
            what,
            expected,
            got: target.dim(),
        })
    }
}

/// Checks and hands a new target value to `target` ([`Task::set_target`]).
fn set_checked(
    target: &mut impl Target,
    position: &[f64],
    velocity: Option<&[f64]>,
) -> Result<(), SetTargetError> {
    let dim = target.dim();
    check_target_value("position", position, dim)?;
    if let Some(velocity) = velocity {
        check_target_value("velocity", velocity, dim)?;
    }
    target.set(position, velocity)
}

/// Column `j` of a 6 x n Jacobian (column-major): `(J_v j, J_w j)`.
#[inline]
fn columns(jacobian: &Matrix6xX<f64>, j: usize) -> (Vector3<f64>, Vector3<f64>) {
    let col = &jacobian.as_slice()[6 * j..6 * j + 6];
    (
        Vector3::new(col[0], col[1], col[2]),
        Vector3::new(col[3], col[4], col[5]),
    )
}

/// The orientation of a frame of the chain driven to a target orientation: one row,
///
/// ```text
/// h     = -gain theta^2                                  rad^2 times gain's units
/// dh/dq = -2 gain (R e)^T J_w                            (1 x n, per rad of each joint)
/// dh/dt = +2 gain (R e) . omega_d
/// ```
///
/// with `theta` in `[0, pi]` the angle of `R_d^T R` and `e = log(R_d^T R)` (rad; `R e = R_d e`
/// in base coordinates), `J_w` the angular rows of the frame's geometric Jacobian (base axes),
/// and `omega_d` the target's base-frame angular velocity from its roll, pitch and yaw rates
/// (docs/method.md#orientation-pose-and-field-of-view). Along a motion with frame angular
/// velocity `omega = J_w q'`, `dh/dt` in all is `-2 gain (R e) . (omega - omega_d)`.
///
/// The target (dimension 3) is `(roll, pitch, yaw)` in rad, `R_d = Rz(yaw) Ry(pitch) Rx(roll)`
/// in the base frame (URDF), and its velocity the rates of those angles (rad/s). `theta` is
/// computed robustly near 0 and pi; at `theta = pi` exactly `e` takes one of its two values
/// (`h` is at its minimum there and not differentiable; the gradient stays finite).
#[derive(Debug, Clone)]
pub struct FrameOrientation<T> {
    frame: Frame,
    gain: f64,
    target: T,
    gamma: ClassK,
    criticality: Criticality,
    desired: RpyCache,
    jacobian: Matrix6xX<f64>,
}

impl<T: Target> FrameOrientation<T> {
    /// The orientation task of `frame` (from `chain.frame`, `link_frame` or `tip_frame`), gain
    /// `gain > 0` (units of `h` per rad^2), target `(roll, pitch, yaw)` (rad, base frame).
    ///
    /// # Errors
    /// [`ConfigError::NotPositive`] / [`ConfigError::NonFinite`] for `gain`,
    /// [`ConfigError::Dimension`] for a target whose dimension is not 3.
    pub fn new(
        frame: Frame,
        gain: f64,
        target: T,
        gamma: ClassK,
        criticality: Criticality,
    ) -> Result<Self, ConfigError> {
        check_positive("orientation gain", gain)?;
        check_dim("orientation target (roll, pitch, yaw)", &target, 3)?;
        Ok(Self {
            frame,
            gain,
            target,
            gamma,
            criticality,
            desired: RpyCache::new(),
            jacobian: Matrix6xX::zeros(0),
        })
    }

    /// The frame.
    pub fn frame(&self) -> &Frame {
        &self.frame
    }

    /// The target.
    pub fn target(&self) -> &T {
        &self.target
    }
}

impl<T: Target + Send> Task<RobotSystem> for FrameOrientation<T> {
    fn n_rows(&self) -> usize {
        1
    }
    fn criticality(&self) -> Criticality {
        self.criticality
    }
    fn class_k(&self) -> &ClassK {
        &self.gamma
    }
    fn setup(&mut self, system: &RobotSystem) -> Result<(), ConfigError> {
        system.check_frame(&self.frame, "frame")?;
        self.jacobian = Matrix6xX::zeros(system.state_dim());
        Ok(())
    }
    fn evaluate(
        &mut self,
        system: &RobotSystem,
        _x: &[f64],
        t: f64,
        rows: TaskRowsMut<'_>,
    ) -> Result<(), EvalError> {
        let cache = system.kinematics()?;
        let pose = cache.pose(&self.frame)?;
        cache.jacobian(&self.frame, &mut self.jacobian)?;
        let (rpy, rates, moving) = read_target::<3>(&self.target, t, "orientation target")?;
        let (theta, re) = orientation_error(pose.rotation.matrix(), self.desired.rotation(rpy));
        let slope = -2.0 * self.gain;
        rows.h[0] = -self.gain * theta * theta;
        for (j, d) in rows.dh_dx.iter_mut().enumerate() {
            *d = slope * re.dot(&columns(&self.jacobian, j).1);
        }
        rows.dh_dt[0] = if moving {
            -slope * re.dot(&rpy_rates_to_omega(rpy, rates))
        } else {
            0.0
        };
        Ok(())
    }
    /// Sets `(roll, pitch, yaw)` (rad) and their rates (rad/s; `None`: 0), through
    /// [`Target::set`].
    fn set_target(
        &mut self,
        position: &[f64],
        velocity: Option<&[f64]>,
    ) -> Result<(), SetTargetError> {
        set_checked(&mut self.target, position, velocity)
    }
}

/// The full pose of a frame of the chain driven to a target pose, as one row with one slack
/// (pink's `FrameTask` as a single CBF):
///
/// ```text
/// h     = -gain (w_p |p - p_d|^2 + w_R theta^2)                        dimensionless
/// dh/dq = -2 gain (w_p (p - p_d)^T J_v + w_R (R e)^T J_w)             (1 x n)
/// dh/dt = +2 gain (w_p (p - p_d) . p_d' + w_R (R e) . omega_d)
/// ```
///
/// `p` the frame's origin and `p_d` the target position (m, base frame), `theta`, `e` and
/// `omega_d` as in [`FrameOrientation`], `J_v`, `J_w` the linear and angular rows of the frame's
/// geometric Jacobian (base axes), `w_p` in 1/m^2 and `w_R` in 1/rad^2, so that `h` and `gain`
/// are dimensionless (docs/method.md#orientation-pose-and-field-of-view).
///
/// The target (dimension 6) is `(x, y, z, roll, pitch, yaw)`: position in m, then orientation
/// in rad (`R_d = Rz(yaw) Ry(pitch) Rx(roll)`, base frame); its velocity is `(p_d', rpy rates)`.
#[derive(Debug, Clone)]
pub struct FramePose<T> {
    frame: Frame,
    gain: f64,
    position_weight: f64,
    orientation_weight: f64,
    target: T,
    gamma: ClassK,
    criticality: Criticality,
    desired: RpyCache,
    jacobian: Matrix6xX<f64>,
}

impl<T: Target> FramePose<T> {
    /// The pose task of `frame`, gain `gain > 0` (dimensionless), weights
    /// `position_weight > 0` (1/m^2) and `orientation_weight > 0` (1/rad^2), target
    /// `(x, y, z, roll, pitch, yaw)` (m, rad; base frame).
    ///
    /// # Errors
    /// [`ConfigError::NotPositive`] / [`ConfigError::NonFinite`] for the gain or a weight,
    /// [`ConfigError::Dimension`] for a target whose dimension is not 6.
    pub fn new(
        frame: Frame,
        gain: f64,
        position_weight: f64,
        orientation_weight: f64,
        target: T,
        gamma: ClassK,
        criticality: Criticality,
    ) -> Result<Self, ConfigError> {
        check_positive("pose gain", gain)?;
        check_positive("pose position weight", position_weight)?;
        check_positive("pose orientation weight", orientation_weight)?;
        check_dim("pose target (x, y, z, roll, pitch, yaw)", &target, 6)?;
        Ok(Self {
            frame,
            gain,
            position_weight,
            orientation_weight,
            target,
            gamma,
            criticality,
            desired: RpyCache::new(),
            jacobian: Matrix6xX::zeros(0),
        })
    }

    /// The frame.
    pub fn frame(&self) -> &Frame {
        &self.frame
    }

    /// The target.
    pub fn target(&self) -> &T {
        &self.target
    }
}

impl<T: Target + Send> Task<RobotSystem> for FramePose<T> {
    fn n_rows(&self) -> usize {
        1
    }
    fn criticality(&self) -> Criticality {
        self.criticality
    }
    fn class_k(&self) -> &ClassK {
        &self.gamma
    }
    fn setup(&mut self, system: &RobotSystem) -> Result<(), ConfigError> {
        system.check_frame(&self.frame, "frame")?;
        self.jacobian = Matrix6xX::zeros(system.state_dim());
        Ok(())
    }
    fn evaluate(
        &mut self,
        system: &RobotSystem,
        _x: &[f64],
        t: f64,
        rows: TaskRowsMut<'_>,
    ) -> Result<(), EvalError> {
        let cache = system.kinematics()?;
        let pose = cache.pose(&self.frame)?;
        cache.jacobian(&self.frame, &mut self.jacobian)?;
        let (target, velocity, moving) = read_target::<6>(&self.target, t, "pose target")?;
        let rpy = [target[3], target[4], target[5]];
        let (theta, re) = orientation_error(pose.rotation.matrix(), self.desired.rotation(rpy));
        let ep = pose.translation.vector - Vector3::new(target[0], target[1], target[2]);
        let (wp, wr) = (self.position_weight, self.orientation_weight);
        rows.h[0] = -self.gain * (wp * ep.norm_squared() + wr * theta * theta);
        // dh/dq_j = c_p . J_v j + c_R . J_w j.
        let (cp, cr) = (-2.0 * self.gain * wp * ep, -2.0 * self.gain * wr * re);
        for (j, d) in rows.dh_dx.iter_mut().enumerate() {
            let (jv, jw) = columns(&self.jacobian, j);
            *d = cp.dot(&jv) + cr.dot(&jw);
        }
        rows.dh_dt[0] = if moving {
            let pd_dot = Vector3::new(velocity[0], velocity[1], velocity[2]);
            let omega_d = rpy_rates_to_omega(rpy, [velocity[3], velocity[4], velocity[5]]);
            -(cp.dot(&pd_dot) + cr.dot(&omega_d))
        } else {
            0.0
        };
        Ok(())
    }
    /// Sets `(x, y, z, roll, pitch, yaw)` (m, rad) and its velocity (m/s, rad/s; `None`: 0),
    /// through [`Target::set`].
    fn set_target(
        &mut self,
        position: &[f64],
        velocity: Option<&[f64]>,
    ) -> Result<(), SetTargetError> {
        set_checked(&mut self.target, position, velocity)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Rotation3, Unit};

    /// `rpy_matrix` is nalgebra's `from_euler_angles` (roll about x, then pitch about y, then
    /// yaw about z, in the fixed axes), to 1e-15.
    #[test]
    fn rpy_matrix_is_the_urdf_convention() {
        for rpy in [[0.3, -1.1, 2.0], [-2.5, 0.7, -0.4], [0.0, 1.5, 3.1]] {
            let expected = Rotation3::from_euler_angles(rpy[0], rpy[1], rpy[2]);
            assert!((rpy_matrix(rpy) - expected.matrix()).abs().max() < 1e-15);
        }
    }

    /// The rotation error of `R_d Rot(n, theta)` from `R_d` is `theta` and `R_d theta n`
    /// (1e-12) over the whole range, both branches.
    #[test]
    fn rotation_error_recovers_angle_and_axis() {
        let r_d = rpy_matrix([0.4, -0.2, 1.3]);
        let axis = Unit::new_normalize(Vector3::new(0.3, -0.8, 0.5));
        for theta in [0.0, 1e-9, 0.3, 1.0, 1.5, 1.6, 2.5, 3.0, 3.1] {
            let r = r_d * Rotation3::from_axis_angle(&axis, theta).matrix();
            let (got, e) = orientation_error(&r, &r_d);
            assert!((got - theta).abs() < 1e-12, "{theta}: {got}");
            assert!(
                (e - r_d * axis.into_inner() * theta).norm() < 1e-12,
                "{theta}"
            );
        }
    }
}
