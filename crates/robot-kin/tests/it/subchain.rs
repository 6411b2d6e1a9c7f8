//! A chain whose base is not the robot's root equals the full chain expressed in that base
//! (pose and Jacobian), the case another Rust kinematics crate gets wrong.

use crate::common;

use nalgebra::{Matrix3, Matrix6xX};
use robot_kin::KinematicsCache;
use test_kit::SplitMix64;

/// With joints before the sub-chain's base frozen, the base link is at rest, so velocities
/// relative to it are the full-chain velocities rotated into its axes:
/// `J_sub = blockdiag(R_0b^T, R_0b^T) J_full[:, k..]` and `T_sub = T_0b^-1 T_0t`. Tolerance
/// 1e-12 (two evaluation orders of the same products).
#[test]
fn sub_chain_equals_full_chain_in_the_sub_base() {
    for (base, tip, first) in [
        ("panda_link2", "panda_link8", 2),
        ("panda_link3", "panda_hand", 3),
        ("panda_link7", "panda_link8", 7),
    ] {
        let full = common::panda_urdf("panda_link0", tip);
        let sub = common::panda_urdf(base, tip);
        assert_eq!(sub.dof(), 7 - first);
        assert_eq!(sub.joint_names(), &full.joint_names()[first..]);
        let (mut cf, mut cs) = (KinematicsCache::new(&full), KinematicsCache::new(&sub));
        let (mut jf, mut js) = (Matrix6xX::zeros(7), Matrix6xX::zeros(sub.dof()));
        let base_frame = full.link_frame(base).unwrap();
        let mut rng = SplitMix64::new(0xba5e);
        for _ in 0..50 {
            let q = common::random_q(&full, &mut rng);
            full.forward(&q, &mut cf).unwrap();
            sub.forward(&q[first..], &mut cs).unwrap();
            let t_0b = cf.pose(&base_frame).unwrap();
            let expected_pose = t_0b.inverse() * cf.tip_pose();
            assert!(
                (cs.tip_pose().to_homogeneous() - expected_pose.to_homogeneous()).amax() < 1e-12
            );
            cf.tip_jacobian(&mut jf).unwrap();
            cs.tip_jacobian(&mut js).unwrap();
            let rt: Matrix3<f64> = t_0b.rotation.matrix().transpose();
            for j in 0..sub.dof() {
                let column = jf.column(first + j);
                let v = rt * column.fixed_rows::<3>(0);
                let w = rt * column.fixed_rows::<3>(3);
                assert!(
                    (js.fixed_view::<3, 1>(0, j) - v).amax() < 1e-12,
                    "{base}: v column {j}"
                );
                assert!(
                    (js.fixed_view::<3, 1>(3, j) - w).amax() < 1e-12,
                    "{base}: w column {j}"
                );
            }
        }
    }
}

/// base == tip is a chain with no joint: identity pose, 6 x 0 Jacobian.
#[test]
fn chain_from_a_link_to_itself_is_empty() {
    let chain = common::panda_urdf("panda_link4", "panda_link4");
    assert_eq!(chain.dof(), 0);
    let mut cache = KinematicsCache::new(&chain);
    chain.forward(&[], &mut cache).unwrap();
    assert_eq!(cache.tip_pose(), nalgebra::IsometryMatrix3::identity());
    cache.tip_jacobian(&mut Matrix6xX::zeros(0)).unwrap();
}
