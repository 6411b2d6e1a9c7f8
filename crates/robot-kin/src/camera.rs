//! A pinhole camera on a chain frame: projection of a world point and the image Jacobian of a
//! point feature (docs/method.md#visual-servoing-of-a-point-feature).

use nalgebra::{
    Dyn, IsometryMatrix3, Matrix, Matrix2x6, Point3, RawStorageMut, Vector2, Vector3, U2,
};

use crate::cache::KinematicsCache;
use crate::error::{KinError, ModelError};
use crate::frame::Frame;
use crate::MAX_COORDINATE;

/// The smallest depth `Z` (m) at which a point counts as in front of the camera; at or below it
/// projection is an error ([`KinError::PointNotInFront`]) rather than a huge or infinite number.
pub const MIN_DEPTH: f64 = 1e-9;

/// Pinhole intrinsics: pixel `u = fx * x + cx`, `v = fy * y + cy` for normalised `(x, y)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Intrinsics {
    fx: f64,
    fy: f64,
    cx: f64,
    cy: f64,
}

impl Intrinsics {
    /// Focal lengths `fx, fy` (pixels, positive) and principal point `cx, cy` (pixels).
    pub fn new(fx: f64, fy: f64, cx: f64, cy: f64) -> Result<Self, ModelError> {
        for (field, value, positive) in [
            ("fx", fx, true),
            ("fy", fy, true),
            ("cx", cx, false),
            ("cy", cy, false),
        ] {
            let in_range = value.is_finite() && value.abs() <= MAX_COORDINATE;
            if !in_range || (positive && value <= 0.0) {
                return Err(ModelError::InvalidIntrinsics { field, value });
            }
        }
        Ok(Self { fx, fy, cx, cy })
    }

    /// `(fx, fy, cx, cy)`.
    pub fn values(&self) -> (f64, f64, f64, f64) {
        (self.fx, self.fy, self.cx, self.cy)
    }

    /// Pixel coordinates of the normalised image point `s`.
    pub fn to_pixel(&self, s: &Vector2<f64>) -> Vector2<f64> {
        Vector2::new(self.fx * s.x + self.cx, self.fy * s.y + self.cy)
    }
}

/// Where a world point lands in the camera.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Projection {
    /// The point in camera coordinates `(X, Y, Z)`, m; `Z > MIN_DEPTH`.
    pub camera_point: Vector3<f64>,
    /// Normalised image coordinates `s = (X/Z, Y/Z)`.
    pub normalized: Vector2<f64>,
    /// Pixel coordinates, when the camera has intrinsics.
    pub pixel: Option<Vector2<f64>>,
}

impl Projection {
    /// Depth `Z` of the point along the optical axis, m.
    pub fn depth(&self) -> f64 {
        self.camera_point.z
    }
}

/// A camera rigidly mounted on a chain: its optical frame (z along the optical axis, x to the
/// right and y down in the image) is a [`Frame`] of the chain, i.e. a link frame and the camera's
/// extrinsic offset.
///
/// World points are in the chain's base frame.
#[derive(Debug, Clone, Copy)]
pub struct Camera {
    frame: Frame,
    intrinsics: Option<Intrinsics>,
}

impl Camera {
    /// A camera whose optical frame is `frame`, e.g.
    /// `chain.frame("panda_link8", extrinsic)?`, without intrinsics.
    pub fn new(frame: Frame) -> Self {
        Self {
            frame,
            intrinsics: None,
        }
    }

    /// The same camera with pixel intrinsics.
    pub fn with_intrinsics(self, intrinsics: Intrinsics) -> Self {
        Self {
            intrinsics: Some(intrinsics),
            ..self
        }
    }

    /// The optical frame.
    pub fn frame(&self) -> &Frame {
        &self.frame
    }

    /// The intrinsics, if any.
    pub fn intrinsics(&self) -> Option<&Intrinsics> {
        self.intrinsics.as_ref()
    }

    /// Projection of the static world point `p` (base frame, m) at the configuration held by
    /// `cache`: `(X, Y, Z) = R_cw (p - p_c)`, `s = (X/Z, Y/Z)`, and pixels if intrinsics are set.
    pub fn project(
        &self,
        cache: &KinematicsCache,
        p: &Point3<f64>,
    ) -> Result<Projection, KinError> {
        self.project_from(&cache.pose(&self.frame)?, p)
    }

    /// Projection of `p` for the camera pose `pose` (optical frame in base frame).
    fn project_from(
        &self,
        pose: &IsometryMatrix3<f64>,
        p: &Point3<f64>,
    ) -> Result<Projection, KinError> {
        if let Some(index) = p.iter().position(|v| !v.is_finite()) {
            return Err(KinError::NonFiniteInput {
                what: "world point",
                index,
            });
        }
        if p.iter().any(|v| v.abs() > MAX_COORDINATE) {
            return Err(KinError::OutOfRange {
                what: "world point",
            });
        }
        let camera_point = pose
            .rotation
            .inverse_transform_vector(&(p.coords - pose.translation.vector));
        let depth = camera_point.z;
        if depth.is_nan() || depth <= MIN_DEPTH {
            return Err(KinError::PointNotInFront { depth });
        }
        let normalized = Vector2::new(camera_point.x / depth, camera_point.y / depth);
        Ok(Projection {
            camera_point,
            normalized,
            pixel: self.intrinsics.map(|k| k.to_pixel(&normalized)),
        })
    }

