//! Property tests: random (often broken) URDF values never panic and never yield a chain whose
//! kinematics is not finite; random configurations give proper rotations.

use nalgebra::{Matrix3, Matrix6xX};
use proptest::prelude::*;
use robot_kin::{KinematicsCache, SerialChain};

/// A number drawn from the values that break parsers and validators, or an ordinary one.
fn awkward() -> impl Strategy<Value = String> {
    prop_oneof![
        30 => (-3.0..3.0_f64).prop_map(|v| v.to_string()),
        1 => Just("nan".to_owned()),
        1 => Just("inf".to_owned()),
        1 => Just("-inf".to_owned()),
        1 => Just("0".to_owned()),
        1 => Just("1e308".to_owned()),
        1 => Just("-1".to_owned()),
    ]
}

/// A joint as text: type, origin (xyz rpy), axis, limit (lower upper velocity), whether a
/// `<limit>` element is written.
type JointXml = (String, [String; 6], [String; 3], [String; 3], bool);

/// Mostly valid axes (so that many chains load), sometimes awkward ones.
fn axis() -> impl Strategy<Value = [String; 3]> {
    let unit = |x: &str, y: &str, z: &str| [x.to_owned(), y.to_owned(), z.to_owned()];
    prop_oneof![
        2 => Just(unit("0", "0", "1")),
        2 => Just(unit("-1", "0", "0")),
        2 => Just(unit("0.6", "0", "0.8")),
        1 => proptest::array::uniform3(awkward()),
    ]
}

/// Mostly valid limits `lower < 0 < upper`, velocity > 0, sometimes awkward ones.
fn limit() -> impl Strategy<Value = [String; 3]> {
    prop_oneof![
        3 => (-3.0..0.0_f64, 0.0..3.0_f64, 0.1..3.0_f64).prop_map(|(l, u, v)| [l.to_string(), u.to_string(), v.to_string()]),
        1 => proptest::array::uniform3(awkward()),
    ]
}

fn joint_xml() -> impl Strategy<Value = JointXml> {
    (
        prop_oneof![
            Just("revolute"),
            Just("continuous"),
            Just("prismatic"),
            Just("fixed"),
            Just("floating")
        ]
        .prop_map(str::to_owned),
        proptest::array::uniform6(awkward()),
        axis(),
        limit(),
        prop_oneof![4 => Just(true), 1 => Just(false)],
    )
}

fn robot(joints: &[JointXml]) -> String {
    let mut xml = String::from("<robot name=\"r\">\n<link name=\"l0\"/>\n");
    for (i, (kind, origin, axis, limit, with_limit)) in joints.iter().enumerate() {
        let limit = if *with_limit {
            format!(
                "<limit lower=\"{}\" upper=\"{}\" velocity=\"{}\"/>",
                limit[0], limit[1], limit[2]
            )
        } else {
            String::new()
        };
        xml.push_str(&format!(
            "<link name=\"l{c}\"/><joint name=\"j{c}\" type=\"{kind}\"><parent link=\"l{i}\"/><child link=\"l{c}\"/>\
             <origin xyz=\"{} {} {}\" rpy=\"{} {} {}\"/><axis xyz=\"{} {} {}\"/>{limit}</joint>\n",
            origin[0], origin[1], origin[2], origin[3], origin[4], origin[5], axis[0], axis[1], axis[2],
            c = i + 1,
        ));
    }
    xml.push_str("</robot>");
    xml
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, failure_persistence: None, rng_seed: proptest::test_runner::RngSeed::Fixed(0x5eed_0003), ..ProptestConfig::default() })]

    /// Loading never panics; a chain that loads has finite FK and Jacobians at finite q.
    #[test]
    fn random_urdf_values_load_or_fail_cleanly(joints in proptest::collection::vec(joint_xml(), 1..5), q in proptest::collection::vec(-10.0..10.0_f64, 5)) {
        let xml = robot(&joints);
        let loaded = SerialChain::from_urdf_str(&xml, "l0", &format!("l{}", joints.len()));
        if let Ok(chain) = loaded {
            let mut cache = KinematicsCache::new(&chain);
            chain.forward(&q[..chain.dof()], &mut cache).unwrap();
            let pose = cache.tip_pose();
            prop_assert!(pose.to_homogeneous().iter().all(|v| v.is_finite()));
            let mut j = Matrix6xX::zeros(chain.dof());
            cache.tip_jacobian(&mut j).unwrap();
            prop_assert!(j.iter().all(|v| v.is_finite()));
        }
    }

    /// Rotations of every Panda link stay orthonormal with determinant 1 (tolerance 1e-12).
    #[test]
    fn panda_rotations_are_proper(q in proptest::array::uniform7(-4.0..4.0_f64)) {
        let chain = SerialChain::panda();
        let mut cache = KinematicsCache::new(&chain);
        chain.forward(&q, &mut cache).unwrap();
        for link in chain.link_names() {
            let r = *cache.pose(&chain.link_frame(link).unwrap()).unwrap().rotation.matrix();
            prop_assert!((r.transpose() * r - Matrix3::identity()).amax() < 1e-12);
            prop_assert!((r.determinant() - 1.0).abs() < 1e-12);
        }
    }
}

