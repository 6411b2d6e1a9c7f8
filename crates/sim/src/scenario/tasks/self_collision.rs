//! `kind = "self_collision"`: one row per pair of the robot's spheres (`[robot] spheres`),
//! `h = gain (|c_i - c_j| - r_i - r_j - margin)`, m (base frame): every pair on links at least
//! two joints apart along the chain, or the pairs of spheres on the links of `pairs = [[link_a,
//! link_b], ...]`. `margin` (m, `>= 0`) defaults to 0. Safety-critical by default; the trace's
//! `h` is the smallest over the pairs. `cbf_core::robot::SelfCollision`.

use super::collision::margin;
use super::{Builder, FieldResult, Kind};
use crate::build::TaskContext;
use crate::scenario::{Problem, ScenarioError};
use serde::Deserialize;

/// Barriers between the robot's own spheres.
#[derive(Debug, Clone, PartialEq)]
pub struct SelfCollision {
    /// Clearance kept, m.
    pub margin: f64,
    /// Pairs of links whose spheres are kept apart (`None`: the default pairs).
    pub pairs: Option<Vec<[String; 2]>>,
}

/// The keys of a `self_collision` task.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Keys {
    /// Clearance kept, m, `>= 0` (default 0).
    pub margin: Option<f64>,
    /// Pairs of links, `[[link_a, link_b], ...]` (default: every pair of spheres on links at
    /// least two joints apart).
    pub pairs: Option<Vec<[String; 2]>>,
}

impl Kind for SelfCollision {
    const WORD: &'static str = "self_collision";
    const DEFAULT_SAFETY: bool = true;
    type Keys = Keys;

    fn check(keys: Keys) -> FieldResult<Self> {
        if let Some(pairs) = &keys.pairs {
            if pairs.is_empty() {
                return Err((
                    "pairs".into(),
                    Problem::BadList("list at least one pair (or leave pairs out: the default pairs)".into()),
                ));
            }
            for (k, [a, b]) in pairs.iter().enumerate() {
                if a == b {
                    return Err((
                        format!("pairs[{k}]"),
                        Problem::BadList(format!("a pair needs two different links, got '{a}' twice")),
                    ));
                }
            }
        }
        Ok(Self {
            margin: margin(keys.margin)?,
            pairs: keys.pairs,
        })
    }

    fn h_unit(&self) -> &'static str {
        "m"
    }

    fn add_to(&self, cx: &TaskContext<'_>, builder: Builder) -> Result<Builder, ScenarioError> {
        let _ = builder;
        // WIRE: cbf_core::robot::SelfCollision once i16-coll is on main.
        Err(cx.error(
            "kind",
            Problem::Nothing("self-collision barriers are not built yet".into()),
        ))
    }
}
