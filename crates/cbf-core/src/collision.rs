//! Collision barriers of the robot adapter (feature `robot`): spheres attached to links kept
//! apart from obstacles ([`Collision`]) and from each other ([`SelfCollision`]).
//!
//! A [`RobotSphere`] is a ball of radius `r` (m) whose centre `c(q)` is the origin of a
//! [`Frame`] on the chain (from [`SerialChain::frame`]`(link, offset)`); `c` is in the **base
//! frame** (m) and its position Jacobian `J_c = dc/dq` (3 x n, base axes) is the linear rows of
//! the frame's geometric Jacobian. Obstacles ([`Obstacle`]) are static spheres and half-spaces
//! given in the base frame.
//!
//! Every row is a distance in metres times a gain: `h = gain (d - margin)`, `d` the signed
//! clearance between two surfaces (negative when they overlap), so `h >= 0` keeps at least
//! `margin` metres between them. Obstacles do not move: `dh/dt = 0`. With `u = q'`,
//! `dh/dq = gain n^T J` where `n` is the unit direction along which `d` grows (below).
//!
//! **Once per step.** Each sphere's centre and position Jacobian is computed once per step
//! (from the system's kinematics cache, [`KinematicsCache::position_jacobian`]) and shared by
//! all of the task's pairs that use it; spheres no pair uses are not computed. Nothing is
//! allocated in `evaluate` (the scratch is sized in `setup`).
//!
//! **Coincident centres.** Where the distance between two centres is below [`COINCIDENT`]
//! (1e-12 m), the direction `(c_a - c_b) / |c_a - c_b|` is undefined; the rows then use the base
//! frame's `+z` axis for it (`c_a` is pushed up, away from `c_b`), which is one of the norm's
//! subgradients there, so `h` and `dh/dq` stay finite (never NaN).

use nalgebra::{IsometryMatrix3, Translation3, Vector3};
use robot_kin::{Frame, KinematicsCache, ModelError, SerialChain};

use crate::class_k::ClassK;
use crate::error::{check_finite, check_positive, ConfigError, EvalError};
use crate::robot::RobotSystem;
use crate::task::{Criticality, Task, TaskRowsMut};

/// Below this distance (m) two centres count as coincident: the direction
/// `(c_a - c_b) / |c_a - c_b|` of a [`Collision`] or [`SelfCollision`] row is undefined there,
/// and the row uses the base frame's `+z` axis for it (`c_a` is pushed up, away from `c_b`),
/// one of the norm's subgradients at 0, so `h` and `dh/dq` stay finite (never NaN).
pub const COINCIDENT: f64 = 1e-12;

/// How far (absolute) the length of a plane's normal may be from 1.
const NORMAL_TOLERANCE: f64 = 1e-9;

/// A sphere attached to a link of the chain: centre at the origin of `frame`, radius in m.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RobotSphere {
    frame: Frame,
    radius: f64,
}

impl RobotSphere {
    /// The sphere of radius `radius` (m, finite, > 0) centred at the origin of `frame` (for
    /// example `chain.frame(link, IsometryMatrix3::translation(x, y, z))?`, the centre at
    /// `(x, y, z)` in the link frame).
    ///
    /// # Errors
    /// [`ConfigError::NonFinite`] or [`ConfigError::NotPositive`] for the radius.
    pub fn new(frame: Frame, radius: f64) -> Result<Self, ConfigError> {
        check_positive("robot sphere radius", radius)?;
        Ok(Self { frame, radius })
    }

