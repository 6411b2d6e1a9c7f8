//! `kind = "visual_point"`: `h = -gain |s - s_d(t)|^2`, normalised image units squared, with `s`
//! the image of the world `point` (m, base frame) in a camera on the tip (`camera = { xyz, rpy }`,
//! m and rad in the tip frame, looking along its z axis) and `target` `s_d` (2 values, a
//! constant or a trajectory). At `q0` the point must be in front of the camera.

use super::{check, Builder, FieldResult, Kind};
use crate::build::{camera_on_tip, TaskContext};
use crate::replay::{pose_values, r6, ReplayFrame};
use crate::scenario::schema::{CameraSpec, TargetSpec};
use crate::scenario::{Problem, ScenarioError, Target};
use cbf_core::robot::PointFeature;
use nalgebra::Point3;
use serde::Deserialize;
use serde_json::{json, Value};

/// A world point seen by a camera on the tip, driven to an image point.
#[derive(Debug, Clone, PartialEq)]
pub struct VisualPoint {
    /// Camera origin in the tip frame, m.
    pub camera_xyz: [f64; 3],
    /// Camera orientation in the tip frame, roll-pitch-yaw, rad.
    pub camera_rpy: [f64; 3],
    /// The observed point, m, base frame.
    pub point: [f64; 3],
    /// Desired normalised image coordinates.
    pub target: Target,
}

/// The keys of a `visual_point` task.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Keys {
    /// Desired normalised image point (2 values); constant or a trajectory.
    pub target: Option<TargetSpec>,
    /// Camera pose in the tip frame.
    pub camera: Option<CameraSpec>,
    /// Observed world point, m, base frame.
    pub point: Option<[f64; 3]>,
}

impl Kind for VisualPoint {
    const WORD: &'static str = "visual_point";
    const HAS_TARGET: bool = true;
    type Keys = Keys;

    fn check(keys: Keys) -> FieldResult<Self> {
        let target = check::required("target", keys.target, Self::WORD)?;
        let camera = check::required("camera", keys.camera, Self::WORD)?;
        let point = check::required("point", keys.point, Self::WORD)?;
        check::finite_all("camera.xyz", &camera.xyz)?;
        check::finite_all("camera.rpy", &camera.rpy)?;
        check::finite_all("point", &point)?;
        Ok(Self {
            camera_xyz: camera.xyz,
            camera_rpy: camera.rpy,
            point,
            target: Target::check(&target, Some(2))?,
        })
    }

    fn h_unit(&self) -> &'static str {
        "image units^2"
    }

    fn target(&self) -> Option<&Target> {
        Some(&self.target)
    }

    fn target_mut(&mut self) -> Option<&mut Target> {
        Some(&mut self.target)
    }

    fn add_to(&self, cx: &TaskContext<'_>, builder: Builder) -> Result<Builder, ScenarioError> {
        let gamma = cx.gamma()?;
        let camera = camera_on_tip(cx.chain, &self.camera_xyz, &self.camera_rpy);
        if let Some(cache) = cx.checked {
            let world = Point3::new(self.point[0], self.point[1], self.point[2]);
            camera.project(cache, &world).map_err(|e| match e {
                robot_kin::KinError::PointNotInFront { depth } => {
                    cx.error("point", Problem::BehindCamera { depth })
                }
                other => cx.error("point", Problem::Kinematics(other)),
            })?;
        }
        let barrier = cx.tracking(&self.target)?;
        let feature = PointFeature::new(camera, self.point).map_err(|e| cx.bad("point", e))?;
        Ok(cx.add(builder, cx.criticality(feature, barrier, gamma)))
    }

    /// The camera's pose (`camera`), the image point (`s`, null behind the camera) and its
    /// target (`s_target`); the image's half-width grows to show both.
    fn replay_frame(&self, frame: &mut ReplayFrame<'_>) {
        let camera = camera_on_tip(frame.chain, &self.camera_xyz, &self.camera_rpy);
        let pose = frame.pose(camera.frame());
        frame.push("camera", json!(pose_values(&pose)));
        let world = Point3::new(self.point[0], self.point[1], self.point[2]);
        let s = match camera.project(frame.cache, &world) {
            Ok(p) => {
                *frame.extent = frame.extent.max(1.2 * p.normalized.amax());
                json!([r6(p.normalized.x), r6(p.normalized.y)])
            }
            Err(_) => Value::Null, // behind the camera
        };
        frame.push("s", s);
        let mut sd = [0.0; 2];
        self.target.value_at(frame.t, &mut sd);
        *frame.extent = frame.extent.max(1.2 * sd[0].abs().max(sd[1].abs()));
        frame.push("s_target", json!(sd.map(r6)));
    }

    /// The world point (`world`) and the image's half-width (`extent`).
    fn replay_info(&self, info: &mut serde_json::Map<String, Value>, extent: f64) {
        info.insert("world".into(), json!(self.point));
        info.insert("extent".into(), json!(extent));
    }
}
