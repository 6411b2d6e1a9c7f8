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

/// One variable joint as the forward pass sees it: the constant transform from the previous
/// joint's internal frame (after its motion) to this joint's internal frame (before its motion),
/// in which the joint axis is `+z`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Step {
    pub(crate) before: IsometryMatrix3<f64>,
    pub(crate) rotational: bool,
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
/// into a caller-owned [`KinematicsCache`]. Fixed joints are folded into constant transforms;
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
                    chain.steps.push(Step {
                        before: to_joint * align,
                        rotational: motion.kind.is_rotational(),
                    });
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
/// isometries here).
#[inline(always)]
pub(crate) fn joint_frame(
    previous: &IsometryMatrix3<f64>,
    before: &IsometryMatrix3<f64>,
    rotational: bool,
    q: f64,
) -> IsometryMatrix3<f64> {
    let a: [[f64; 3]; 3] = (*previous.rotation.matrix()).into();
    let b: [[f64; 3]; 3] = (*before.rotation.matrix()).into();
    let ta: [f64; 3] = previous.translation.vector.into();
    let tb: [f64; 3] = before.translation.vector.into();
    // a * v for a column vector v.
    let apply = |v: [f64; 3]| -> [f64; 3] {
        [
            a[0][0] * v[0] + a[1][0] * v[1] + a[2][0] * v[2],
            a[0][1] * v[0] + a[1][1] * v[1] + a[2][1] * v[2],
            a[0][2] * v[0] + a[1][2] * v[1] + a[2][2] * v[2],
        ]
    };
    let mut x = apply(b[0]);
    let mut y = apply(b[1]);
    let z = apply(b[2]);
    let at = apply(tb);
    let mut t = [at[0] + ta[0], at[1] + ta[1], at[2] + ta[2]];
    if rotational {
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
