//! The robot adapter on the Panda: output Jacobians against finite differences, the paper's task
//! set (joint limits, end-effector position, image point) under a `Schedule` in closed loop, and a
//! point behind the camera as a typed step-time error.
#![cfg(feature = "robot")]

use cbf_core::robot::{joint_limits, FramePosition, PointFeature, RobotSystem};
use cbf_core::{
    BoxSet, CbfTask, ClassK, ConfigError, ControlAffine, Controller, ControllerBuilder, EvalError,
    FixedTarget, Output, StepError, Tracking,
};
use nalgebra::{IsometryMatrix3, Translation3};
use priority::{
    Event, InsertionForm, Profile, Schedule, ScheduleSpec, Slot, TaskSet, TransitionMethod,
};
use qp_backends::ActiveSetSolver;
use robot_kin::{panda, Camera};
use test_kit::central_jacobian;

/// A camera on the flange, 5 cm along its z axis (the optical axis), looking where the flange does.
fn camera(system: &RobotSystem) -> Camera {
    let offset = IsometryMatrix3::from_parts(Translation3::new(0.0, 0.0, 0.05), Default::default());
    Camera::new(system.chain().frame(panda::FLANGE_LINK, offset).unwrap())
}

/// A world point below the flange at the ready pose (in front of the downward-looking camera), m.
const POINT: [f64; 3] = [0.35, 0.05, 0.05];

/// `J` of an output against central differences of `sigma` in q (step 1e-6, tolerance 1e-6).
fn check_output(mut system: RobotSystem, mut output: impl Output<RobotSystem>, what: &str) {
    output.setup(&system).unwrap();
    let (m, n) = (output.dim(), 7);
    let mut q = panda::READY;
    q[0] += 0.1;
    q[3] += 0.2;
    let (mut sigma, mut jac) = (vec![0.0; m], vec![0.0; m * n]);
    system.prepare(&q).unwrap();
    output.evaluate(&system, &q, &mut sigma, &mut jac).unwrap();
    let fd = central_jacobian(
        |qs, out| {
            system.prepare(qs).unwrap();
            output
                .evaluate(&system, qs, out, &mut vec![0.0; m * n])
                .unwrap();
        },
        &q,
        m,
        1e-6,
    );
    for (i, (a, b)) in jac.iter().zip(&fd).enumerate() {
        assert!(
            (a - b).abs() <= 1e-6 * (1.0 + b.abs()),
            "{what}: J[{i}] = {a}, finite difference {b}"
        );
    }
}

#[test]
fn robot_outputs_match_finite_differences() {
    let system = RobotSystem::panda();
    let position = FramePosition::new(system.chain().tip_frame());
    check_output(system.clone(), position, "flange position");
    let feature = PointFeature::new(camera(&system), POINT).unwrap();
    check_output(system, feature, "image point");
}

/// The paper's experiment in short: T_v at t = 0, T_p inserted at 1 s, swap at 2 s (tau 0.5 s).
fn paper_controller() -> Controller<RobotSystem, ActiveSetSolver, Schedule> {
    let system = RobotSystem::panda();
    let limits = joint_limits(system.chain(), 1.0, ClassK::linear(10.0).unwrap()).unwrap();
    let position = CbfTask::soft(
        FramePosition::new(system.chain().tip_frame()),
        Tracking::new(1.0, FixedTarget::new([0.45, 0.2, 0.45]).unwrap()).unwrap(),
        ClassK::linear(2.0).unwrap(),
    );
    let visual = CbfTask::soft(
        PointFeature::new(camera(&system), POINT).unwrap(),
        Tracking::new(1.0, FixedTarget::new([0.0, 0.0]).unwrap()).unwrap(),
        ClassK::linear(2.0).unwrap(),
    );
    let fov = CbfTask::safety(
        PointFeature::new(camera(&system), POINT).unwrap(),
        BoxSet::new([-1.0, -1.0], [1.0, 1.0], 1.0).unwrap(),
        ClassK::linear(5.0).unwrap(),
    );
    let spec = ScheduleSpec {
        tasks: TaskSet::new(["position", "visual"]).unwrap(),
        initial: vec![vec!["visual".to_owned()]],
        events: vec![
            Event::insert(1.0, 0.5, Profile::Smoothstep, "position", Slot::Bottom),
            Event::swap(2.0, 0.5, Profile::Smoothstep, "position", "visual"),
        ],
        kappa: 10.0,
        method: TransitionMethod::Rotate,
        insertion_form: InsertionForm::Inert,
    };
    ControllerBuilder::new(system)
        .task("limits", limits)
        .task("fov", fov)
        .task("position", position)
        .task("visual", visual)
        .slack_weight(10.0)
        .build::<ActiveSetSolver, _>(Schedule::new(&spec).unwrap(), Default::default())
        .unwrap()
}

