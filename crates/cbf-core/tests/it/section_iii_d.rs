//! The three examples of the paper's section III-D, on a point in the plane (`x' = u`, x in m).
//!
//! The tasks conflict by construction (targets on opposite sides), so every slack is positive and
//! the priority rows bind: the higher task's slack is at most `1/kappa` times the lower one's.
//! These are the paper's QP (eq. 13), so the conflict damping is off here.

use crate::common;

use cbf_core::{
    BoxSet, CbfTask, ClassK, ConflictDamping, ControllerBuilder, Criticality, StateSelection,
    VelocityResolved,
};
use common::{disc_safety, track};
use priority::{FixedPriority, InsertionForm, Stack};
use qp_backends::ActiveSetSolver;

const KAPPA: f64 = 10.0;
/// Solver tolerance for row checks (active-set primal tolerance is 1e-9 relative).
const TOL: f64 = 1e-8;

/// The priority crate's fixed stack (levels of indices into `names`, highest first), chain K.
fn stack(levels: Vec<Vec<usize>>, names: &[&str]) -> FixedPriority {
    FixedPriority::from_stack(
        priority::TaskSet::new(names.iter().copied()).unwrap(),
        &Stack::from_indices(levels, names.len()).unwrap(),
        KAPPA,
        InsertionForm::Inert,
    )
    .unwrap()
}

#[test]
fn same_level_tasks_are_not_ranked_between_themselves() {
    // T1 above {T2, T3}: two rows, none between T2 and T3.
    let mut ctl = ControllerBuilder::new(VelocityResolved::new(2))
        .conflict_damping(ConflictDamping::off())
        .task("t1", track(&[0, 1], &[1.0, 0.0], 1.0, 1.0))
        .task("t2", track(&[0, 1], &[-1.0, 0.0], 1.0, 1.0))
        .task("t3", track(&[0, 1], &[0.0, -1.0], 1.0, 1.0))
        .build::<ActiveSetSolver, _>(
            stack(vec![vec![0], vec![1, 2]], &["t1", "t2", "t3"]),
            Default::default(),
        )
        .unwrap();
    assert!(ctl.step(&[0.1, 0.2], 0.0).unwrap().is_solved());
    let d = ctl.slacks();
    assert!(
        d[0] <= d[1] / KAPPA + TOL && d[0] <= d[2] / KAPPA + TOL,
        "{d:?}"
    );
    // Without a row between them, T2 and T3 are not forced a kappa apart either way.
    assert!(d[1] < KAPPA * d[2] && d[2] < KAPPA * d[1], "{d:?}");
}

#[test]
fn three_soft_tasks_in_strict_order_t1_t3_t2() {
    // Three targets pulling the point apart: (1, 0), (-1, 0), (0, 1).
    let ctl = ControllerBuilder::new(VelocityResolved::new(2))
        .conflict_damping(ConflictDamping::off())
        .task("t1", track(&[0, 1], &[1.0, 0.0], 1.0, 1.0))
        .task("t2", track(&[0, 1], &[-1.0, 0.0], 1.0, 1.0))
        .task("t3", track(&[0, 1], &[0.0, -1.0], 1.0, 1.0))
        .build::<ActiveSetSolver, _>(
            stack(vec![vec![0], vec![2], vec![1]], &["t1", "t2", "t3"]),
            Default::default(),
        );
    let mut ctl = ctl.unwrap();
    let x = [0.1, 0.2];
    assert!(ctl.step(&x, 0.0).unwrap().is_solved());
    let d = ctl.slacks().to_vec();
    assert!(
        d.iter().all(|&v| v > 1e-6),
        "conflicting tasks must all be relaxed: {d:?}"
    );
    assert!(d[0] <= d[2] / KAPPA + TOL, "T1 above T3: {d:?}");
    assert!(d[2] <= d[1] / KAPPA + TOL, "T3 above T2: {d:?}");
    // Every soft row holds with its slack, a.u - b + delta >= 0. The top task's row binds; a
    // lower task's slack may be set by its K row alone (delta_3 >= kappa delta_1), its own row slack.
    assert_eq!(ctl.report(0).unwrap().is_active(0), Some(true));
    for r in ctl.reports() {
        assert!(
            r.row_value(0).unwrap() + r.delta >= -TOL,
            "{}: {:?}",
            r.name,
            r
        );
    }
}

