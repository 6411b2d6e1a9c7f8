//! The collision geometry of a scenario: spheres attached to the robot's links (`[robot]
//! spheres = "panda"` or `[[robot.spheres]]`) and the obstacles (`[[obstacles]]`), read, checked
//! without the robot (finite values, positive radii, unit normals, unique names), and used by
//! the `collision` and `self_collision` tasks ([`super::tasks`]). The links are checked against
//! the chain when the run is built.

use super::tasks::check::{finite, finite_all, positive};
use super::tasks::FieldResult;
use super::{Problem, Scenario, ScenarioError};
use cbf_core::robot::{Obstacle, RobotSphere};
use robot_kin::SerialChain;
use serde::Deserialize;

/// `spheres = "panda"` (the built-in set) or a list of `[[robot.spheres]]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(untagged)]
pub enum SpheresSpec {
    /// A built-in set by name.
    Set(String),
    /// Spheres given one by one.
    List(Vec<SphereSpec>),
}

/// One `[[robot.spheres]]` entry.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SphereSpec {
    /// The link the sphere moves with (a link of the chain).
    pub link: String,
    /// Its centre in the link's frame, m (default the frame's origin).
    #[serde(default)]
    pub xyz: [f64; 3],
    /// Its radius, m, `> 0`.
    pub radius: f64,
}

/// The kind of an obstacle.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ObstacleKind {
    /// A ball (`center`, `radius`).
    Sphere,
    /// A half-space (`normal`, `offset`).
    Plane,
}

impl ObstacleKind {
    /// The word of scenario files.
    pub fn as_str(self) -> &'static str {
        match self {
            ObstacleKind::Sphere => "sphere",
            ObstacleKind::Plane => "plane",
        }
    }
}

/// One `[[obstacles]]` entry.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObstacleSpec {
    /// Unique name (`collision` tasks select obstacles by it).
    pub name: String,
    /// `sphere` or `plane`.
    pub kind: ObstacleKind,
    /// Centre of a sphere, m, base frame.
    pub center: Option<[f64; 3]>,
    /// Radius of a sphere, m, `> 0`.
    pub radius: Option<f64>,
    /// Unit normal of a plane, base frame, pointing to the free side `normal . x >= offset`.
    pub normal: Option<[f64; 3]>,
    /// Offset of a plane, m.
    pub offset: Option<f64>,
}

/// The checked spheres of the robot.
#[derive(Debug, Clone, PartialEq)]
pub enum RobotSpheres {
    /// None given.
    None,
    /// The built-in Panda's set (`robot_kin::panda::COLLISION_SPHERES`).
    Panda,
    /// The spheres of `[[robot.spheres]]`.
    List(Vec<SphereDef>),
}

/// A checked sphere attached to a link.
#[derive(Debug, Clone, PartialEq)]
pub struct SphereDef {
    /// The link (checked against the chain when the run is built).
    pub link: String,
    /// Centre in the link frame, m.
    pub xyz: [f64; 3],
    /// Radius, m.
    pub radius: f64,
}

impl RobotSpheres {
    /// The spheres, in order (the built-in set expanded).
    pub fn spheres(&self) -> Vec<SphereDef> {
        match self {
            RobotSpheres::None => Vec::new(),
            RobotSpheres::Panda => PANDA_SPHERES
                .iter()
                .map(|&(link, xyz, radius)| SphereDef {
                    link: link.to_owned(),
                    xyz,
                    radius,
                })
                .collect(),
            RobotSpheres::List(list) => list.clone(),
        }
    }

    /// The field that gives them (`robot.spheres`), for messages.
    pub fn field(&self, k: usize) -> String {
        match self {
            RobotSpheres::List(_) => format!("robot.spheres[{k}]"),
            _ => "robot.spheres".to_owned(),
        }
    }
}

/// A checked obstacle.
#[derive(Debug, Clone, PartialEq)]
pub struct ObstacleDef {
    /// Its name.
    pub name: String,
    /// Its shape.
    pub shape: Shape,
}

/// The shape of an obstacle, base frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Shape {
    /// The ball `|x - center| <= radius` (m).
    Sphere {
        /// Centre, m.
        center: [f64; 3],
        /// Radius, m.
        radius: f64,
    },
    /// The half-space `normal . x < offset` (the free side is `normal . x >= offset`).
    Plane {
        /// Unit normal.
        normal: [f64; 3],
        /// Offset, m.
        offset: f64,
    },
}

/// The built-in Panda's spheres: link, centre in the link frame (m), radius (m).
const PANDA_SPHERES: &[(&str, [f64; 3], f64)] = robot_kin::panda::COLLISION_SPHERES;

/// The names of the built-in sphere sets.
pub const SPHERE_SETS: &str = "panda";