#[test]
fn paper_task_set_runs_in_closed_loop() {
    let mut ctl = paper_controller();
    let mut q = panda::READY;
    let dt = 1e-3;
    let mut visual_h = Vec::new();
    for k in 0..3000 {
        let info = ctl.step(&q, k as f64 * dt).unwrap();
        assert!(info.is_solved(), "step {k}: {info:?}");
        let limits = ctl.report(0).unwrap();
        assert!(limits.h_min() > 0.0, "joint limits left at step {k}");
        assert!(limits.row_values().all(|v| v >= -1e-8));
        assert!(
            ctl.report(1).unwrap().h_min() > 0.0,
            "the point left the field of view"
        );
        visual_h.push(ctl.report(3).unwrap().h[0]);
        for (qi, ui) in q.iter_mut().zip(ctl.u()) {
            *qi += dt * ui;
        }
    }
    // The visual task converges while it is on (h -> 0 from below; relaxed by its slack, so
    // slower than exp(-2 t)): at least halved in its first second.
    assert!(
        visual_h[999] > 0.5 * visual_h[0],
        "{} vs {}",
        visual_h[999],
        visual_h[0]
    );
}

#[test]
fn a_frame_of_another_chain_is_refused_at_configuration() {
    let other = RobotSystem::panda();
    let position = CbfTask::soft(
        FramePosition::new(other.chain().tip_frame()),
        Tracking::new(1.0, FixedTarget::new([0.4, 0.0, 0.4]).unwrap()).unwrap(),
        ClassK::linear(1.0).unwrap(),
    );
    let prio = alone("position");
    let r = ControllerBuilder::new(RobotSystem::panda())
        .task("position", position)
        .build::<ActiveSetSolver, _>(prio, Default::default());
    assert!(
        matches!(r, Err(ConfigError::Task { ref source, .. }) if matches!(**source, ConfigError::ForeignChain { what: "frame" })),
        "{:?}",
        r.err()
    );
}

#[test]
fn point_behind_the_camera_is_a_typed_step_error() {
    let system = RobotSystem::panda();
    // A point above the flange: behind the downward-looking camera.
    let visual = CbfTask::soft(
        PointFeature::new(camera(&system), [0.3, 0.0, 1.5]).unwrap(),
        Tracking::new(1.0, FixedTarget::new([0.0, 0.0]).unwrap()).unwrap(),
        ClassK::linear(1.0).unwrap(),
    );
    let prio = alone("visual");
    let mut ctl = ControllerBuilder::new(system)
        .task("visual", visual)
        .build::<ActiveSetSolver, _>(prio, Default::default())
        .unwrap();
    let err = ctl.step(&panda::READY, 0.0).unwrap_err();
    assert!(
        matches!(err, StepError::Task { ref task, source: EvalError::Kinematics(robot_kin::KinError::PointNotInFront { .. }) } if task == "visual"),
        "{err:?}"
    );
    assert!(ctl.u().iter().all(|v| v.is_finite()));
}

/// One soft task `name`, alone in the stack.
fn alone(name: &str) -> priority::FixedPriority {
    let tasks = priority::TaskSet::new([name]).unwrap();
    priority::FixedPriority::new(tasks, &[[name]], 10.0, InsertionForm::Inert).unwrap()
}
