//! Small constant-transform helpers: URDF `rpy` origins and the rotation that turns a joint axis
//! into the local z axis.

use nalgebra::{IsometryMatrix3, Matrix3, Rotation3, Translation3, Vector3};

/// The URDF origin transform: translation `xyz` (m), then the fixed-axis roll-pitch-yaw rotation
/// `R = Rz(yaw) * Ry(pitch) * Rx(roll)` (rad).
pub(crate) fn origin(xyz: [f64; 3], rpy: [f64; 3]) -> IsometryMatrix3<f64> {
    let [roll, pitch, yaw] = rpy;
    let rotation = rot_z(yaw) * rot_y(pitch) * rot_x(roll);
    IsometryMatrix3::from_parts(Translation3::new(xyz[0], xyz[1], xyz[2]), rotation)
}

fn rot_x(a: f64) -> Rotation3<f64> {
    let (s, c) = a.sin_cos();
    Rotation3::from_matrix_unchecked(Matrix3::new(1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c))
}

fn rot_y(a: f64) -> Rotation3<f64> {
    let (s, c) = a.sin_cos();
    Rotation3::from_matrix_unchecked(Matrix3::new(c, 0.0, s, 0.0, 1.0, 0.0, -s, 0.0, c))
}

fn rot_z(a: f64) -> Rotation3<f64> {
    let (s, c) = a.sin_cos();
    Rotation3::from_matrix_unchecked(Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0))
}

/// A rotation `A` with `A * z = axis` for a unit `axis`, exact (a signed permutation) when
/// `axis` is a coordinate axis, so that the common cases add no rounding.
pub(crate) fn align_z_to(axis: &Vector3<f64>) -> Rotation3<f64> {
    let m = match (axis.x, axis.y, axis.z) {
        (0.0, 0.0, 1.0) => Some(Matrix3::identity()),
        (0.0, 0.0, -1.0) => Some(Matrix3::new(1.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, -1.0)),
        // Signed permutations with determinant +1 whose third column is the axis.
        (1.0, 0.0, 0.0) => Some(Matrix3::new(0.0, 0.0, 1.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0)),
        (-1.0, 0.0, 0.0) => Some(Matrix3::new(0.0, 0.0, -1.0, -1.0, 0.0, 0.0, 0.0, 1.0, 0.0)),
        (0.0, 1.0, 0.0) => Some(Matrix3::new(0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 1.0, 0.0, 0.0)),
        (0.0, -1.0, 0.0) => Some(Matrix3::new(0.0, -1.0, 0.0, 0.0, 0.0, -1.0, 1.0, 0.0, 0.0)),
        _ => None,
    };
    match m {
        Some(m) => Rotation3::from_matrix_unchecked(m),
        None => {
            // Any orthonormal completion of the axis: pick the coordinate axis least aligned
            // with it, Gram-Schmidt, cross product.
            let helper = if axis.x.abs() <= axis.y.abs() && axis.x.abs() <= axis.z.abs() {
                Vector3::x()
            } else if axis.y.abs() <= axis.z.abs() {
                Vector3::y()
            } else {
                Vector3::z()
            };
            let x = (helper - axis * axis.dot(&helper)).normalize();
            let y = axis.cross(&x);
            Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[x, y, *axis]))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rpy_matches_nalgebra_euler_convention() {
        // nalgebra documents from_euler_angles as roll, then pitch, then yaw about fixed axes,
        // the URDF convention; an independent construction of the same rotation.
        let (r, p, y) = (0.3, -1.1, 2.4);
        let ours = origin([0.0; 3], [r, p, y]).rotation;
        let theirs = Rotation3::from_euler_angles(r, p, y);
        assert!((ours.matrix() - theirs.matrix()).amax() < 1e-15);
    }

    #[test]
    fn alignment_maps_z_to_axis_and_is_orthonormal() {
        let axes = [
            Vector3::x(),
            -Vector3::x(),
            Vector3::y(),
            -Vector3::y(),
            Vector3::z(),
            -Vector3::z(),
            Vector3::new(1.0, 2.0, -3.0).normalize(),
            Vector3::new(-0.2, 0.1, 0.05).normalize(),
        ];
        for a in axes {
            let r = align_z_to(&a);
            assert!((r * Vector3::z() - a).amax() < 1e-15, "{a}");
            let m = r.matrix();
            assert!((m.transpose() * m - Matrix3::identity()).amax() < 1e-15);
            assert!((m.determinant() - 1.0).abs() < 1e-15);
        }
    }
}
