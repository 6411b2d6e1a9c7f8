//! The orientation, pose and field-of-view tasks (docs/method.md#orientation-pose-and-field-of-view)
//! against central finite differences of `h` along random motions, on the Panda and on a second
//! chain from a URDF (robot-kin's `exotic.urdf`: revolute joints on oblique axes, a prismatic and
//! a continuous joint); the orientation error near 0 and pi; and the claim
//! `d(-gain theta^2)/dt = -2 gain (R e) . (omega - omega_d)` with `e` and `omega_d` computed
//! independently (nalgebra's rotation log, finite differences of `R_d(t)`).
#![cfg(feature = "robot")]

use std::f64::consts::PI;

use cbf_core::robot::{
    orientation_error, rpy_matrix, FieldOfView, FrameOrientation, FramePose, RobotSystem,
};
use cbf_core::{
    ClassK, ControlAffine, Criticality, EvalError, FixedTarget, FnTarget, Task, TaskRowsMut,
};
use nalgebra::{IsometryMatrix3, Matrix3, Matrix6xX, Rotation3, Translation3, Unit, Vector3};
use robot_kin::{panda, Camera, Frame, SerialChain};
use test_kit::SplitMix64;

/// The finite-difference step along a motion (s; the motion is `q' ~ 1`, so also rad).
const STEP: f64 = 1e-6;
/// Tolerance of the directional derivative, relative to `1 + |value|`.
const TOL: f64 = 1e-7;

/// The exotic arm of robot-kin's fixtures: 5 joints (revolute, revolute, prismatic,
/// continuous, revolute), base `world`, tip `tool`.
fn exotic() -> SerialChain {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../robot-kin/tests/fixtures/exotic.urdf"
    );
    SerialChain::from_urdf_file(path, "world", "tool").unwrap()
}

fn gamma() -> ClassK {
    ClassK::linear(1.0).unwrap()
}

/// `(h, dh/dq, dh/dt)` of `task` at `(q, t)`.
fn eval(
    task: &mut dyn Task<RobotSystem>,
    system: &mut RobotSystem,
    q: &[f64],
    t: f64,
) -> (f64, Vec<f64>, f64) {
    let (mut h, mut dh_dq, mut dh_dt) = ([0.0], vec![0.0; q.len()], [0.0]);
    system.prepare(q).unwrap();
    task.evaluate(
        system,
        q,
        t,
        TaskRowsMut {
            h: &mut h,
            dh_dx: &mut dh_dq,
            dh_dt: &mut dh_dt,
        },
    )
    .unwrap();
    (h[0], dh_dq, dh_dt[0])
}

/// A random configuration within the chain's limits (`[-3, 3]` where a joint has none).
fn random_q(chain: &SerialChain, rng: &mut SplitMix64) -> Vec<f64> {
    (chain.lower_limits().iter().zip(chain.upper_limits()))
        .map(|(&lo, &hi)| {
            let (lo, hi) = (lo.max(-3.0), hi.min(3.0));
            rng.uniform(lo, hi)
        })
        .collect()
}

/// Over `samples` random `(q, q', t)`: `dh/dq . q' + dh/dt` against
/// `(h(q + e q', t + e) - h(q - e q', t - e)) / 2e`. Returns the largest absolute error.
fn check_along_motions(
    what: &str,
    mut task: Box<dyn Task<RobotSystem>>,
    mut system: RobotSystem,
    seed: u64,
    samples: usize,
) -> f64 {
    task.setup(&system).unwrap();
    let mut rng = SplitMix64::new(seed);
    let chain = system.chain().clone();
    let mut worst: f64 = 0.0;
    for _ in 0..samples {
        let q = random_q(&chain, &mut rng);
        let qdot: Vec<f64> = q.iter().map(|_| rng.uniform(-1.0, 1.0)).collect();
        let t = rng.uniform(0.0, 5.0);
        let (_, dh_dq, dh_dt) = eval(task.as_mut(), &mut system, &q, t);
        let analytic: f64 = dh_dq.iter().zip(&qdot).map(|(a, b)| a * b).sum::<f64>() + dh_dt;
        let moved = |sign: f64| -> Vec<f64> {
            q.iter()
                .zip(&qdot)
                .map(|(q, v)| q + sign * STEP * v)
                .collect()
        };
        let plus = eval(task.as_mut(), &mut system, &moved(1.0), t + STEP).0;
        let minus = eval(task.as_mut(), &mut system, &moved(-1.0), t - STEP).0;
        let fd = (plus - minus) / (2.0 * STEP);
        let error = (analytic - fd).abs();
        assert!(
            error <= TOL * (1.0 + fd.abs()),
            "{what}: dh/dq . q' + dh/dt = {analytic}, finite difference {fd} at q = {q:?}, t = {t}"
        );
        worst = worst.max(error);
    }
    #[allow(clippy::print_stderr)] // the figure for the report, with --nocapture
    {
        eprintln!("{what}: largest |analytic - finite difference| = {worst:.2e}");
    }
    worst
}

