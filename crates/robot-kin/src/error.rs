//! Typed errors: [`ModelError`] while a chain, a frame or a camera is built, [`KinError`] while
//! one is evaluated.

use std::fmt;
use std::path::PathBuf;

/// A numeric field of a URDF `<joint>`, as named in the file.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum JointField {
    /// `<origin xyz="...">`, metres.
    OriginXyz,
    /// `<origin rpy="...">`, radians.
    OriginRpy,
    /// `<axis xyz="...">`, a unit vector in the joint frame.
    Axis,
    /// `<limit lower="...">`, rad or m.
    LimitLower,
    /// `<limit upper="...">`, rad or m.
    LimitUpper,
    /// `<limit velocity="...">`, rad/s or m/s.
    LimitVelocity,
}

impl fmt::Display for JointField {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::OriginXyz => "origin xyz",
            Self::OriginRpy => "origin rpy",
            Self::Axis => "axis xyz",
            Self::LimitLower => "limit lower",
            Self::LimitUpper => "limit upper",
            Self::LimitVelocity => "limit velocity",
        })
    }
}

/// Which link reference of a `<joint>` an error is about.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum LinkRef {
    /// `<parent link="...">`.
    Parent,
    /// `<child link="...">`.
    Child,
}

impl fmt::Display for LinkRef {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::Parent => "parent link",
            Self::Child => "child link",
        })
    }
}

/// Which end of the requested chain an error is about.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ChainEnd {
    /// The base link (the frame every result is expressed in).
    Base,
    /// The tip link.
    Tip,
}

impl fmt::Display for ChainEnd {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::Base => "base",
            Self::Tip => "tip",
        })
    }
}

