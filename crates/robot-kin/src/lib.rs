//! Serial-chain manipulator kinematics for the cbf-stack controller (Notomista et al., ICRA
//! 2020): URDF to a validated chain, forward kinematics, geometric Jacobians, and a camera with
//! the image Jacobian of a point feature.
//!
//! # Model
//!
//! A [`SerialChain`] is the path of joints from a base link down to a tip link of a URDF
//! ([`SerialChain::from_urdf_file`], [`SerialChain::from_urdf_str`]) or the built-in Franka
//! Emika Panda ([`SerialChain::panda`], data in [`panda`]). Revolute, continuous and prismatic
//! joints are the variables `q` (rad or m), in base-to-tip order; fixed joints are folded into
//! constant transforms; joints off the path are ignored. A joint's transform is the URDF one,
//!
//! ```text
//! T_joint(q) = T_origin(xyz, rpy) * Rot(axis, q)      (revolute, continuous)
//! T_joint(q) = T_origin(xyz, rpy) * Trans(axis * q)   (prismatic)
//! T_origin   = Trans(xyz) * Rz(yaw) * Ry(pitch) * Rx(roll)
//! ```
//!
//! and the pose of link `k` in the base frame is the product along the path. Internally each
//! joint frame is turned so that its axis is `+z` (`Rot(a, q) = A Rz(q) A^T` with `A z = a`,
//! `A^T` folded into the next constant), so one step costs a 3x3 product and a column rotation.
//!
//! Every file is validated in full (NaN origins, `lower > upper`, zero or non-unit axes,
//! non-positive velocity limits, revolute joints without limits, unknown, multiply-parented or
//! cyclic links, duplicate names, missing base or tip, no path): each is its own
//! [`ModelError`] variant naming the joint or link and the field.
//!
//! # Evaluation
//!
//! [`SerialChain::forward`] computes every joint frame once per control step into a
//! caller-owned [`KinematicsCache`]; the cache then answers any number of queries without
//! allocating:
//!
//! * [`KinematicsCache::pose`]: pose of a [`Frame`] (a link frame plus a constant offset) in
//!   the **base frame**;
//! * [`KinematicsCache::jacobian`]: the 6 x n geometric Jacobian of the frame's **origin**, rows
//!   `(v, w)` in the **base frame's axes**: column `j` is `(z_j x (p - o_j), z_j)` for a
//!   rotational joint with unit axis `z_j` through `o_j`, `(z_j, 0)` for a prismatic one, zero
//!   for joints after the frame. Its rows are the task Jacobians `J(q)` of the paper's
//!   Jacobian-based tasks, eq. (2) `sigma' = J(q) q'`, i.e. the `d sigma / d x` of the CBF
//!   constraint eq. (6) for the velocity-resolved arm `x = q`, `u = q'` (MATH.md sections 1-2):
//!   rows 0..3 for the end-effector position task `T_p` of the paper's section IV;
//! * [`KinematicsCache::position_jacobian`]: the frame's origin and those rows 0..3 alone,
//!   row-major (`rows[r * n + j]`), the layout of a QP's constraint rows.
//!
//! # Camera (MATH.md section 7)
//!
//! A [`Camera`] sits on a [`Frame`] (z optical axis, x right, y down). For a static world
//! point `P` (base frame), `(X, Y, Z) = R_cw (P - p_c)`, `s = (X/Z, Y/Z)` with `Z >`
//! [`MIN_DEPTH`] (otherwise [`KinError::PointNotInFront`]); [`interaction_matrix`] is
//!
//! ```text
//! L_s = [ -1/Z   0    x/Z   x*y      -(1+x^2)   y ]
//!       [  0   -1/Z   y/Z   1+y^2    -x*y      -x ]
//! ```
//!
//! and [`Camera::image_jacobian`] the 2 x n `ds/dq = L_s blockdiag(R_cw, R_cw) J_c(q)`, the
//! Jacobian of the visual servoing task `T_s` of the paper's section IV (`sigma = s`);
//! [`Camera::image_jacobian_rows`] writes the same entries row-major.
//!
//! # Example
//!
//! ```
//! use nalgebra::Matrix6xX;
//! use robot_kin::{KinematicsCache, SerialChain};
//!
//! let panda = SerialChain::panda();
//! let mut cache = KinematicsCache::new(&panda);   // setup: allocates
//! let mut jacobian = Matrix6xX::zeros(panda.dof());
//! panda.forward(&robot_kin::panda::READY, &mut cache)?;   // per step: allocates nothing
//! let flange = cache.tip_pose();                  // panda_link8 in panda_link0
//! cache.tip_jacobian(&mut jacobian)?;             // 6 x 7, origin of panda_link8, base axes
//! assert!((flange.translation.vector.x - 0.30689).abs() < 1e-5);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod cache;
mod camera;
mod chain;
mod error;
mod frame;
mod geometry;
pub mod panda;
mod spec;
mod tree;
mod trig;
mod urdf;

pub use cache::KinematicsCache;
pub use camera::{interaction_matrix, Camera, Intrinsics, Projection, MIN_DEPTH};
pub use chain::{SerialChain, MAX_COORDINATE};
pub use error::{ChainEnd, JointField, KinError, LinkRef, ModelError};
pub use frame::Frame;
pub use spec::JointKind;
pub use urdf::AXIS_NORM_TOLERANCE;
