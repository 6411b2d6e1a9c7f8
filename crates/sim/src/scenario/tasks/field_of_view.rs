//! `kind = "field_of_view"`: `h = gain (cos(angle(z_c, P - c)) - cos(half_angle))`,
//! dimensionless: the world `point` `P` (m, base frame) stays inside the cone of `half_angle`
//! (rad, in `(0, pi)`) around the optical axis `z_c` of a camera on the tip (`camera = { xyz,
//! rpy }` in the tip frame, m and rad, as `visual_point`'s); safety-critical by default, so the
//! point never leaves the view. `cbf_core::robot::FieldOfView`.

use super::{check, Builder, FieldResult, Kind};
use crate::build::{camera_on_tip, TaskContext};
use crate::replay::{pose_values, ReplayFrame};
use crate::scenario::schema::CameraSpec;
use crate::scenario::{Problem, ScenarioError};
use serde::Deserialize;
use serde_json::json;

/// A world point kept inside a camera's cone of view.
#[derive(Debug, Clone, PartialEq)]
pub struct FieldOfView {
    /// Camera origin in the tip frame, m.
    pub camera_xyz: [f64; 3],
    /// Camera orientation in the tip frame, roll-pitch-yaw, rad.
    pub camera_rpy: [f64; 3],
    /// The point, m, base frame.
    pub point: [f64; 3],
    /// Half-angle of the cone, rad, in `(0, pi)`.
    pub half_angle: f64,
}

/// The keys of a `field_of_view` task.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Keys {
    /// Camera pose in the tip frame.
    pub camera: Option<CameraSpec>,
    /// The world point, m, base frame.
    pub point: Option<[f64; 3]>,
    /// Half-angle of the cone around the optical axis, rad, in `(0, pi)`.
    pub half_angle: Option<f64>,
}

impl Kind for FieldOfView {
    const WORD: &'static str = "field_of_view";
    const DEFAULT_SAFETY: bool = true;
    type Keys = Keys;

    fn check(keys: Keys) -> FieldResult<Self> {
        let camera = check::required("camera", keys.camera, Self::WORD)?;
        let point = check::required("point", keys.point, Self::WORD)?;
        let half_angle = check::required("half_angle", keys.half_angle, Self::WORD)?;
        check::finite_all("camera.xyz", &camera.xyz)?;
        check::finite_all("camera.rpy", &camera.rpy)?;
        check::finite_all("point", &point)?;
        if !(half_angle > 0.0 && half_angle < std::f64::consts::PI) {
            return Err((
                "half_angle".into(),
                Problem::OutOfRange {
                    value: half_angle,
                    range: "(0, pi)",
                },
            ));
        }
        Ok(Self {
            camera_xyz: camera.xyz,
            camera_rpy: camera.rpy,
            point,
            half_angle,
        })
    }

    fn h_unit(&self) -> &'static str {
        "1"
    }

    fn add_to(&self, cx: &TaskContext<'_>, builder: Builder) -> Result<Builder, ScenarioError> {
        let gamma = cx.gamma()?;
        let camera = camera_on_tip(cx.chain, &self.camera_xyz, &self.camera_rpy);
        let task = cbf_core::robot::FieldOfView::new(
            camera,
            self.point,
            self.half_angle,
            cx.task.gain,
            gamma,
            cx.criticality_word(),
        )
        .map_err(|e| cx.bad("half_angle", e))?;
        Ok(cx.add(builder, task))
    }

    /// The camera's pose (`camera`).
    fn replay_frame(&self, frame: &mut ReplayFrame<'_>) {
        let camera = camera_on_tip(frame.chain, &self.camera_xyz, &self.camera_rpy);
        let pose = frame.pose(camera.frame());
        frame.push("camera", json!(pose_values(&pose)));
    }

    /// The world point (`world`) and the half-angle (`half_angle`, rad).
    fn replay_info(&self, info: &mut serde_json::Map<String, serde_json::Value>, _: f64) {
        info.insert("world".into(), json!(self.point));
        info.insert("half_angle".into(), json!(self.half_angle));
    }
}
