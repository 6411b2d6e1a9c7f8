//! `ActiveSetSolver::solve` allocates nothing after setup: checked with the counting allocator on
//! warm and cold solves, a changed dense Hessian, equalities and bounds, an infeasible problem and
//! a refused (bad) input. `ClarabelSolver::solve` allocates in full only when it builds its
//! Clarabel solver: a solve that updates it in place makes at most one allocation (Clarabel's own
//! timers).
#![cfg(feature = "active-set")]

use crate::common;

use common::{controller_problem, controller_problem_moved, Problem};
use qp_backends::{ActiveSetSettings, ActiveSetSolver, QpSolution, QpSolver, QpStatus};

#[test]
fn solve_after_setup_allocates_nothing() {
    assert!(test_kit::allocator_is_counting());
    let problems: Vec<Problem> = (0..20)
        .map(|k| controller_problem(0.5 * k as f64))
        .collect();
    let dims = problems[0].dims();
    for warm_start in [true, false] {
        let mut solver = ActiveSetSolver::new(
            dims,
            ActiveSetSettings {
                warm_start,
                ..Default::default()
            },
        )
        .unwrap();
        let mut sol = QpSolution::new(dims);
        let (statuses, allocations) = test_kit::allocations_during(|| {
            problems
                .iter()
                .map(|p| solver.solve(&p.as_ref(), &mut sol).map(|i| i.status))
                .fold(0, |ok, s| ok + usize::from(s == Ok(QpStatus::Optimal)))
        });
        assert_eq!(statuses, problems.len());
        assert_eq!(allocations, 0, "warm_start = {warm_start}");
    }
}

#[test]
fn dense_hessian_changes_equalities_infeasibility_and_errors_allocate_nothing() {
    assert!(test_kit::allocator_is_counting());
    let make = |s: f64| {
        Problem::new(
            vec![3.0 + s, 1.0, 0.5, 1.0, 2.0, 0.2, 0.5, 0.2, 1.5],
            vec![-1.0, 2.0, -3.0],
        )
        .eq(&[1.0, 1.0, 1.0], 1.0)
        .leq(&[1.0, -1.0, 0.0], 0.2)
        .leq(&[1.0, 1.0, 0.0], 0.9 - s)
        .bounds(vec![0.0, 0.0, 0.0], vec![0.6, 1.0, 0.7])
    };
    let problems: Vec<Problem> = (0..10).map(|k| make(0.05 * k as f64)).collect();
    let mut infeasible = make(0.0);
    infeasible.h[1] = -5.0;
    let mut bad = make(0.0);
    bad.q[0] = f64::NAN;
    let dims = problems[0].dims();
    let mut solver = ActiveSetSolver::new(dims, ActiveSetSettings::default()).unwrap();
    let mut sol = QpSolution::new(dims);
    let ((), allocations) = test_kit::allocations_during(|| {
        for p in &problems {
            assert_eq!(
                solver.solve(&p.as_ref(), &mut sol).map(|i| i.status),
                Ok(QpStatus::Optimal)
            );
        }
        assert_eq!(
            solver
                .solve(&infeasible.as_ref(), &mut sol)
                .map(|i| i.status),
            Ok(QpStatus::Infeasible)
        );
        assert!(solver.solve(&bad.as_ref(), &mut sol).is_err());
    });
    assert_eq!(allocations, 0);
}

/// The Clarabel backend's promise on the controller's QP, its right-hand sides and its task rows'
/// entries changing from solve to solve (a moving robot), and a Hessian changing too: the first
/// solve builds the Clarabel solver (and allocates), the next ones update it in place and
/// allocate at most once each (Clarabel's solve re-creates one table of its timers); a row
/// switched off (`h = +inf`) changes the rows handed over, so that solve builds again.
#[cfg(feature = "clarabel")]
#[test]
fn clarabel_allocates_only_when_it_builds_its_solver() {
    use qp_backends::ClarabelSolver;
    assert!(test_kit::allocator_is_counting());
    let mut problems: Vec<Problem> = (0..20)
        .map(|k| controller_problem_moved(0.5 * k as f64, 1e-3 * k as f64))
        .collect();
    let n = problems[0].n;
    problems[10].p[(n - 1) * n + n - 1] *= 2.0;
    let dims = problems[0].dims();
    let mut solver = ClarabelSolver::new(dims, Default::default()).unwrap();
    let mut sol = QpSolution::new(dims);
    let mut solve = |p: &Problem| solver.solve(&p.as_ref(), &mut sol).unwrap().status;
    let (status, first) = test_kit::allocations_during(|| solve(&problems[0]));
    assert_eq!(status, QpStatus::Optimal);
    assert!(first > 100, "the first solve builds: {first} allocations");
    let (optimal, allocations) = test_kit::allocations_during(|| {
        problems[1..]
            .iter()
            .filter(|p| solve(p) == QpStatus::Optimal)
            .count()
    });
    assert_eq!(optimal, problems.len() - 1);
    assert!(
        allocations < problems.len(),
        "{allocations} allocations in {} solves updated in place",
        problems.len() - 1
    );
    let mut switched_off = problems[0].clone();
    switched_off.h[8] = f64::INFINITY;
    let (status, rebuilt) = test_kit::allocations_during(|| solve(&switched_off));
    assert_eq!(status, QpStatus::Optimal);
    assert!(
        rebuilt > 100,
        "a new set of rows, built again: {rebuilt} allocations"
    );
    assert_eq!(solver.solver_builds(), 2);
}
