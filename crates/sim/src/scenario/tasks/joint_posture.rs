//! `kind = "joint_posture"`: `h = -gain |q - q_d(t)|^2`, rad^2 (m^2 for prismatic joints), with
//! `target` the configuration `q_d` (one value per joint, a constant or a trajectory).

use super::{check, Builder, FieldResult, Kind};
use crate::build::TaskContext;
use crate::replay::ReplayFrame;
use crate::scenario::schema::TargetSpec;
use crate::scenario::{Problem, ScenarioError, Target};
use robot_kin::KinematicsCache;
use serde::Deserialize;
use serde_json::json;

/// Joint posture `q_d(t)`.
#[derive(Debug, Clone, PartialEq)]
pub struct JointPosture {
    /// Desired configuration, rad.
    pub target: Target,
}

/// The keys of a `joint_posture` task.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Keys {
    /// Desired configuration, rad (or m), one value per joint; constant or a trajectory.
    pub target: Option<TargetSpec>,
}

impl Kind for JointPosture {
    const WORD: &'static str = "joint_posture";
    const HAS_TARGET: bool = true;
    type Keys = Keys;

    fn check(keys: Keys) -> FieldResult<Self> {
        let target = check::required("target", keys.target, Self::WORD)?;
        Ok(Self {
            target: Target::check(&target, None)?,
        })
    }

    fn h_unit(&self) -> &'static str {
        "rad^2"
    }

    fn target(&self) -> Option<&Target> {
        Some(&self.target)
    }

    fn target_mut(&mut self) -> Option<&mut Target> {
        Some(&mut self.target)
    }

    fn add_to(&self, cx: &TaskContext<'_>, builder: Builder) -> Result<Builder, ScenarioError> {
        let gamma = cx.gamma()?;
        let n = cx.chain.dof();
        if self.target.dim() != n {
            return Err(cx.error(
                "target",
                Problem::Length {
                    expected: n,
                    got: self.target.dim(),
                },
            ));
        }
        let barrier = cx.tracking(&self.target)?;
        let output = cbf_core::StateSelection::new((0..n).collect::<Vec<_>>());
        Ok(cx.add(builder, cx.criticality(output, barrier, gamma)))
    }

    /// The arm at the target configuration (`ghost`: its link origins).
    fn replay_frame(&self, frame: &mut ReplayFrame<'_>) {
        let mut qd = vec![0.0; frame.chain.dof()];
        self.target.value_at(frame.t, &mut qd);
        let mut ghost = KinematicsCache::new(frame.chain);
        let flat: Vec<f64> = match frame.chain.forward(&qd, &mut ghost) {
            Ok(()) => (frame.links.iter())
                .flat_map(|f| {
                    let o = ghost.pose(f).expect("a frame").translation.vector;
                    [o.x, o.y, o.z].map(crate::replay::r6)
                })
                .collect(),
            Err(_) => Vec::new(),
        };
        frame.push("ghost", json!(flat));
    }
}
