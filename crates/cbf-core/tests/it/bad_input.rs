//! Bad input gives typed errors (configuration time where possible, step time otherwise); solver
//! trouble gives the documented fallback; degenerate rows give no NaN and no spurious slack.

use crate::common;

use cbf_core::{
    BoxSet, CbfTask, ClassK, ConfigError, ControlAffine, ControllerBuilder, EvalError,
    FallbackReason, FixedTarget, FnTarget, JointLimits, StateSelection, StepError, StepOutcome,
    Structure, Tracking, VelocityResolved,
};
use common::{track, ConstPriority, NanDuring, Spoiled};
use priority::InsertionForm;
use qp_backends::{ActiveSetSolver, QpStatus};

type Result<T> = std::result::Result<T, ConfigError>;

fn one_task(n: usize) -> ControllerBuilder<VelocityResolved> {
    ControllerBuilder::new(VelocityResolved::new(n)).task("reach", track(&[0], &[1.0], 1.0, 1.0))
}

#[test]
fn configuration_errors_are_typed() {
    let build = |b: ControllerBuilder<VelocityResolved>, p: ConstPriority| {
        b.build::<ActiveSetSolver, _>(p, Default::default())
            .map(|_| ())
    };
    // gamma_T <= 0, NaN gain, kappa-free bad class-K.
    assert!(matches!(
        Tracking::new(0.0, FixedTarget::new([1.0]).unwrap()),
        Err(ConfigError::NotPositive {
            what: "tracking gamma_T",
            ..
        })
    ));
    assert!(matches!(
        Tracking::new(f64::NAN, FixedTarget::new([1.0]).unwrap()),
        Err(ConfigError::NonFinite { .. })
    ));
    assert!(matches!(
        FixedTarget::new([f64::INFINITY]),
        Err(ConfigError::NonFinite {
            what: "fixed target",
            index: 0,
            ..
        })
    ));
    assert!(matches!(
        JointLimits::new([1.0], [0.0], 1.0, ClassK::default()),
        Err(ConfigError::EmptyInterval { index: 0, .. })
    ));
    assert!(matches!(
        JointLimits::new([0.0; 2], [1.0; 3], 1.0, ClassK::default()),
        Err(ConfigError::Dimension { .. })
    ));
    // l <= 0.
    assert!(matches!(
        build(
            one_task(2).slack_weight(-1.0),
            ConstPriority::none(1).named(&["reach"])
        ),
        Err(ConfigError::NotPositive {
            what: "slack weight l",
            ..
        })
    ));
    // Input weights of the wrong length.
    assert!(matches!(
        build(
            one_task(2).input_weights([1.0]),
            ConstPriority::none(1).named(&["reach"])
        ),
        Err(ConfigError::Dimension {
            what: "input weights",
            expected: 2,
            got: 1
        })
    ));
    // A task reading a state entry that does not exist.
    let r: Result<()> = build(
        ControllerBuilder::new(VelocityResolved::new(2)).task("far", track(&[5], &[1.0], 1.0, 1.0)),
        ConstPriority::none(1).named(&["far"]),
    );
    assert!(
        matches!(r, Err(ConfigError::Task { ref task, .. }) if task == "far"),
        "{r:?}"
    );
    // Output / target dimensions that differ.
    let r = build(
        ControllerBuilder::new(VelocityResolved::new(2))
            .task("mismatch", track(&[0, 1], &[1.0], 1.0, 1.0)),
        ConstPriority::none(1).named(&["mismatch"]),
    );
    assert!(matches!(r, Err(ConfigError::Task { .. })), "{r:?}");
    // Joint limits for more joints than the state has.
    let r = build(
        ControllerBuilder::new(VelocityResolved::new(2)).task(
            "limits",
            JointLimits::new([-1.0; 3], [1.0; 3], 1.0, ClassK::default()).unwrap(),
        ),
        ConstPriority::none(0),
    );
    assert!(matches!(r, Err(ConfigError::Task { .. })), "{r:?}");
    // Soft tasks are bound to K's columns by name: a soft task the prioritization does not
    // name, a name that is no task, and a name that is a safety task are refused.
    let r = build(one_task(2), ConstPriority::none(1));
    assert_eq!(
        r.unwrap_err().to_string(),
        "soft task 'reach' is not one of the prioritization's tasks (t1)"
    );
    let r = build(
        one_task(2),
        ConstPriority::none(2).named(&["reach", "ghost"]),
    );
    assert_eq!(
        r.unwrap_err().to_string(),
        "the prioritization ranks 'ghost', which is no task of the controller"
    );
    let with_safety = one_task(2).task(
        "limits",
        JointLimits::new([-1.0; 2], [1.0; 2], 1.0, ClassK::default()).unwrap(),
    );
    let r = build(
        with_safety,
        ConstPriority::none(2).named(&["reach", "limits"]),
    );
    assert!(
        matches!(r, Err(ConfigError::NotASoftTask { ref name, what }) if name == "limits" && what.starts_with("a safety task")),
        "{r:?}"
    );
    // Duplicate and empty names.
    let dup = one_task(2).task("reach", track(&[1], &[1.0], 1.0, 1.0));
    assert!(matches!(
        build(dup, ConstPriority::none(2)),
        Err(ConfigError::DuplicateTaskName { .. })
    ));
    let empty =
        ControllerBuilder::new(VelocityResolved::new(1)).task("", track(&[0], &[1.0], 1.0, 1.0));
    assert!(matches!(
        build(empty, ConstPriority::none(1)),
        Err(ConfigError::EmptyTaskName { index: 0 })
    ));
}