    /// The spheres of a table of `(link, centre in the link frame (m), radius (m))` on `chain`,
    /// such as [`robot_kin::panda::COLLISION_SPHERES`] (`RobotSphere::table(system.chain(),
    /// panda::COLLISION_SPHERES)`, on the built-in Panda or one loaded from its URDF).
    ///
    /// # Errors
    /// [`SphereTableError::Link`] for a link that is not on the chain or a centre out of range,
    /// [`SphereTableError::Sphere`] for a bad radius; each names the table entry.
    pub fn table(
        chain: &SerialChain,
        table: &[(&str, [f64; 3], f64)],
    ) -> Result<Vec<Self>, SphereTableError> {
        table
            .iter()
            .enumerate()
            .map(|(index, &(link, [x, y, z], radius))| {
                let offset = IsometryMatrix3::from_parts(
                    Translation3::new(x, y, z),
                    nalgebra::Rotation3::identity(),
                );
                let frame = chain
                    .frame(link, offset)
                    .map_err(|source| SphereTableError::Link { index, source })?;
                Self::new(frame, radius)
                    .map_err(|source| SphereTableError::Sphere { index, source })
            })
            .collect()
    }

    /// The frame whose origin is the centre.
    pub fn frame(&self) -> &Frame {
        &self.frame
    }

    /// The radius, m.
    pub fn radius(&self) -> f64 {
        self.radius
    }
}

/// Why a table of spheres could not be placed on a chain ([`RobotSphere::table`]).
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SphereTableError {
    /// The entry's link is not on the chain, or its centre is out of range.
    #[error("sphere #{index}: {source}")]
    Link {
        /// The entry's position in the table.
        index: usize,
        /// robot-kin's verdict.
        #[source]
        source: ModelError,
    },
    /// The entry's radius is not finite and positive.
    #[error("sphere #{index}: {source}")]
    Sphere {
        /// The entry's position in the table.
        index: usize,
        /// What is wrong with it.
        #[source]
        source: ConfigError,
    },
}

/// A static obstacle, in the base frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Obstacle {
    /// A ball: `center` (m, base frame), `radius` (m, finite, > 0).
    Sphere {
        /// Centre, m, base frame.
        center: [f64; 3],
        /// Radius, m.
        radius: f64,
    },
    /// A half-space with free side `normal . x >= offset` (base frame): `normal` of unit length
    /// (within 1e-9), pointing into the free side; `offset` in m. The floor under the Panda is
    /// `normal = [0, 0, 1], offset = 0`.
    Plane {
        /// Unit normal, base axes, pointing into the free side.
        normal: [f64; 3],
        /// Signed distance of the plane from the base origin along `normal`, m.
        offset: f64,
    },
}

impl Obstacle {
    /// [`Obstacle::Sphere`], checked.
    ///
    /// # Errors
    /// As [`Obstacle::check`].
    pub fn sphere(center: [f64; 3], radius: f64) -> Result<Self, ConfigError> {
        let obstacle = Self::Sphere { center, radius };
        obstacle.check()?;
        Ok(obstacle)
    }

    /// [`Obstacle::Plane`], checked.
    ///
    /// # Errors
    /// As [`Obstacle::check`].
    pub fn plane(normal: [f64; 3], offset: f64) -> Result<Self, ConfigError> {
        let obstacle = Self::Plane { normal, offset };
        obstacle.check()?;
        Ok(obstacle)
    }

    /// Checks the obstacle: finite numbers, a sphere's radius > 0, a plane's normal of unit
    /// length within 1e-9.
    ///
    /// # Errors
    /// [`ConfigError::NonFinite`], [`ConfigError::NotPositive`] (radius) or
    /// [`ConfigError::OutOfRange`] (the normal's length).
    pub fn check(&self) -> Result<(), ConfigError> {
        match *self {
            Self::Sphere { center, radius } => {
                check_finite("obstacle sphere center", &center)?;
                check_positive("obstacle sphere radius", radius)
            }
            Self::Plane { normal, offset } => {
                check_finite("obstacle plane normal", &normal)?;
                check_finite("obstacle plane offset", &[offset])?;
                let length = Vector3::from(normal).norm();
                if (length - 1.0).abs() <= NORMAL_TOLERANCE {
                    Ok(())
                } else {
                    Err(ConfigError::OutOfRange {
                        what: "obstacle plane normal length",
                        value: length,
                        range: "1 +- 1e-9",
                    })
                }
            }
        }
    }
}