/// A moving roll-pitch-yaw: `rpy_k(t) = a_k + b_k sin(w_k t)`, with its rates.
fn moving_rpy(offset: usize, dim: usize) -> FnTarget {
    FnTarget::new(dim, move |t, p, v| {
        p.fill(0.3);
        v.fill(0.0);
        if offset > 0 {
            // A moving position too: p_d = (0.4, 0.1, 0.5) + 0.1 (sin t, cos 2t, sin 3t).
            let base = [0.4, 0.1, 0.5];
            for k in 0..3 {
                let w = (k + 1) as f64;
                p[k] = base[k] + 0.1 * (w * t).sin();
                v[k] = 0.1 * w * (w * t).cos();
            }
        }
        let (a, b, w) = ([0.5, -0.8, 2.0], [0.4, 0.3, 1.2], [0.7, 1.3, 0.9]);
        for k in 0..3 {
            p[offset + k] = a[k] + b[k] * (w[k] * t).sin();
            v[offset + k] = b[k] * w[k] * (w[k] * t).cos();
        }
    })
}

/// The tasks of each chain: frame, camera, and a world point for the field of view.
fn chains() -> Vec<(&'static str, RobotSystem, Frame, Camera, [f64; 3])> {
    let panda = RobotSystem::panda();
    let link4 = panda.chain().link_frame("panda_link4").unwrap();
    let offset = IsometryMatrix3::from_parts(
        Translation3::new(0.0, 0.0, 0.05),
        Rotation3::from_euler_angles(0.1, -0.2, 0.3),
    );
    let camera = Camera::new(panda.chain().frame(panda::FLANGE_LINK, offset).unwrap());
    let exotic = RobotSystem::new(exotic());
    let l3 = exotic.chain().link_frame("l3").unwrap();
    let exotic_camera = Camera::new(exotic.chain().frame("l5", offset).unwrap());
    vec![
        (
            "panda flange",
            panda.clone(),
            panda.chain().tip_frame(),
            camera,
            [0.35, 0.05, 0.05],
        ),
        ("panda link4", panda, link4, camera, [1.2, -0.8, 1.5]),
        (
            "exotic tool",
            exotic.clone(),
            exotic.chain().tip_frame(),
            exotic_camera,
            [1.5, -1.0, 2.0],
        ),
        (
            "exotic l3 (after the prismatic joint)",
            exotic,
            l3,
            exotic_camera,
            [-1.0, 0.5, 0.2],
        ),
    ]
}

