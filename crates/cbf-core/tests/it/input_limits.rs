//! Input limits (docs/method.md#input-limits): hard bounds `|u_i| <= max_i` merged with the
//! joint-limit bounds. A task that wants more speed gets exactly the limit on both backends
//! (active-set to 1e-12, Clarabel to 1e-6, the two agreeing to 1e-5), every QP solved; a
//! configuration outside its joint limits is clipped, without fallback; the strict hierarchy
//! respects the same bounds; bad limits are typed errors; the margin is `min_i (max_i - |u_i|)`.

use crate::common::{track, ConstPriority};
use cbf_core::{
    ConfigError, Controller, ControllerBuilder, HqpController, InputLimits, StepOutcome,
    VelocityResolved,
};
use qp_backends::{ActiveSetSolver, ClarabelSolver, QpSolver};

/// Tracking of `x -> (10, -10, 0.1)`: `h = -|x - x_d|^2 = -200.01` at 0, which the row asks to
/// rise at `-gamma(h) = 200` per second: `u ~ (5, -5, 0.05)` rad/s without limits.
fn far_tracking<Q: QpSolver>(
    limits: Option<InputLimits>,
) -> Controller<VelocityResolved, Q, ConstPriority> {
    let mut builder = ControllerBuilder::new(VelocityResolved::new(3))
        .task("track", track(&[0, 1, 2], &[10.0, -10.0, 0.1], 1.0, 1.0))
        .slack_weight(1000.0);
    if let Some(limits) = limits {
        builder = builder.input_limits(limits);
    }
    builder
        .build::<Q, _>(ConstPriority::none(1).named(&["track"]), Default::default())
        .unwrap()
}

#[test]
fn a_task_that_wants_more_speed_gets_exactly_the_limit_on_both_backends() {
    let x = [0.0; 3];
    let mut free = far_tracking::<ActiveSetSolver>(None);
    assert!(free.step(&x, 0.0).unwrap().is_solved());
    assert!(free.u()[0] > 4.0 && free.u()[1] < -4.0, "{:?}", free.u());
    assert_eq!(free.input_limit_margin(), None);
    assert!(free.input_limits().is_none());

    let limits = InputLimits::new([1.0, 2.0, 0.5]).unwrap();
    let mut active = far_tracking::<ActiveSetSolver>(Some(limits.clone()));
    let mut clarabel = far_tracking::<ClarabelSolver>(Some(limits.clone()));
    assert!(active.step(&x, 0.0).unwrap().is_solved());
    assert!(clarabel.step(&x, 0.0).unwrap().is_solved());
    let (a, c) = (active.u(), clarabel.u());
    assert!(
        (a[0] - 1.0).abs() < 1e-12 && (a[1] + 2.0).abs() < 1e-12,
        "{a:?}"
    );
    assert!(
        (c[0] - 1.0).abs() < 1e-6 && (c[1] + 2.0).abs() < 1e-6,
        "{c:?}"
    );
    assert!(a[2].abs() < 0.5, "{a:?}");
    for (a, c) in a.iter().zip(c) {
        assert!((a - c).abs() < 1e-6, "active-set {a} vs Clarabel {c}");
    }
    // The margin: min_i (max_i - |u_i|), 0 at the saturated joints.
    let expected = limits.margin(active.u());
    let by_hand = (0..3)
        .map(|i| limits.max()[i] - active.u()[i].abs())
        .fold(f64::INFINITY, f64::min);
    assert_eq!(active.input_limit_margin(), Some(expected));
    assert_eq!(expected, by_hand);
    assert!(expected.abs() < 1e-12, "{expected}");
    assert_eq!(active.input_limits(), Some(&limits));

    // The strict hierarchy on the same tasks and bounds: the same saturation.
    let mut hqp = HqpController::new(
        far_tracking::<ActiveSetSolver>(Some(limits)),
        Default::default(),
    )
    .unwrap();
    hqp.set_levels(&[vec!["track"]]).unwrap();
    assert!(hqp.step(&x, 0.0).unwrap().is_solved());
    let h = hqp.u();
    assert!(
        (h[0] - 1.0).abs() < 1e-12 && (h[1] + 2.0).abs() < 1e-12,
        "{h:?}"
    );
    assert!(h[2].abs() <= 0.5);
}