/// The gain and margin checks shared by both tasks.
fn check_gain_margin(what: &'static str, gain: f64, margin: f64) -> Result<(), ConfigError> {
    check_positive(what, gain)?;
    check_finite("collision margin", &[margin])?;
    if margin < 0.0 {
        return Err(ConfigError::OutOfRange {
            what: "collision margin (m)",
            value: margin,
            range: "[0, inf)",
        });
    }
    Ok(())
}

/// Checks that `index < size`.
fn check_index(what: &'static str, index: usize, size: usize) -> Result<(), ConfigError> {
    if index < size {
        Ok(())
    } else {
        Err(ConfigError::IndexOutOfRange { what, index, size })
    }
}

/// The centre (base frame, m) and position Jacobian (row-major 3 x n, base axes) of every
/// sphere some pair uses, filled once per step.
#[derive(Debug, Clone)]
struct SphereKinematics {
    /// Whether a pair uses sphere `i`.
    used: Vec<bool>,
    centres: Vec<Vector3<f64>>,
    /// Sphere `i`'s rows at `jacobians[3 n i .. 3 n (i + 1)]`.
    jacobians: Vec<f64>,
    n: usize,
    /// The input limits `max_k` (rad/s or m/s per joint), when the controller has them.
    max_speed: Option<Vec<f64>>,
    /// With `max_speed`: at `reach[(n + 1) i + k]`, `sum_{j >= k} max_j |J_i[:, j]|`, the
    /// fastest sphere `i`'s centre can move (m/s) by joints `k..n` within the limits.
    reach: Vec<f64>,
}

impl SphereKinematics {
    fn new(n_spheres: usize, used: impl Iterator<Item = usize>) -> Self {
        let mut flags = vec![false; n_spheres];
        for i in used {
            flags[i] = true;
        }
        Self {
            used: flags,
            centres: vec![Vector3::zeros(); n_spheres],
            jacobians: Vec::new(),
            n: 0,
            max_speed: None,
            reach: Vec::new(),
        }
    }

    /// Keeps the input limits, so that [`SphereKinematics::fill`] also bounds each sphere's
    /// speed ([`SphereKinematics::reach`]).
    fn limit_inputs(&mut self, n_spheres: usize, max: &[f64]) {
        // An unlimited joint (`+inf`) as the largest float: it adds nothing for a sphere it does
        // not move (`0 * inf` would be NaN) and an unbounded speed for one it moves.
        self.max_speed = Some(max.iter().map(|m| m.min(f64::MAX)).collect());
        self.reach = vec![0.0; (max.len() + 1) * n_spheres];
    }

    /// The fastest sphere `i`'s centre can move (m/s) by joints `from..` within the input
    /// limits: `sum_{j >= from} max_j |J_i[:, j]|` (`None` without limits).
    #[inline]
    fn reach(&self, i: usize, from: usize) -> Option<f64> {
        self.limits().map(|_| self.reach[(self.n + 1) * i + from])
    }

    /// The input limits, if they were given and fit the chain.
    fn limits(&self) -> Option<&[f64]> {
        self.max_speed.as_deref().filter(|max| max.len() == self.n)
    }

    /// Checks that every sphere is on `system`'s chain and sizes the Jacobians.
    fn setup(&mut self, spheres: &[RobotSphere], system: &RobotSystem) -> Result<(), ConfigError> {
        let cache = KinematicsCache::new(system.chain());
        for sphere in spheres {
            if cache.pose(&sphere.frame).is_err() {
                return Err(ConfigError::ForeignChain { what: "frame" });
            }
        }
        self.n = system.chain().dof();
        self.jacobians = vec![0.0; 3 * self.n * spheres.len()];
        Ok(())
    }

