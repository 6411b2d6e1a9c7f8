//! The malformed-URDF corpus (tests/fixtures/malformed, one defect per file), a truncated file,
//! a huge generated one, and bad requests: each gives its own typed error naming the joint or
//! link and the field, never a panic.

use crate::common;

use robot_kin::{ChainEnd, JointField, KinematicsCache, LinkRef, ModelError, SerialChain};

fn load(name: &str, tip: &str) -> ModelError {
    let path = common::fixture(&format!("malformed/{name}.urdf"));
    match SerialChain::from_urdf_file(&path, "base", tip) {
        Ok(_) => panic!("{name} loaded"),
        Err(e) => e,
    }
}

fn assert_names(e: &ModelError, words: &[&str]) {
    let message = e.to_string();
    for w in words {
        assert!(message.contains(w), "`{message}` does not name {w}");
    }
}

#[test]
fn non_finite_numbers_name_joint_and_field() {
    for (file, field) in [
        ("nan_origin_xyz", JointField::OriginXyz),
        ("infinite_origin_rpy", JointField::OriginRpy),
        ("nan_limit", JointField::LimitUpper),
        ("nan_axis", JointField::Axis),
    ] {
        let e = load(file, "l2");
        assert!(
            matches!(&e, ModelError::NonFinite { joint, field: f } if joint == "j2" && *f == field),
            "{file}: {e:?}"
        );
        assert_names(&e, &["j2", &field.to_string()]);
    }
}

#[test]
fn origins_beyond_the_largest_coordinate_are_errors() {
    let xml = std::fs::read_to_string(common::fixture("malformed/nan_origin_xyz.urdf")).unwrap();
    let e = SerialChain::from_urdf_str(&xml.replace("0 nan 0.2", "0 -1e150 0.2"), "base", "l2")
        .unwrap_err();
    assert!(
        matches!(&e, ModelError::OutOfRange { joint, field: JointField::OriginXyz, value } if joint == "j2" && *value == -1e150),
        "{e:?}"
    );
}

#[test]
fn limit_defects_are_their_own_variants() {
    let e = load("inverted_limits", "l2");
    assert!(
        matches!(&e, ModelError::InvertedLimits { joint, lower, upper } if joint == "j2" && *lower == 1.5 && *upper == -1.5),
        "{e:?}"
    );
    let e = load("negative_velocity", "l2");
    assert!(
        matches!(&e, ModelError::NonPositiveVelocityLimit { joint, velocity } if joint == "j2" && *velocity == -2.0),
        "{e:?}"
    );
    let e = load("revolute_without_limits", "l2");
    assert!(
        matches!(&e, ModelError::MissingLimits { joint, kind: "revolute" } if joint == "j2"),
        "{e:?}"
    );
    assert_names(&e, &["j2", "limit"]);
}

#[test]
fn axis_defects_are_their_own_variants() {
    let e = load("zero_axis", "l2");
    assert!(
        matches!(&e, ModelError::ZeroAxis { joint } if joint == "j2"),
        "{e:?}"
    );
    let e = load("non_unit_axis", "l2");
    assert!(
        matches!(&e, ModelError::NonUnitAxis { joint, norm } if joint == "j2" && *norm == 2.0),
        "{e:?}"
    );
    assert_names(&e, &["j2", "axis"]);
}

#[test]
fn link_graph_defects_are_their_own_variants() {
    let e = load("unknown_parent", "l2");
    assert!(
        matches!(&e, ModelError::UnknownLink { joint, field: LinkRef::Parent, link } if joint == "j2" && link == "l9"),
        "{e:?}"
    );
    let e = load("unknown_child", "l2");
    assert!(
        matches!(&e, ModelError::UnknownLink { joint, field: LinkRef::Child, link } if joint == "j2" && link == "l9"),
        "{e:?}"
    );
    assert_names(&e, &["j2", "child link", "l9"]);
    let e = load("cyclic", "l1");
    assert!(
        matches!(&e, ModelError::Cycle { link } if link == "base" || link == "l1"),
        "{e:?}"
    );
    let e = load("self_parent", "l2");
    assert!(
        matches!(&e, ModelError::Cycle { link } if link == "l2"),
        "{e:?}"
    );
    let e = load("two_parents", "l1");
    assert!(
        matches!(&e, ModelError::MultipleParents { link, first, second } if link == "l1" && first == "j1" && second == "j2"),
        "{e:?}"
    );
    let e = load("duplicate_link", "l2");
    assert!(
        matches!(&e, ModelError::DuplicateLink { link } if link == "l1"),
        "{e:?}"
    );
    let e = load("duplicate_joint", "l2");
    assert!(
        matches!(&e, ModelError::DuplicateJoint { joint } if joint == "j1"),
        "{e:?}"
    );
}

