//! `Controller::step` allocates nothing after setup (counting allocator of test-kit).

use crate::common;

use cbf_core::{
    BoxSet, CbfTask, ClassK, ControllerBuilder, JointLimits, StateSelection, VelocityResolved,
};
use common::{track, track_affine, ConstPriority};
use qp_backends::ActiveSetSolver;

#[test]
fn step_does_not_allocate() {
    assert!(test_kit::allocator_is_counting());
    let fov = CbfTask::safety(
        StateSelection::new([0, 1]),
        BoxSet::new([-2.0, -2.0], [2.0, 2.0], 1.0).unwrap(),
        ClassK::linear(1.0).unwrap(),
    );
    let mut ctl = ControllerBuilder::new(VelocityResolved::new(4))
        .task(
            "limits",
            JointLimits::new([-3.0; 4], [3.0; 4], 1.0, ClassK::linear(5.0).unwrap()).unwrap(),
        )
        .task("fov", fov)
        .task("a", track(&[0, 1, 2], &[1.0, 0.0, 0.5], 1.0, 1.0))
        .task(
            "b",
            track_affine(&[1.0, 0.0, 0.0, 1.0], &[0.0], &[-1.0], 1.0, 1.0),
        )
        .build::<ActiveSetSolver, _>(
            ConstPriority::chain(&[1, 0], 2, 10.0).named(&["a", "b"]),
            Default::default(),
        )
        .unwrap();
    let mut x = [0.1, -0.2, 0.3, 0.0];
    ctl.step(&x, 0.0).unwrap();
    for k in 1..200 {
        let (info, n) = test_kit::allocations_during(|| ctl.step(&x, k as f64 * 1e-3).unwrap());
        assert_eq!(n, 0, "step {k} allocated {n} times");
        assert!(info.is_solved());
        let (reports, n) = test_kit::allocations_during(|| {
            ctl.reports()
                .map(|r| {
                    r.h_min() + r.delta + r.row_value_min() + f64::from(u8::from(r.any_active()))
                })
                .sum::<f64>()
        });
        assert_eq!(n, 0, "reading the diagnostics allocated");
        assert!(reports.is_finite());
        for (xi, ui) in x.iter_mut().zip(ctl.u()) {
            *xi += 1e-3 * ui;
        }
    }
}

#[cfg(feature = "robot")]
#[test]
fn robot_step_does_not_allocate() {
    use cbf_core::robot::{joint_limits, FramePosition, PointFeature, RobotSystem};
    use cbf_core::{FixedTarget, Tracking};
    use robot_kin::{panda, Camera};
    assert!(test_kit::allocator_is_counting());
    let system = RobotSystem::panda();
    let camera = Camera::new(system.chain().tip_frame());
    let gamma = ClassK::linear(1.0).unwrap();
    let position = CbfTask::soft(
        FramePosition::new(system.chain().tip_frame()),
        Tracking::new(1.0, FixedTarget::new([0.4, 0.1, 0.5]).unwrap()).unwrap(),
        gamma.clone(),
    );
    let visual = CbfTask::soft(
        PointFeature::new(camera, [0.35, 0.05, 0.05]).unwrap(),
        Tracking::new(1.0, FixedTarget::new([0.0, 0.0]).unwrap()).unwrap(),
        gamma.clone(),
    );
    let limits = joint_limits(system.chain(), 1.0, ClassK::linear(10.0).unwrap()).unwrap();
    let mut ctl = ControllerBuilder::new(system)
        .task("limits", limits)
        .task("position", position)
        .task("visual", visual)
        .build::<ActiveSetSolver, _>(
            ConstPriority::chain(&[1, 0], 2, 10.0).named(&["position", "visual"]),
            Default::default(),
        )
        .unwrap();
    let mut q = panda::READY;
    ctl.step(&q, 0.0).unwrap();
    for k in 1..200 {
        // A target set between steps (with and without its velocity) allocates nothing either.
        let t = k as f64 * 1e-3;
        let ((), n) = test_kit::allocations_during(|| {
            let position = [0.4, 0.1 + 0.05 * t, 0.5];
            let velocity = [0.0, 0.05, 0.0];
            let velocity = (k % 2 == 0).then_some(&velocity[..]);
            ctl.set_target("position", &position, velocity).unwrap();
        });
        assert_eq!(n, 0, "set_target before step {k} allocated {n} times");
        let (info, n) = test_kit::allocations_during(|| ctl.step(&q, t).unwrap());
        assert_eq!(n, 0, "robot step {k} allocated {n} times");
        assert!(info.is_solved());
        for (qi, ui) in q.iter_mut().zip(ctl.u()) {
            *qi += 1e-3 * ui;
        }
    }
}

