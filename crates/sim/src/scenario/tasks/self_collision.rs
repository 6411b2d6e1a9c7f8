//! `kind = "self_collision"`: one row per pair of the robot's spheres (`[robot] spheres`),
//! `h = gain (|c_i - c_j| - r_i - r_j - margin)`, m (base frame): every pair on links at least
//! two joints apart along the chain, or the pairs of spheres on the links of `pairs = [[link_a,
//! link_b], ...]`. `margin` (m, `>= 0`) defaults to 0. Safety-critical by default; the trace's
//! `h` is the smallest over the pairs. `cbf_core::robot::SelfCollision`.

use super::collision::margin;
use super::{Builder, FieldResult, Kind};
use crate::build::{frame_on_link, TaskContext};
use crate::scenario::geometry::robot_spheres;
use crate::scenario::{Problem, ScenarioError};
use cbf_core::robot::RobotSphere;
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
                    Problem::BadList(
                        "list at least one pair (or leave pairs out: the default pairs)".into(),
                    ),
                ));
            }
            for (k, [a, b]) in pairs.iter().enumerate() {
                if a == b {
                    return Err((
                        format!("pairs[{k}]"),
                        Problem::BadList(format!(
                            "a pair needs two different links, got '{a}' twice"
                        )),
                    ));
                }
                let same = |[c, d]: &[String; 2]| (a, b) == (c, d) || (a, b) == (d, c);
                if let Some(first) = pairs[..k].iter().position(same) {
                    return Err((
                        format!("pairs[{k}]"),
                        Problem::BadList(format!(
                            "the pair ['{a}', '{b}'] is pairs[{first}] already (each pair makes its rows once)"
                        )),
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
        let gamma = cx.gamma()?;
        let spheres = robot_spheres(cx.scenario, cx.chain)?;
        if spheres.is_empty() {
            return Err(cx.scenario.error(
                "robot.spheres",
                Problem::Nothing(format!(
                    "the self_collision task {} needs spheres on the robot: spheres = \"panda\" or [[robot.spheres]]",
                    cx.field("kind").trim_end_matches(".kind")
                )),
            ));
        }
        let (links, spheres): (Vec<String>, Vec<RobotSphere>) = spheres.into_iter().unzip();
        let pairs = match &self.pairs {
            None => cbf_core::robot::SelfCollision::default_pairs(&spheres),
            Some(list) => {
                let mut pairs = Vec::new();
                for (k, [a, b]) in list.iter().enumerate() {
                    for link in [a, b] {
                        frame_on_link(cx.chain, Some(link), &[0.0; 3])
                            .map_err(|p| cx.error(&format!("pairs[{k}]"), p))?;
                        if !links.contains(link) {
                            return Err(cx.error(
                                &format!("pairs[{k}]"),
                                Problem::Nothing(format!("no robot sphere is on '{link}'")),
                            ));
                        }
                    }
                    for i in 0..spheres.len() {
                        for j in i + 1..spheres.len() {
                            let (li, lj) = (&links[i], &links[j]);
                            if (li == a && lj == b) || (li == b && lj == a) {
                                pairs.push((i, j));
                            }
                        }
                    }
                }
                pairs
            }
        };
        if pairs.is_empty() {
            return Err(cx.error(
                "pairs",
                Problem::Nothing("no pair of robot spheres to keep apart".into()),
            ));
        }
        let task = cbf_core::robot::SelfCollision::new(
            spheres,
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
