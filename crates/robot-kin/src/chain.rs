//! [`SerialChain`]: the validated chain between two links, its constant transforms folded and
//! every joint axis turned into the local z axis, and the forward pass that fills a
//! [`KinematicsCache`].

use std::path::Path;
use std::sync::atomic::{AtomicU64, Ordering};

use nalgebra::{IsometryMatrix3, Matrix3, Rotation3, Translation3};

use crate::cache::KinematicsCache;
use crate::error::{KinError, ModelError};
use crate::frame::Frame;
use crate::geometry::align_z_to;
use crate::spec::{JointKind, JointSpec};
use crate::urdf;

/// The largest coordinate magnitude (m) anywhere in the kinematics: URDF origins, frame offsets,
/// world points and every computed position must stay within it, so that no sum, difference or
/// cross product can overflow to infinity or NaN. Beyond it the result is an error.
pub const MAX_COORDINATE: f64 = 1e100;

/// How far (absolute) an entry of a constant rotation may be from 0 or +-1 and still be taken as
/// exactly that, for the rotations of [`LinkTwist`]: a URDF `rpy` of `+-pi/2` gives
/// `cos(pi/2) = 6.1e-17` for 0.
const LINK_TWIST_TOL: f64 = 1e-15;

/// The rotation of a [`Step`]'s constant transform, with the link twists of Denavit-Hartenberg
/// arms (0 and `+-pi/2` about x, as on the Panda) told apart: for those the forward pass picks
/// and negates the previous frame's axes instead of multiplying by the matrix.
#[derive(Debug, Clone, Copy, PartialEq)]
enum LinkTwist {
    /// No rotation.
    Zero,
    /// `Rx(pi/2)`: the axes `(x, y, z)` become `(x, z, -y)`.
    QuarterX,
    /// `Rx(-pi/2)`: the axes become `(x, -z, y)`.
    MinusQuarterX,
    /// Any other rotation, applied as a matrix.
    Other,
}

/// The twists the forward pass picks columns for, with `(cos, sin)` of their angle about x.
const EXACT_TWISTS: [(LinkTwist, f64, f64); 3] = [
    (LinkTwist::Zero, 1.0, 0.0),
    (LinkTwist::QuarterX, 0.0, 1.0),
    (LinkTwist::MinusQuarterX, 0.0, -1.0),
];

impl LinkTwist {
    /// The twist `rotation` is within [`LINK_TWIST_TOL`] of, entry by entry, and that rotation
    /// exactly (`rotation` itself for [`LinkTwist::Other`]).
    fn of(rotation: &Rotation3<f64>) -> (Self, Rotation3<f64>) {
        for (twist, c, s) in EXACT_TWISTS {
            #[rustfmt::skip]
            let rx = Matrix3::new(
                1.0, 0.0, 0.0,
                0.0, c, -s,
                0.0, s, c,
            );
            if (rotation.matrix() - rx).abs().max() <= LINK_TWIST_TOL {
                return (twist, Rotation3::from_matrix_unchecked(rx));
            }
        }
        (LinkTwist::Other, *rotation)
    }
}

/// One variable joint as the forward pass sees it: the constant transform from the previous
/// joint's internal frame (after its motion) to this joint's internal frame (before its motion),
/// in which the joint axis is `+z`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Step {
    /// Set by [`Step::new`] only: `twist` is derived from its rotation.
    before: IsometryMatrix3<f64>,
    twist: LinkTwist,
    pub(crate) rotational: bool,
}

impl Step {
    /// The step through `before`; a rotation within [`LINK_TWIST_TOL`] of a [`LinkTwist`] other
    /// than [`LinkTwist::Other`] is stored as that rotation, exactly.
    pub(crate) fn new(before: IsometryMatrix3<f64>, rotational: bool) -> Self {
        let (twist, rotation) = LinkTwist::of(&before.rotation);
        Self {
            before: IsometryMatrix3::from_parts(before.translation, rotation),
            twist,
            rotational,
        }
    }
}

/// Where a link of the chain sits: rigidly on the internal frame of joint `joint` (`None`: on the
/// base), at a constant `offset` from it.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Anchor {
    pub(crate) joint: Option<usize>,
    pub(crate) offset: IsometryMatrix3<f64>,
}