#[cfg(feature = "robot")]
mod panda {
    use super::*;
    use cbf_core::robot::{
        joint_limits, velocity_limits, FrameOrientation, FramePose, RobotSystem,
    };
    use cbf_core::{ClassK, Criticality, FixedTarget, StateSelection, Tracking};
    use test_kit::SplitMix64;

    /// Joint limits (safety, `alpha = 50` 1/s), a pose task to a far pose and a posture task.
    fn arm<Q: QpSolver>(
        limits: Option<InputLimits>,
        pose_target: [f64; 6],
    ) -> Controller<RobotSystem, Q, ConstPriority> {
        let system = RobotSystem::panda();
        let joint = joint_limits(system.chain(), 1.0, ClassK::linear(50.0).unwrap()).unwrap();
        let pose = FramePose::new(
            system.chain().tip_frame(),
            1.0,
            10.0,
            1.0,
            FixedTarget::new(pose_target).unwrap(),
            ClassK::linear(20.0).unwrap(),
            Criticality::Soft,
        )
        .unwrap();
        let posture = cbf_core::CbfTask::soft(
            StateSelection::new([0, 1, 2, 3, 4, 5, 6]),
            Tracking::new(1.0, FixedTarget::new(robot_kin::panda::READY).unwrap()).unwrap(),
            ClassK::linear(5.0).unwrap(),
        );
        let mut builder = ControllerBuilder::new(system)
            .task("joint_limits", joint)
            .task("pose", pose)
            .task("posture", posture)
            .slack_weight(100.0);
        if let Some(limits) = limits {
            builder = builder.input_limits(limits);
        }
        builder
            .build::<Q, _>(
                ConstPriority::chain(&[0, 1], 2, 10.0).named(&["pose", "posture"]),
                Default::default(),
            )
            .unwrap()
    }

    fn within(u: &[f64], limits: &InputLimits, tol: f64) -> bool {
        u.iter().zip(limits.max()).all(|(u, m)| u.abs() <= m + tol)
    }

    /// 300 steps at 1 kHz toward a far pose with half the Panda's velocity limits: every QP
    /// solved on both backends (each fed the active-set loop's state), the commands agree to
    /// 1e-5 (Clarabel's default tolerances on a QP whose cost is about 1e3), they stay within
    /// the limits (exactly: the command is clamped), and joints do saturate.
    #[test]
    fn panda_pose_loop_saturates_at_the_limits_on_both_backends() {
        let chain = RobotSystem::panda().chain().clone();
        let limits = velocity_limits(&chain, 0.5).unwrap();
        assert_eq!(limits.max()[0], 0.5 * 2.175);
        assert_eq!(limits.max()[6], 0.5 * 2.61);
        let target = [0.2, -0.5, 0.3, 3.0, 0.3, -1.0];
        let mut active = arm::<ActiveSetSolver>(Some(limits.clone()), target);
        let mut clarabel = arm::<ClarabelSolver>(Some(limits.clone()), target);
        let mut free = arm::<ActiveSetSolver>(None, target);
        assert!(free
            .step(&robot_kin::panda::READY, 0.0)
            .unwrap()
            .is_solved());
        assert!(
            !within(free.u(), &limits, 0.0),
            "the task must want more: {:?}",
            free.u()
        );
        let mut q = robot_kin::panda::READY;
        let mut saturated_steps = 0;
        for k in 0..300 {
            let t = k as f64 * 1e-3;
            assert!(active.step(&q, t).unwrap().is_solved(), "step {k}");
            assert!(clarabel.step(&q, t).unwrap().is_solved(), "step {k}");
            assert!(within(active.u(), &limits, 0.0), "{k}: {:?}", active.u());
            assert!(
                within(clarabel.u(), &limits, 0.0),
                "{k}: {:?}",
                clarabel.u()
            );
            for (a, c) in active.u().iter().zip(clarabel.u()) {
                assert!(
                    (a - c).abs() < 1e-5,
                    "step {k}: active-set {a} vs Clarabel {c}"
                );
            }
            let margin = active.input_limit_margin().unwrap();
            assert!(margin >= 0.0);
            if margin < 1e-12 {
                saturated_steps += 1;
            }
            for (qi, ui) in q.iter_mut().zip(active.u()) {
                *qi += 1e-3 * ui;
            }
        }
        assert!(saturated_steps > 100, "{saturated_steps} saturated steps");
    }

