//! The per-row diagnostics, computed on request from the step's rows, against the QP the step
//! built and the solver's own working set.
//!
//! A point in the plane (`x' = u`, m) with joint limits on both coordinates (safety, passed to the
//! QP as bounds), a ball it must stay in (safety, a row of `G`) and a soft target outside both:
//! it drives into the corner where a limit and the ball bind together.

use crate::common;

use cbf_core::{ClassK, ControllerBuilder, JointLimits};
use cbf_core::{TaskReport, VelocityResolved};
use common::{disc_safety, dot, track, ConstPriority};
use priority::{FixedPriority, InsertionForm, TaskSet};
use qp_backends::{ActiveSetSolver, BoundState};

const DT: f64 = 1e-3;

#[test]
fn row_values_and_active_flags_agree_with_the_qp_and_the_working_set() {
    let limits = JointLimits::new([-1.0, -1.0], [0.5, 1.0], 1.0, ClassK::linear(5.0).unwrap());
    let ball = disc_safety(0.8, 5.0);
    let tasks = TaskSet::new(["reach"]).unwrap();
    let prio = FixedPriority::new(tasks, &[["reach"]], 10.0, InsertionForm::Inert).unwrap();
    let mut ctl = ControllerBuilder::new(VelocityResolved::new(2))
        .task("limits", limits.unwrap())
        .task("ball", ball)
        .task("reach", track(&[0, 1], &[2.0, 2.0], 1.0, 1.0))
        .warm_start(true)
        .build::<ActiveSetSolver, _>(prio, Default::default())
        .unwrap();
    let mut x = [0.0, 0.0];
    let (mut ball_active, mut limit_active, mut free) = (0, 0, 0);
    for k in 0..3000 {
        assert!(ctl.step(&x, k as f64 * DT).unwrap().is_solved());
        let report = |name| ctl.report(ctl.task_index(name).unwrap()).unwrap();
        let (limits, ball, reach) = (report("limits"), report("ball"), report("reach"));
        let qp = ctl.last_qp();
        let sol = ctl.last_solution();
        // The rows of G are ball's then reach's: G = (-a, -1 for the slack), h = -b, so a safety
        // row's value a . u - b is h - G z.
        let g_ball = &qp.g.as_slice()[..qp.g.ncols()];
        let from_qp = qp.h[0] - dot(g_ball, &sol.x);
        assert!(
            (ball.row_value(0).unwrap() - from_qp).abs() <= 1e-12 * (1.0 + from_qp.abs()),
            "step {k}: ball row {:?} vs the QP's {from_qp}",
            ball.row_value(0)
        );
        // Every row the solver holds with equality involves u and is reported active.
        assert_active_if(sol.active_ineq[0], &ball, 0, k);
        assert_active_if(sol.active_ineq[1], &reach, 0, k);
        for j in 0..2 {
            assert_active_if(sol.active_box[j] != BoundState::Free, &limits, j, k);
        }
        assert_eq!(limits.row_values().len(), 2);
        assert!(limits.row_values().all(|v| v >= -1e-8), "step {k}");
        assert!(ball.is_active(1).is_none() && ball.row_value(1).is_none());
        ball_active += usize::from(ball.any_active());
        limit_active += usize::from(limits.any_active());
        free += usize::from(!ball.any_active() && !limits.any_active());
        for (xi, ui) in x.iter_mut().zip(ctl.u()) {
            *xi += DT * ui;
        }
    }
    // The run visits the free space, then the corner where a limit and the ball bind.
    assert!(
        ball_active > 100 && limit_active > 100 && free > 100,
        "ball {ball_active}, limit {limit_active}, free {free} steps"
    );
}

fn assert_active_if(in_working_set: bool, report: &TaskReport<'_>, row: usize, step: usize) {
    if in_working_set {
        assert_eq!(
            report.is_active(row),
            Some(true),
            "step {step}: {} row {row} is in the working set but not reported active ({:?})",
            report.name,
            report.row_value(row)
        );
    }
}

/// The soft rows' diagnostics in both insertion forms with rho of 0.6 and 0: every row of `G`
/// (ball, then the two soft tasks) reads `scale a.u + delta >= rho b` with `G_i = (-scale a, -1)`
/// and `h_i = -rho b`, so the QP gives `a.u - b` (where `rho != 0`) and whether the row binds,
/// which the reports must match both ways.
#[test]
fn soft_rows_match_the_qp_in_both_insertion_forms_and_at_every_rho() {
    const TOL: f64 = 1e-7;
    for form in [InsertionForm::Inert, InsertionForm::Paper] {
        // reach above away (kappa = 10), their insertion gains set by the test.
        let prio = ConstPriority::chain(&[0, 1], 2, 10.0)
            .named(&["reach", "away"])
            .with_rho(vec![0.6, 0.0], form);
        let ball = disc_safety(0.8, 5.0);
        let mut ctl = ControllerBuilder::new(VelocityResolved::new(2))
            .task("ball", ball)
            .task("reach", track(&[0, 1], &[2.0, 2.0], 1.0, 1.0))
            .task("away", track(&[0, 1], &[-2.0, 1.0], 1.0, 1.0))
            .build::<ActiveSetSolver, _>(prio, Default::default())
            .unwrap();
        let mut x = [0.1, -0.1];
        let (mut active, mut inactive) = (0, 0);
        for k in 0..1500 {
            assert!(ctl.step(&x, k as f64 * DT).unwrap().is_solved());
            let qp = ctl.last_qp();
            let z = &ctl.last_solution().x;
            let n_z = qp.g.ncols();
            for (i, name) in ["ball", "reach", "away"].into_iter().enumerate() {
                let report = ctl.report(ctl.task_index(name).unwrap()).unwrap();
                let g_i = &qp.g.as_slice()[i * n_z..(i + 1) * n_z];
                let (g_u, h_i) = (&g_i[..2], qp.h[i]);
                let scale = if name != "ball" && form == InsertionForm::Inert {
                    report.rho
                } else {
                    1.0
                };
                if report.rho != 0.0 {
                    // a.u = -G_u u / scale, b = -h / rho.
                    let expected = -dot(g_u, &z[..2]) / scale + h_i / report.rho;
                    let got = report.row_value(0).unwrap();
                    assert!(
                        (got - expected).abs() <= 1e-9 * (1.0 + expected.abs()),
                        "{form:?} {name} step {k}: {got} vs {expected}"
                    );
                }
                // The QP row's margin h - G z, and whether it binds and involves u.
                let margin = h_i - dot(g_i, z);
                let tol = TOL * (1.0 + h_i.abs());
                if (margin - tol).abs() <= 0.5 * tol {
                    continue; // too close to the threshold to tell rounding apart
                }
                let binds = margin <= tol && g_u.iter().any(|&g| g != 0.0);
                assert_eq!(
                    report.is_active(0),
                    Some(binds),
                    "{form:?} {name} step {k}: margin {margin:e}"
                );
                if name != "ball" {
                    active += usize::from(binds);
                    inactive += usize::from(!binds);
                }
            }
            for (xi, ui) in x.iter_mut().zip(ctl.u()) {
                *xi += DT * ui;
            }
        }
        assert!(
            active > 100 && inactive > 100,
            "{form:?}: {active} active, {inactive} not"
        );
    }
}