/// A serial kinematic chain from a base link to a tip link, with `dof()` variable joints in
/// base-to-tip order.
///
/// Built once (from a URDF or [`SerialChain::panda`]); evaluated with [`SerialChain::forward`]
/// into a caller-owned [`KinematicsCache`]. Fixed joints are folded into constant transforms; a
/// constant rotation ahead of a joint that is within 1e-15 per entry of no turn or of a quarter
/// turn about x (a URDF `rpy` of `+-pi/2` reads `cos(pi/2) = 6.1e-17`) is taken as exactly that;
/// joints off the base-to-tip path are ignored. Every pose and Jacobian is expressed in the
/// **base link frame**; lengths are in metres, angles in radians.
#[derive(Debug, Clone)]
pub struct SerialChain {
    id: u64,
    base: String,
    tip: String,
    joint_names: Vec<String>,
    kinds: Vec<JointKind>,
    lower: Vec<f64>,
    upper: Vec<f64>,
    velocity: Vec<f64>,
    steps: Vec<Step>,
    /// The links of the path, base first, tip last.
    links: Vec<(String, Anchor)>,
}

/// Every chain gets its own identity, so that a frame or cache of one chain cannot be used
/// with another by mistake (clones share it: they are the same chain).
fn next_chain_id() -> u64 {
    static NEXT: AtomicU64 = AtomicU64::new(1);
    NEXT.fetch_add(1, Ordering::Relaxed)
}

impl SerialChain {
    /// The chain from link `base` down to link `tip` of the URDF text `xml`.
    ///
    /// The whole file is validated (see [`ModelError`] for every check), then the joints on the
    /// path become the chain's variables in base-to-tip order.
    pub fn from_urdf_str(xml: &str, base: &str, tip: &str) -> Result<Self, ModelError> {
        let specs = urdf::chain_specs(xml, base, tip)?;
        Ok(Self::from_specs(base, &specs))
    }

    /// [`SerialChain::from_urdf_str`] on the contents of the file at `path`.
    pub fn from_urdf_file(
        path: impl AsRef<Path>,
        base: &str,
        tip: &str,
    ) -> Result<Self, ModelError> {
        let path = path.as_ref();
        let xml = std::fs::read_to_string(path).map_err(|source| ModelError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Self::from_urdf_str(&xml, base, tip)
    }

    /// Builds the chain from validated joints (the path from `base`, in order).
    pub(crate) fn from_specs(base: &str, specs: &[JointSpec]) -> Self {
        let dof = specs.iter().filter(|s| s.motion.is_some()).count();
        let mut chain = Self {
            id: next_chain_id(),
            base: base.to_owned(),
            tip: specs.last().map_or(base, |s| s.child.as_str()).to_owned(),
            joint_names: Vec::with_capacity(dof),
            kinds: Vec::with_capacity(dof),
            lower: Vec::with_capacity(dof),
            upper: Vec::with_capacity(dof),
            velocity: Vec::with_capacity(dof),
            steps: Vec::with_capacity(dof),
            links: Vec::with_capacity(specs.len() + 1),
        };
        let mut anchor = Anchor {
            joint: None,
            offset: IsometryMatrix3::identity(),
        };
        chain.links.push((base.to_owned(), anchor));
        for spec in specs {
            let to_joint = anchor.offset * spec.origin;
            match spec.motion {
                None => anchor.offset = to_joint,
                Some(motion) => {
                    // Rot(axis, q) = A Rz(q) A^T with A z = axis: the joint's internal frame is
                    // the URDF joint frame times A, and the child link sits at A^T from it.
                    let align = align_z_to(&motion.axis);
                    chain
                        .steps
                        .push(Step::new(to_joint * align, motion.kind.is_rotational()));
                    anchor = Anchor {
                        joint: Some(chain.steps.len() - 1),
                        offset: IsometryMatrix3::from_parts(Default::default(), align.inverse()),
                    };
                    chain.joint_names.push(spec.name.clone());
                    chain.kinds.push(motion.kind);
                    chain.lower.push(motion.lower);
                    chain.upper.push(motion.upper);
                    chain.velocity.push(motion.velocity);
                }
            }
            chain.links.push((spec.child.clone(), anchor));
        }
        chain
    }

    /// Number of variable joints `n` (the length of `q`, the number of Jacobian columns).
    pub fn dof(&self) -> usize {
        self.steps.len()
    }

    /// Name of the base link: the frame whose axes every result is expressed in.
    pub fn base_link(&self) -> &str {
        &self.base
    }

    /// Name of the tip link.
    pub fn tip_link(&self) -> &str {
        &self.tip
    }

    /// Names of the links on the chain, base first, tip last (fixed-joint links included).
    pub fn link_names(&self) -> impl ExactSizeIterator<Item = &str> + '_ {
        self.links.iter().map(|(name, _)| name.as_str())
    }

    /// Names of the variable joints in base-to-tip order (the order of `q`).
    pub fn joint_names(&self) -> &[String] {
        &self.joint_names
    }

    /// Kind of each variable joint, in the order of `q`.
    pub fn joint_kinds(&self) -> &[JointKind] {
        &self.kinds
    }