#[test]
fn ill_formed_k_is_refused_at_configuration() {
    // T0 above T1 above T0: a cycle, no d > 0 with K d <= 0.
    let mut p = ConstPriority::chain(&[0, 1], 2, 10.0).named(&["reach", "other"]);
    p.k = vec![1.0, -0.1, -0.1, 1.0];
    p.n_rows = 2;
    let r = one_task(2)
        .task("other", track(&[1], &[1.0], 1.0, 1.0))
        .build::<ActiveSetSolver, _>(p, Default::default());
    assert!(
        matches!(
            r,
            Err(ConfigError::IllFormedK {
                source: priority::PriorityError::NotWellFormed { .. },
                ..
            })
        ),
        "{:?}",
        r.err()
    );
    // kappa <= 1 is refused by the priority crate's stack builder.
    let tasks = priority::TaskSet::new(["reach", "other"]).unwrap();
    let levels = [["reach"], ["other"]];
    assert!(priority::FixedPriority::new(tasks, &levels, 1.0, InsertionForm::Inert).is_err());
}

#[test]
fn step_errors_are_typed_and_leave_no_nan() {
    let mut ctl = one_task(2)
        .build::<ActiveSetSolver, _>(ConstPriority::none(1).named(&["reach"]), Default::default())
        .unwrap();
    assert_eq!(
        ctl.step(&[0.0], 0.0),
        Err(StepError::StateDimension {
            expected: 2,
            got: 1
        })
    );
    assert!(matches!(
        ctl.step(&[0.0, f64::NAN], 0.0),
        Err(StepError::NonFiniteState { index: 1, .. })
    ));
    assert!(matches!(
        ctl.step(&[0.0, 0.0], f64::INFINITY),
        Err(StepError::NonFiniteTime { .. })
    ));
    assert!(ctl.u().iter().all(|v| v.is_finite()));

    // A target that turns NaN at t > 1 s: a step-time error naming the task.
    let bad = CbfTask::soft(
        StateSelection::new([0]),
        Tracking::new(
            1.0,
            FnTarget::new(1, |t, p, v| {
                p[0] = if t > 1.0 { f64::NAN } else { 0.0 };
                v[0] = 0.0;
            }),
        )
        .unwrap(),
        ClassK::default(),
    );
    let mut ctl = ControllerBuilder::new(VelocityResolved::new(1))
        .task("moving", bad)
        .build::<ActiveSetSolver, _>(
            ConstPriority::none(1).named(&["moving"]),
            Default::default(),
        )
        .unwrap();
    assert!(ctl.step(&[0.5], 0.5).unwrap().is_solved());
    let err = ctl.step(&[0.5], 2.0).unwrap_err();
    assert!(
        matches!(err, StepError::Task { ref task, source: EvalError::NonFinite { what: "tracking target", .. } } if task == "moving"),
        "{err:?}"
    );

    // Non-finite K: caught at configuration (at the check time) ...
    let mut p = ConstPriority::chain(&[0, 1], 2, 10.0).named(&["reach", "other"]);
    p.k[0] = f64::NAN;
    let r = one_task(2)
        .task("other", track(&[1], &[1.0], 1.0, 1.0))
        .build::<ActiveSetSolver, _>(p, Default::default());
    assert!(matches!(r, Err(ConfigError::IllFormedK { t, .. }) if t == 0.0));
    // ... and at step time when it turns non-finite later.
    let mut ctl = one_task(2)
        .task("other", track(&[1], &[1.0], 1.0, 1.0))
        .build::<ActiveSetSolver, _>(
            // K turns NaN from t = 1 s on.
            NanDuring {
                inner: ConstPriority::chain(&[0, 1], 2, 10.0).named(&["reach", "other"]),
                what: Spoiled::K,
                index: 0,
                during: 1.0..f64::INFINITY,
                spans: false,
            },
            Default::default(),
        )
        .unwrap();
    assert!(ctl.step(&[0.0, 0.0], 0.5).unwrap().is_solved());
    assert!(matches!(
        ctl.step(&[0.0, 0.0], 2.0),
        Err(StepError::NonFinitePriority {
            what: "K",
            index: 0,
            ..
        })
    ));
}