#[test]
fn unsupported_joints_on_the_chain_are_errors() {
    let e = load("floating_on_chain", "l2");
    assert!(
        matches!(&e, ModelError::UnsupportedJoint { joint, kind: "floating" } if joint == "j2"),
        "{e:?}"
    );
    let e = load("mimic_on_chain", "l2");
    assert!(
        matches!(&e, ModelError::UnsupportedJoint { joint, kind: "mimic" } if joint == "j2"),
        "{e:?}"
    );
    // Off the chain they are ignored: the chain base -> l1 stops before j2.
    let path = common::fixture("malformed/floating_on_chain.urdf");
    assert_eq!(
        SerialChain::from_urdf_file(path, "base", "l1")
            .unwrap()
            .dof(),
        1
    );
}

#[test]
fn truncated_and_missing_files_are_errors() {
    let e = load("truncated", "l2");
    assert!(matches!(e, ModelError::Parse { .. }), "{e:?}");
    let e =
        SerialChain::from_urdf_file(common::fixture("malformed/no_such_file.urdf"), "base", "l2")
            .unwrap_err();
    assert!(
        matches!(&e, ModelError::Io { path, .. } if path.ends_with("no_such_file.urdf")),
        "{e:?}"
    );
    for text in [
        "",
        "<robot",
        "not xml at all",
        "<robot name='x'><joint name='j' type='revolute'/></robot>",
    ] {
        assert!(
            matches!(
                SerialChain::from_urdf_str(text, "a", "b"),
                Err(ModelError::Parse { .. })
            ),
            "{text}"
        );
    }
}

#[test]
fn bad_requests_on_a_good_file() {
    let xml = std::fs::read_to_string(common::fixture("panda.urdf")).unwrap();
    let e = SerialChain::from_urdf_str(&xml, "nope", "panda_link8").unwrap_err();
    assert!(
        matches!(&e, ModelError::LinkNotFound { end: ChainEnd::Base, link } if link == "nope"),
        "{e:?}"
    );
    let e = SerialChain::from_urdf_str(&xml, "panda_link0", "nope").unwrap_err();
    assert!(
        matches!(&e, ModelError::LinkNotFound { end: ChainEnd::Tip, link } if link == "nope"),
        "{e:?}"
    );
    // Upwards, and across two branches, there is no base-to-tip path.
    for (base, tip) in [
        ("panda_link8", "panda_link0"),
        ("panda_leftfinger", "panda_rightfinger"),
    ] {
        let e = SerialChain::from_urdf_str(&xml, base, tip).unwrap_err();
        assert!(
            matches!(&e, ModelError::NoPath { base: b, tip: t } if b == base && t == tip),
            "{e:?}"
        );
    }
    let chain = SerialChain::panda();
    assert!(
        matches!(chain.link_frame("panda_hand"), Err(ModelError::LinkNotOnChain { link }) if link == "panda_hand")
    );
    let bad = nalgebra::IsometryMatrix3::translation(f64::NAN, 0.0, 0.0);
    assert!(matches!(
        chain.frame("panda_link8", bad),
        Err(ModelError::InvalidOffset { .. })
    ));
}

/// A planar chain of `n` revolute joints about z, each link `length` along x of its parent.
fn polygon_arm(n: usize, length: f64, defect_at: Option<usize>) -> String {
    let mut xml = String::from("<robot name=\"huge\">\n<link name=\"l0\"/>\n");
    for i in 1..=n {
        xml.push_str(&format!("<link name=\"l{i}\"/>\n"));
    }
    for i in 1..=n {
        let x = if defect_at == Some(i) {
            "nan".to_owned()
        } else {
            length.to_string()
        };
        xml.push_str(&format!(
            "<joint name=\"j{i}\" type=\"revolute\"><origin xyz=\"{x} 0 0\"/><parent link=\"l{}\"/>\
             <child link=\"l{i}\"/><axis xyz=\"0 0 1\"/><limit lower=\"-3.2\" upper=\"3.2\" velocity=\"1\"/></joint>\n",
            i - 1
        ));
    }
    xml.push_str("</robot>\n");
    xml
}

/// 2000 joints (about 0.4 MB of XML) load in linear time; with every joint at 2 pi / n the links
/// close a regular polygon, so the tip returns to the base origin (tolerance 1e-12 m over 2000
/// products of O(1) rotations). A defect in the last joint is still found and named.
#[test]
fn huge_generated_file() {
    let n = 2000;
    let chain =
        SerialChain::from_urdf_str(&polygon_arm(n, 0.001, None), "l0", &format!("l{n}")).unwrap();
    assert_eq!(chain.dof(), n);
    let mut cache = KinematicsCache::new(&chain);
    let q = vec![std::f64::consts::TAU / n as f64; n];
    chain.forward(&q, &mut cache).unwrap();
    let tip = cache.tip_pose().translation.vector;
    assert!(tip.amax() < 1e-12, "{tip}");
    let e = SerialChain::from_urdf_str(&polygon_arm(n, 0.001, Some(n)), "l0", "l1").unwrap_err();
    assert!(
        matches!(&e, ModelError::NonFinite { joint, field: JointField::OriginXyz } if *joint == format!("j{n}")),
        "{e:?}"
    );
}
