//! Helpers shared by the integration tests: fixtures, seeded configurations, finite-difference
//! references.
#![allow(dead_code)] // each test binary uses a subset.

use nalgebra::{Matrix3, Vector3};
use robot_kin::{Frame, KinematicsCache, SerialChain};
use test_kit::SplitMix64;

/// Path of a file in tests/fixtures.
pub fn fixture(name: &str) -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures")
        .join(name)
}

/// The Panda loaded from the fixture written from the data sheet.
pub fn panda_urdf(base: &str, tip: &str) -> SerialChain {
    SerialChain::from_urdf_file(fixture("panda.urdf"), base, tip).expect("panda fixture loads")
}

/// The awkward test arm, world to tool.
pub fn exotic() -> SerialChain {
    SerialChain::from_urdf_file(fixture("exotic.urdf"), "world", "tool")
        .expect("exotic fixture loads")
}

/// A seeded configuration: uniform within the limits (a finite box of +-pi for continuous
/// joints), except that with probability 1/3 a joint is put within 1e-4 of one of its limits.
pub fn random_q(chain: &SerialChain, rng: &mut SplitMix64) -> Vec<f64> {
    chain
        .lower_limits()
        .iter()
        .zip(chain.upper_limits())
        .map(|(&lo, &hi)| {
            let (lo, hi) = if lo.is_finite() {
                (lo, hi)
            } else {
                (-std::f64::consts::PI, std::f64::consts::PI)
            };
            match rng.next_u64() % 6 {
                0 => lo + 1e-4 * rng.unit(),
                1 => hi - 1e-4 * rng.unit(),
                _ => rng.uniform(lo, hi),
            }
        })
        .collect()
}

/// Pose (position, rotation) of `frame` at `q`, by a fresh forward pass.
pub fn pose_at(chain: &SerialChain, frame: &Frame, q: &[f64]) -> (Vector3<f64>, Matrix3<f64>) {
    let mut cache = KinematicsCache::new(chain);
    chain.forward(q, &mut cache).expect("valid q");
    let pose = cache.pose(frame).expect("own frame");
    (pose.translation.vector, *pose.rotation.matrix())
}

/// The angular velocity `w` with `R' = [w]x R`, from the central difference `r_dot` of `R`.
pub fn angular_velocity(r_dot: &Matrix3<f64>, r: &Matrix3<f64>) -> Vector3<f64> {
    let w = r_dot * r.transpose();
    Vector3::new(
        w[(2, 1)] - w[(1, 2)],
        w[(0, 2)] - w[(2, 0)],
        w[(1, 0)] - w[(0, 1)],
    ) * 0.5
}

/// The 6 x n geometric Jacobian of `frame`'s origin by central differences (test-kit's
/// `central_jacobian`, step `h`) of the pose: `v` is the derivative of the origin, `w` the
/// vee of `R' R^T`. Returned as one `[v, w]` array per column, base axes.
pub fn numeric_jacobian(chain: &SerialChain, frame: &Frame, q: &[f64], h: f64) -> Vec<[f64; 6]> {
    let (_, r0) = pose_at(chain, frame, q);
    let pose_vector = |x: &[f64], out: &mut [f64]| {
        let (p, r) = pose_at(chain, frame, x);
        out[..3].copy_from_slice(p.as_slice());
        out[3..].copy_from_slice(r.as_slice());
    };
    let d = test_kit::central_jacobian(pose_vector, q, 12, h);
    let n = q.len();
    (0..n)
        .map(|j| {
            let row = |i: usize| d[i * n + j];
            let r_dot = Matrix3::from_iterator((3..12).map(row));
            let w = angular_velocity(&r_dot, &r0);
            [row(0), row(1), row(2), w.x, w.y, w.z]
        })
        .collect()
}
