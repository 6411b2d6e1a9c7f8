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
            spheres.retain(|(link, _)| links.contains(link));
            if spheres.is_empty() {
                return Err(cx.error(
                    "links",
                    Problem::Nothing("no robot sphere is on these links".into()),
                ));
            }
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
        let mut obstacles = Vec::with_capacity(chosen.len());
        for o in chosen {
            let obstacle = scenario.obstacles[o].obstacle().map_err(|e| {
                scenario.error(format!("obstacles[{o}]"), Problem::Controller(e))
            })?;
            obstacles.push(obstacle);
        }
        let pairs = cbf_core::robot::Collision::all_pairs(spheres.len(), obstacles.len());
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
