//! [`KinematicsCache`]: the joint frames of one configuration, and the pose and Jacobian queries
//! answered from them.

use nalgebra::{Dyn, IsometryMatrix3, Matrix, RawStorageMut, Vector3, U6};

use crate::chain::{joint_frame, SerialChain, Step, MAX_COORDINATE};
use crate::error::KinError;
use crate::frame::Frame;

/// The result of [`SerialChain::forward`] for one configuration `q`: the frame of every joint in
/// the base frame. Created once per chain (the only allocation), refilled at every control step,
/// then queried any number of times without recomputing the forward kinematics.
///
/// A new cache holds the configuration `q = 0`.
#[derive(Debug, Clone)]
pub struct KinematicsCache {
    chain: u64,
    tip: Frame,
    q: Vec<f64>,
    rotational: Vec<bool>,
    /// Internal frame of each joint after its motion, in the base frame. Its z axis is the joint
    /// axis and its origin a point on that axis.
    joints: Vec<IsometryMatrix3<f64>>,
}

impl KinematicsCache {
    /// A cache for `chain`, filled at `q = 0`.
    pub fn new(chain: &SerialChain) -> Self {
        let n = chain.dof();
        let mut cache = Self {
            chain: chain.id(),
            tip: chain.tip_frame(),
            q: vec![0.0; n],
            rotational: chain.steps().iter().map(|s| s.rotational).collect(),
            joints: vec![IsometryMatrix3::identity(); n],
        };
        let q = vec![0.0; n];
        cache.fill(chain.steps(), &q);
        cache
    }

    pub(crate) fn chain_id(&self) -> u64 {
        self.chain
    }

    /// The forward pass (`q` already checked against the chain).
    pub(crate) fn fill(&mut self, steps: &[Step], q: &[f64]) {
        let mut previous = IsometryMatrix3::identity();
        for ((frame, step), &qi) in self.joints.iter_mut().zip(steps).zip(q) {
            *frame = joint_frame(&previous, step, qi);
            previous = *frame;
        }
        self.q.copy_from_slice(q);
    }

    /// Every joint frame origin within [`MAX_COORDINATE`] (NaN fails too).
    pub(crate) fn positions_in_range(&self) -> bool {
        self.joints.iter().all(|f| {
            f.translation
                .vector
                .iter()
                .all(|v| v.abs() <= MAX_COORDINATE)
        })
    }

    /// The configuration the cache holds.
    pub fn q(&self) -> &[f64] {
        &self.q
    }

    /// Number of joints (columns of every Jacobian).
    pub fn dof(&self) -> usize {
        self.q.len()
    }

    fn check(&self, frame: &Frame) -> Result<(), KinError> {
        if frame.chain() == self.chain {
            Ok(())
        } else {
            Err(KinError::ForeignChain { what: "frame" })
        }
    }

    /// Pose of `frame` in the base frame: `rotation` maps the frame's axes to the base axes,
    /// `translation` is the frame origin in base coordinates (m).
    pub fn pose(&self, frame: &Frame) -> Result<IsometryMatrix3<f64>, KinError> {
        self.check(frame)?;
        Ok(self.pose_unchecked(frame))
    }

    pub(crate) fn pose_unchecked(&self, frame: &Frame) -> IsometryMatrix3<f64> {
        match frame.joint() {
            Some(j) => self.joints[j] * frame.offset(),
            None => *frame.offset(),
        }
    }

    /// The origin of `frame` in base coordinates (m): the translation of
    /// [`pose_unchecked`](Self::pose_unchecked) without its rotation product.
    fn origin_unchecked(&self, frame: &Frame) -> Vector3<f64> {
        let offset = frame.offset().translation.vector;
        match frame.joint() {
            Some(j) => self.joints[j].rotation * offset + self.joints[j].translation.vector,
            None => offset,
        }
    }

    /// Pose of the tip link frame in the base frame (see [`pose`](Self::pose)).
    pub fn tip_pose(&self) -> IsometryMatrix3<f64> {
        self.pose_unchecked(&self.tip)
    }