/// An error while building a model: reading or validating a URDF, extracting the chain, attaching
/// a frame or a camera. Every variant names the joint or link and the field at fault.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ModelError {
    /// The URDF file could not be read.
    #[error("cannot read URDF file {}: {source}", path.display())]
    Io {
        /// The file asked for.
        path: PathBuf,
        /// The operating system's error.
        #[source]
        source: std::io::Error,
    },
    /// The text is not a URDF that urdf-rs can parse (malformed or truncated XML, a missing
    /// required attribute, a number that does not parse).
    #[error("URDF does not parse: {source}")]
    Parse {
        /// The parser's error.
        #[source]
        source: urdf_rs::UrdfError,
    },
    /// Two `<link>` elements share a name.
    #[error("link `{link}` is defined twice")]
    DuplicateLink {
        /// The repeated name.
        link: String,
    },
    /// Two `<joint>` elements share a name.
    #[error("joint `{joint}` is defined twice")]
    DuplicateJoint {
        /// The repeated name.
        joint: String,
    },
    /// A numeric field is NaN or infinite where a finite number is required.
    #[error("joint `{joint}`: {field} holds a NaN or infinite value")]
    NonFinite {
        /// The joint.
        joint: String,
        /// The field.
        field: JointField,
    },
    /// A length is so large (above [`MAX_COORDINATE`](crate::MAX_COORDINATE) m in magnitude)
    /// that the kinematics could overflow.
    #[error("joint `{joint}`: {field} value {value} exceeds the largest supported coordinate")]
    OutOfRange {
        /// The joint.
        joint: String,
        /// The field.
        field: JointField,
        /// The value read.
        value: f64,
    },
    /// The joint axis is the zero vector.
    #[error("joint `{joint}`: axis xyz is the zero vector")]
    ZeroAxis {
        /// The joint.
        joint: String,
    },
    /// The joint axis is not a unit vector (its norm differs from 1 by more than
    /// [`AXIS_NORM_TOLERANCE`](crate::AXIS_NORM_TOLERANCE)).
    #[error("joint `{joint}`: axis xyz has norm {norm}, not 1")]
    NonUnitAxis {
        /// The joint.
        joint: String,
        /// The norm found.
        norm: f64,
    },
    /// `lower > upper`.
    #[error("joint `{joint}`: limit lower ({lower}) is above limit upper ({upper})")]
    InvertedLimits {
        /// The joint.
        joint: String,
        /// The lower limit read.
        lower: f64,
        /// The upper limit read.
        upper: f64,
    },
    /// The velocity limit is zero or negative.
    #[error("joint `{joint}`: limit velocity ({velocity}) must be positive")]
    NonPositiveVelocityLimit {
        /// The joint.
        joint: String,
        /// The velocity limit read.
        velocity: f64,
    },
    /// A revolute or prismatic joint has no `<limit>` element (or one with every value zero, which
    /// is how urdf-rs reports a missing one), or infinite position limits.
    #[error("joint `{joint}` ({kind}) has no finite position limits (<limit lower upper>)")]
    MissingLimits {
        /// The joint.
        joint: String,
        /// `"revolute"` or `"prismatic"`.
        kind: &'static str,
    },
    /// A joint refers to a link that no `<link>` element defines.
    #[error("joint `{joint}`: {field} `{link}` is not a link of the robot")]
    UnknownLink {
        /// The joint.
        joint: String,
        /// Parent or child.
        field: LinkRef,
        /// The unknown name.
        link: String,
    },
    /// A link is the child of two joints (the links do not form a tree).
    #[error("link `{link}` is the child of two joints, `{first}` and `{second}`")]
    MultipleParents {
        /// The link.
        link: String,
        /// The first joint naming it as child.
        first: String,
        /// The second joint naming it as child.
        second: String,
    },
    /// Following parent links from `link` comes back to `link`.
    #[error("link `{link}` is its own ancestor: the parent links form a cycle")]
    Cycle {
        /// A link on the cycle.
        link: String,
    },
    /// The requested base or tip link does not exist.
    #[error("{end} link `{link}` is not a link of the robot")]
    LinkNotFound {
        /// Base or tip.
        end: ChainEnd,
        /// The name asked for.
        link: String,
    },
    /// The tip is not a descendant of the base.
    #[error("no chain from base link `{base}` down to tip link `{tip}`")]
    NoPath {
        /// The base link.
        base: String,
        /// The tip link.
        tip: String,
    },
    /// A joint on the base-to-tip path has a type this crate does not model.
    #[error("joint `{joint}` on the chain is {kind}, which is not supported")]
    UnsupportedJoint {
        /// The joint.
        joint: String,
        /// `"floating"`, `"planar"`, `"spherical"` or `"mimic"`.
        kind: &'static str,
    },
    /// A frame was asked for on a link that is not on the chain.
    #[error("link `{link}` is not on the chain")]
    LinkNotOnChain {
        /// The link.
        link: String,
    },
    /// A constant offset (tool, camera extrinsic) holds NaN or infinity, or a translation above
    /// [`MAX_COORDINATE`](crate::MAX_COORDINATE) m.
    #[error("the {what} offset holds a NaN, infinite or out-of-range value")]
    InvalidOffset {
        /// Which offset.
        what: &'static str,
    },
    /// Camera intrinsics out of range: focal lengths must be positive, all four finite and at
    /// most [`MAX_COORDINATE`](crate::MAX_COORDINATE) in magnitude.
    #[error("camera intrinsic {field} = {value} is invalid")]
    InvalidIntrinsics {
        /// `"fx"`, `"fy"`, `"cx"` or `"cy"`.
        field: &'static str,
        /// The value given.
        value: f64,
    },
}

/// An error while evaluating kinematics.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum KinError {
    /// An input or output has the wrong size.
    #[error("{what}: expected {expected}, got {got}")]
    Dimension {
        /// Which argument.
        what: &'static str,
        /// The size required.
        expected: usize,
        /// The size given.
        got: usize,
    },
    /// An input holds NaN or infinity.
    #[error("{what}[{index}] is NaN or infinite")]
    NonFiniteInput {
        /// Which argument.
        what: &'static str,
        /// The first offending index.
        index: usize,
    },
    /// A coordinate beyond [`MAX_COORDINATE`](crate::MAX_COORDINATE) m (a huge prismatic joint
    /// value or world point), where the kinematics would overflow.
    #[error("{what} exceeds the largest supported coordinate")]
    OutOfRange {
        /// `"joint frame position"` or `"world point"`.
        what: &'static str,
    },
    /// A frame or camera was used with a cache of a different chain.
    #[error("the {what} belongs to another chain than the kinematics cache")]
    ForeignChain {
        /// `"frame"`, `"camera"` or `"cache"`.
        what: &'static str,
    },
    /// The point is at or behind the camera plane (depth `Z <= MIN_DEPTH`).
    #[error("point at depth {depth} m is not in front of the camera")]
    PointNotInFront {
        /// The point's depth `Z` along the optical axis, metres.
        depth: f64,
    },
}