/// Two safety boxes on `x_0` that do not intersect: `[-1, -0.5]` and `[0.5, 1]`.
fn disjoint_safety_boxes() -> (
    CbfTask<StateSelection, BoxSet>,
    CbfTask<StateSelection, BoxSet>,
) {
    let in_box = |lo: f64, hi: f64| {
        CbfTask::safety(
            StateSelection::new([0]),
            BoxSet::new([lo], [hi], 1.0).unwrap(),
            ClassK::linear(1.0).unwrap(),
        )
    };
    (in_box(-1.0, -0.5), in_box(0.5, 1.0))
}

#[test]
fn contradictory_safety_rows_fall_back_to_zero_velocity() {
    let (left, right) = disjoint_safety_boxes();
    let mut ctl = ControllerBuilder::new(VelocityResolved::new(1))
        .task("left", left)
        .task("right", right)
        .build::<ActiveSetSolver, _>(ConstPriority::none(0), Default::default())
        .unwrap();
    let info = ctl.step(&[0.0], 0.0).unwrap();
    assert_eq!(
        info.outcome,
        StepOutcome::Fallback(FallbackReason::Status(QpStatus::Infeasible))
    );
    assert_eq!(ctl.u(), &[0.0]);
    assert!(ctl.reports().all(|r| r.row_values().all(f64::is_finite)));
}

#[test]
fn contradictory_bounds_fall_back_without_calling_the_solver() {
    // Two joint-limit tasks on the same joint with disjoint intervals: both become bounds on u0.
    let a = JointLimits::new([-1.0], [-0.5], 1.0, ClassK::linear(1.0).unwrap()).unwrap();
    let b = JointLimits::new([0.5], [1.0], 1.0, ClassK::linear(1.0).unwrap()).unwrap();
    let mut ctl = ControllerBuilder::new(VelocityResolved::new(1))
        .task("a", a)
        .task("b", b)
        .build::<ActiveSetSolver, _>(ConstPriority::none(0), Default::default())
        .unwrap();
    // At x = 0: a says u <= b_a / c_a < 0, b says u >= ... > 0.
    let info = ctl.step(&[0.0], 0.0).unwrap();
    assert_eq!(
        info.outcome,
        StepOutcome::Fallback(FallbackReason::InfeasibleSafetyBound { input: 0 })
    );
    assert_eq!(ctl.u(), &[0.0]);
}