    fn fill(&mut self, spheres: &[RobotSphere], system: &RobotSystem) -> Result<(), EvalError> {
        let cache = system.kinematics()?;
        let size = 3 * self.n;
        for (i, sphere) in spheres.iter().enumerate() {
            if self.used[i] {
                let rows = &mut self.jacobians[size * i..size * (i + 1)];
                self.centres[i] = cache.position_jacobian(&sphere.frame, rows)?;
                if let Some(max) = self.max_speed.as_deref().filter(|m| m.len() == self.n) {
                    let n = self.n;
                    let reach = &mut self.reach[(n + 1) * i..(n + 1) * (i + 1)];
                    let (jx, rest) = rows.split_at(n);
                    let (jy, jz) = rest.split_at(n);
                    let mut total = 0.0;
                    reach[n] = total;
                    let columns = reach[..n]
                        .iter_mut()
                        .zip(max)
                        .zip(jx.iter().zip(jy).zip(jz));
                    for ((r, &m), ((&x, &y), &z)) in columns.rev() {
                        total += m * (x * x + y * y + z * z).sqrt();
                        *r = total;
                    }
                }
            }
        }
        Ok(())
    }

    fn rows(&self, i: usize) -> &[f64] {
        let size = 3 * self.n;
        &self.jacobians[size * i..size * (i + 1)]
    }
}

/// The unit direction of `v` and its length; `+z` where the length is below [`COINCIDENT`].
#[inline]
fn direction(v: Vector3<f64>) -> (Vector3<f64>, f64) {
    let length = v.norm();
    if length >= COINCIDENT {
        (v * length.recip(), length)
    } else {
        (Vector3::z(), length)
    }
}

/// `out = scale * dir^T J` for row-major 3 x n `j`.
#[inline]
fn project(out: &mut [f64], scale: f64, dir: &Vector3<f64>, j: &[f64]) {
    let n = out.len();
    let (jx, rest) = j.split_at(n);
    let (jy, jz) = rest.split_at(n);
    let (dx, dy, dz) = (scale * dir.x, scale * dir.y, scale * dir.z);
    for (((o, &x), &y), &z) in out.iter_mut().zip(jx).zip(jy).zip(jz) {
        *o = dx * x + dy * y + dz * z;
    }
}

/// [`project`] of the columns `from..` of `j` (row-major 3 x n) into `out` (length `n - from`).
#[inline]
fn project_from(out: &mut [f64], scale: f64, dir: &Vector3<f64>, j: &[f64], from: usize) {
    let n = from + out.len();
    let (jx, jy, jz) = (&j[from..n], &j[n + from..2 * n], &j[2 * n + from..3 * n]);
    let (dx, dy, dz) = (scale * dir.x, scale * dir.y, scale * dir.z);
    for (((o, &x), &y), &z) in out.iter_mut().zip(jx).zip(jy).zip(jz) {
        *o = dx * x + dy * y + dz * z;
    }
}

/// Robot spheres kept clear of static obstacles: one row per (sphere, obstacle) pair,
/// `h = gain (d - margin)` (m times `gain`), with the clearance `d` (m) of the pair
///
/// * [`Obstacle::Sphere`] `(c_o, r_o)`: `d = |c_i - c_o| - r_i - r_o`,
///   `dh/dq = gain n^T J_i`, `n = (c_i - c_o) / |c_i - c_o|` (base `+z` where the centres
///   coincide, [`COINCIDENT`]);
/// * [`Obstacle::Plane`] `(n, offset)`: `d = n . c_i - offset - r_i`, `dh/dq = gain n^T J_i`;
///
/// `c_i` the sphere's centre (the origin of its [`Frame`], base frame, m) and `J_i = dc_i/dq` its
/// 3 x n position Jacobian (the linear rows of the frame's geometric Jacobian, base axes).
/// `d` is negative when the two overlap; `h >= 0` keeps at least `margin` metres between them.
/// Obstacles do not move: `dh/dt = 0`.
///
/// Each sphere's centre and Jacobian is computed once per step from the system's kinematics
/// cache ([`KinematicsCache::position_jacobian`]) and shared by all the pairs that use it;
/// spheres no pair uses are not computed; nothing is allocated per step (the scratch is sized
/// in `setup`).
///
/// Usually safety-critical: with `h >= 0` at the start every sphere keeps at least `margin`
/// metres from every obstacle of its pairs. A sphere that no joint moves (on the base link, or
/// centred on the first joint's axis) gives a constant row (`dh/dq = 0`): pair it with an
/// obstacle it is clear of, or a safety row with `h < 0` leaves the QP infeasible.
#[derive(Debug, Clone)]
pub struct Collision {
    spheres: Vec<RobotSphere>,
    obstacles: Vec<Obstacle>,
    pairs: Vec<(usize, usize)>,
    gain: f64,
    margin: f64,
    gamma: ClassK,
    criticality: Criticality,
    kinematics: SphereKinematics,
}