    /// Joints 4 and 6 (indices 3 and 5) outside their limits, where the joint-limit rows ask for
    /// more than the velocity limits: with the limits the step is solved (no fallback) and those
    /// joints return at exactly their limits; without them the command breaks the limits. The
    /// strict hierarchy gives the same clipped command on those joints.
    #[test]
    fn outside_the_joint_limits_the_recovery_is_clipped_to_the_limits() {
        let mut q = robot_kin::panda::READY;
        q[3] = 0.1; // above -0.0698
        q[5] = -0.2; // below -0.0175
        let limits = velocity_limits(RobotSystem::panda().chain(), 1.0).unwrap();
        let target = [0.4, 0.0, 0.5, 3.1, 0.0, 0.0];
        let mut free = arm::<ActiveSetSolver>(None, target);
        assert!(free.step(&q, 0.0).unwrap().is_solved());
        assert!(free.u()[3] < -2.175 && free.u()[5] > 2.61, "{:?}", free.u());
        for backend_is_clarabel in [false, true] {
            let (outcome, u) = if backend_is_clarabel {
                let mut ctl = arm::<ClarabelSolver>(Some(limits.clone()), target);
                (ctl.step(&q, 0.0).unwrap().outcome, ctl.u().to_vec())
            } else {
                let mut ctl = arm::<ActiveSetSolver>(Some(limits.clone()), target);
                (ctl.step(&q, 0.0).unwrap().outcome, ctl.u().to_vec())
            };
            assert_eq!(outcome, StepOutcome::Solved);
            let tol = if backend_is_clarabel { 1e-6 } else { 1e-12 };
            assert!(
                (u[3] + 2.175).abs() < tol && (u[5] - 2.61).abs() < tol,
                "{u:?}"
            );
            assert!(within(&u, &limits, tol));
        }
        let mut hqp = HqpController::new(
            arm::<ActiveSetSolver>(Some(limits.clone()), target),
            Default::default(),
        )
        .unwrap();
        hqp.set_levels(&[vec!["pose"], vec!["posture"]]).unwrap();
        assert!(hqp.step(&q, 0.0).unwrap().is_solved());
        let u = hqp.u();
        assert!(
            (u[3] + 2.175).abs() < 1e-12 && (u[5] - 2.61).abs() < 1e-12,
            "{u:?}"
        );
        assert!(within(u, &limits, 0.0), "{u:?}");
    }

