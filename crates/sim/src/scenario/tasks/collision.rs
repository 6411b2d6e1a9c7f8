//! `kind = "collision"`: one row per (robot sphere, obstacle) pair, `h = gain (d - margin)`, m,
//! with `d = |c_i - c_o| - r_i - r_o` for a sphere obstacle and `d = normal . c_i - offset - r_i`
//! for a plane (base frame); the robot's spheres are `[robot] spheres`, the obstacles
//! `[[obstacles]]`, every pair of them or those of the `links = [...]` and `obstacles = [...]`
//! filters. `margin` (m, `>= 0`) defaults to 0. Safety-critical by default; the trace's `h` is
//! the smallest over the pairs. `cbf_core::robot::Collision`.

use super::{check, Builder, FieldResult, Kind};
use crate::build::TaskContext;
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
        let _ = (check::positive, builder);
        // WIRE: cbf_core::robot::Collision once i16-coll is on main.
        Err(cx.error(
            "kind",
            Problem::Nothing("collision barriers are not built yet".into()),
        ))
    }
}