#[test]
fn wrong_inputs_are_errors_not_panics() {
    use robot_kin::KinError;
    let chain = SerialChain::panda();
    let other = SerialChain::panda();
    let mut cache = KinematicsCache::new(&chain);
    assert_eq!(
        chain.forward(&[0.0; 6], &mut cache),
        Err(KinError::Dimension {
            what: "q",
            expected: 7,
            got: 6
        })
    );
    let mut q = [0.0; 7];
    q[4] = f64::NAN;
    assert_eq!(
        chain.forward(&q, &mut cache),
        Err(KinError::NonFiniteInput {
            what: "q",
            index: 4
        })
    );
    assert_eq!(
        other.forward(&[0.0; 7], &mut cache),
        Err(KinError::ForeignChain { what: "cache" })
    );
    assert_eq!(
        cache.pose(&other.tip_frame()).unwrap_err(),
        KinError::ForeignChain { what: "frame" }
    );
    let mut j = Matrix6xX::zeros(8);
    assert!(matches!(
        cache.tip_jacobian(&mut j),
        Err(KinError::Dimension {
            expected: 7,
            got: 8,
            ..
        })
    ));
    assert!(matches!(
        cache.position_jacobian(&chain.tip_frame(), &mut [0.0; 20]),
        Err(KinError::Dimension {
            expected: 21,
            got: 20,
            ..
        })
    ));
    assert_eq!(
        cache
            .position_jacobian(&other.tip_frame(), &mut [0.0; 21])
            .unwrap_err(),
        KinError::ForeignChain { what: "frame" }
    );
    // A prismatic joint pushed to 1e300 m is reported, not turned into infinities.
    let xml = r#"<robot name="r"><link name="a"/><link name="b"/><link name="c"/>
        <joint name="p1" type="prismatic"><parent link="a"/><child link="b"/><axis xyz="1 0 0"/>
        <limit lower="-1" upper="1" velocity="1"/></joint>
        <joint name="p2" type="prismatic"><parent link="b"/><child link="c"/><axis xyz="1 0 0"/>
        <limit lower="-1" upper="1" velocity="1"/></joint></robot>"#;
    let slider = SerialChain::from_urdf_str(xml, "a", "c").unwrap();
    let mut c = KinematicsCache::new(&slider);
    assert_eq!(
        slider.forward(&[1e300, 1e300], &mut c),
        Err(KinError::OutOfRange {
            what: "joint frame position"
        })
    );
    assert_eq!(slider.forward(&[0.5, 0.25], &mut c), Ok(()));
    assert_eq!(c.tip_pose().translation.vector.x, 0.75);
    // A clone is the same chain.
    assert!(chain.clone().forward(&[0.0; 7], &mut cache).is_ok());
}
