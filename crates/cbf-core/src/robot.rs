//! The robot adapter (feature `robot`): the one place where robot-kin's frames and cameras become
//! task outputs.
//!
//! [`RobotSystem`] is the velocity-resolved arm (`x = q` in rad / m, `u = q'`, `f = 0`, `g = I`)
//! of a [`SerialChain`]. Its [`ControlAffine::prepare`] runs forward kinematics **once per step**
//! into a [`KinematicsCache`]; every robot output below reads that cache, so all tasks of a step
//! share one FK evaluation.
//!
//! * [`FramePosition`]: `sigma = p(q)`, a frame's origin in the **base frame** (m), with
//!   `J` = the linear rows of the geometric Jacobian (base axes), 3 x n.
//! * [`PointFeature`]: `sigma = s = (X/Z, Y/Z)`, the normalised image coordinates of a static
//!   world point (base frame, m) seen by a [`Camera`], with the image Jacobian
//!   `ds/dq = L_s blockdiag(R_cw, R_cw) J_c` (docs/method.md#visual-servoing-of-a-point-feature), 2 x n. A point at or behind the
//!   camera plane is an [`EvalError::Kinematics`] error at step time.
//! * [`FrameOrientation`], [`FramePose`]: a frame's orientation, or its position and
//!   orientation, driven to a target given in roll, pitch and yaw (one row each,
//!   `h = -gain theta^2`, `h = -gain (w_p |p - p_d|^2 + w_R theta^2)`).
//! * [`FieldOfView`]: a world point kept inside a cone around a camera's optical axis.
//! * [`Collision`], [`SelfCollision`]: [`RobotSphere`]s on the links kept off [`Obstacle`]s
//!   (spheres, planes) and off each other, one row per pair, `h = gain (d - margin)` in m.
//! * [`joint_limits`]: the joint-limit task from the chain's URDF limits; [`velocity_limits`]:
//!   its joint velocity limits as [`InputLimits`] (bounds of the QP, not a task).
//!
//! (docs/method.md#orientation-pose-and-field-of-view, docs/method.md#collision-and-self-collision,
//! docs/method.md#input-limits)

use std::cell::RefCell;

use nalgebra::{Point3, Vector3};
use robot_kin::{Camera, Frame, KinematicsCache, SerialChain};

pub use crate::collision::{
    Collision, Obstacle, RobotSphere, SelfCollision, SphereTableError, COINCIDENT,
};

use crate::class_k::ClassK;
use crate::error::{check_finite, ConfigError, EvalError};
pub use crate::field_of_view::{FieldOfView, MIN_RAY_LENGTH};
use crate::input_limits::InputLimits;
use crate::joint_limits::JointLimits;
use crate::output::Output;
pub use crate::pose::{
    orientation_error, rpy_matrix, rpy_rates_to_omega, FrameOrientation, FramePose,
};
use crate::system::{ControlAffine, Structure};

/// A serial-chain arm under velocity control, with its per-step kinematics cache.
#[derive(Debug, Clone)]
pub struct RobotSystem {
    chain: SerialChain,
    cache: KinematicsCache,
    prepared: bool,
    /// The last frame origin and position Jacobian asked of this step's cache: tasks on one
    /// frame (several position targets of the flange) share one evaluation.
    position: RefCell<PositionMemo>,
}

/// A frame's origin (base frame, m) and position Jacobian rows (row-major 3 x n) at the
/// prepared configuration; `frame` is `None` when nothing is held for it.
#[derive(Debug, Clone)]
struct PositionMemo {
    frame: Option<Frame>,
    origin: Vector3<f64>,
    rows: Vec<f64>,
}

impl RobotSystem {
    /// The velocity-resolved system of `chain` (allocates its cache).
    pub fn new(chain: SerialChain) -> Self {
        let cache = KinematicsCache::new(&chain);
        let position = RefCell::new(PositionMemo {
            frame: None,
            origin: Vector3::zeros(),
            rows: vec![0.0; 3 * chain.dof()],
        });
        Self {
            chain,
            cache,
            prepared: false,
            position,
        }
    }

    /// The Franka Emika Panda, base `panda_link0`, tip `panda_link8` (robot-kin's built-in model).
    pub fn panda() -> Self {
        Self::new(SerialChain::panda())
    }

    /// The chain.
    pub fn chain(&self) -> &SerialChain {
        &self.chain
    }

    /// Checks that `frame` belongs to this system's chain (frames carry their chain's identity).
    pub(crate) fn check_frame(&self, frame: &Frame, what: &'static str) -> Result<(), ConfigError> {
        match self.cache.pose(frame) {
            Ok(_) => Ok(()),
            Err(_) => Err(ConfigError::ForeignChain { what }),
        }
    }

    /// The kinematics of the last `prepare(q)`.
    ///
    /// # Errors
    /// [`EvalError::NotPrepared`] before the first successful `prepare`.
    pub fn kinematics(&self) -> Result<&KinematicsCache, EvalError> {
        if self.prepared {
            Ok(&self.cache)
        } else {
            Err(EvalError::NotPrepared)
        }
    }