impl Collision {
    /// The rows of `pairs` = `(sphere index, obstacle index)` (one row each, in that order), with
    /// `gain > 0` (`h` per metre of clearance: with `gain = 1`, `h` is in m) and `margin >= 0` (m).
    ///
    /// # Errors
    /// An obstacle that fails [`Obstacle::check`]; an index out of range
    /// ([`ConfigError::IndexOutOfRange`]); a bad gain or margin.
    pub fn new(
        spheres: Vec<RobotSphere>,
        obstacles: Vec<Obstacle>,
        pairs: Vec<(usize, usize)>,
        gain: f64,
        margin: f64,
        gamma: ClassK,
        criticality: Criticality,
    ) -> Result<Self, ConfigError> {
        for sphere in &spheres {
            check_positive("robot sphere radius", sphere.radius)?;
        }
        for obstacle in &obstacles {
            obstacle.check()?;
        }
        for &(i, o) in &pairs {
            check_index("collision pair's robot sphere", i, spheres.len())?;
            check_index("collision pair's obstacle", o, obstacles.len())?;
        }
        check_gain_margin("collision gain", gain, margin)?;
        let kinematics = SphereKinematics::new(spheres.len(), pairs.iter().map(|p| p.0));
        Ok(Self {
            spheres,
            obstacles,
            pairs,
            gain,
            margin,
            gamma,
            criticality,
            kinematics,
        })
    }

    /// Every (sphere, obstacle) pair, sphere-major: `(0, 0), (0, 1), ..., (1, 0), ...`.
    pub fn all_pairs(n_spheres: usize, n_obstacles: usize) -> Vec<(usize, usize)> {
        (0..n_spheres)
            .flat_map(|i| (0..n_obstacles).map(move |o| (i, o)))
            .collect()
    }

    /// The robot spheres.
    pub fn spheres(&self) -> &[RobotSphere] {
        &self.spheres
    }

    /// The obstacles.
    pub fn obstacles(&self) -> &[Obstacle] {
        &self.obstacles
    }

    /// The pairs `(sphere, obstacle)`, one per row.
    pub fn pairs(&self) -> &[(usize, usize)] {
        &self.pairs
    }

    /// The margin, m.
    pub fn margin(&self) -> f64 {
        self.margin
    }

    /// The gain (`h` per m).
    pub fn gain(&self) -> f64 {
        self.gain
    }
}

impl Task<RobotSystem> for Collision {
    fn n_rows(&self) -> usize {
        self.pairs.len()
    }
    fn criticality(&self) -> Criticality {
        self.criticality
    }
    fn class_k(&self) -> &ClassK {
        &self.gamma
    }
    fn setup(&mut self, system: &RobotSystem) -> Result<(), ConfigError> {
        self.kinematics.setup(&self.spheres, system)
    }
    /// A safety-critical task keeps the limits: a pair whose `gamma(h)` exceeds the fastest its
    /// clearance can shrink within them (`gain sum_j max_j |J[:, j]|` over the joints that move
    /// the pair apart) is written with `dh/dq = 0`, and the controller leaves it out. (A soft
    /// task's row `a . u + delta >= rho b` can bind even then: it keeps its rows.)
    fn limit_inputs(&mut self, max: &[f64]) {
        if self.criticality == Criticality::Safety {
            self.kinematics.limit_inputs(self.spheres.len(), max);
        }
    }
    fn evaluate(
        &mut self,
        system: &RobotSystem,
        _x: &[f64],
        _t: f64,
        rows: TaskRowsMut<'_>,
    ) -> Result<(), EvalError> {
        let kin = &mut self.kinematics;
        kin.fill(&self.spheres, system)?;
        let n = kin.n;
        for (r, &(i, o)) in self.pairs.iter().enumerate() {
            let (centre, radius) = (kin.centres[i], self.spheres[i].radius);
            let (normal, d) = match self.obstacles[o] {
                Obstacle::Sphere {
                    center,
                    radius: r_o,
                } => {
                    let (normal, distance) = direction(centre - Vector3::from(center));
                    (normal, distance - radius - r_o)
                }
                Obstacle::Plane { normal, offset } => {
                    let normal = Vector3::from(normal);
                    (normal, normal.dot(&centre) - offset - radius)
                }
            };
            let h = self.gain * (d - self.margin);
            rows.h[r] = h;
            rows.dh_dt[r] = 0.0;
            let dh_dq = &mut rows.dh_dx[r * n..(r + 1) * n];
            // Within the input limits `|dh/dt| <= gain * reach`: a row whose `gamma(h)` covers
            // that holds for every command, and is written as 0 (`Task::limit_inputs`).
            if kin
                .reach(i, 0)
                .is_some_and(|reach| self.gamma.eval(h) >= self.gain * reach)
            {
                dh_dq.fill(0.0);
            } else {
                project(dh_dq, self.gain, &normal, kin.rows(i));
            }
        }
        Ok(())
    }
}