    /// Lower position limits (rad or m), `-inf` for continuous joints.
    pub fn lower_limits(&self) -> &[f64] {
        &self.lower
    }

    /// Upper position limits (rad or m), `+inf` for continuous joints.
    pub fn upper_limits(&self) -> &[f64] {
        &self.upper
    }

    /// Velocity limits (rad/s or m/s), `+inf` where the file gives none (continuous joints only).
    pub fn velocity_limits(&self) -> &[f64] {
        &self.velocity
    }

    /// A frame rigidly attached to link `link` of the chain at the constant `offset` (the pose of
    /// the new frame in the link frame, e.g. a tool centre point or a camera mount).
    pub fn frame(&self, link: &str, offset: IsometryMatrix3<f64>) -> Result<Frame, ModelError> {
        let rotation_finite = offset.rotation.matrix().iter().all(|v| v.is_finite());
        let translation_in_range = offset
            .translation
            .vector
            .iter()
            .all(|v| v.abs() <= MAX_COORDINATE);
        if !(rotation_finite && translation_in_range) {
            return Err(ModelError::InvalidOffset { what: "frame" });
        }
        let (_, anchor) = self
            .links
            .iter()
            .find(|(name, _)| name == link)
            .ok_or_else(|| ModelError::LinkNotOnChain {
                link: link.to_owned(),
            })?;
        Ok(Frame::new(self.id, anchor.joint, anchor.offset * offset))
    }

    /// The frame of the link `link` itself (no offset).
    pub fn link_frame(&self, link: &str) -> Result<Frame, ModelError> {
        self.frame(link, IsometryMatrix3::identity())
    }

    /// The tip link's frame.
    pub fn tip_frame(&self) -> Frame {
        let (_, anchor) = self
            .links
            .last()
            .expect("a chain always holds its base link");
        Frame::new(self.id, anchor.joint, anchor.offset)
    }

    /// Forward kinematics at `q` (length [`dof`](Self::dof), finite; limits are not enforced):
    /// computes every joint frame once into `cache`, for any number of pose and Jacobian queries
    /// afterwards. Allocates nothing.
    ///
    /// After an error the cache's content is unspecified until the next successful call
    /// (only [`KinError::OutOfRange`] is detected after the cache was written).
    pub fn forward(&self, q: &[f64], cache: &mut KinematicsCache) -> Result<(), KinError> {
        if cache.chain_id() != self.id {
            return Err(KinError::ForeignChain { what: "cache" });
        }
        if q.len() != self.dof() {
            return Err(KinError::Dimension {
                what: "q",
                expected: self.dof(),
                got: q.len(),
            });
        }
        if let Some(index) = q.iter().position(|v| !v.is_finite()) {
            return Err(KinError::NonFiniteInput { what: "q", index });
        }
        cache.fill(&self.steps, q);
        if cache.positions_in_range() {
            Ok(())
        } else {
            Err(KinError::OutOfRange {
                what: "joint frame position",
            })
        }
    }

    pub(crate) fn id(&self) -> u64 {
        self.id
    }

    pub(crate) fn steps(&self) -> &[Step] {
        &self.steps
    }
}

