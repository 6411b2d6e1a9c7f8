//! The built-in Panda against hand computations from the DH table and against the same arm
//! loaded from tests/fixtures/panda.urdf.

use crate::common;

use nalgebra::{Matrix3, Matrix6xX, Vector3};
use robot_kin::{panda, JointKind, KinematicsCache, SerialChain};
use test_kit::SplitMix64;

const H: f64 = std::f64::consts::FRAC_1_SQRT_2; // sqrt(2)/2

fn flange(q: &[f64]) -> (Vector3<f64>, Matrix3<f64>) {
    let chain = SerialChain::panda();
    common::pose_at(&chain, &chain.tip_frame(), q)
}

/// q = 0, by hand from the modified DH table (T_i = RotX(alpha) TransX(a) RotZ(q) TransZ(d),
/// origin step in the previous frame (a, -sin(alpha) d, cos(alpha) d)):
///   o1 = (0, 0, 0.333), R1 = I
///   R2 = Rx(-pi/2): y2 = (0, 0, -1);     o2 = o1
///   step (0, -0.316, 0) in frame 2 = -0.316 y2 = (0, 0, 0.316): o3 = (0, 0, 0.649), R3 = I
///   step (0.0825, 0, 0):          o4 = (0.0825, 0, 0.649), R4 = Rx(pi/2): y4 = (0, 0, 1)
///   step (-0.0825, 0.384, 0) in 4 = (-0.0825, 0, 0.384): o5 = (0, 0, 1.033), R5 = I
///   R6 = Rx(pi/2), o6 = o5; step (0.088, 0, 0): o7 = (0.088, 0, 1.033), R7 = Rx(pi) = diag(1,-1,-1)
///   flange: o7 + 0.107 z7 = (0.088, 0, 1.033 - 0.107) = (0.088, 0, 0.926), R = diag(1, -1, -1).
/// This is also the published flange position of the Panda at q = 0.
#[test]
fn flange_at_zero_configuration_matches_hand_computation() {
    let (p, r) = flange(&[0.0; 7]);
    assert!((p - Vector3::new(0.088, 0.0, 0.926)).amax() < 1e-12, "{p}");
    assert!(
        (r - Matrix3::from_diagonal(&Vector3::new(1.0, -1.0, -1.0))).amax() < 1e-12,
        "{r}"
    );
}

/// Ready pose q = [0, -pi/4, 0, -3pi/4, 0, pi/2, pi/4], by hand (h = sqrt(2)/2), q1 = q3 = q5 = 0
/// so the arm stays in the x-z plane:
///   R2 = Rx(-pi/2) Rz(-pi/4): x2 = (h, 0, h), y2 = (h, 0, -h), z2 = (0, 1, 0); o2 = (0, 0, 0.333)
///   o3 = o2 - 0.316 y2 = (-0.316 h, 0, 0.333 + 0.316 h); x3 = x2, y3 = (0,1,0), z3 = -y2 = (-h, 0, h)
///   o4 = o3 + 0.0825 x3 = (-0.2335 h, 0, 0.333 + 0.3985 h)
///   R4 = R3 Rx(pi/2) Rz(-3pi/4): x4 = -h (x3 + z3) = (0, 0, -1), y4 = h (x3 - z3) = (1, 0, 0)
///   o5 = o4 - 0.0825 x4 + 0.384 y4 = (0.384 - 0.2335 h, 0, 0.4155 + 0.3985 h)
///   R5 = R4 Rx(-pi/2): x5 = (0,0,-1), y5 = -z4 = (0,1,0), z5 = y4 = (1,0,0)
///   R6 = R5 Rx(pi/2) Rz(pi/2): x6 = z5 = (1,0,0), y6 = -x5 = (0,0,1), z6 = -y5 = (0,-1,0)
///   o7 = o6 + 0.088 x6 = (0.472 - 0.2335 h, 0, 0.4155 + 0.3985 h); z7 = -y6 = (0, 0, -1)
///   R7 = R6 Rx(pi/2) Rz(pi/4): x7 = h x6 + h z6 = (h, -h, 0), y7 = -h x6 + h z6 = (-h, -h, 0)
///   flange = o7 + 0.107 z7 = (0.472 - 0.2335 h, 0, 0.3085 + 0.3985 h)
///          = (0.306890567, 0, 0.590282052)  (the published ~ (0.307, 0, 0.590) of the ready pose).
#[test]
fn flange_at_ready_pose_matches_hand_computation() {
    let (p, r) = flange(&panda::READY);
    let expected = Vector3::new(0.472 - 0.2335 * H, 0.0, 0.3085 + 0.3985 * H);
    assert!((p - expected).amax() < 1e-12, "{p} vs {expected}");
    assert!((p - Vector3::new(0.306_890_567, 0.0, 0.590_282_052)).amax() < 1e-9);
    let expected_r = Matrix3::from_columns(&[
        Vector3::new(H, -H, 0.0),
        Vector3::new(-H, -H, 0.0),
        Vector3::new(0.0, 0.0, -1.0),
    ]);
    assert!((r - expected_r).amax() < 1e-12, "{r}");
}

