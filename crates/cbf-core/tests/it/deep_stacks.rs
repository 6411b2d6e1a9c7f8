//! Deep stacks: the rows of `K` the controller leaves out (right-hand side `+inf`, see
//! `priority::RedundantRows`) change nothing: the QP with every row of `K` in (right-hand side
//! 0), solved by both backends from scratch, gives the same command (to rounding; Clarabel to
//! its accuracy), at rest and through a transition of a chain of 8 conflicting tasks on 8 levels.

use cbf_core::{AffineOutput, CbfTask, ClassK, ControllerBuilder, FixedTarget, Tracking};
use cbf_core::{JointLimits, VelocityResolved};
use priority::{
    Event, InsertionForm, Prioritization, Profile, Schedule, ScheduleSpec, Slot, TaskSet,
    TransitionMethod,
};
use qp_backends::{ActiveSetSolver, ClarabelSolver, QpDims, QpRef, QpSolution, QpSolver};
use test_kit::SplitMix64;

/// Solves `qp` from scratch by `Q`, with every row of `K` in (`+inf` right-hand sides set to 0)
/// when `full`.
fn solve<Q: QpSolver>(qp: &QpRef<'_>, full: bool) -> Vec<f64> {
    let settings = Q::Settings::default();
    let h: Vec<f64> = (qp.h.iter())
        .map(|&h| if full && h == f64::INFINITY { 0.0 } else { h })
        .collect();
    let full = QpRef { h: &h, ..*qp };
    let dims = QpDims {
        n: qp.p.nrows(),
        m_ineq: qp.g.nrows(),
        m_eq: 0,
    };
    let mut solver = Q::new(dims, settings).unwrap();
    let mut out = QpSolution::new(dims);
    let info = solver.solve(&full, &mut out).unwrap();
    assert_eq!(info.status, qp_backends::QpStatus::Optimal);
    out.x
}

#[test]
fn the_rows_left_out_change_nothing() {
    let (n, n_tasks) = (7, 8);
    let mut rng = SplitMix64::new(7);
    let names: Vec<String> = (0..n_tasks).map(|i| format!("t{i}")).collect();
    let mut builder = ControllerBuilder::new(VelocityResolved::new(n)).task(
        "limits",
        JointLimits::new([-2.0; 7], [2.0; 7], 1.0, ClassK::linear(5.0).unwrap()).unwrap(),
    );
    // Eight tasks on one 3-D output with targets 20 cm apart: they cannot all be met.
    let c: Vec<f64> = (0..3 * n).map(|_| rng.uniform(-1.0, 1.0)).collect();
    for (i, name) in names.iter().enumerate() {
        let angle = std::f64::consts::TAU * i as f64 / n_tasks as f64;
        let target = [0.1 * angle.cos(), 0.1 * angle.sin(), 0.05];
        let task = CbfTask::soft(
            AffineOutput::new(c.clone(), [0.0; 3]).unwrap(),
            Tracking::new(1.0, FixedTarget::new(target).unwrap()).unwrap(),
            ClassK::linear(1.0).unwrap(),
        );
        builder = builder.task(name.clone(), task);
    }
    // A chain inserted at 0.1 s, then the top and bottom swapped at 0.3 s.
    let mut events: Vec<Event> = (names.iter())
        .map(|t| Event::insert(0.1, 0.1, Profile::Smoothstep, t.clone(), Slot::Bottom))
        .collect();
    events.push(Event::swap(0.3, 0.1, Profile::Smoothstep, "t0", "t7"));
    let schedule = Schedule::new(&ScheduleSpec {
        tasks: TaskSet::new(names).unwrap(),
        initial: vec![],
        events,
        kappa: 30.0,
        method: TransitionMethod::Rotate,
        insertion_form: InsertionForm::Inert,
    })
    .unwrap();
    assert_eq!(schedule.n_rows(), 28);
    let mut ctl = builder
        .slack_weight(1000.0)
        .build::<ActiveSetSolver, _>(schedule, Default::default())
        .unwrap();
    let mut x = vec![0.05; n];
    let (mut left_out_at_rest, mut compared) = (0, 0);
    for k in 0..500 {
        let t = f64::from(k) * 1e-3;
        let info = ctl.step(&x, t).unwrap();
        assert!(info.is_solved(), "t = {t}: {info:?}");
        if k % 10 == 0 {
            let qp = ctl.last_qp();
            let left_out = qp.h.iter().filter(|h| **h == f64::INFINITY).count();
            if (0.25..0.3).contains(&t) {
                // At rest in a chain of 8: the 7 neighbour relations of 28 pairs bind.
                left_out_at_rest = left_out_at_rest.max(left_out);
            }
            // Each backend gives the same command with and without the rows left out: the
            // active-set one to rounding, the interior-point one to its accuracy.
            for (backend, left_out, full, tol) in [
                (
                    "active-set",
                    ctl.u().to_vec(),
                    solve::<ActiveSetSolver>(&qp, true),
                    1e-9,
                ),
                (
                    "clarabel",
                    solve::<ClarabelSolver>(&qp, false),
                    solve::<ClarabelSolver>(&qp, true),
                    1e-5,
                ),
            ] {
                for (j, (a, b)) in left_out.iter().zip(&full).take(n).enumerate() {
                    assert!(
                        (a - b).abs() < tol * (1.0 + b.abs()),
                        "t = {t}, u[{j}]: {a} with rows left out, {b} by {backend} with all"
                    );
                }
            }
            compared += 1;
        }
        for (xi, ui) in x.iter_mut().zip(ctl.u()) {
            *xi += 1e-3 * ui;
        }
    }
    assert_eq!(left_out_at_rest, 21, "28 pairs, 7 neighbour rows kept");
    assert_eq!(compared, 50);
}