#[test]
fn orientation_pose_and_field_of_view_match_finite_differences_along_motions() {
    let mut worst: f64 = 0.0;
    for (seed, (name, system, frame, camera, point)) in chains().into_iter().enumerate() {
        let seed = 100 * seed as u64;
        let constant = FixedTarget::new([0.3, -1.2, 2.5]).unwrap();
        let tasks: Vec<(&str, Box<dyn Task<RobotSystem>>)> = vec![
            (
                "orientation, constant target",
                Box::new(
                    FrameOrientation::new(frame, 1.7, constant, gamma(), Criticality::Soft)
                        .unwrap(),
                ),
            ),
            (
                "orientation, moving target",
                Box::new(
                    FrameOrientation::new(frame, 0.8, moving_rpy(0, 3), gamma(), Criticality::Soft)
                        .unwrap(),
                ),
            ),
            (
                "pose, constant target",
                Box::new(
                    FramePose::new(
                        frame,
                        2.0,
                        4.0,
                        0.25,
                        FixedTarget::new([0.4, -0.2, 0.6, 1.0, 0.2, -2.0]).unwrap(),
                        gamma(),
                        Criticality::Soft,
                    )
                    .unwrap(),
                ),
            ),
            (
                "pose, moving target",
                Box::new(
                    FramePose::new(
                        frame,
                        1.5,
                        10.0,
                        0.5,
                        moving_rpy(3, 6),
                        gamma(),
                        Criticality::Soft,
                    )
                    .unwrap(),
                ),
            ),
            (
                "field of view",
                Box::new(
                    FieldOfView::new(camera, point, 0.7, 3.0, gamma(), Criticality::Safety)
                        .unwrap(),
                ),
            ),
        ];
        for (k, (what, task)) in tasks.into_iter().enumerate() {
            let what = format!("{name}: {what}");
            worst = worst.max(check_along_motions(
                &what,
                task,
                system.clone(),
                seed + k as u64,
                50,
            ));
        }
    }
    assert!(worst < 1e-7, "{worst}");
}

/// The angular rows of the frame's Jacobian, and its rotation, at `q`.
fn frame_state(
    system: &mut RobotSystem,
    frame: &Frame,
    q: &[f64],
) -> (Matrix3<f64>, Matrix6xX<f64>) {
    system.prepare(q).unwrap();
    let cache = system.kinematics().unwrap();
    let mut jacobian = Matrix6xX::zeros(q.len());
    cache.jacobian(frame, &mut jacobian).unwrap();
    (*cache.pose(frame).unwrap().rotation.matrix(), jacobian)
}

/// `e = log(R_d^T R)` by nalgebra (independent of the code under test).
fn log(r_e: &Matrix3<f64>) -> Vector3<f64> {
    Rotation3::from_matrix_unchecked(*r_e).scaled_axis()
}

/// The claim: along a motion with frame angular velocity `omega = J_w q'`,
/// `dh/dt = -2 gain (R e) . omega` for a constant target, and
/// `-2 gain (R e) . (omega - omega_d)` for a moving one, with `R e = R_d e`, `e` from nalgebra's
/// rotation log and `omega_d` the axial vector of `R_d' R_d^T` by central differences of
/// `R_d(t)`: both against central differences of `h` along the motion (1e-7).
#[test]
fn orientation_rate_is_minus_two_gain_re_dot_relative_omega() {
    let mut system = RobotSystem::panda();
    let frame = system.chain().tip_frame();
    let gain = 1.3;
    let mut rng = SplitMix64::new(7);
    let target = moving_rpy(0, 3);
    let mut task =
        FrameOrientation::new(frame, gain, target.clone(), gamma(), Criticality::Soft).unwrap();
    task.setup(&system).unwrap();
    let chain = system.chain().clone();
    let rpy_at = |t: f64| {
        let (mut p, mut v) = ([0.0; 3], [0.0; 3]);
        cbf_core::Target::at(&target, t, &mut p, &mut v);
        p
    };
    let mut worst: f64 = 0.0;
    for _ in 0..50 {
        let q = random_q(&chain, &mut rng);
        let qdot: Vec<f64> = q.iter().map(|_| rng.uniform(-1.0, 1.0)).collect();
        let t = rng.uniform(0.0, 5.0);
        let (r, jacobian) = frame_state(&mut system, &frame, &q);
        let omega: Vector3<f64> =
            jacobian.fixed_rows::<3>(3) * nalgebra::DVector::from_column_slice(&qdot);
        let r_d = rpy_matrix(rpy_at(t));
        let e = log(&(r_d.transpose() * r));
        assert!((r * e - r_d * e).norm() < 1e-12, "R e = R_d e");
        let dr_d = (rpy_matrix(rpy_at(t + STEP)) - rpy_matrix(rpy_at(t - STEP))) / (2.0 * STEP);
        let w = dr_d * r_d.transpose();
        let omega_d = Vector3::new(
            w[(2, 1)] - w[(1, 2)],
            w[(0, 2)] - w[(2, 0)],
            w[(1, 0)] - w[(0, 1)],
        ) / 2.0;
        // Constant target (frozen at t): the claim without omega_d.
        let mut frozen = FrameOrientation::new(
            frame,
            gain,
            FixedTarget::new(rpy_at(t)).unwrap(),
            gamma(),
            Criticality::Soft,
        )
        .unwrap();
        frozen.setup(&system).unwrap();
        let claim_constant = -2.0 * gain * (r * e).dot(&omega);
        let claim_moving = -2.0 * gain * (r * e).dot(&(omega - omega_d));
        let moved = |sign: f64| -> Vec<f64> {
            q.iter()
                .zip(&qdot)
                .map(|(q, v)| q + sign * STEP * v)
                .collect()
        };
        let fd_constant = (eval(&mut frozen, &mut system, &moved(1.0), t).0
            - eval(&mut frozen, &mut system, &moved(-1.0), t).0)
            / (2.0 * STEP);
        let fd_moving = (eval(&mut task, &mut system, &moved(1.0), t + STEP).0
            - eval(&mut task, &mut system, &moved(-1.0), t - STEP).0)
            / (2.0 * STEP);
        for (claim, fd) in [(claim_constant, fd_constant), (claim_moving, fd_moving)] {
            assert!(
                (claim - fd).abs() <= TOL * (1.0 + fd.abs()),
                "{claim} vs {fd}"
            );
            worst = worst.max((claim - fd).abs());
        }
    }
    #[allow(clippy::print_stderr)]
    {
        eprintln!("dh/dt = -2 gain (R e) . (omega - omega_d): largest error {worst:.2e}");
    }
}