#[test]
fn one_safety_and_two_prioritised_soft_tasks_in_both_orders() {
    for (order, higher, lower) in [([0, 1], 0, 1), ([1, 0], 1, 0)] {
        // Safety: stay in the box [-2, 0.5] x [-2, 2]; soft: reach x0 = 1 (outside) or x0 = -1.
        let safety = CbfTask::safety(
            StateSelection::new([0, 1]),
            BoxSet::new([-2.0, -2.0], [0.5, 2.0], 1.0).unwrap(),
            ClassK::linear(2.0).unwrap(),
        );
        let mut ctl = ControllerBuilder::new(VelocityResolved::new(2))
            .conflict_damping(ConflictDamping::off())
            .task("limits", safety)
            .task("right", track(&[0], &[1.0], 1.0, 1.0))
            .task("left", track(&[0], &[-1.0], 1.0, 1.0))
            .build::<ActiveSetSolver, _>(
                stack(order.iter().map(|&t| vec![t]).collect(), &["right", "left"]),
                Default::default(),
            )
            .unwrap();
        let x = [0.45, 0.0];
        assert!(ctl.step(&x, 0.0).unwrap().is_solved());
        let limits = ctl.report(0).unwrap();
        assert_eq!(limits.criticality, Criticality::Safety);
        assert_eq!(limits.delta, 0.0);
        assert!(
            limits.row_values().all(|v| v >= -TOL),
            "safety rows hold: {:?}",
            limits.row_values().collect::<Vec<_>>()
        );
        let d = ctl.slacks();
        assert!(d[lower] > 1e-6);
        assert!(
            d[higher] <= d[lower] / KAPPA + TOL,
            "order {order:?}: {d:?}"
        );
    }
}

#[test]
fn two_safety_tasks_and_one_soft() {
    // Safety 1: x0 in [-1, 0.5]; safety 2: inside the ball |x| <= 0.8. Soft: reach (2, 2).
    let box_task = CbfTask::safety(
        StateSelection::new([0]),
        BoxSet::new([-1.0], [0.5], 1.0).unwrap(),
        ClassK::linear(5.0).unwrap(),
    );
    let ball = disc_safety(0.8, 5.0);
    let mut ctl = ControllerBuilder::new(VelocityResolved::new(2))
        .conflict_damping(ConflictDamping::off())
        .task("box", box_task)
        .task("ball", ball)
        .task("reach", track(&[0, 1], &[2.0, 2.0], 1.0, 1.0))
        .build::<ActiveSetSolver, _>(stack(vec![vec![0]], &["reach"]), Default::default())
        .unwrap();
    let mut x = [0.0, 0.0];
    let dt = 1e-3;
    for k in 0..3000 {
        assert!(ctl.step(&x, k as f64 * dt).unwrap().is_solved());
        for name in ["box", "ball"] {
            let r = ctl.report(ctl.task_index(name).unwrap()).unwrap();
            assert!(
                r.row_values().all(|v| v >= -TOL),
                "{name} row violated at step {k}"
            );
            assert!(
                r.h_min() >= -1e-6,
                "{name} left its set at step {k}: h = {}",
                r.h_min()
            );
        }
        for (xi, ui) in x.iter_mut().zip(ctl.u()) {
            *xi += dt * ui;
        }
    }
    // The soft task is incompatible with the safety sets: it is relaxed, never reached.
    assert!(ctl.slacks()[0] > 1e-3);
    assert!(
        x[0] <= 0.5 + 1e-6 && x[0] * x[0] + x[1] * x[1] <= 0.64 + 1e-6,
        "{x:?}"
    );
}