/// Checks `spheres` of `[robot]` (fields relative to `robot.spheres`: `[2].radius`).
pub(crate) fn check_spheres(spec: Option<&SpheresSpec>) -> FieldResult<RobotSpheres> {
    match spec {
        None => Ok(RobotSpheres::None),
        Some(SpheresSpec::Set(name)) if name == "panda" => Ok(RobotSpheres::Panda),
        Some(SpheresSpec::Set(name)) => Err((
            String::new(),
            Problem::UnknownWord {
                what: "sphere set",
                name: name.clone(),
                known: SPHERE_SETS,
            },
        )),
        Some(SpheresSpec::List(list)) => {
            let mut out = Vec::with_capacity(list.len());
            for (k, s) in list.iter().enumerate() {
                finite_all(&format!("[{k}].xyz"), &s.xyz)?;
                let radius = positive(s.radius).map_err(|p| (format!("[{k}].radius"), p))?;
                out.push(SphereDef {
                    link: s.link.clone(),
                    xyz: s.xyz,
                    radius,
                });
            }
            Ok(RobotSpheres::List(out))
        }
    }
}

/// Checks `[[obstacles]]` (fields relative to `obstacles`: `[1].normal`).
pub(crate) fn check_obstacles(specs: &[ObstacleSpec]) -> FieldResult<Vec<ObstacleDef>> {
    let mut out: Vec<ObstacleDef> = Vec::with_capacity(specs.len());
    for (i, spec) in specs.iter().enumerate() {
        let field = |f: &str| format!("[{i}].{f}");
        if !super::validate::valid_name(&spec.name) {
            return Err((
                field("name"),
                Problem::BadName {
                    name: spec.name.clone(),
                },
            ));
        }
        if let Some(first) = out.iter().position(|o| o.name == spec.name) {
            return Err((
                field("name"),
                Problem::DuplicateName {
                    name: spec.name.clone(),
                    first: format!("obstacles[{first}]"),
                },
            ));
        }
        let kind = spec.kind.as_str();
        let (used, unused): (&[&str], &[&str]) = match spec.kind {
            ObstacleKind::Sphere => (&["center", "radius"], &["normal", "offset"]),
            ObstacleKind::Plane => (&["normal", "offset"], &["center", "radius"]),
        };
        let given = |f: &str| match f {
            "center" => spec.center.is_some(),
            "radius" => spec.radius.is_some(),
            "normal" => spec.normal.is_some(),
            _ => spec.offset.is_some(),
        };
        if let Some(f) = unused.iter().find(|f| given(f)) {
            return Err((field(f), Problem::NotApplicable { kind }));
        }
        if let Some(f) = used.iter().find(|f| !given(f)) {
            return Err((field(f), Problem::Missing { kind }));
        }
        let shape = match spec.kind {
            ObstacleKind::Sphere => {
                let center = spec.center.unwrap_or_default();
                finite_all(&field("center"), &center)?;
                let radius =
                    positive(spec.radius.unwrap_or_default()).map_err(|p| (field("radius"), p))?;
                Shape::Sphere { center, radius }
            }
            ObstacleKind::Plane => {
                let normal = spec.normal.unwrap_or_default();
                finite_all(&field("normal"), &normal)?;
                let norm = normal.iter().map(|x| x * x).sum::<f64>().sqrt();
                if (norm - 1.0).abs() > 1e-9 {
                    return Err((field("normal"), Problem::NotUnit { norm }));
                }
                let offset = finite(&field("offset"), spec.offset.unwrap_or_default())?;
                Shape::Plane { normal, offset }
            }
        };
        out.push(ObstacleDef {
            name: spec.name.clone(),
            shape,
        });
    }
    Ok(out)
}

/// The robot's spheres placed on `chain` (a link that is not on it: an error naming the
/// sphere's `link`), each with its link's name.
///
/// # Errors
/// A [`ScenarioError`] naming the sphere.
pub(crate) fn robot_spheres(
    scenario: &Scenario,
    chain: &SerialChain,
) -> Result<Vec<(String, RobotSphere)>, ScenarioError> {
    let defs = scenario.spheres.spheres();
    let mut out = Vec::with_capacity(defs.len());
    for (k, def) in defs.into_iter().enumerate() {
        let field = scenario.spheres.field(k);
        let frame = crate::build::frame_on_link(chain, Some(&def.link), &def.xyz)
            .map_err(|p| scenario.error(format!("{field}.link"), p))?;
        let sphere = RobotSphere::new(frame, def.radius)
            .map_err(|e| scenario.error(format!("{field}.radius"), Problem::Controller(e)))?;
        out.push((def.link, sphere));
    }
    Ok(out)
}

impl ObstacleDef {
    /// The obstacle for the controller.
    ///
    /// # Errors
    /// cbf-core's refusal (the checks of [`check_obstacles`] make it unreachable).
    pub(crate) fn obstacle(&self) -> Result<Obstacle, cbf_core::ConfigError> {
        match self.shape {
            Shape::Sphere { center, radius } => Obstacle::sphere(center, radius),
            Shape::Plane { normal, offset } => Obstacle::plane(normal, offset),
        }
    }
}
