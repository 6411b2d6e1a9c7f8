//! The camera's field of view as a barrier (feature `robot`): [`FieldOfView`], one row that keeps
//! a static world point inside a cone around the optical axis
//! (docs/method.md#orientation-pose-and-field-of-view).

use nalgebra::{Matrix6xX, Vector3};
use robot_kin::Camera;

use crate::class_k::ClassK;
use crate::error::{check_finite, check_positive, ConfigError, EvalError};
use crate::robot::RobotSystem;
use crate::system::ControlAffine;
use crate::task::{Criticality, Task, TaskRowsMut};

/// The distance (m) from the camera centre below which the direction of the ray to the point,
/// hence [`FieldOfView`]'s `h`, is undefined: a step there is an [`EvalError::PointAtCamera`].
pub const MIN_RAY_LENGTH: f64 = 1e-9;

/// A static world point kept inside the cone of half-angle `alpha` around a camera's optical
/// axis: one row,
///
/// ```text
/// h     = gain (cos(angle(z_c, r)) - cos(alpha)) = gain (z_c . r / |r| - cos(alpha))
/// dh/dq = gain ((z_c x r^)^T J_w - ((z_c - (z_c . r^) r^) / |r|)^T J_v)      (1 x n)
/// dh/dt = 0                                                            (a static point)
/// ```
///
/// `h` is dimensionless (a difference of cosines times a dimensionless `gain`), positive while
/// the point is inside the cone. `z_c` is the optical axis (the camera frame's z axis, base
/// coordinates), `c` the camera centre (the frame's origin, m), `r = P - c` the ray to the point
/// `P` (base frame, m), `r^ = r / |r|`, and `J_v`, `J_w` the linear and angular rows of the
/// geometric Jacobian of the camera frame (base axes): the centre moves at `v = J_v q'`, so
/// `r' = -v`, and the axis turns at `omega = J_w q'`, so `z_c' = omega x z_c`. Safety-critical
/// by default in the scenarios: the point never leaves the cone. A point closer than
/// [`MIN_RAY_LENGTH`] to the centre is an [`EvalError::PointAtCamera`] at step time.
#[derive(Debug, Clone)]
pub struct FieldOfView {
    camera: Camera,
    point: Vector3<f64>,
    half_angle: f64,
    cos_half_angle: f64,
    gain: f64,
    gamma: ClassK,
    criticality: Criticality,
    jacobian: Matrix6xX<f64>,
}

impl FieldOfView {
    /// The cone of half-angle `half_angle` (rad, in `(0, pi)`) around `camera`'s optical axis
    /// that must hold `point` (base frame, m), scaled by `gain > 0`.
    ///
    /// # Errors
    /// [`ConfigError::NonFinite`] for a coordinate of `point`, [`ConfigError::OutOfRange`] for
    /// `half_angle`, [`ConfigError::NotPositive`] / [`ConfigError::NonFinite`] for `gain`.
    pub fn new(
        camera: Camera,
        point: [f64; 3],
        half_angle: f64,
        gain: f64,
        gamma: ClassK,
        criticality: Criticality,
    ) -> Result<Self, ConfigError> {
        check_finite("field of view point", &point)?;
        if !(half_angle > 0.0 && half_angle < std::f64::consts::PI) {
            return Err(ConfigError::OutOfRange {
                what: "field of view half angle (rad)",
                value: half_angle,
                range: "(0, pi)",
            });
        }
        check_positive("field of view gain", gain)?;
        Ok(Self {
            camera,
            point: Vector3::from(point),
            half_angle,
            cos_half_angle: half_angle.cos(),
            gain,
            gamma,
            criticality,
            jacobian: Matrix6xX::zeros(0),
        })
    }

    /// The camera.
    pub fn camera(&self) -> &Camera {
        &self.camera
    }

    /// The observed point (base frame, m).
    pub fn point(&self) -> [f64; 3] {
        self.point.into()
    }

    /// The cone's half-angle (rad).
    pub fn half_angle(&self) -> f64 {
        self.half_angle
    }
}

impl Task<RobotSystem> for FieldOfView {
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
        system.check_frame(self.camera.frame(), "camera")?;
        self.jacobian = Matrix6xX::zeros(system.state_dim());
        Ok(())
    }
    fn evaluate(
        &mut self,
        system: &RobotSystem,
        _x: &[f64],
        _t: f64,
        rows: TaskRowsMut<'_>,
    ) -> Result<(), EvalError> {
        let cache = system.kinematics()?;
        let frame = self.camera.frame();
        let pose = cache.pose(frame)?;
        let ray = self.point - pose.translation.vector;
        let distance = ray.norm();
        if distance.is_nan() || distance < MIN_RAY_LENGTH {
            return Err(EvalError::PointAtCamera {
                distance,
                min: MIN_RAY_LENGTH,
            });
        }
        cache.jacobian(frame, &mut self.jacobian)?;
        let axis: Vector3<f64> = pose.rotation.matrix().column(2).into();
        let unit = ray / distance;
        let cos = axis.dot(&unit);
        rows.h[0] = self.gain * (cos - self.cos_half_angle);
        // Coefficients of omega and v in dh/dt.
        let along_w = self.gain * axis.cross(&unit);
        let along_v = (-self.gain / distance) * (axis - cos * unit);
        let js = self.jacobian.as_slice();
        for (d, col) in rows.dh_dx.iter_mut().zip(js.chunks_exact(6)) {
            *d = along_v.x * col[0]
                + along_v.y * col[1]
                + along_v.z * col[2]
                + along_w.x * col[3]
                + along_w.y * col[4]
                + along_w.z * col[5];
        }
        rows.dh_dt[0] = 0.0;
        Ok(())
    }
}
