//! `kind = "velocity_limits"`: the hard bounds `|u_i| <= scale v_max_i` of the QP
//! (`cbf_core::InputLimits`, `ControllerBuilder::input_limits`), not a barrier: no `gain`,
//! `alpha` or `safety` (always enforced, with every QP still feasible: `u = 0` meets them and
//! the joint limits' bounds together while `q` is inside its limits, see
//! docs/method.md#input-limits). `max` (rad/s, or m/s for a prismatic joint; one per joint)
//! defaults to the chain's velocity limits (the URDF's, the built-in Panda's data sheet: 2.175
//! rad/s for joints 1 to 4, 2.61 for 5 to 7); `scale` in `(0, 1]`, default 1. The trace's `h` of
//! the task is the smallest margin `min_i (scale v_max_i - |u_i|)`, rad/s. A scenario has one
//! such task at most.

use super::{check, Builder, FieldResult, Kind, TaskKind};
use crate::build::TaskContext;
use crate::scenario::{Problem, ScenarioError};
use cbf_core::InputLimits;
use serde::Deserialize;

/// Joint velocity limits as bounds of the QP.
#[derive(Debug, Clone, PartialEq)]
pub struct VelocityLimits {
    /// Fraction of `max` enforced, in `(0, 1]`.
    pub scale: f64,
    /// Limits, rad/s (`None`: the chain's).
    pub max: Option<Vec<f64>>,
}

/// The keys of a `velocity_limits` task.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Keys {
    /// Fraction of the limits enforced, in `(0, 1]` (default 1).
    pub scale: Option<f64>,
    /// The limits, rad/s, one per joint, each `> 0` (default the chain's).
    pub max: Option<Vec<f64>>,
}

impl Kind for VelocityLimits {
    const WORD: &'static str = "velocity_limits";
    const DEFAULT_SAFETY: bool = true;
    const GAINS: bool = false;
    const IS_TASK: bool = false;
    type Keys = Keys;

    fn check(keys: Keys) -> FieldResult<Self> {
        let scale = keys.scale.unwrap_or(1.0);
        if !(scale > 0.0 && scale <= 1.0) {
            return Err((
                "scale".into(),
                Problem::OutOfRange {
                    value: scale,
                    range: "(0, 1]",
                },
            ));
        }
        if let Some(max) = &keys.max {
            for (k, &m) in max.iter().enumerate() {
                check::positive(m).map_err(|p| (format!("max[{k}]"), p))?;
            }
        }
        Ok(Self {
            scale,
            max: keys.max,
        })
    }

    fn h_unit(&self) -> &'static str {
        "rad/s"
    }

    fn add_to(&self, cx: &TaskContext<'_>, builder: Builder) -> Result<Builder, ScenarioError> {
        let earlier = &cx.scenario.tasks[..cx.index];
        if let Some(first) =
            (earlier.iter()).position(|t| t.kind.kind() == TaskKind::VelocityLimits)
        {
            return Err(cx.error(
                "kind",
                Problem::OnlyOne {
                    kind: Self::WORD,
                    first,
                },
            ));
        }
        let n = cx.chain.dof();
        let max = match &self.max {
            Some(max) if max.len() != n => {
                return Err(cx.error(
                    "max",
                    Problem::Length {
                        expected: n,
                        got: max.len(),
                    },
                ))
            }
            Some(max) => max.clone(),
            None => {
                let own = cx.chain.velocity_limits();
                if let Some(joint) = own.iter().position(|m| !m.is_finite()) {
                    return Err(cx.error(
                        "max",
                        Problem::NoVelocityLimit {
                            joint,
                            name: cx.chain.joint_names()[joint].clone(),
                        },
                    ));
                }
                own.to_vec()
            }
        };
        let limits = InputLimits::new(max)
            .and_then(|l| l.scaled(self.scale))
            .map_err(|e| cx.bad("max", e))?;
        Ok(builder.input_limits(limits))
    }
}