/// The strict hierarchy of QPs, the baseline: level 1 is the QP of its task alone (the same
/// numbers as a controller with only that task), a lower task compatible with it is met in
/// what it leaves free, a conflicting one gives way entirely, the safety row stays hard at
/// every level, and bad hierarchies are refused by name.
#[test]
fn the_strict_hierarchy_baseline() {
    use cbf_core::HqpController;
    let l = 1e3;
    let build = |tasks: &[(&str, Vec<usize>, Vec<f64>)], safety: bool| {
        let mut b = ControllerBuilder::new(VelocityResolved::new(2)).slack_weight(l);
        if safety {
            b = b.task("disc", disc_safety(1.0, 1.0));
        }
        for (name, idx, target) in tasks {
            b = b.task(*name, track(idx, target, 1.0, 1.0));
        }
        // One level with every task (the hierarchy ignores it; a controller alone needs it).
        let names: Vec<&str> = tasks.iter().map(|t| t.0).collect();
        let all = vec![(0..names.len()).collect()];
        b.build::<ActiveSetSolver, _>(stack(all, &names), Default::default())
            .unwrap()
    };
    let x = [0.3, -0.2];
    // Level 1 alone against a controller with only that task.
    let up = ("up", vec![0], vec![2.0]);
    let mut alone = build(std::slice::from_ref(&up), true);
    assert!(alone.step(&x, 0.0).unwrap().is_solved());
    let down = ("down", vec![0, 1], vec![-2.0, 0.5]);
    let side = ("side", vec![1], vec![0.5]);
    let mut hqp = HqpController::new(
        build(&[up.clone(), down.clone(), side.clone()], true),
        Default::default(),
    )
    .unwrap();
    // Empty, the hierarchy is the safety rows' QP: at rest inside the disc, u = 0.
    assert!(hqp.step(&x, 0.0).unwrap().is_solved());
    assert_eq!(hqp.u(), [0.0, 0.0]);
    hqp.set_levels(&[vec!["up"], vec!["down"]]).unwrap();
    assert!(hqp.step(&x, 0.0).unwrap().is_solved());
    // "up" is level 1 and "down" conflicts with it on x0: level 2 must keep up's row at its
    // optimum, so up's slack is the one it has alone and the command moves x0 the same way.
    assert!((hqp.delta(1) - alone.slacks()[0]).abs() < 1e-9, "{hqp:?}");
    let a = alone.u()[0];
    assert!(
        (hqp.u()[0] - a).abs() <= 1e-6 * (1.0 + a.abs()),
        "{:?} vs {a}",
        hqp.u()
    );
    assert!(hqp.delta(2) > 0.0);
    // "side" (x1 -> 0.5) is compatible with "up": under it, it is met as if alone.
    hqp.set_levels(&[vec!["up"], vec!["side"]]).unwrap();
    assert!(hqp.step(&x, 0.0).unwrap().is_solved());
    let mut side_alone = build(std::slice::from_ref(&side), true);
    assert!(side_alone.step(&x, 0.0).unwrap().is_solved());
    assert!(
        (hqp.u()[1] - side_alone.u()[1]).abs() < 1e-6,
        "{:?}",
        hqp.u()
    );
    assert_eq!(hqp.delta(2), 0.0, "down takes no part");
    // The safety row holds at every level: from the rim, every task pulls outwards.
    hqp.set_levels(&[vec!["down"], vec!["up"]]).unwrap();
    let rim = [0.999, 0.0];
    assert!(hqp.step(&rim, 0.0).unwrap().is_solved());
    let disc = hqp.controller().report(0).unwrap();
    assert!(disc.h_min() > 0.0);
    let (c, a) = (disc.h_min(), 2.0 * rim[0]);
    // h = 1 - |x|^2: dh/dt = -2 x . u >= -alpha h.
    assert!(-a * hqp.u()[0] >= -c - 1e-9, "{:?}", hqp.u());
    // Bad hierarchies.
    for (levels, needle) in [
        (
            vec![vec!["up"], vec!["nope"]],
            "'nope', which is no soft task",
        ),
        (vec![vec!["disc"]], "'disc', which is no soft task"),
        (vec![vec!["up"], vec!["up"]], "'up', which is ranked twice"),
    ] {
        let err = hqp.set_levels(&levels).unwrap_err().to_string();
        assert!(err.contains(needle), "{err}");
    }
}

/// Switching the conflict damping on in the middle of a run: the lower task's factor starts
/// at 1 and moves at the rule's rate (no jump of the weight, so none of the command), and the
/// higher task keeps `l`.
#[test]
fn damping_switched_on_mid_run_follows_its_rate() {
    let l = 1e3;
    let mut ctl = ControllerBuilder::new(VelocityResolved::new(2))
        .conflict_damping(ConflictDamping::off())
        .slack_weight(l)
        .task("up", track(&[0], &[1.0], 1.0, 1.0))
        .task("down", track(&[0], &[-1.0], 1.0, 1.0))
        .build::<ActiveSetSolver, _>(
            stack(vec![vec![0], vec![1]], &["up", "down"]),
            Default::default(),
        )
        .unwrap();
    let dt = 1e-3;
    let x = [0.2, 0.0];
    for k in 0..10 {
        assert!(ctl.step(&x, k as f64 * dt).unwrap().is_solved());
    }
    let rule = ConflictDamping::recommended();
    ctl.set_conflict_damping(rule);
    let mut last = 1.0;
    for k in 10..2000 {
        assert!(ctl.step(&x, k as f64 * dt).unwrap().is_solved());
        let f = ctl.report(1).unwrap().slack_weight / l;
        assert!(
            f <= last && f >= last * (-rule.rate() * dt).exp() * (1.0 - 1e-12),
            "step {k}: {last} -> {f}"
        );
        assert_eq!(
            ctl.report(0).unwrap().slack_weight,
            l,
            "the higher task keeps l"
        );
        last = f;
    }
    // The rows are exactly opposed: the lower task ends at the floor.
    assert!((last / rule.floor() - 1.0).abs() < 1e-2, "{last}");
}