    /// Geometric Jacobian of `frame`'s origin into `out` (6 x n): rows 0..3 the linear velocity
    /// of the frame origin, rows 3..6 the angular velocity of the frame, both in the base frame's
    /// axes, per unit joint velocity (`(v, w) = J q'`). Joints that do not move the frame give
    /// zero columns.
    pub fn jacobian<S>(
        &self,
        frame: &Frame,
        out: &mut Matrix<f64, U6, Dyn, S>,
    ) -> Result<(), KinError>
    where
        S: RawStorageMut<f64, U6, Dyn>,
    {
        self.check(frame)?;
        if out.ncols() != self.dof() {
            return Err(KinError::Dimension {
                what: "jacobian columns",
                expected: self.dof(),
                got: out.ncols(),
            });
        }
        let point = self.origin_unchecked(frame);
        self.write_jacobian(frame.moved_by(), &point, out);
        Ok(())
    }

    /// Geometric Jacobian of the tip link frame's origin (see [`jacobian`](Self::jacobian)).
    pub fn tip_jacobian<S>(&self, out: &mut Matrix<f64, U6, Dyn, S>) -> Result<(), KinError>
    where
        S: RawStorageMut<f64, U6, Dyn>,
    {
        self.jacobian(&self.tip, out)
    }

    fn write_jacobian<S>(
        &self,
        moved_by: usize,
        point: &Vector3<f64>,
        out: &mut Matrix<f64, U6, Dyn, S>,
    ) where
        S: RawStorageMut<f64, U6, Dyn>,
    {
        for j in 0..self.dof() {
            let mut column = out.column_mut(j);
            if j >= moved_by {
                column.fill(0.0);
                continue;
            }
            let (linear, angular) = self.jacobian_column(j, point);
            column.fixed_rows_mut::<3>(0).copy_from(&linear);
            column.fixed_rows_mut::<3>(3).copy_from(&angular);
        }
    }

    /// The position of `frame`'s origin (base frame, m) and the linear-velocity rows of its
    /// geometric Jacobian (base axes, m/rad or m/m) into `rows`, **row-major** 3 x n:
    /// `rows[r * n + j] = dp_r / dq_j`. The rows 0..3 of [`jacobian`](Self::jacobian) without the
    /// angular ones, laid out as a QP's constraint rows are.
    pub fn position_jacobian(
        &self,
        frame: &Frame,
        rows: &mut [f64],
    ) -> Result<Vector3<f64>, KinError> {
        self.check(frame)?;
        let n = self.dof();
        if rows.len() != 3 * n {
            return Err(KinError::Dimension {
                what: "position jacobian entries (3 x n)",
                expected: 3 * n,
                got: rows.len(),
            });
        }
        let point = self.origin_unchecked(frame);
        let (x_row, rest) = rows.split_at_mut(n);
        let (y_row, z_row) = rest.split_at_mut(n);
        for j in 0..n {
            let linear = if j < frame.moved_by() {
                self.jacobian_column(j, &point).0
            } else {
                Vector3::zeros()
            };
            (x_row[j], y_row[j], z_row[j]) = (linear.x, linear.y, linear.z);
        }
        Ok(point)
    }

    /// Column `j` of the geometric Jacobian of a point `point` (base frame) moved by joint `j`:
    /// `(z_j x (point - o_j), z_j)` for a revolute joint with axis `z_j` through `o_j`,
    /// `(z_j, 0)` for a prismatic one.
    #[inline]
    fn jacobian_column(&self, j: usize, point: &Vector3<f64>) -> (Vector3<f64>, Vector3<f64>) {
        let (z, on_axis, rotational) = self.joint_axis(j);
        if rotational {
            (z.cross(&(point - on_axis)), z)
        } else {
            (z, Vector3::zeros())
        }
    }

    /// Axis (unit, base axes) and a point on the axis (base coordinates, m) of joint `j` at the
    /// cached configuration, for `j < dof()`.
    pub(crate) fn joint_axis(&self, j: usize) -> (Vector3<f64>, Vector3<f64>, bool) {
        let frame = &self.joints[j];
        (
            frame.rotation.matrix().column(2).into(),
            frame.translation.vector,
            self.rotational[j],
        )
    }
}