    /// 100 random configurations strictly inside the joint limits, random pose and orientation
    /// targets, a quarter of the velocity limits: every QP solved on both backends, within the
    /// limits (u = 0 is feasible for the bounds, the slacks take the soft rows).
    #[test]
    fn every_qp_stays_feasible_with_the_joint_limit_barrier() {
        let chain = RobotSystem::panda().chain().clone();
        let limits = velocity_limits(&chain, 0.25).unwrap();
        let mut rng = SplitMix64::new(21);
        for trial in 0..100 {
            let q: Vec<f64> = (chain.lower_limits().iter().zip(chain.upper_limits()))
                .map(|(&lo, &hi)| rng.uniform(lo + 1e-6, hi - 1e-6))
                .collect();
            let target: [f64; 6] = std::array::from_fn(|_| rng.uniform(-3.0, 3.0));
            let system = RobotSystem::panda();
            let frame = system.chain().link_frame("panda_link6").unwrap();
            let orientation = FrameOrientation::new(
                frame,
                1.0,
                FixedTarget::new([target[3], target[4], target[5]]).unwrap(),
                ClassK::linear(10.0).unwrap(),
                Criticality::Soft,
            )
            .unwrap();
            let build = |b: ControllerBuilder<RobotSystem>| {
                b.task(
                    "joint_limits",
                    joint_limits(&chain, 1.0, ClassK::linear(50.0).unwrap()).unwrap(),
                )
                .task("orientation", orientation.clone())
                .input_limits(limits.clone())
                .slack_weight(1000.0)
            };
            let prio = ConstPriority::none(1).named(&["orientation"]);
            let mut a = build(ControllerBuilder::new(system.clone()))
                .build::<ActiveSetSolver, _>(prio.clone(), Default::default())
                .unwrap();
            let mut c = build(ControllerBuilder::new(system))
                .build::<ClarabelSolver, _>(prio, Default::default())
                .unwrap();
            assert!(a.step(&q, 0.0).unwrap().is_solved(), "trial {trial}");
            assert!(c.step(&q, 0.0).unwrap().is_solved(), "trial {trial}");
            assert!(within(a.u(), &limits, 0.0) && within(c.u(), &limits, 0.0));
            // The same optimum: the cost |u|^2 + l |delta|^2 of both commands agrees to 1e-9
            // relative (the slack's cost is large here; Clarabel meets its tolerance relative
            // to the cost, so the joint the task cannot move, 7, reads a few 1e-3 rad/s
            // there, where the active-set solver gives it 0).
            let cost = |u: &[f64], delta: &[f64]| {
                u.iter().map(|v| v * v).sum::<f64>() + 1000.0 * delta[0] * delta[0]
            };
            let (ja, jc) = (cost(a.u(), a.slacks()), cost(c.u(), c.slacks()));
            assert!(
                (ja - jc).abs() <= 1e-8 * (1.0 + ja),
                "trial {trial}: {ja} vs {jc}"
            );
        }
    }
}

#[test]
fn bad_limits_are_typed_errors() {
    for (max, index) in [
        (vec![1.0, f64::NAN], 1),
        (vec![0.0, 1.0], 0),
        (vec![1.0, 2.0, -1.0], 2),
        (vec![f64::NEG_INFINITY], 0),
        (vec![-0.0], 0),
    ] {
        match InputLimits::new(max.clone()) {
            Err(ConfigError::InputLimit { index: i, .. }) => assert_eq!(i, index, "{max:?}"),
            other => panic!("{max:?}: {other:?}"),
        }
    }
    // +inf: an unbounded input; its margin is +inf.
    let unbounded = InputLimits::new([f64::INFINITY, 2.0]).unwrap();
    assert_eq!(unbounded.margin(&[5.0, 0.5]), 1.5);
    assert_eq!(
        InputLimits::new([f64::INFINITY]).unwrap().margin(&[3.0]),
        f64::INFINITY
    );
    for scale in [0.0, 1.5, -1.0, f64::NAN] {
        assert!(matches!(
            unbounded.scaled(scale),
            Err(ConfigError::OutOfRange { .. })
        ));
    }
    assert_eq!(unbounded.scaled(0.5).unwrap().max(), &[f64::INFINITY, 1.0]);
    // Length checked against n_u at build.
    let err = ControllerBuilder::new(VelocityResolved::new(3))
        .task("track", track(&[0], &[1.0], 1.0, 1.0))
        .input_limits(InputLimits::new([1.0, 1.0]).unwrap())
        .build::<ActiveSetSolver, _>(ConstPriority::none(1).named(&["track"]), Default::default())
        .err()
        .unwrap();
    assert_eq!(
        err,
        ConfigError::Dimension {
            what: "input limits",
            expected: 3,
            got: 2
        }
    );
}