    /// The 2 x n image Jacobian `ds/dq` of the normalised coordinates of the static world point
    /// `p` (base frame, m) into `out`, and the point's [`Projection`].
    ///
    /// Equal to `L_s * blockdiag(R_cw, R_cw) * J_c` (docs/method.md#visual-servoing-of-a-point-feature) with `J_c` the geometric
    /// Jacobian of the camera frame origin in base axes, computed here without forming either
    /// factor: a revolute joint with axis `z_j` through `o_j` moves the point in camera
    /// coordinates by `dX/dq_j = -R_cw (z_j x (p - o_j))`, a prismatic one by `-R_cw z_j`, and
    /// `ds = [dX/Z - x dZ/Z, dY/Z - y dZ/Z]`. Pixel rows are these rows times `fx` and `fy`.
    pub fn image_jacobian<S>(
        &self,
        cache: &KinematicsCache,
        p: &Point3<f64>,
        out: &mut Matrix<f64, U2, Dyn, S>,
    ) -> Result<Projection, KinError>
    where
        S: RawStorageMut<f64, U2, Dyn>,
    {
        if out.ncols() != cache.dof() {
            return Err(KinError::Dimension {
                what: "image jacobian columns",
                expected: cache.dof(),
                got: out.ncols(),
            });
        }
        self.image_jacobian_columns(cache, p, |j, dx, dy| {
            (out[(0, j)], out[(1, j)]) = (dx, dy);
        })
    }

    /// [`image_jacobian`](Self::image_jacobian) into `rows`, **row-major** 2 x n:
    /// `rows[j] = dx/dq_j`, `rows[n + j] = dy/dq_j`, laid out as a QP's constraint rows are.
    pub fn image_jacobian_rows(
        &self,
        cache: &KinematicsCache,
        p: &Point3<f64>,
        rows: &mut [f64],
    ) -> Result<Projection, KinError> {
        let n = cache.dof();
        if rows.len() != 2 * n {
            return Err(KinError::Dimension {
                what: "image jacobian entries (2 x n)",
                expected: 2 * n,
                got: rows.len(),
            });
        }
        let (x_row, y_row) = rows.split_at_mut(n);
        self.image_jacobian_columns(cache, p, |j, dx, dy| {
            (x_row[j], y_row[j]) = (dx, dy);
        })
    }

    /// The projection of `p`, and column `j` of its image Jacobian passed to `write(j, dx/dq_j,
    /// dy/dq_j)` for every joint (`out` sized by the caller).
    #[inline]
    fn image_jacobian_columns(
        &self,
        cache: &KinematicsCache,
        p: &Point3<f64>,
        mut write: impl FnMut(usize, f64, f64),
    ) -> Result<Projection, KinError> {
        let pose = cache.pose(&self.frame)?;
        let projection = self.project_from(&pose, p)?;
        let inv_z = 1.0 / projection.depth();
        let s = projection.normalized;
        // Joint j moves the point, seen from the camera, by d = -R' w_j (camera axes) with
        // w_j = z_j x (p - o_j) (rotational) or z_j (prismatic); the image point by
        // ((d_x - s_x d_z) / z, (d_y - s_y d_z) / z). With the camera's axes r_0, r_1, r_2 (the
        // columns of R, base frame) that is (m_x . w_j, m_y . w_j) for the two fixed rows
        // m_x = -(r_0 - s_x r_2) / z and m_y = -(r_1 - s_y r_2) / z.
        let r = pose.rotation.matrix();
        let (r0, r1, r2) = (r.column(0), r.column(1), r.column(2));
        let m_x = (r2 * s.x - r0) * inv_z;
        let m_y = (r2 * s.y - r1) * inv_z;
        for j in 0..cache.dof() {
            if j >= self.frame.moved_by() {
                write(j, 0.0, 0.0);
                continue;
            }
            let (axis, on_axis, rotational) = cache.joint_axis(j);
            let world = if rotational {
                axis.cross(&(p.coords - on_axis))
            } else {
                axis
            };
            write(j, m_x.dot(&world), m_y.dot(&world));
        }
        Ok(projection)
    }
}

/// The interaction matrix `L_s` of a point feature at normalised coordinates `s = (x, y)` and
/// depth `z` (m): `s' = L_s (v, w)` with the camera twist `(v, w)` in camera axes
/// (docs/method.md#visual-servoing-of-a-point-feature). `z` must exceed [`MIN_DEPTH`].
pub fn interaction_matrix(s: &Vector2<f64>, z: f64) -> Result<Matrix2x6<f64>, KinError> {
    if z.is_nan() || z <= MIN_DEPTH {
        return Err(KinError::PointNotInFront { depth: z });
    }
    if z.is_infinite() {
        return Err(KinError::NonFiniteInput {
            what: "depth",
            index: 0,
        });
    }
    if let Some(index) = s.iter().position(|v| !v.is_finite()) {
        return Err(KinError::NonFiniteInput {
            what: "image point",
            index,
        });
    }
    let (x, y) = (s.x, s.y);
    let iz = 1.0 / z;
    #[rustfmt::skip]
    let l = Matrix2x6::new(
        -iz, 0.0, x * iz, x * y, -(1.0 + x * x), y,
        0.0, -iz, y * iz, 1.0 + y * y, -x * y, -x,
    );
    Ok(l)
}