    /// The origin of `frame` (base frame, m) and its position Jacobian rows into `rows`
    /// (row-major 3 x n) at the prepared configuration, as
    /// [`KinematicsCache::position_jacobian`]; the second and later asks for one frame in a step
    /// copy the first one's result.
    fn position_jacobian(
        &self,
        frame: &Frame,
        rows: &mut [f64],
    ) -> Result<Vector3<f64>, EvalError> {
        let cache = self.kinematics()?;
        let mut memo = self.position.borrow_mut();
        if memo.frame.as_ref() == Some(frame) && memo.rows.len() == rows.len() {
            rows.copy_from_slice(&memo.rows);
            return Ok(memo.origin);
        }
        let origin = cache.position_jacobian(frame, rows)?;
        if memo.rows.len() == rows.len() {
            memo.rows.copy_from_slice(rows);
            (memo.frame, memo.origin) = (Some(*frame), origin);
        }
        Ok(origin)
    }
}

impl ControlAffine for RobotSystem {
    fn state_dim(&self) -> usize {
        self.chain.dof()
    }
    fn input_dim(&self) -> usize {
        self.chain.dof()
    }
    fn structure(&self) -> Structure {
        Structure::Kinematic
    }
    fn prepare(&mut self, x: &[f64]) -> Result<(), EvalError> {
        self.prepared = false;
        self.position.get_mut().frame = None;
        self.chain.forward(x, &mut self.cache)?;
        self.prepared = true;
        Ok(())
    }
    fn drift(&self, _x: &[f64], f: &mut [f64]) {
        f.fill(0.0);
    }
    fn input_matrix(&self, _x: &[f64], g: &mut [f64]) {
        let n = self.chain.dof();
        g.fill(0.0);
        for i in 0..n {
            g[i * n + i] = 1.0;
        }
    }
}

/// The joint-limit task of `chain` (its URDF lower / upper limits, rad or m), safety-critical:
/// `h_i = gamma_T (q_max_i - q_i)(q_i - q_min_i)`.
///
/// # Errors
/// As [`JointLimits::new`] (for example `gamma_t <= 0`).
pub fn joint_limits(
    chain: &SerialChain,
    gamma_t: f64,
    gamma: ClassK,
) -> Result<JointLimits, ConfigError> {
    JointLimits::new(chain.lower_limits(), chain.upper_limits(), gamma_t, gamma)
}

/// The joint velocity limits of `chain` (its URDF `velocity` limits, rad/s or m/s; `+inf` for a
/// joint without one) times `scale` in `(0, 1]`, as hard bounds on `q'`
/// ([`crate::ControllerBuilder::input_limits`]). The built-in Panda's: 2.175 rad/s for joints 1
/// to 4, 2.61 for 5 to 7.
///
/// # Errors
/// [`ConfigError::OutOfRange`] for a `scale` outside `(0, 1]`; [`ConfigError::InputLimit`]
/// for a limit that is not `> 0` (a chain never holds one).
pub fn velocity_limits(chain: &SerialChain, scale: f64) -> Result<InputLimits, ConfigError> {
    InputLimits::new(chain.velocity_limits())?.scaled(scale)
}

/// The position of a frame's origin in the base frame (m), `J` the linear rows of its geometric
/// Jacobian (base axes).
#[derive(Debug, Clone)]
pub struct FramePosition {
    frame: Frame,
}

impl FramePosition {
    /// The origin of `frame` (for example `chain.tip_frame()`, the flange).
    pub fn new(frame: Frame) -> Self {
        Self { frame }
    }
}

impl Output<RobotSystem> for FramePosition {
    fn dim(&self) -> usize {
        3
    }
    fn setup(&mut self, system: &RobotSystem) -> Result<(), ConfigError> {
        system.check_frame(&self.frame, "frame")
    }
    fn evaluate(
        &mut self,
        system: &RobotSystem,
        _x: &[f64],
        sigma: &mut [f64],
        jacobian: &mut [f64],
    ) -> Result<(), EvalError> {
        // The linear rows of the geometric Jacobian, written row-major by robot-kin.
        let origin = system.position_jacobian(&self.frame, jacobian)?;
        sigma.copy_from_slice(origin.as_slice());
        Ok(())
    }
}

/// The normalised image coordinates `s = (X/Z, Y/Z)` of a static world point seen by a camera
/// on the chain, with the 2 x n image Jacobian.
#[derive(Debug, Clone)]
pub struct PointFeature {
    camera: Camera,
    point: Point3<f64>,
}

impl PointFeature {
    /// The world point `point` (base frame, m) seen by `camera`.
    ///
    /// # Errors
    /// [`ConfigError::NonFinite`] for a NaN or infinite coordinate.
    pub fn new(camera: Camera, point: [f64; 3]) -> Result<Self, ConfigError> {
        check_finite("observed world point", &point)?;
        Ok(Self {
            camera,
            point: Point3::from(point),
        })
    }
}

impl Output<RobotSystem> for PointFeature {
    fn dim(&self) -> usize {
        2
    }
    fn setup(&mut self, system: &RobotSystem) -> Result<(), ConfigError> {
        system.check_frame(self.camera.frame(), "camera")
    }
    fn evaluate(
        &mut self,
        system: &RobotSystem,
        _x: &[f64],
        sigma: &mut [f64],
        jacobian: &mut [f64],
    ) -> Result<(), EvalError> {
        let cache = system.kinematics()?;
        // The image Jacobian, written row-major by robot-kin.
        let projection = self
            .camera
            .image_jacobian_rows(cache, &self.point, jacobian)?;
        sigma.copy_from_slice(projection.normalized.as_slice());
        Ok(())
    }
}
