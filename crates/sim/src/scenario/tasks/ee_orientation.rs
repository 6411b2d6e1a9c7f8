//! `kind = "ee_orientation"`: `h = -gain theta^2`, rad^2, with `theta` in `[0, pi]` the angle of
//! `R_d^T R`, `R` the orientation of `link` (default the tip) and `target` `R_d` as roll, pitch,
//! yaw (rad, `R_d = Rz(yaw) Ry(pitch) Rx(roll)`, base frame; 3 values, a constant or a
//! trajectory, whose rates give the target's angular velocity). `cbf_core::robot::FrameOrientation`.

use super::{check, Builder, FieldResult, Kind};
use crate::build::{frame_on_link, TaskContext};
use crate::replay::{pose_values, ReplayFrame};
use crate::scenario::schema::TargetSpec;
use crate::scenario::{ScenarioError, Target};
use cbf_core::robot::FrameOrientation;
use serde::Deserialize;
use serde_json::json;

/// The orientation of a link driven to `R_d(t)`.
#[derive(Debug, Clone, PartialEq)]
pub struct EeOrientation {
    /// Desired roll, pitch, yaw, rad, base frame.
    pub target: Target,
    /// The link (`None`: the tip).
    pub link: Option<String>,
}

/// The keys of an `ee_orientation` task.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Keys {
    /// Desired orientation as `[roll, pitch, yaw]`, rad, base frame; constant or a trajectory.
    pub target: Option<TargetSpec>,
    /// The link whose orientation is controlled (a link of the chain; default the tip).
    pub link: Option<String>,
}

impl Kind for EeOrientation {
    const WORD: &'static str = "ee_orientation";
    const HAS_TARGET: bool = true;
    type Keys = Keys;

    fn check(keys: Keys) -> FieldResult<Self> {
        let target = check::required("target", keys.target, Self::WORD)?;
        Ok(Self {
            target: Target::check(&target, Some(3))?,
            link: keys.link,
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
        let frame = cx.frame_on(self.link.as_deref(), &[0.0; 3])?;
        let target = cx.target(&self.target)?;
        let task = FrameOrientation::new(frame, cx.task.gain, target, gamma, cx.criticality_word())
            .map_err(|e| cx.bad("target", e))?;
        Ok(cx.add(builder, task))
    }

    /// The link's pose (`frame`: origin and axes).
    fn replay_frame(&self, frame: &mut ReplayFrame<'_>) {
        if let Ok(link) = frame_on_link(frame.chain, self.link.as_deref(), &[0.0; 3]) {
            let pose = frame.pose(&link);
            frame.push("frame", json!(pose_values(&pose)));
        }
    }
}
