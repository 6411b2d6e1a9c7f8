//! `kind = "ee_pose"`: `h = -gain (w_p |p - p_d|^2 + w_R theta^2)`, dimensionless (pink's
//! FrameTask as one barrier with one slack), with `p`, `R` the origin and orientation of `link`
//! (default the tip), `target = { xyz = [...], rpy = [...] }` the desired position (m) and
//! roll, pitch, yaw (rad, `R_d = Rz(yaw) Ry(pitch) Rx(roll)`), both in the base frame and each a
//! constant or a trajectory, `position_weight` `w_p` (1/m^2, default 1) and
//! `orientation_weight` `w_R` (1/rad^2, default 1). `cbf_core::robot::FramePose`. The sweeps
//! perturb the position (`target_spread` in m).

use super::{check, Builder, FieldResult, Kind};
use crate::build::{frame_on_link, TaskContext, TaskTarget};
use crate::replay::{pose_values, r6, ReplayFrame};
use crate::scenario::schema::TargetSpec;
use crate::scenario::{ScenarioError, Target};
use cbf_core::robot::FramePose;
use serde::Deserialize;
use serde_json::json;

/// The pose of a link driven to `(p_d(t), R_d(t))`.
#[derive(Debug, Clone, PartialEq)]
pub struct EePose {
    /// Desired position, m, base frame.
    pub xyz: Target,
    /// Desired roll, pitch, yaw, rad, base frame.
    pub rpy: Target,
    /// `w_p > 0`, 1/m^2.
    pub position_weight: f64,
    /// `w_R > 0`, 1/rad^2.
    pub orientation_weight: f64,
    /// The link (`None`: the tip).
    pub link: Option<String>,
}

/// `target = { xyz = [...], rpy = [...] }`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PoseTargetSpec {
    /// Desired position, m, base frame (3 values); constant or a trajectory.
    pub xyz: TargetSpec,
    /// Desired roll, pitch, yaw, rad, base frame (3 values); constant or a trajectory.
    pub rpy: TargetSpec,
}

/// The keys of an `ee_pose` task.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Keys {
    /// The desired pose.
    pub target: Option<PoseTargetSpec>,
    /// `w_p > 0`, 1/m^2 (default 1).
    pub position_weight: Option<f64>,
    /// `w_R > 0`, 1/rad^2 (default 1).
    pub orientation_weight: Option<f64>,
    /// The link whose pose is controlled (a link of the chain; default the tip).
    pub link: Option<String>,
}

impl Kind for EePose {
    const WORD: &'static str = "ee_pose";
    const HAS_TARGET: bool = true;
    type Keys = Keys;

    fn check(keys: Keys) -> FieldResult<Self> {
        let target = check::required("target", keys.target, Self::WORD)?;
        let prefixed = |(f, p): (String, crate::scenario::Problem), key: &str| {
            (f.replacen("target", &format!("target.{key}"), 1), p)
        };
        let xyz = Target::check(&target.xyz, Some(3)).map_err(|e| prefixed(e, "xyz"))?;
        let rpy = Target::check(&target.rpy, Some(3)).map_err(|e| prefixed(e, "rpy"))?;
        let weight = |key: &str, w: Option<f64>| {
            check::positive(w.unwrap_or(1.0)).map_err(|p| (key.to_owned(), p))
        };
        Ok(Self {
            xyz,
            rpy,
            position_weight: weight("position_weight", keys.position_weight)?,
            orientation_weight: weight("orientation_weight", keys.orientation_weight)?,
            link: keys.link,
        })
    }

    fn h_unit(&self) -> &'static str {
        "1"
    }

    fn target(&self) -> Option<&Target> {
        Some(&self.xyz)
    }

    fn target_mut(&mut self) -> Option<&mut Target> {
        Some(&mut self.xyz)
    }

    fn add_to(&self, cx: &TaskContext<'_>, builder: Builder) -> Result<Builder, ScenarioError> {
        let gamma = cx.gamma()?;
        let frame = cx.frame_on(self.link.as_deref(), &[0.0; 3])?;
        let target = match (&self.xyz, &self.rpy) {
            (Target::Constant(p), Target::Constant(r)) => {
                cx.target(&Target::Constant([&p[..], &r[..]].concat()))?
            }
            (p, r) => TaskTarget::Pose(Box::new((p.clone(), r.clone()))),
        };
        let task = FramePose::new(
            frame,
            cx.task.gain,
            self.position_weight,
            self.orientation_weight,
            target,
            gamma,
            cx.criticality_word(),
        )
        .map_err(|e| cx.bad("target", e))?;
        Ok(cx.add(builder, task))
    }

    /// The target position (`target`) and the link's pose (`frame`: origin and axes).
    fn replay_frame(&self, frame: &mut ReplayFrame<'_>) {
        let mut p = [0.0; 3];
        self.xyz.value_at(frame.t, &mut p);
        frame.push("target", json!(p.map(r6)));
        if let Ok(link) = frame_on_link(frame.chain, self.link.as_deref(), &[0.0; 3]) {
            let pose = frame.pose(&link);
            frame.push("frame", json!(pose_values(&pose)));
        }
    }
}
