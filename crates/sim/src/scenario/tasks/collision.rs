//! `kind = "collision"`: one row per (robot sphere, obstacle) pair, `h = gain (d - margin)`, m,
//! with `d = |c_i - c_o| - r_i - r_o` for a sphere obstacle and `d = normal . c_i - offset - r_i`
//! for a plane (base frame); the robot's spheres are `[robot] spheres`, the obstacles
//! `[[obstacles]]`, every pair of them or those of the `links = [...]` and `obstacles = [...]`
//! filters. `margin` (m, `>= 0`) defaults to 0. Safety-critical by default; the trace's `h` is
//! the smallest over the pairs. `cbf_core::robot::Collision`.

use super::{Builder, FieldResult, Kind};
use crate::build::{frame_on_link, TaskContext};
use crate::scenario::geometry::robot_spheres;
use crate::scenario::{Problem, ScenarioError};
use serde::Deserialize;

/// Barriers between the robot's spheres and the obstacles.
#[derive(Debug, Clone, PartialEq)]
pub struct Collision {
    /// Clearance kept, m.
    pub margin: f64,
    /// The obstacles by name (`None`: all).
    pub obstacles: Option<Vec<String>>,
    /// The links whose spheres take part (`None`: all).
    pub links: Option<Vec<String>>,
}

/// The keys of a `collision` task.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Keys {
    /// Clearance kept, m, `>= 0` (default 0).
    pub margin: Option<f64>,
    /// The obstacles avoided, by name (default all of `[[obstacles]]`).
    pub obstacles: Option<Vec<String>>,
    /// The links whose spheres avoid them (default every sphere's).
    pub links: Option<Vec<String>>,
}

/// A margin: finite and `>= 0` (default 0).
pub(super) fn margin(value: Option<f64>) -> FieldResult<f64> {
    let m = value.unwrap_or(0.0);
    if m.is_finite() && m >= 0.0 {
        Ok(m)
    } else {
        Err(("margin".into(), Problem::Negative { value: m }))
    }
}

/// A filter list: not empty, no name twice.
pub(super) fn names(key: &str, list: Option<Vec<String>>) -> FieldResult<Option<Vec<String>>> {
    if let Some(list) = &list {
        if list.is_empty() {
            return Err((
                key.into(),
                Problem::BadList(format!("list at least one name (or leave {key} out: all)")),
            ));
        }
        for (k, name) in list.iter().enumerate() {
            if list[..k].contains(name) {
                return Err((
                    format!("{key}[{k}]"),
                    Problem::BadList(format!("'{name}' is listed twice")),
                ));
            }
        }
    }
    Ok(list)
}

impl Kind for Collision {
    const WORD: &'static str = "collision";
    const DEFAULT_SAFETY: bool = true;
    type Keys = Keys;

    fn check(keys: Keys) -> FieldResult<Self> {
        Ok(Self {
            margin: margin(keys.margin)?,
            obstacles: names("obstacles", keys.obstacles)?,
            links: names("links", keys.links)?,
        })
    }

