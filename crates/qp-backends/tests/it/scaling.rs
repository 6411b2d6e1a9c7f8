//! Row scaling: multiplying rows by factors from 1e-3 to 1e3 leaves the feasible set and the
//! minimiser unchanged, so every backend must return the same status and `x` (active-set to
//! `1e-9`, Clarabel to `1e-6`, relative to `1 + |x|`). The controller's CBF rows have norms in
//! the hundreds next to joint-limit rows of norm 1; such feasible problems must come back optimal.
// Every test here runs on a backend; without one the file is empty.
#![cfg(any(feature = "active-set", feature = "clarabel"))]

use crate::common;

use common::{check_outcome, controller_problem, same_x, Problem};
use qp_backends::{QpSolver, QpStatus};

const FACTORS: [&[f64]; 4] = [
    &[1e-3, 1e3],
    &[1e3, 1e-3, 1.0],
    &[1e-3, 1e-2, 1e-1, 1.0, 1e1, 1e2, 1e3],
    &[1e3],
];

fn problems() -> Vec<(&'static str, Problem, QpStatus)> {
    let eye3 = vec![1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0];
    vec![
        ("controller", controller_problem(0.0), QpStatus::Optimal),
        (
            "controller shifted",
            controller_problem(3.0),
            QpStatus::Optimal,
        ),
        (
            "mixed",
            Problem::new(
                vec![3.0, 1.0, 0.5, 1.0, 2.0, 0.2, 0.5, 0.2, 1.5],
                vec![-1.0, 2.0, -3.0],
            )
            .eq(&[1.0, 1.0, 1.0], 1.0)
            .leq(&[1.0, -1.0, 0.0], 0.2)
            .leq(&[0.0, 1.0, 1.0], 0.8)
            .geq(&[0.0, 1.0, 1.0], 0.3),
            QpStatus::Optimal,
        ),
        (
            "infeasible",
            Problem::new(eye3, vec![0.0; 3])
                .geq(&[1.0, 0.0, 0.0], 1.0)
                .geq(&[0.0, 1.0, 0.0], 1.0)
                .leq(&[1.0, 1.0, 0.0], 1.0),
            QpStatus::Infeasible,
        ),
    ]
}

fn check<S: QpSolver>(tol: f64) {
    for (name, prob, status) in problems() {
        let (info, reference) = prob.solve_with::<S>(S::Settings::default());
        check_outcome(name, &prob, &info, &reference, status);
        for factors in FACTORS {
            let scaled = prob.rows_scaled(factors);
            let (info_s, sol) = scaled.solve_with::<S>(S::Settings::default());
            check_outcome(name, &scaled, &info_s, &sol, status);
            if status == QpStatus::Optimal {
                assert!(
                    same_x(&reference.x, &sol.x, tol),
                    "{name} {factors:?}: {:?} vs {:?}",
                    reference.x,
                    sol.x
                );
            }
        }
    }
}

#[cfg(feature = "active-set")]
#[test]
fn active_set_is_row_scale_invariant() {
    check::<qp_backends::ActiveSetSolver>(1e-9);
}

#[cfg(feature = "clarabel")]
#[test]
fn clarabel_is_row_scale_invariant() {
    check::<qp_backends::ClarabelSolver>(1e-6);
}