/// The tasks of issue 16 on the Panda: a pose task on the flange, an orientation task on link 6
/// with a moving target, a field-of-view keep-set (safety) and the joint limits, with the
/// joint velocity limits as input bounds: no step allocates, nor does setting the pose target
/// or reading the input-limit margin.
#[cfg(feature = "robot")]
#[test]
fn robot_step_with_pose_orientation_field_of_view_and_input_limits_does_not_allocate() {
    use cbf_core::robot::{
        joint_limits, velocity_limits, FieldOfView, FrameOrientation, FramePose, RobotSystem,
    };
    use cbf_core::{Criticality, FixedTarget, FnTarget};
    use robot_kin::{panda, Camera};
    assert!(test_kit::allocator_is_counting());
    let system = RobotSystem::panda();
    let chain = system.chain().clone();
    let gamma = ClassK::linear(1.0).unwrap();
    let pose = FramePose::new(
        chain.tip_frame(),
        1.0,
        10.0,
        1.0,
        FixedTarget::new([0.4, 0.1, 0.5, 3.1, 0.1, 0.0]).unwrap(),
        gamma.clone(),
        Criticality::Soft,
    )
    .unwrap();
    let moving = FnTarget::new(3, |t, p, v| {
        p.copy_from_slice(&[3.0, 0.2 * t.sin(), 0.5]);
        v.copy_from_slice(&[0.0, 0.2 * t.cos(), 0.0]);
    });
    let orientation = FrameOrientation::new(
        chain.link_frame("panda_link6").unwrap(),
        0.5,
        moving,
        gamma.clone(),
        Criticality::Soft,
    )
    .unwrap();
    let fov = FieldOfView::new(
        Camera::new(chain.tip_frame()),
        [0.35, 0.05, 0.05],
        1.2,
        1.0,
        ClassK::linear(5.0).unwrap(),
        Criticality::Safety,
    )
    .unwrap();
    let limits = joint_limits(&chain, 1.0, ClassK::linear(10.0).unwrap()).unwrap();
    let mut ctl = ControllerBuilder::new(system)
        .task("limits", limits)
        .task("fov", fov)
        .task("pose", pose)
        .task("orientation", orientation)
        .input_limits(velocity_limits(&chain, 0.5).unwrap())
        .build::<ActiveSetSolver, _>(
            ConstPriority::chain(&[0, 1], 2, 10.0).named(&["pose", "orientation"]),
            Default::default(),
        )
        .unwrap();
    let mut q = panda::READY;
    ctl.step(&q, 0.0).unwrap();
    for k in 1..200 {
        let t = k as f64 * 1e-3;
        let ((), n) = test_kit::allocations_during(|| {
            let target = [0.4, 0.1 + 0.05 * t, 0.5, 3.1, 0.1, 0.0];
            ctl.set_target("pose", &target, None).unwrap();
        });
        assert_eq!(n, 0, "set_target before step {k} allocated {n} times");
        let (info, n) = test_kit::allocations_during(|| ctl.step(&q, t).unwrap());
        assert_eq!(n, 0, "robot step {k} allocated {n} times");
        assert!(info.is_solved(), "step {k}: {info:?}");
        let (margin, n) = test_kit::allocations_during(|| ctl.input_limit_margin());
        assert_eq!(n, 0);
        assert!(margin.unwrap() >= 0.0);
        for (qi, ui) in q.iter_mut().zip(ctl.u()) {
            *qi += 1e-3 * ui;
        }
    }
}