    fn h_unit(&self) -> &'static str {
        "m"
    }

    fn add_to(&self, cx: &TaskContext<'_>, builder: Builder) -> Result<Builder, ScenarioError> {
        let gamma = cx.gamma()?;
        let scenario = cx.scenario;
        let mut spheres = robot_spheres(scenario, cx.chain)?;
        if spheres.is_empty() {
            return Err(scenario.error(
                "robot.spheres",
                Problem::Nothing(format!(
                    "the collision task {} needs spheres on the robot: spheres = \"panda\" or [[robot.spheres]]",
                    cx.field("kind").trim_end_matches(".kind")
                )),
            ));
        }
        if let Some(links) = &self.links {
            for (k, link) in links.iter().enumerate() {
                frame_on_link(cx.chain, Some(link), &[0.0; 3])
                    .map_err(|p| cx.error(&format!("links[{k}]"), p))?;
            }
            if let Some((k, link)) = (links.iter().enumerate())
                .find(|(_, link)| !spheres.iter().any(|(on, _)| on == *link))
            {
                return Err(cx.error(
                    &format!("links[{k}]"),
                    Problem::Nothing(format!("no robot sphere is on {link}")),
                ));
            }
            spheres.retain(|(link, _)| links.contains(link));
        }
        if scenario.obstacles.is_empty() {
            return Err(scenario.error(
                "obstacles",
                Problem::Nothing(format!(
                    "the collision task {} needs [[obstacles]]",
                    cx.field("kind").trim_end_matches(".kind")
                )),
            ));
        }
        let chosen: Vec<usize> = match &self.obstacles {
            None => (0..scenario.obstacles.len()).collect(),
            Some(names) => {
                let mut chosen = Vec::with_capacity(names.len());
                for (k, name) in names.iter().enumerate() {
                    let o = (scenario.obstacles.iter())
                        .position(|o| &o.name == name)
                        .ok_or_else(|| {
                            cx.error(
                                &format!("obstacles[{k}]"),
                                Problem::UnknownObstacle {
                                    name: name.clone(),
                                    known: (scenario.obstacles.iter())
                                        .map(|o| o.name.as_str())
                                        .collect::<Vec<_>>()
                                        .join(", "),
                                },
                            )
                        })?;
                    chosen.push(o);
                }
                chosen
            }
        };
        let chosen_names: Vec<&str> = (chosen.iter())
            .map(|&o| scenario.obstacles[o].name.as_str())
            .collect();
        let mut obstacles = Vec::with_capacity(chosen.len());
        for o in chosen {
            let obstacle = scenario.obstacles[o]
                .obstacle()
                .map_err(|e| scenario.error(format!("obstacles[{o}]"), Problem::Controller(e)))?;
            obstacles.push(obstacle);
        }
        let pairs = moving_pairs(cx, &spheres, &obstacles, &chosen_names, self.margin)?;
        let spheres = spheres.into_iter().map(|(_, s)| s).collect();
        let task = cbf_core::robot::Collision::new(
            spheres,
            obstacles,
            pairs,
            cx.task.gain,
            self.margin,
            gamma,
            cx.criticality_word(),
        )
        .map_err(|e| cx.bad("margin", e))?;
        Ok(cx.add(builder, task))
    }
}

/// Every (robot sphere, obstacle) pair, but those of a sphere that no joint moves (on the base
/// link, or a link fixed to it), which keep a constant distance: such a pair is left out when it
/// holds (a row that can never bind) and is an error otherwise. At the checked configuration
/// (`q0`), a pair within `margin` (m) that no joint can move apart (its row's gradient is zero:
/// a sphere on the axis of the only joints that move it, facing a plane) is an error too: every
/// step's QP would be infeasible.
///
/// # Errors
/// A pair of those two kinds, naming `links`.
fn moving_pairs(
    cx: &TaskContext<'_>,
    spheres: &[(String, cbf_core::robot::RobotSphere)],
    obstacles: &[cbf_core::robot::Obstacle],
    names: &[&str],
    margin: f64,
) -> Result<Vec<(usize, usize)>, ScenarioError> {
    // A fixed sphere's centre is the same at every configuration: the cache's own, q = 0.
    let rest = robot_kin::KinematicsCache::new(cx.chain);
    let n = cx.chain.dof();
    let mut jacobian = vec![0.0; 3 * n];
    let mut pairs = Vec::with_capacity(spheres.len() * obstacles.len());
    for (i, (link, sphere)) in spheres.iter().enumerate() {
        let fixed = sphere.frame().moved_by() == 0;
        let kinematics = match cx.checked {
            Some(checked) if !fixed => checked,
            _ => &rest,
        };
        let centre = (kinematics.position_jacobian(sphere.frame(), &mut jacobian))
            .map_err(|e| cx.error("links", Problem::Kinematics(e)))?;
        for (o, obstacle) in obstacles.iter().enumerate() {
            let (normal, distance) = match *obstacle {
                cbf_core::robot::Obstacle::Sphere { center, radius } => {
                    let away = centre - nalgebra::Vector3::from(center);
                    (away.normalize(), away.norm() - sphere.radius() - radius)
                }
                cbf_core::robot::Obstacle::Plane { normal, offset } => {
                    let normal = nalgebra::Vector3::from(normal);
                    (normal, normal.dot(&centre) - offset - sphere.radius())
                }
            };
            if distance >= margin && fixed {
                continue;
            }
            // |n^T J| per joint: zero for a fixed sphere, or one no joint can move away.
            let stuck = fixed
                || (cx.checked.is_some()
                    && (0..n).all(|j| {
                        let column = nalgebra::Vector3::new(
                            jacobian[j],
                            jacobian[n + j],
                            jacobian[2 * n + j],
                        );
                        normal.dot(&column).abs() <= 1e-12
                    }));
            if distance < margin && stuck {
                return Err(cx.error(
                    "links",
                    Problem::Nothing(format!(
                        "a sphere on {link} is {distance:.4} m from obstacle {} (margin {margin} m) and no joint moves it away: its row could never hold; leave {link} out with links = [...]",
                        names[o]
                    )),
                ));
            }
            pairs.push((i, o));
        }
    }
    Ok(pairs)
}
