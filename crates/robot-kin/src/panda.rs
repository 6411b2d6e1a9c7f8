//! The Franka Emika Panda, built in from its public data sheet (docs/method.md#the-pandas-data).
//!
//! The kinematics are Craig's modified Denavit-Hartenberg parameters: the transform from link
//! `i-1` to link `i` is `RotX(alpha_i) TransX(a_i) RotZ(q_i) TransZ(d_i)` (the table's row `i`
//! holds `a_{i-1}, alpha_{i-1}` in Craig's indexing). As a URDF joint origin that is
//! `xyz = (a, -sin(alpha) d, cos(alpha) d)`, `rpy = (alpha, 0, 0)`, axis `+z`. The flange
//! (`panda_link8`) is `d = 0.107` m further along z of link 7, through the fixed joint
//! `panda_joint8`. Link and joint names follow franka_description.

use std::f64::consts::FRAC_PI_2;

use crate::geometry::origin;
use crate::spec::{JointKind, JointMotion, JointSpec};
use crate::SerialChain;

/// Lower joint position limits, rad.
pub const LOWER_LIMITS: [f64; 7] = [
    -2.8973, -1.7628, -2.8973, -3.0718, -2.8973, -0.0175, -2.8973,
];
/// Upper joint position limits, rad.
pub const UPPER_LIMITS: [f64; 7] = [2.8973, 1.7628, 2.8973, -0.0698, 2.8973, 3.7525, 2.8973];
/// Joint velocity limits, rad/s.
pub const VELOCITY_LIMITS: [f64; 7] = [2.175, 2.175, 2.175, 2.175, 2.61, 2.61, 2.61];
/// Joint acceleration limits, rad/s^2.
pub const ACCELERATION_LIMITS: [f64; 7] = [15.0, 7.5, 10.0, 12.5, 15.0, 20.0, 20.0];
/// Joint jerk limits, rad/s^3.
pub const JERK_LIMITS: [f64; 7] = [7500.0, 3750.0, 5000.0, 6250.0, 7500.0, 10000.0, 10000.0];
/// The usual "ready" configuration `[0, -pi/4, 0, -3pi/4, 0, pi/2, pi/4]`, rad.
pub const READY: [f64; 7] = [
    0.0,
    -std::f64::consts::FRAC_PI_4,
    0.0,
    -3.0 * std::f64::consts::FRAC_PI_4,
    0.0,
    FRAC_PI_2,
    std::f64::consts::FRAC_PI_4,
];

/// Modified DH rows `(a, d, alpha)` of joints 1..7, m and rad.
pub const DH: [(f64, f64, f64); 7] = [
    (0.0, 0.333, 0.0),
    (0.0, 0.0, -FRAC_PI_2),
    (0.0, 0.316, FRAC_PI_2),
    (0.0825, 0.0, FRAC_PI_2),
    (-0.0825, 0.384, -FRAC_PI_2),
    (0.0, 0.0, FRAC_PI_2),
    (0.088, 0.0, FRAC_PI_2),
];

/// Distance from link 7 to the flange along link 7's z axis, m.
pub const FLANGE: f64 = 0.107;

/// Name of the base link.
pub const BASE_LINK: &str = "panda_link0";
/// Name of the flange link (the tip of [`SerialChain::panda`]).
pub const FLANGE_LINK: &str = "panda_link8";

fn dh_origin(a: f64, d: f64, alpha: f64) -> nalgebra::IsometryMatrix3<f64> {
    let (s, c) = alpha.sin_cos();
    origin([a, -s * d, c * d], [alpha, 0.0, 0.0])
}

impl SerialChain {
    /// The built-in Franka Emika Panda from `panda_link0` (base) to `panda_link8` (flange):
    /// seven revolute joints `panda_joint1..7` with the data sheet limits, no file needed.
    /// Identical to loading `tests/fixtures/panda.urdf` of this crate.
    pub fn panda() -> Self {
        let mut specs: Vec<JointSpec> = DH
            .iter()
            .enumerate()
            .map(|(i, &(a, d, alpha))| JointSpec {
                name: format!("panda_joint{}", i + 1),
                child: format!("panda_link{}", i + 1),
                origin: dh_origin(a, d, alpha),
                motion: Some(JointMotion {
                    kind: JointKind::Revolute,
                    axis: nalgebra::Vector3::z(),
                    lower: LOWER_LIMITS[i],
                    upper: UPPER_LIMITS[i],
                    velocity: VELOCITY_LIMITS[i],
                }),
            })
            .collect();
        specs.push(JointSpec {
            name: "panda_joint8".to_owned(),
            child: FLANGE_LINK.to_owned(),
            origin: origin([0.0, 0.0, FLANGE], [0.0; 3]),
            motion: None,
        });
        Self::from_specs(BASE_LINK, &specs)
    }
}

