//! Warm starts of the active-set backend: the same answers as cold solves along a control-loop
//! sequence, no dual iteration when the active set does not change, recovery from a wrong guess,
//! and the iteration cap as a status with a finite `x`.
#![cfg(feature = "active-set")]

mod common;

use common::{assert_kkt, controller_problem, same_x};
use qp_backends::{
    ActiveSetSettings, ActiveSetSolver, BoundState, QpSolution, QpSolver, QpStatus, WarmStart,
};

fn cold() -> ActiveSetSettings {
    ActiveSetSettings {
        warm_start: false,
        ..Default::default()
    }
}

#[test]
fn warm_sequence_matches_cold_solves() {
    let dims = controller_problem(0.0).dims();
    let mut warm = ActiveSetSolver::new(dims, ActiveSetSettings::default()).unwrap();
    let mut sol = QpSolution::new(dims);
    // A drifting task target, large enough to change the active set on the way (shift up to 60).
    for k in 0..200 {
        let prob = controller_problem(0.3 * k as f64);
        let info = warm.solve(&prob.as_ref(), &mut sol).unwrap();
        let (info_c, sol_c) = prob.solve_with::<ActiveSetSolver>(cold());
        assert_eq!(info.status, QpStatus::Optimal, "step {k}");
        assert_eq!(info_c.status, QpStatus::Optimal, "step {k}");
        assert_kkt("warm", &prob, &sol);
        assert!(
            same_x(&sol.x, &sol_c.x, 1e-9),
            "step {k}: {:?} vs {:?}",
            sol.x,
            sol_c.x
        );
    }
}

#[test]
fn unchanged_active_set_needs_no_dual_iteration() {
    let prob = controller_problem(0.0);
    let mut solver = ActiveSetSolver::new(prob.dims(), ActiveSetSettings::default()).unwrap();
    let mut sol = QpSolution::new(prob.dims());
    let first = solver.solve(&prob.as_ref(), &mut sol).unwrap();
    let n_active = sol.active_ineq.iter().filter(|&&a| a).count()
        + sol
            .active_box
            .iter()
            .filter(|&&b| b != BoundState::Free)
            .count();
    assert!(n_active > 0);
    let again = solver
        .solve(&controller_problem(0.001).as_ref(), &mut sol)
        .unwrap();
    assert_eq!(again.status, QpStatus::Optimal);
    // The remembered working set is checked by one equality-constrained solve: no dual iteration.
    assert_eq!(again.iterations, 0);
    assert!(again.iterations <= first.iterations);
}

#[test]
fn a_wrong_guess_still_gives_the_optimum() {
    let prob = controller_problem(0.0);
    let (_, reference) = prob.solve_with::<ActiveSetSolver>(cold());
    let mut solver = ActiveSetSolver::new(prob.dims(), ActiveSetSettings::default()).unwrap();
    let mut guess = QpSolution::new(prob.dims());
    guess.active_ineq.fill(true); // every row claimed active: dependent and wrong-signed ones must go
    solver.warm_start_from(&guess);
    let mut sol = QpSolution::new(prob.dims());
    assert_eq!(
        solver.solve(&prob.as_ref(), &mut sol).unwrap().status,
        QpStatus::Optimal
    );
    assert!(same_x(&sol.x, &reference.x, 1e-9));
    solver.reset_warm_start();
    assert_eq!(
        solver.solve(&prob.as_ref(), &mut sol).unwrap().status,
        QpStatus::Optimal
    );
    assert!(same_x(&sol.x, &reference.x, 1e-9));
}

#[test]
fn iteration_cap_is_a_status_with_a_finite_x() {
    let prob = controller_problem(0.0);
    let settings = ActiveSetSettings {
        max_iter: 1,
        ..cold()
    };
    let (info, sol) = prob.solve_with::<ActiveSetSolver>(settings);
    assert_eq!(info.status, QpStatus::IterationLimit);
    assert!(sol.x.iter().all(|v| v.is_finite()));
    assert!(info.objective.is_finite());
}