/// Robot spheres kept apart from each other: one row per pair `(i, j)` of spheres,
/// `h = gain (|c_i - c_j| - r_i - r_j - margin)` (m times `gain`), `c` the centres in the base
/// frame, with `dh/dq = gain n^T (J_i - J_j)`, `n = (c_i - c_j) / |c_i - c_j|` (base `+z` where
/// the centres coincide, [`COINCIDENT`]) and `J` the 3 x n position Jacobians
/// (base axes). `dh/dt = 0`. Usually safety-critical. Centres and Jacobians are computed once
/// per step and shared by the pairs, as for [`Collision`].
///
/// A joint that moves both spheres of a pair moves them rigidly and leaves their distance as it
/// is: that column of `dh/dq` is exactly 0 (`n^T (z x (c_i - c_j)) = 0` with `c_i - c_j` along
/// `n`) and is written as 0; only the joints that move one sphere of the pair (between the two
/// frames' [`Frame::moved_by`]) give nonzero columns.
#[derive(Debug, Clone)]
pub struct SelfCollision {
    spheres: Vec<RobotSphere>,
    pairs: Vec<(usize, usize)>,
    gain: f64,
    margin: f64,
    gamma: ClassK,
    criticality: Criticality,
    kinematics: SphereKinematics,
}

impl SelfCollision {
    /// The rows of `pairs` of sphere indices (one row each, in that order; the two indices of a
    /// pair differ), with `gain > 0` (`h` per metre, as for [`Collision::new`]) and `margin >= 0`
    /// (m).
    ///
    /// # Errors
    /// An index out of range or a sphere paired with itself
    /// ([`ConfigError::IndexOutOfRange`]); a bad gain or margin.
    pub fn new(
        spheres: Vec<RobotSphere>,
        pairs: Vec<(usize, usize)>,
        gain: f64,
        margin: f64,
        gamma: ClassK,
        criticality: Criticality,
    ) -> Result<Self, ConfigError> {
        for sphere in &spheres {
            check_positive("robot sphere radius", sphere.radius)?;
        }
        for &(i, j) in &pairs {
            check_index("self-collision pair's first sphere", i, spheres.len())?;
            check_index("self-collision pair's second sphere", j, spheres.len())?;
            if i == j {
                return Err(ConfigError::IndexOutOfRange {
                    what: "self-collision pair's second sphere (the first one's index is excluded)",
                    index: j,
                    size: spheres.len(),
                });
            }
        }
        check_gain_margin("self-collision gain", gain, margin)?;
        let used = pairs.iter().flat_map(|&(i, j)| [i, j]);
        let kinematics = SphereKinematics::new(spheres.len(), used);
        Ok(Self {
            spheres,
            pairs,
            gain,
            margin,
            gamma,
            criticality,
            kinematics,
        })
    }