#[test]
fn built_in_names_and_limits_match_the_urdf_fixture_and_data_sheet() {
    let built_in = SerialChain::panda();
    let loaded = common::panda_urdf("panda_link0", "panda_link8");
    assert_eq!(built_in.joint_names(), loaded.joint_names());
    assert_eq!(
        built_in.link_names().collect::<Vec<_>>(),
        loaded.link_names().collect::<Vec<_>>()
    );
    assert_eq!(built_in.joint_kinds(), &[JointKind::Revolute; 7]);
    assert_eq!(built_in.joint_kinds(), loaded.joint_kinds());
    assert_eq!(built_in.lower_limits(), loaded.lower_limits());
    assert_eq!(built_in.upper_limits(), loaded.upper_limits());
    assert_eq!(built_in.velocity_limits(), loaded.velocity_limits());
    // Data sheet values (docs/method.md#the-pandas-data), typed again here.
    assert_eq!(built_in.lower_limits()[3], -3.0718);
    assert_eq!(built_in.upper_limits()[5], 3.7525);
    assert_eq!(built_in.velocity_limits()[6], 2.61);
    assert_eq!(
        (built_in.base_link(), built_in.tip_link()),
        ("panda_link0", "panda_link8")
    );
}

/// Every link frame and the tip Jacobian agree to 1e-12 (the only differences are the
/// rounding of pi/2 in the file and cos(pi/2) ~ 6e-17 in the table) at seeded configurations.
#[test]
fn built_in_equals_urdf_fixture_in_fk_and_jacobian() {
    let built_in = SerialChain::panda();
    let loaded = common::panda_urdf("panda_link0", "panda_link8");
    let (mut c1, mut c2) = (
        KinematicsCache::new(&built_in),
        KinematicsCache::new(&loaded),
    );
    let (mut j1, mut j2) = (Matrix6xX::zeros(7), Matrix6xX::zeros(7));
    let mut rng = SplitMix64::new(0x9a4d_a001);
    for _ in 0..200 {
        let q = common::random_q(&built_in, &mut rng);
        built_in.forward(&q, &mut c1).unwrap();
        loaded.forward(&q, &mut c2).unwrap();
        for link in built_in.link_names() {
            let p1 = c1.pose(&built_in.link_frame(link).unwrap()).unwrap();
            let p2 = c2.pose(&loaded.link_frame(link).unwrap()).unwrap();
            assert!(
                (p1.to_homogeneous() - p2.to_homogeneous()).amax() < 1e-12,
                "{link} at {q:?}"
            );
        }
        c1.tip_jacobian(&mut j1).unwrap();
        c2.tip_jacobian(&mut j2).unwrap();
        assert!((&j1 - &j2).amax() < 1e-12);
    }
}

/// The off-chain hand branch is ignored, and fixed joints after the last moving one are folded:
/// panda_hand is the flange turned by -pi/4 about z.
#[test]
fn chain_to_the_hand_folds_the_fixed_joints() {
    let to_hand = common::panda_urdf("panda_link0", "panda_hand");
    assert_eq!(to_hand.dof(), 7);
    let q = panda::READY;
    let (p_hand, r_hand) = common::pose_at(&to_hand, &to_hand.tip_frame(), &q);
    let (p_flange, r_flange) = flange(&q);
    let rz = nalgebra::Rotation3::from_axis_angle(&Vector3::z_axis(), -std::f64::consts::FRAC_PI_4);
    assert!((p_hand - p_flange).amax() < 1e-12);
    assert!((r_hand - r_flange * rz.matrix()).amax() < 1e-12);
}