/// A default set of collision spheres covering the arm: `(link, centre, radius)` with the centre
/// in that link's frame (m, the link frames of [`SerialChain::panda`], which are
/// franka_description's) and the radius in m. Nineteen spheres, one to four per link, on
/// `panda_link0` to `panda_link8`; the hand is not part of the built-in chain, and the sphere on
/// `panda_link8` (its origin is the flange face) stands in for the flange and the start of a tool.
///
/// The numbers come from the self-collision capsules of franka_description (franka_ros,
/// `franka_description/robots/common/franka_arm.xacro`, the `collision_capsule` entries of each
/// `link_with_sc`, `safety_distance = 0`): a capsule with centre `c`, axis direction `e`,
/// cylinder length `L` (between its end-sphere centres) and radius `r`. Each capsule is cut
/// along its axis into `k` equal pieces (`k = 1` for capsules shorter than their radius, else 2),
/// and each piece becomes the sphere at its midpoint with radius `sqrt(r^2 + (L / 2k)^2)`, the
/// smallest sphere around that piece of the cylinder: the spheres contain the capsule's cylinder
/// (the caps overhang by at most 4 cm, on `panda_link1` whose lower cap is inside the base).
/// Radii are rounded up to 0.1 mm. `panda_link7`'s capsules are given in a frame turned by
/// `pi/4` about its z axis (`link_with_sc rpy = "0 0 pi/4"`), applied here. The `panda_link8`
/// sphere (0.04 m at the flange face) is not from franka_description.
///
/// The spheres of `panda_link0` and `panda_link1` never move (the latter are centred on joint
/// 1's axis) and reach below the mount plane `z = 0` of the base frame (to `z = -0.022` m): leave
/// them out of the pairs with a floor or table plane at `z = 0`, whose rows they would make
/// constant and negative.
///
/// | link | capsule `c` (m), `e` | `L`, `r` (m) | spheres |
/// |---|---|---|---|
/// | 0 | (-0.075, 0, 0.06), x | 0.03, 0.06 | 1 |
/// | 1 | (0, 0, -0.1915), z | 0.283, 0.06 | 2 |
/// | 2 | (0, 0, 0), z | 0.12, 0.06 | 2 |
/// | 3 | (0, 0, -0.145), z | 0.15, 0.06 | 2 |
/// | 4 | (0, 0, 0), z | 0.12, 0.06 | 2 |
/// | 5 | (0, 0, -0.26), z | 0.10, 0.06 | 2 |
/// | 5 | (0, 0.08, -0.13), z | 0.14, 0.025 | 2 |
/// | 6 | (0, 0, -0.03), z | 0.08, 0.05 | 2 |
/// | 7 | (0, 0, 0.01), z | 0.14, 0.04 | 2 |
/// | 7 | (0.06, 0, 0.082) turned by pi/4 about z, x | 0.01, 0.03 | 1 |
pub const COLLISION_SPHERES: &[(&str, [f64; 3], f64)] = &[
    ("panda_link0", [-0.075, 0.0, 0.06], 0.0619),
    ("panda_link1", [0.0, 0.0, -0.26225], 0.0928),
    ("panda_link1", [0.0, 0.0, -0.12075], 0.0928),
    ("panda_link2", [0.0, 0.0, -0.03], 0.0671),
    ("panda_link2", [0.0, 0.0, 0.03], 0.0671),
    ("panda_link3", [0.0, 0.0, -0.1825], 0.0708),
    ("panda_link3", [0.0, 0.0, -0.1075], 0.0708),
    ("panda_link4", [0.0, 0.0, -0.03], 0.0671),
    ("panda_link4", [0.0, 0.0, 0.03], 0.0671),
    ("panda_link5", [0.0, 0.0, -0.285], 0.065),
    ("panda_link5", [0.0, 0.0, -0.235], 0.065),
    ("panda_link5", [0.0, 0.08, -0.165], 0.0431),
    ("panda_link5", [0.0, 0.08, -0.095], 0.0431),
    ("panda_link6", [0.0, 0.0, -0.05], 0.0539),
    ("panda_link6", [0.0, 0.0, -0.01], 0.0539),
    ("panda_link7", [0.0, 0.0, -0.025], 0.0532),
    ("panda_link7", [0.0, 0.0, 0.045], 0.0532),
    (
        "panda_link7",
        [0.042_426_406_871_192_85, 0.042_426_406_871_192_85, 0.082],
        0.0305,
    ),
    ("panda_link8", [0.0, 0.0, 0.0], 0.04),
];
