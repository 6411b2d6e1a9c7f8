//! `kind = "joint_limits"`: `h_i = gain (q_i_max - q_i)(q_i - q_i_min)`, one row per joint of
//! the chain (its URDF or built-in limits), rad^2; always safety-critical. No keys of its own.

use super::{Builder, FieldResult, Kind};
use crate::build::TaskContext;
use crate::scenario::ScenarioError;
use serde::Deserialize;

/// The joint limits of the chain.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct JointLimits;

/// No keys.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Keys {}

impl Kind for JointLimits {
    const WORD: &'static str = "joint_limits";
    const DEFAULT_SAFETY: bool = true;
    const ALWAYS_SAFETY: Option<&'static str> = Some("joint_limits (always safety-critical)");
    type Keys = Keys;

    fn check(_: Keys) -> FieldResult<Self> {
        Ok(JointLimits)
    }

    fn h_unit(&self) -> &'static str {
        "rad^2"
    }

    fn add_to(&self, cx: &TaskContext<'_>, builder: Builder) -> Result<Builder, ScenarioError> {
        let gamma = cx.gamma()?;
        let limits = cbf_core::robot::joint_limits(cx.chain, cx.task.gain, gamma)
            .map_err(|e| cx.bad("gain", e))?;
        Ok(cx.add(builder, limits))
    }
}
