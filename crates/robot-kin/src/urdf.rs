//! URDF (parsed by urdf-rs) to the validated joint list of one chain.
//!
//! urdf-rs checks the XML and the presence of required attributes; it lets through NaN and
//! infinite numbers, `lower > upper`, zero or non-unit axes, negative velocity limits, revolute
//! joints without limits, unknown or cyclic links and duplicate names. This module checks all of
//! them, for every joint of the file (not only those on the requested chain), so that a broken
//! file is reported as broken whichever chain is asked for.

use nalgebra::Vector3;

use crate::error::{JointField, ModelError};
use crate::geometry::origin;
use crate::spec::{JointKind, JointMotion, JointSpec};
use crate::tree;
use crate::MAX_COORDINATE;

/// How far from 1 the norm of a URDF joint axis may be. Axes within it are normalised (files
/// often round to four digits); axes outside it are rejected as [`ModelError::NonUnitAxis`].
pub const AXIS_NORM_TOLERANCE: f64 = 1e-3;

/// Parses `xml` and returns the validated joints from `base` down to `tip`.
pub(crate) fn chain_specs(xml: &str, base: &str, tip: &str) -> Result<Vec<JointSpec>, ModelError> {
    let robot = urdf_rs::read_from_string(xml).map_err(|source| ModelError::Parse { source })?;
    for joint in &robot.joints {
        validate_joint(joint)?;
    }
    let path = tree::path(&robot, base, tip)?;
    path.into_iter()
        .map(|index| to_spec(&robot.joints[index]))
        .collect()
}

fn finite(joint: &urdf_rs::Joint, field: JointField, values: &[f64]) -> Result<(), ModelError> {
    if values.iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(ModelError::NonFinite {
            joint: joint.name.clone(),
            field,
        })
    }
}

/// The position limits of a revolute or prismatic joint, checked.
fn position_limits(joint: &urdf_rs::Joint, kind: &'static str) -> Result<(f64, f64), ModelError> {
    let limit = &joint.limit;
    if *limit == urdf_rs::JointLimit::default() {
        return Err(ModelError::MissingLimits {
            joint: joint.name.clone(),
            kind,
        });
    }
    for (field, value) in [
        (JointField::LimitLower, limit.lower),
        (JointField::LimitUpper, limit.upper),
    ] {
        if value.is_nan() {
            return Err(ModelError::NonFinite {
                joint: joint.name.clone(),
                field,
            });
        }
    }
    if limit.lower > limit.upper {
        return Err(ModelError::InvertedLimits {
            joint: joint.name.clone(),
            lower: limit.lower,
            upper: limit.upper,
        });
    }
    if limit.lower.is_infinite() || limit.upper.is_infinite() {
        return Err(ModelError::MissingLimits {
            joint: joint.name.clone(),
            kind,
        });
    }
    Ok((limit.lower, limit.upper))
}

/// The velocity limit, `+inf` when a continuous joint has no `<limit>` element.
fn velocity_limit(joint: &urdf_rs::Joint) -> Result<f64, ModelError> {
    let limit = &joint.limit;
    if joint.joint_type == urdf_rs::JointType::Continuous
        && *limit == urdf_rs::JointLimit::default()
    {
        return Ok(f64::INFINITY);
    }
    let velocity = limit.velocity;
    if velocity.is_nan() {
        return Err(ModelError::NonFinite {
            joint: joint.name.clone(),
            field: JointField::LimitVelocity,
        });
    }
    if velocity <= 0.0 {
        return Err(ModelError::NonPositiveVelocityLimit {
            joint: joint.name.clone(),
            velocity,
        });
    }
    Ok(velocity)
}

/// The unit axis of a moving joint.
fn unit_axis(joint: &urdf_rs::Joint) -> Result<Vector3<f64>, ModelError> {
    let xyz = *joint.axis.xyz;
    finite(joint, JointField::Axis, &xyz)?;
    let axis = Vector3::from(xyz);
    let norm = axis.norm();
    if norm == 0.0 {
        return Err(ModelError::ZeroAxis {
            joint: joint.name.clone(),
        });
    }
    if (norm - 1.0).abs() > AXIS_NORM_TOLERANCE {
        return Err(ModelError::NonUnitAxis {
            joint: joint.name.clone(),
            norm,
        });
    }
    Ok(if norm == 1.0 { axis } else { axis / norm })
}

/// The motion of a joint, `None` for fixed joints and for the types the chain does not model
/// (those are rejected only when they lie on the chain, see [`to_spec`]).
fn motion(joint: &urdf_rs::Joint) -> Result<Option<JointMotion>, ModelError> {
    use urdf_rs::JointType as T;
    let (kind, (lower, upper)) = match joint.joint_type {
        T::Revolute => (JointKind::Revolute, position_limits(joint, "revolute")?),
        T::Prismatic => (JointKind::Prismatic, position_limits(joint, "prismatic")?),
        T::Continuous => (JointKind::Continuous, (f64::NEG_INFINITY, f64::INFINITY)),
        T::Fixed | T::Floating | T::Planar | T::Spherical => return Ok(None),
    };
    let axis = unit_axis(joint)?;
    let velocity = velocity_limit(joint)?;
    Ok(Some(JointMotion {
        kind,
        axis,
        lower,
        upper,
        velocity,
    }))
}

fn validate_joint(joint: &urdf_rs::Joint) -> Result<(), ModelError> {
    finite(joint, JointField::OriginXyz, &*joint.origin.xyz)?;
    if let Some(&value) = joint.origin.xyz.iter().find(|v| v.abs() > MAX_COORDINATE) {
        return Err(ModelError::OutOfRange {
            joint: joint.name.clone(),
            field: JointField::OriginXyz,
            value,
        });
    }
    finite(joint, JointField::OriginRpy, &*joint.origin.rpy)?;
    motion(joint).map(drop)
}

fn to_spec(joint: &urdf_rs::Joint) -> Result<JointSpec, ModelError> {
    use urdf_rs::JointType as T;
    let unsupported = match joint.joint_type {
        T::Floating => Some("floating"),
        T::Planar => Some("planar"),
        T::Spherical => Some("spherical"),
        _ if joint.mimic.is_some() => Some("mimic"),
        _ => None,
    };
    if let Some(kind) = unsupported {
        return Err(ModelError::UnsupportedJoint {
            joint: joint.name.clone(),
            kind,
        });
    }
    Ok(JointSpec {
        name: joint.name.clone(),
        child: joint.child.link.clone(),
        origin: origin(*joint.origin.xyz, *joint.origin.rpy),
        motion: motion(joint)?,
    })
}