/// The internal frame of a joint after its motion, from the previous joint's frame:
/// `previous * before * Rz(q)` (rotational) or `previous * before * Tz(q)` (prismatic), with
/// the products written out on column arrays (about twice as fast as composing nalgebra
/// isometries here); a [`LinkTwist`] of 0 or `+-pi/2` about x picks and negates columns.
#[inline(always)]
pub(crate) fn joint_frame(
    previous: &IsometryMatrix3<f64>,
    step: &Step,
    q: f64,
) -> IsometryMatrix3<f64> {
    let a: [[f64; 3]; 3] = (*previous.rotation.matrix()).into();
    let b: [[f64; 3]; 3] = (*step.before.rotation.matrix()).into();
    let ta: [f64; 3] = previous.translation.vector.into();
    let tb: [f64; 3] = step.before.translation.vector.into();
    // a * v for a column vector v.
    let apply = |v: [f64; 3]| -> [f64; 3] {
        [
            a[0][0] * v[0] + a[1][0] * v[1] + a[2][0] * v[2],
            a[0][1] * v[0] + a[1][1] * v[1] + a[2][1] * v[2],
            a[0][2] * v[0] + a[1][2] * v[1] + a[2][2] * v[2],
        ]
    };
    let minus = |v: [f64; 3]| v.map(|e| -e);
    let (mut x, mut y, z) = match step.twist {
        LinkTwist::Zero => (a[0], a[1], a[2]),
        LinkTwist::QuarterX => (a[0], a[2], minus(a[1])),
        LinkTwist::MinusQuarterX => (a[0], minus(a[2]), a[1]),
        LinkTwist::Other => (apply(b[0]), apply(b[1]), apply(b[2])),
    };
    let at = apply(tb);
    let mut t = [at[0] + ta[0], at[1] + ta[1], at[2] + ta[2]];
    if step.rotational {
        let (s, c) = crate::trig::sin_cos(q);
        let (x0, y0) = (x, y);
        x = [
            c * x0[0] + s * y0[0],
            c * x0[1] + s * y0[1],
            c * x0[2] + s * y0[2],
        ];
        y = [
            c * y0[0] - s * x0[0],
            c * y0[1] - s * x0[1],
            c * y0[2] - s * x0[2],
        ];
    } else {
        t = [t[0] + q * z[0], t[1] + q * z[1], t[2] + q * z[2]];
    }
    IsometryMatrix3::from_parts(
        Translation3::from(t),
        Rotation3::from_matrix_unchecked(Matrix3::from([x, y, z])),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector3;
    use std::f64::consts::FRAC_PI_2;
    use test_kit::SplitMix64;

    fn pose(roll: f64, pitch: f64, yaw: f64, t: [f64; 3]) -> IsometryMatrix3<f64> {
        IsometryMatrix3::from_parts(
            Translation3::new(t[0], t[1], t[2]),
            Rotation3::from_euler_angles(roll, pitch, yaw),
        )
    }

    fn max_diff(a: &IsometryMatrix3<f64>, b: &IsometryMatrix3<f64>) -> f64 {
        (a.to_homogeneous() - b.to_homogeneous()).abs().max()
    }

    #[test]
    fn twists_of_dh_arms_are_recognised_and_stored_exactly() {
        for (roll, twist) in [
            (0.0, LinkTwist::Zero),
            (FRAC_PI_2, LinkTwist::QuarterX),
            (-FRAC_PI_2, LinkTwist::MinusQuarterX),
            (0.3, LinkTwist::Other),
            (FRAC_PI_2 + 1e-12, LinkTwist::Other),
        ] {
            let before = pose(roll, 0.0, 0.0, [0.0825, -0.316, 1.9e-17]);
            let step = Step::new(before, true);
            assert_eq!(step.twist, twist, "roll {roll}");
            assert_eq!(step.before.translation, before.translation);
            if twist == LinkTwist::Other {
                assert_eq!(step.before, before);
            } else {
                let m = step.before.rotation.matrix();
                assert!(m.iter().all(|&v| v == 0.0 || v.abs() == 1.0), "{m}");
                assert!(max_diff(&step.before, &before) <= LINK_TWIST_TOL);
            }
        }
        // A quarter turn about another axis is a general rotation here.
        assert_eq!(
            Step::new(pose(0.0, FRAC_PI_2, 0.0, [0.0; 3]), true).twist,
            LinkTwist::Other
        );
        // The Panda's joints all sit behind no twist or a quarter turn about x.
        let panda = SerialChain::panda();
        assert!(panda.steps().iter().all(|s| s.twist != LinkTwist::Other));
        assert!(panda.steps().iter().any(|s| s.twist == LinkTwist::QuarterX));
        assert!(panda
            .steps()
            .iter()
            .any(|s| s.twist == LinkTwist::MinusQuarterX));
    }

    /// Each twist's column picking against the general product on the same (exact) transform
    /// and against nalgebra's composition: from arbitrary previous frames, at angles over
    /// several turns, rotational and prismatic.
    #[test]
    fn picking_columns_equals_the_general_product() {
        let mut rng = SplitMix64::new(7);
        for case in 0..300 {
            let mut r = || rng.uniform(-4.0, 4.0);
            let previous = pose(r(), r(), r(), [r(), 0.5, -1.0]);
            let roll = [0.0, FRAC_PI_2, -FRAC_PI_2][case % 3];
            let (q, offset) = (2.0 * r(), r());
            let step = Step::new(pose(roll, 0.0, 0.0, [0.0825, offset, 0.1]), case % 4 != 0);
            let general = Step {
                twist: LinkTwist::Other,
                ..step
            };
            let (fast, slow) = (
                joint_frame(&previous, &step, q),
                joint_frame(&previous, &general, q),
            );
            // Exactly equal: the general product multiplies by exact 0 and +-1.
            assert_eq!(fast.to_homogeneous(), slow.to_homogeneous(), "case {case}");
            let motion = if step.rotational {
                let rz = Rotation3::from_axis_angle(&Vector3::z_axis(), q);
                IsometryMatrix3::from_parts(Translation3::identity(), rz)
            } else {
                IsometryMatrix3::from_parts(Translation3::new(0.0, 0.0, q), Rotation3::identity())
            };
            let composed = previous * step.before * motion;
            assert!(max_diff(&fast, &composed) <= 1e-14, "case {case}");
        }
    }
}
