//! `ActiveSetSolver::solve` allocates nothing after setup: checked with the counting allocator on
//! warm and cold solves, a changed dense Hessian, equalities and bounds, an infeasible problem and
//! a refused (bad) input.
#![cfg(feature = "active-set")]

mod common;

use common::{controller_problem, Problem};
use qp_backends::{ActiveSetSettings, ActiveSetSolver, QpSolution, QpSolver, QpStatus};

#[global_allocator]
static ALLOC: test_kit::CountingAllocator = test_kit::CountingAllocator;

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