/// `orientation_error` at angles near and at pi about several axes (`R_d^T R` a rotation by
/// `pi - 1e-9`, by `pi` as nalgebra rounds it, and by pi exactly with integer entries) and near
/// 0: `theta` within 1e-12, `e = theta n` within 1e-6 (up to the sign of `n` at pi, where both
/// are rotations by pi), never NaN.
#[test]
fn orientation_error_near_pi_and_near_zero() {
    let r_d = rpy_matrix([0.4, -1.1, 2.2]);
    let axes = [
        Vector3::x(),
        Vector3::y(),
        Vector3::z(),
        Vector3::new(1.0, 1.0, 0.0),
        Vector3::new(1.0, -2.0, 3.0),
        Vector3::new(-0.3, 0.1, 0.9),
    ];
    for axis in axes {
        let n = Unit::new_normalize(axis);
        for theta in [PI - 1e-9, PI - 1e-12, PI, 1e-9, 1e-13, 0.0] {
            let r = r_d * Rotation3::from_axis_angle(&n, theta).matrix();
            let (got, e) = orientation_error(&r, &r_d);
            assert!(
                got.is_finite() && e.iter().all(|v| v.is_finite()),
                "{theta}"
            );
            assert!((got - theta).abs() < 1e-12, "{axis:?} {theta}: {got}");
            let expected = r_d * n.into_inner() * theta;
            let close = |sign: f64| (e - sign * expected).norm() < 1e-6;
            if theta < PI - 1e-10 {
                assert!(
                    close(1.0),
                    "{axis:?} {theta}: e = {e:?}, expected {expected:?}"
                );
            } else {
                assert!(close(1.0) || close(-1.0), "{axis:?} {theta}: {e:?}");
            }
        }
    }
    // Rotations by pi exactly (integer entries): about x, y, z and (1, 1, 0) / sqrt 2.
    #[rustfmt::skip]
    let exact = [
        Matrix3::new(1.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, -1.0),
        Matrix3::new(-1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, -1.0),
        Matrix3::new(-1.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, 1.0),
        Matrix3::new(0.0, 1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, -1.0),
    ];
    let exact_axes = [
        Vector3::x(),
        Vector3::y(),
        Vector3::z(),
        Vector3::new(1.0, 1.0, 0.0),
    ];
    for (r, axis) in exact.iter().zip(exact_axes) {
        let (theta, e) = orientation_error(r, &Matrix3::identity());
        assert_eq!(theta, PI);
        let n = axis.normalize();
        assert!(
            (e - PI * n).norm() < 1e-15 || (e + PI * n).norm() < 1e-15,
            "{e:?}"
        );
    }
    // The identity: 0 and 0.
    let (theta, e) = orientation_error(&r_d, &r_d);
    assert!(theta < 1e-15 && e.norm() < 1e-15);
}

