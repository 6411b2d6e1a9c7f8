//! Geometric Jacobians against central finite differences of the forward map, at seeded random
//! configurations (a third of the joints within 1e-4 of a limit), on the Panda and on an arm with
//! oblique axes, a prismatic and a continuous joint, rpy origins and fixed joints.

use crate::common;

use nalgebra::{DVector, IsometryMatrix3, Matrix6xX, Translation3, UnitQuaternion, Vector3};
use robot_kin::{Frame, KinematicsCache, SerialChain};
use test_kit::SplitMix64;

/// Step and tolerance of the central differences: truncation O(h^2) ~ 1e-12, rounding
/// ~ eps / h ~ 2e-10 for poses of order 1 m; 1e-8 leaves a margin of 50.
const STEP: f64 = 1e-6;
const TOL: f64 = 1e-8;

fn tool_offset() -> IsometryMatrix3<f64> {
    IsometryMatrix3::from_parts(
        Translation3::new(0.03, -0.05, 0.11),
        UnitQuaternion::from_euler_angles(0.4, -0.7, 1.3).to_rotation_matrix(),
    )
}

/// Every frame of interest on `chain`: each link frame, and the tip and one middle link with a
/// tool offset.
fn frames(chain: &SerialChain) -> Vec<Frame> {
    let links: Vec<&str> = chain.link_names().collect();
    let mut frames: Vec<Frame> = links.iter().map(|l| chain.link_frame(l).unwrap()).collect();
    frames.push(chain.frame(chain.tip_link(), tool_offset()).unwrap());
    frames.push(chain.frame(links[links.len() / 2], tool_offset()).unwrap());
    frames
}

fn check_against_finite_differences(chain: &SerialChain, seed: u64, configurations: usize) {
    let mut rng = SplitMix64::new(seed);
    let mut cache = KinematicsCache::new(chain);
    let n = chain.dof();
    let mut jacobian = Matrix6xX::zeros(n);
    let frames = frames(chain);
    for _ in 0..configurations {
        let q = common::random_q(chain, &mut rng);
        chain.forward(&q, &mut cache).unwrap();
        for frame in &frames {
            cache.jacobian(frame, &mut jacobian).unwrap();
            // The row-major position query: the same position and linear rows, bit for bit.
            let mut rows = vec![f64::NAN; 3 * n];
            let position = cache.position_jacobian(frame, &mut rows).unwrap();
            assert_eq!(position, cache.pose(frame).unwrap().translation.vector);
            for (r, row) in rows.chunks_exact(n).enumerate() {
                for (j, &v) in row.iter().enumerate() {
                    assert_eq!(v, jacobian[(r, j)], "linear row {r}, column {j}");
                }
            }
            let numeric = common::numeric_jacobian(chain, frame, &q, STEP);
            for (j, column) in numeric.iter().enumerate() {
                for (i, &expected) in column.iter().enumerate() {
                    let got = jacobian[(i, j)];
                    assert!(
                        (got - expected).abs() < TOL,
                        "J[{i},{j}] = {got}, numeric {expected}, q = {q:?}"
                    );
                }
            }
        }
    }
}

#[test]
fn panda_position_and_orientation_jacobians_match_finite_differences() {
    check_against_finite_differences(&SerialChain::panda(), 0x5eed_0001, 40);
}

#[test]
fn exotic_arm_jacobians_match_finite_differences() {
    let chain = common::exotic();
    assert_eq!(chain.joint_names(), ["j1", "j2", "j3", "j4", "j5"]);
    check_against_finite_differences(&chain, 0x5eed_0002, 40);
}

/// `J q'` equals the derivative of the pose along random straight motions `q(t) = q0 + t q'`
/// (central difference in t, step 1e-6, tolerance 1e-8 as above).
#[test]
fn jacobian_times_qdot_is_the_pose_derivative_along_random_motions() {
    for (chain, seed) in [(SerialChain::panda(), 11), (common::exotic(), 12)] {
        let mut rng = SplitMix64::new(seed);
        let mut cache = KinematicsCache::new(&chain);
        let mut jacobian = Matrix6xX::zeros(chain.dof());
        let frame = chain.frame(chain.tip_link(), tool_offset()).unwrap();
        for _ in 0..50 {
            let q0 = common::random_q(&chain, &mut rng);
            let qdot: Vec<f64> = (0..chain.dof()).map(|_| rng.uniform(-2.0, 2.0)).collect();
            let at =
                |t: f64| -> Vec<f64> { q0.iter().zip(&qdot).map(|(q, v)| q + t * v).collect() };
            let (pp, rp) = common::pose_at(&chain, &frame, &at(STEP));
            let (pm, rm) = common::pose_at(&chain, &frame, &at(-STEP));
            let (_, r0) = common::pose_at(&chain, &frame, &q0);
            let v = (pp - pm) / (2.0 * STEP);
            let w = common::angular_velocity(&((rp - rm) / (2.0 * STEP)), &r0);
            chain.forward(&q0, &mut cache).unwrap();
            cache.jacobian(&frame, &mut jacobian).unwrap();
            let twist = &jacobian * DVector::from_column_slice(&qdot);
            let expected = [v.x, v.y, v.z, w.x, w.y, w.z];
            for (i, e) in expected.iter().enumerate() {
                assert!(
                    (twist[i] - e).abs() < 4.0 * TOL,
                    "row {i}: {} vs {e}",
                    twist[i]
                );
            }
        }
    }
}

/// A frame on link 3 of the Panda moves only with joints 1..3: the other columns are exactly
/// zero and the pose does not depend on them.
#[test]
fn joints_after_a_frame_give_zero_columns() {
    let chain = SerialChain::panda();
    let frame = chain.frame("panda_link3", tool_offset()).unwrap();
    assert_eq!(frame.moved_by(), 3);
    let mut cache = KinematicsCache::new(&chain);
    let mut jacobian = Matrix6xX::from_element(7, f64::NAN);
    chain.forward(&robot_kin::panda::READY, &mut cache).unwrap();
    cache.jacobian(&frame, &mut jacobian).unwrap();
    for j in 3..7 {
        assert!(jacobian.column(j).iter().all(|&v| v == 0.0));
    }
    let base = chain.link_frame("panda_link0").unwrap();
    cache.jacobian(&base, &mut jacobian).unwrap();
    assert!(jacobian.iter().all(|&v| v == 0.0));
    assert_eq!(cache.pose(&base).unwrap(), IsometryMatrix3::identity());
}

/// A prismatic joint contributes (axis, 0); the exotic arm's j3 slides along -x of its frame.
#[test]
fn prismatic_column_is_the_axis_in_base_axes() {
    let chain = common::exotic();
    let mut cache = KinematicsCache::new(&chain);
    let mut jacobian = Matrix6xX::zeros(chain.dof());
    chain
        .forward(&[0.3, -0.2, 0.1, 1.0, 0.5], &mut cache)
        .unwrap();
    cache.tip_jacobian(&mut jacobian).unwrap();
    let l3 = cache.pose(&chain.link_frame("l3").unwrap()).unwrap();
    let axis = l3.rotation * -Vector3::x();
    assert!((jacobian.fixed_view::<3, 1>(0, 2) - axis).amax() < 1e-14);
    assert!(jacobian.fixed_view::<3, 1>(3, 2).amax() == 0.0);
}