    /// The pairs `(i, j)`, `i < j`, of spheres whose frames are at least two joints apart
    /// (`|moved_by_i - moved_by_j| >= 2`, [`Frame::moved_by`]): spheres on one link or on
    /// neighbouring links, which overlap by design at the joint between them, are left out.
    pub fn default_pairs(spheres: &[RobotSphere]) -> Vec<(usize, usize)> {
        let mut pairs = Vec::new();
        for (i, a) in spheres.iter().enumerate() {
            for (j, b) in spheres.iter().enumerate().skip(i + 1) {
                if a.frame.moved_by().abs_diff(b.frame.moved_by()) >= 2 {
                    pairs.push((i, j));
                }
            }
        }
        pairs
    }

    /// The spheres.
    pub fn spheres(&self) -> &[RobotSphere] {
        &self.spheres
    }

    /// The pairs, one per row.
    pub fn pairs(&self) -> &[(usize, usize)] {
        &self.pairs
    }

    /// The margin, m.
    pub fn margin(&self) -> f64 {
        self.margin
    }

    /// The gain (`h` per m).
    pub fn gain(&self) -> f64 {
        self.gain
    }
}

impl Task<RobotSystem> for SelfCollision {
    fn n_rows(&self) -> usize {
        self.pairs.len()
    }
    fn criticality(&self) -> Criticality {
        self.criticality
    }
    fn class_k(&self) -> &ClassK {
        &self.gamma
    }
    fn setup(&mut self, system: &RobotSystem) -> Result<(), ConfigError> {
        self.kinematics.setup(&self.spheres, system)
    }
    /// A safety-critical task keeps the limits: a pair whose `gamma(h)` exceeds the fastest its
    /// clearance can shrink within them (`gain sum_j max_j |J[:, j]|` over the joints that move
    /// the pair apart) is written with `dh/dq = 0`, and the controller leaves it out. (A soft
    /// task's row `a . u + delta >= rho b` can bind even then: it keeps its rows.)
    fn limit_inputs(&mut self, max: &[f64]) {
        if self.criticality == Criticality::Safety {
            self.kinematics.limit_inputs(self.spheres.len(), max);
        }
    }
    fn evaluate(
        &mut self,
        system: &RobotSystem,
        _x: &[f64],
        _t: f64,
        rows: TaskRowsMut<'_>,
    ) -> Result<(), EvalError> {
        let kin = &mut self.kinematics;
        kin.fill(&self.spheres, system)?;
        let n = kin.n;
        for (r, &(i, j)) in self.pairs.iter().enumerate() {
            let (a, b) = (&self.spheres[i], &self.spheres[j]);
            let (normal, distance) = direction(kin.centres[i] - kin.centres[j]);
            let h = self.gain * (distance - a.radius - b.radius - self.margin);
            rows.h[r] = h;
            rows.dh_dt[r] = 0.0;
            let dh_dq = &mut rows.dh_dx[r * n..(r + 1) * n];
            // gain n^T (J_i - J_j). A joint that moves both spheres turns (or shifts) them
            // rigidly: its column `n^T (z x (c_i - c_j))` (or `n^T (z - z)`) is exactly 0, as
            // `c_i - c_j` is along `n`. Only the joints between the two spheres' `moved_by`
            // contribute, through the sphere further out alone.
            let (mi, mj) = (a.frame.moved_by(), b.frame.moved_by());
            let (far, scale, lo) = if mi >= mj {
                (i, self.gain, mj)
            } else {
                (j, -self.gain, mi)
            };
            // Within the input limits `|dh/dt| <= gain * reach` (joints `lo..` only): as for
            // `Collision`, a row that holds for every command is written as 0.
            if kin
                .reach(far, lo)
                .is_some_and(|reach| self.gamma.eval(h) >= self.gain * reach)
            {
                dh_dq.fill(0.0);
                continue;
            }
            // The columns before `lo` are those of joints moving both spheres: 0.
            let (both, between) = dh_dq.split_at_mut(lo);
            both.fill(0.0);
            project_from(between, scale, &normal, kin.rows(far), lo);
        }
        Ok(())
    }
}