/// Through the task on the Panda: a target whose `R_d^T R` is a rotation by `pi - 1e-9`, by pi
/// (to the rounding of the target's roll, pitch and yaw) and by `1e-9` about several axes gives a
/// finite `h = -gain theta^2` (1e-6) and a finite gradient `-2 gain theta (R_d n)^T J_w` (1e-6;
/// up to its sign at pi), and near 0 it still matches finite differences.
#[test]
fn orientation_task_near_pi_and_near_zero() {
    let mut system = RobotSystem::panda();
    let frame = system.chain().tip_frame();
    let gain = 2.0;
    let q = [0.3, -0.5, 0.2, -2.0, 0.4, 1.8, -0.6];
    let (r, jacobian) = frame_state(&mut system, &frame, &q);
    let j_w = jacobian.fixed_rows::<3>(3).clone_owned();
    for axis in [
        Vector3::x(),
        Vector3::new(0.2, -1.0, 0.4),
        Vector3::new(1.0, 1.0, 1.0),
    ] {
        let n = Unit::new_normalize(axis);
        for theta in [PI - 1e-9, PI, 1e-9] {
            // R_d = R Rot(n, theta)^T, so R_d^T R = Rot(n, theta); as roll, pitch, yaw.
            let r_d = Rotation3::from_matrix_unchecked(
                r * Rotation3::from_axis_angle(&n, theta).matrix().transpose(),
            );
            let (roll, pitch, yaw) = r_d.euler_angles();
            let target = FixedTarget::new([roll, pitch, yaw]).unwrap();
            let mut task =
                FrameOrientation::new(frame, gain, target, gamma(), Criticality::Soft).unwrap();
            task.setup(&system).unwrap();
            let (h, dh_dq, dh_dt) = eval(&mut task, &mut system, &q, 0.0);
            assert!(h.is_finite() && dh_dq.iter().all(|v| v.is_finite()) && dh_dt == 0.0);
            assert!((h + gain * theta * theta).abs() < 1e-6, "{theta}: h = {h}");
            let axis_base = r_d.matrix() * n.into_inner();
            let expected: Vec<f64> = (0..7)
                .map(|j| -2.0 * gain * theta * axis_base.dot(&j_w.column(j)))
                .collect();
            let close = |sign: f64| {
                dh_dq
                    .iter()
                    .zip(&expected)
                    .all(|(a, b)| (a - sign * b).abs() < 1e-6)
            };
            if theta < 3.0 {
                assert!(close(1.0), "{theta}: {dh_dq:?} vs {expected:?}");
            } else {
                assert!(
                    close(1.0) || close(-1.0),
                    "{theta}: {dh_dq:?} vs {expected:?}"
                );
            }
            if theta < 1.0 {
                // Near 0, h is smooth: central differences along random motions from q.
                let mut rng = SplitMix64::new(11);
                for _ in 0..10 {
                    let qdot: Vec<f64> = (0..7).map(|_| rng.uniform(-1.0, 1.0)).collect();
                    let moved = |sign: f64| -> Vec<f64> {
                        q.iter()
                            .zip(&qdot)
                            .map(|(q, v)| q + sign * STEP * v)
                            .collect()
                    };
                    let fd = (eval(&mut task, &mut system, &moved(1.0), 0.0).0
                        - eval(&mut task, &mut system, &moved(-1.0), 0.0).0)
                        / (2.0 * STEP);
                    let analytic: f64 = dh_dq.iter().zip(&qdot).map(|(a, b)| a * b).sum();
                    assert!((analytic - fd).abs() < 1e-9, "near 0: {analytic} vs {fd}");
                }
            }
        }
    }
}

