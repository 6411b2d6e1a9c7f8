//! The validated description of one joint on a chain, independent of where it came from
//! (a URDF file or the built-in Panda table).

use nalgebra::{IsometryMatrix3, Vector3};

/// How a joint on a chain moves.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum JointKind {
    /// Rotation about the axis by `q` rad, within finite limits.
    Revolute,
    /// Rotation about the axis by `q` rad, without position limits (limits are `±inf`).
    Continuous,
    /// Translation along the axis by `q` m, within finite limits.
    Prismatic,
}

impl JointKind {
    /// True for the two rotational kinds.
    pub fn is_rotational(self) -> bool {
        !matches!(self, Self::Prismatic)
    }
}

/// One joint of the base-to-tip path, already validated: finite origin, unit axis, limits with
/// `lower <= upper` and a positive velocity limit.
#[derive(Debug, Clone)]
pub(crate) struct JointSpec {
    pub(crate) name: String,
    /// The link the joint moves (its child).
    pub(crate) child: String,
    /// Parent link frame to joint frame at `q = 0`.
    pub(crate) origin: IsometryMatrix3<f64>,
    /// `None` for a fixed joint.
    pub(crate) motion: Option<JointMotion>,
}

/// The variable part of a non-fixed joint.
#[derive(Debug, Clone, Copy)]
pub(crate) struct JointMotion {
    pub(crate) kind: JointKind,
    /// Unit axis in the joint frame.
    pub(crate) axis: Vector3<f64>,
    pub(crate) lower: f64,
    pub(crate) upper: f64,
    pub(crate) velocity: f64,
}
