//! `kind = "keep_set"`: `h = gain (radius^2 - |p - center|^2)`, m^2: the point `offset` (m, in the
//! frame of `link`, default the tip) stays inside the ball of `center` (m, base frame) and `radius` (m);
//! safety-critical by default.

use super::{check, Builder, FieldResult, Kind};
use crate::build::{frame_on_link, TaskContext};
use crate::replay::ReplayFrame;
use crate::scenario::ScenarioError;
use cbf_core::robot::FramePosition;
use serde::Deserialize;
use serde_json::json;

/// Keep the controlled point inside a ball.
#[derive(Debug, Clone, PartialEq)]
pub struct KeepSet {
    /// Centre, m, base frame.
    pub center: [f64; 3],
    /// Radius, m.
    pub radius: f64,
    /// Controlled point in the frame of `link`, m.
    pub offset: [f64; 3],
    /// The link that carries it (`None`: the tip).
    pub link: Option<String>,
}

/// The keys of a `keep_set` task.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Keys {
    /// Centre of the ball, m, base frame.
    pub center: Option<[f64; 3]>,
    /// Radius of the ball, m, `> 0`.
    pub radius: Option<f64>,
    /// The controlled point in the frame of `link`, m (default the frame's origin).
    pub offset: Option<[f64; 3]>,
    /// The link that carries the point (a link of the chain; default the tip).
    pub link: Option<String>,
}

impl Kind for KeepSet {
    const WORD: &'static str = "keep_set";
    const DEFAULT_SAFETY: bool = true;
    type Keys = Keys;

    fn check(keys: Keys) -> FieldResult<Self> {
        let offset = keys.offset.unwrap_or([0.0; 3]);
        check::finite_all("offset", &offset)?;
        let center = check::required("center", keys.center, Self::WORD)?;
        let radius = check::required("radius", keys.radius, Self::WORD)?;
        check::finite_all("center", &center)?;
        let radius = check::positive(radius).map_err(|p| ("radius".to_owned(), p))?;
        Ok(Self {
            center,
            radius,
            offset,
            link: keys.link,
        })
    }

    fn h_unit(&self) -> &'static str {
        "m^2"
    }

    fn add_to(&self, cx: &TaskContext<'_>, builder: Builder) -> Result<Builder, ScenarioError> {
        let gamma = cx.gamma()?;
        let frame = cx.frame_on(self.link.as_deref(), &self.offset)?;
        let barrier = cbf_core::BallSet::new(self.center.to_vec(), self.radius, cx.task.gain)
            .map_err(|e| cx.bad("radius", e))?;
        Ok(cx.add(
            builder,
            cx.criticality(FramePosition::new(frame), barrier, gamma),
        ))
    }

    /// The controlled point (`point`).
    fn replay_frame(&self, frame: &mut ReplayFrame<'_>) {
        if let Ok(point) = frame_on_link(frame.chain, self.link.as_deref(), &self.offset) {
            let at = frame.pose(&point);
            frame.push("point", crate::replay::point(&at.translation.vector));
        }
    }

    /// The ball (`center`, `radius`).
    fn replay_info(&self, info: &mut serde_json::Map<String, serde_json::Value>, _: f64) {
        info.insert("center".into(), json!(self.center));
        info.insert("radius".into(), json!(self.radius));
    }
}