/// A system whose fallback input is not zero (a hover command), to show the hook is used.
struct Hover;
impl ControlAffine for Hover {
    fn state_dim(&self) -> usize {
        1
    }
    fn input_dim(&self) -> usize {
        1
    }
    fn structure(&self) -> Structure {
        Structure::General
    }
    fn drift(&self, _x: &[f64], f: &mut [f64]) {
        f[0] = -9.81;
    }
    fn input_matrix(&self, _x: &[f64], g: &mut [f64]) {
        g[0] = 1.0;
    }
    fn fallback_input(&self, _x: &[f64], u: &mut [f64]) {
        u[0] = 9.81;
    }
}

#[test]
fn fallback_uses_the_systems_safe_input() {
    let (left, right) = disjoint_safety_boxes();
    let mut ctl = ControllerBuilder::new(Hover)
        .task("l", left)
        .task("r", right)
        .build::<ActiveSetSolver, _>(ConstPriority::none(0), Default::default())
        .unwrap();
    assert!(!ctl.step(&[0.0], 0.0).unwrap().is_solved());
    assert_eq!(ctl.u(), &[9.81]);
}

#[test]
fn degenerate_row_on_target_gives_no_nan_and_no_slack() {
    // Two soft tasks, one exactly on its target (a = 0, b = 0), under both insertion forms.
    for form in [
        priority::InsertionForm::Paper,
        priority::InsertionForm::Inert,
    ] {
        let mut ctl = ControllerBuilder::new(VelocityResolved::new(2))
            .task("on_target", track(&[0, 1], &[0.3, -0.2], 1.0, 1.0))
            .task("other", track(&[0], &[1.0], 1.0, 1.0))
            .build::<ActiveSetSolver, _>(
                ConstPriority::chain(&[0, 1], 2, 10.0)
                    .named(&["on_target", "other"])
                    .with_rho(vec![1.0, 1.0], form),
                Default::default(),
            )
            .unwrap();
        let info = ctl.step(&[0.3, -0.2], 0.0).unwrap();
        assert!(info.is_solved());
        let r = ctl.report(0).unwrap();
        assert_eq!(r.h[0], 0.0);
        assert!(r.delta.abs() <= 1e-12, "spurious slack {}", r.delta);
        assert!(ctl.u().iter().all(|v| v.is_finite()));
        // The other task alone decides u (the on-target row `0 + delta >= 0` costs nothing):
        // min u0^2 + delta^2 s.t. 1.4 u0 + delta >= 0.49 gives u0 = 1.4 * 0.49 / 2.96.
        assert!(
            (ctl.u()[0] - 1.4 * 0.49 / 2.96).abs() < 1e-9,
            "{:?}",
            ctl.u()
        );
        assert!(ctl.u()[1].abs() < 1e-12);
    }
}

/// A safety task that writes `h = 1`, `dh/dx = e_0`, `dh/dt = 0`, except that from `t > 1` it
/// writes NaN into `field` ("h", "dh/dt" or "dh/dx") of its row 0.
struct Poisoned {
    field: &'static str,
    gamma: ClassK,
}

impl cbf_core::Task<VelocityResolved> for Poisoned {
    fn n_rows(&self) -> usize {
        1
    }
    fn criticality(&self) -> cbf_core::Criticality {
        cbf_core::Criticality::Safety
    }
    fn class_k(&self) -> &ClassK {
        &self.gamma
    }
    fn setup(&mut self, _: &VelocityResolved) -> Result<()> {
        Ok(())
    }
    fn evaluate(
        &mut self,
        _: &VelocityResolved,
        _: &[f64],
        t: f64,
        rows: cbf_core::TaskRowsMut<'_>,
    ) -> std::result::Result<(), EvalError> {
        rows.h[0] = 1.0;
        rows.dh_dt[0] = 0.0;
        rows.dh_dx.fill(0.0);
        rows.dh_dx[0] = 1.0;
        if t > 1.0 {
            match self.field {
                "h" => rows.h[0] = f64::NAN,
                "dh/dt" => rows.dh_dt[0] = f64::NAN,
                _ => rows.dh_dx[1] = f64::INFINITY,
            }
        }
        Ok(())
    }
}