/// A point at the camera centre is a typed step-time error, not a NaN.
#[test]
fn field_of_view_point_at_the_camera_centre_is_a_typed_error() {
    let mut system = RobotSystem::panda();
    let camera = Camera::new(system.chain().tip_frame());
    let q = panda::READY;
    system.prepare(&q).unwrap();
    let centre = system.kinematics().unwrap().tip_pose().translation.vector;
    let mut task = FieldOfView::new(
        camera,
        centre.into(),
        0.5,
        1.0,
        gamma(),
        Criticality::Safety,
    )
    .unwrap();
    task.setup(&system).unwrap();
    let (mut h, mut dh, mut dt) = ([0.0], [0.0; 7], [0.0]);
    let err = task
        .evaluate(
            &system,
            &q,
            0.0,
            TaskRowsMut {
                h: &mut h,
                dh_dx: &mut dh,
                dh_dt: &mut dt,
            },
        )
        .unwrap_err();
    assert!(
        matches!(err, EvalError::PointAtCamera { distance, .. } if distance < 1e-9),
        "{err:?}"
    );
}

/// Bad parameters are typed configuration errors naming what.
#[test]
fn bad_parameters_are_typed_errors() {
    use cbf_core::ConfigError;
    let system = RobotSystem::panda();
    let frame = system.chain().tip_frame();
    let camera = Camera::new(frame);
    let target3 = || FixedTarget::new([0.0; 3]).unwrap();
    let soft = Criticality::Soft;
    assert!(matches!(
        FrameOrientation::new(frame, 0.0, target3(), gamma(), soft),
        Err(ConfigError::NotPositive { .. })
    ));
    assert!(matches!(
        FrameOrientation::new(
            frame,
            1.0,
            FixedTarget::new([0.0; 6]).unwrap(),
            gamma(),
            soft
        ),
        Err(ConfigError::Dimension {
            expected: 3,
            got: 6,
            ..
        })
    ));
    assert!(matches!(
        FramePose::new(frame, 1.0, 1.0, 1.0, target3(), gamma(), soft),
        Err(ConfigError::Dimension {
            expected: 6,
            got: 3,
            ..
        })
    ));
    let target6 = || FixedTarget::new([0.0; 6]).unwrap();
    assert!(matches!(
        FramePose::new(frame, 1.0, -1.0, 1.0, target6(), gamma(), soft),
        Err(ConfigError::NotPositive { what, .. }) if what.contains("position weight")
    ));
    assert!(matches!(
        FramePose::new(frame, 1.0, 1.0, f64::NAN, target6(), gamma(), soft),
        Err(ConfigError::NonFinite { what, .. }) if what.contains("orientation weight")
    ));
    for half_angle in [0.0, PI, -1.0, f64::NAN] {
        assert!(matches!(
            FieldOfView::new(camera, [1.0, 0.0, 0.0], half_angle, 1.0, gamma(), soft),
            Err(ConfigError::OutOfRange { .. })
        ));
    }
    assert!(matches!(
        FieldOfView::new(camera, [f64::NAN, 0.0, 0.0], 0.5, 1.0, gamma(), soft),
        Err(ConfigError::NonFinite { .. })
    ));
    // A frame of another chain is refused at setup.
    let other = RobotSystem::new(exotic());
    let mut task =
        FrameOrientation::new(other.chain().tip_frame(), 1.0, target3(), gamma(), soft).unwrap();
    assert!(matches!(
        task.setup(&system),
        Err(ConfigError::ForeignChain { .. })
    ));
    // The target is settable through the task, checked.
    let mut task = FrameOrientation::new(frame, 1.0, target3(), gamma(), soft).unwrap();
    assert!(task
        .set_target(&[0.1, 0.2, 0.3], Some(&[0.0, 0.0, 1.0]))
        .is_ok());
    assert!(task.set_target(&[0.1, 0.2], None).is_err());
    assert!(task.set_target(&[0.1, f64::NAN, 0.3], None).is_err());
}
