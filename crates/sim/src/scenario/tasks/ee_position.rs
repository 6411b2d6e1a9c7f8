//! `kind = "ee_position"`: `h = -gain |p - p_d(t)|^2`, m^2, with `p` the point `offset` (m, in the
//! frame of `link`) on `link` (default the tip) and `target` `p_d` (m, base frame; 3 values, a constant or a trajectory).

use super::{check, Builder, FieldResult, Kind};
use crate::build::{frame_on_link, TaskContext};
use crate::replay::ReplayFrame;
use crate::scenario::schema::TargetSpec;
use crate::scenario::{ScenarioError, Target};
use cbf_core::robot::FramePosition;
use serde::Deserialize;
use serde_json::json;

/// Tip position `p_d(t)` in the base frame.
#[derive(Debug, Clone, PartialEq)]
pub struct EePosition {
    /// Desired position, m.
    pub target: Target,
    /// Controlled point in the frame of `link`, m.
    pub offset: [f64; 3],
    /// The link that carries it (`None`: the tip).
    pub link: Option<String>,
}

/// The keys of an `ee_position` task.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Keys {
    /// Desired position, m, base frame (3 values); constant or a trajectory.
    pub target: Option<TargetSpec>,
    /// The controlled point in the frame of `link`, m (default the frame's origin).
    pub offset: Option<[f64; 3]>,
    /// The link that carries the point (a link of the chain; default the tip).
    pub link: Option<String>,
}

impl Kind for EePosition {
    const WORD: &'static str = "ee_position";
    const HAS_TARGET: bool = true;
    type Keys = Keys;

    fn check(keys: Keys) -> FieldResult<Self> {
        let offset = keys.offset.unwrap_or([0.0; 3]);
        check::finite_all("offset", &offset)?;
        let target = check::required("target", keys.target, Self::WORD)?;
        Ok(Self {
            target: Target::check(&target, Some(3))?,
            offset,
            link: keys.link,
        })
    }

    fn h_unit(&self) -> &'static str {
        "m^2"
    }

    fn target(&self) -> Option<&Target> {
        Some(&self.target)
    }

    fn target_mut(&mut self) -> Option<&mut Target> {
        Some(&mut self.target)
    }

    fn add_to(&self, cx: &TaskContext<'_>, builder: Builder) -> Result<Builder, ScenarioError> {
        let gamma = cx.gamma()?;
        let frame = cx.frame_on(self.link.as_deref(), &self.offset)?;
        let barrier = cx.tracking(&self.target)?;
        Ok(cx.add(
            builder,
            cx.criticality(FramePosition::new(frame), barrier, gamma),
        ))
    }

    /// The target (`target`) and the controlled point (`point`).
    fn replay_frame(&self, frame: &mut ReplayFrame<'_>) {
        let mut p = [0.0; 3];
        self.target.value_at(frame.t, &mut p);
        frame.push("target", json!(p.map(crate::replay::r6)));
        if let Ok(point) = frame_on_link(frame.chain, self.link.as_deref(), &self.offset) {
            let at = frame.pose(&point);
            frame.push("point", crate::replay::point(&at.translation.vector));
        }
    }
}