/// A task whose values turn non-finite is named with the field and index, and when two tasks do,
/// the first one in the controller's order is the one named.
#[test]
fn non_finite_task_values_name_the_first_bad_task_and_field() {
    for (field, index) in [("h", 0), ("dh/dt", 0), ("dh/dx", 1)] {
        let poisoned = |field| Poisoned {
            field,
            gamma: ClassK::default(),
        };
        let mut ctl = ControllerBuilder::new(VelocityResolved::new(2))
            .task("reach", track(&[0], &[1.0], 1.0, 1.0))
            .task("first", poisoned(field))
            .task("second", poisoned("h"))
            .build::<ActiveSetSolver, _>(
                ConstPriority::none(1).named(&["reach"]),
                Default::default(),
            )
            .unwrap();
        assert!(ctl.step(&[0.5, 0.0], 0.5).unwrap().is_solved());
        let err = ctl.step(&[0.5, 0.0], 2.0).unwrap_err();
        assert!(
            matches!(err, StepError::Task { ref task, source: EvalError::NonFinite { what, index: i, .. } }
                if task == "first" && what == field && i == index),
            "{field}: {err:?}"
        );
        assert!(ctl.u().iter().all(|v| v.is_finite()));
    }
}

/// A right-hand side `b = -(dh/dt + gamma(h))` that overflows (finite `h = 1e200`, cubic `gamma`)
/// names its task and its row among the controller's rows (row 0 is the first task's), also when a
/// later task's values are not finite.
#[test]
fn an_overflowing_right_hand_side_names_its_task_and_row() {
    for later_poisoned in [false, true] {
        let huge = CbfTask::safety(
            StateSelection::new([0, 1]),
            BoxSet::new([-1e100, -1e100], [1e100, 1e100], 1.0).unwrap(),
            ClassK::cubic(1.0).unwrap(),
        );
        let mut builder = ControllerBuilder::new(VelocityResolved::new(2))
            .task("reach", track(&[0], &[1.0], 1.0, 1.0))
            .task("huge", huge);
        if later_poisoned {
            let poisoned = Poisoned {
                field: "h",
                gamma: ClassK::default(),
            };
            builder = builder.task("later", poisoned);
        }
        let mut ctl = builder
            .build::<ActiveSetSolver, _>(
                ConstPriority::none(1).named(&["reach"]),
                Default::default(),
            )
            .unwrap();
        let err = ctl.step(&[0.0, 0.0], 2.0).unwrap_err();
        assert!(
            matches!(err, StepError::Task { ref task, source: EvalError::NonFinite { what: "row right-hand side b", index: 1, value } }
                if task == "huge" && value == f64::NEG_INFINITY),
            "{err:?}"
        );
        assert!(ctl.u().iter().all(|v| v.is_finite()));
    }
}

/// A class-K function is a function on the reals: the controller never calls a user's with a NaN
/// or infinite `h` (the values are checked before the rows are formed), and the error still names
/// the task and the field.
#[test]
fn a_class_k_function_never_sees_a_non_finite_h() {
    use std::sync::atomic::{AtomicBool, Ordering};
    use std::sync::Arc;
    let saw_non_finite = Arc::new(AtomicBool::new(false));
    let flag = Arc::clone(&saw_non_finite);
    let gamma = ClassK::custom(move |h: f64| {
        if !h.is_finite() {
            flag.store(true, Ordering::SeqCst);
        }
        h
    })
    .unwrap();
    let mut ctl = ControllerBuilder::new(VelocityResolved::new(2))
        .task("poisoned", Poisoned { field: "h", gamma })
        .build::<ActiveSetSolver, _>(ConstPriority::none(0), Default::default())
        .unwrap();
    assert!(ctl.step(&[0.5, 0.0], 0.5).unwrap().is_solved());
    let err = ctl.step(&[0.5, 0.0], 2.0).unwrap_err();
    assert!(
        matches!(err, StepError::Task { ref task, source: EvalError::NonFinite { what: "h", .. } }
            if task == "poisoned"),
        "{err:?}"
    );
    assert!(
        !saw_non_finite.load(Ordering::SeqCst),
        "the class-K function was called with a non-finite h"
    );
}
