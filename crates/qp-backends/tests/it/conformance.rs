//! The conformance suite: every enabled backend solves the same problems; optimal answers are
//! checked against the KKT conditions (tolerances in `common::assert_kkt`), hand-computed
//! minimisers where they are known (to `1e-7` relative), and the statuses of infeasible problems
//! (never `optimal`). With both backends compiled in, they must agree on the objective and on `x` in
//! the `P`-norm (`common::assert_agree`).
// Every test here runs on a backend; without one the file is empty.
#![cfg(any(feature = "active-set", feature = "clarabel"))]

use crate::common;

use common::{check_outcome, controller_problem, same_x, Controller, Problem};
use qp_backends::{QpSolver, QpStatus};

/// One problem of the suite, its expected status and, when known by hand, its minimiser.
struct Case {
    name: &'static str,
    prob: Problem,
    status: QpStatus,
    x: Option<Vec<f64>>,
}

fn case(name: &'static str, prob: Problem, status: QpStatus, x: Option<Vec<f64>>) -> Case {
    Case {
        name,
        prob,
        status,
        x,
    }
}

const INF: f64 = f64::INFINITY;

fn eye(n: usize) -> Vec<f64> {
    (0..n * n)
        .map(|k| if k / n == k % n { 1.0 } else { 0.0 })
        .collect()
}

/// The controller's problem with the joint-limit rows given as box bounds instead.
fn controller_with_bounds() -> Problem {
    let full = controller_problem(0.0);
    let n = full.n;
    let mut p = Problem::new(full.p.clone(), full.q.clone());
    let mut lb = vec![-INF; n];
    let mut ub = vec![INF; n];
    for r in 0..full.m_ineq() {
        let row = &full.g[r * n..(r + 1) * n];
        let nz: Vec<usize> = (0..n).filter(|&j| row[j] != 0.0).collect();
        if let [j] = nz[..] {
            // row[j] * x_j <= h
            let bound = full.h[r] / row[j];
            if row[j] > 0.0 {
                ub[j] = ub[j].min(bound);
            } else {
                lb[j] = lb[j].max(bound);
            }
        } else {
            p = p.leq(row, full.h[r]);
        }
    }
    p.bounds(lb, ub)
}

fn suite() -> Vec<Case> {
    use QpStatus::{Infeasible, Optimal};
    let c = Controller {
        n_u: 7,
        n_d: 3,
        l: 10.0,
    };
    let mut vanishing = controller_problem(0.0);
    // A task on its target: a = 0, b = 0, i.e. the row 0 >= -delta_0.
    let (row, h) = c.task_row(&[0.0; 7], 0, 0.0);
    vanishing = vanishing.leq(&row, h);
    let mut safety_clash = c.base();
    let a = [1.0, 2.0, -1.0, 0.5, 0.0, 3.0, 1.0];
    let neg: Vec<f64> = a.iter().map(|v| -v).collect();
    let pad = |v: &[f64]| -> Vec<f64> { v.iter().copied().chain([0.0; 3]).collect() };
    safety_clash = safety_clash.geq(&pad(&a), 1.0).geq(&pad(&neg), 1.0);
    vec![
        // x = -P^{-1} q = -(1, 7)/11 (P^{-1} = [[3, -1], [-1, 4]] / 11).
        case(
            "unconstrained",
            Problem::new(vec![4.0, 1.0, 1.0, 3.0], vec![1.0, 2.0]),
            Optimal,
            Some(vec![-1.0 / 11.0, -7.0 / 11.0]),
        ),
        case(
            "one active row",
            Problem::new(eye(2), vec![0.0; 2]).geq(&[1.0, 1.0], 2.0),
            Optimal,
            Some(vec![1.0, 1.0]),
        ),
        case("controller rows", controller_problem(0.0), Optimal, None),
        case("controller bounds", controller_with_bounds(), Optimal, None),
        case("controller vanishing gradient", vanishing, Optimal, None),
        case(
            "zero rows that hold",
            Problem::new(eye(2), vec![-1.0, -1.0])
                .leq(&[0.0, 0.0], 0.5)
                .leq(&[0.0, 0.0], 0.0),
            Optimal,
            Some(vec![1.0, 1.0]),
        ),
        case(
            "duplicated rows",
            Problem::new(eye(2), vec![0.0; 2])
                .geq(&[1.0, 1.0], 2.0)
                .geq(&[1.0, 1.0], 2.0)
                .geq(&[2.0, 2.0], 4.0)
                .geq(&[1.0, 1.0], 2.0),
            Optimal,
            Some(vec![1.0, 1.0]),
        ),
        case(
            "nearly parallel rows",
            Problem::new(eye(2), vec![0.0; 2])
                .geq(&[1.0, 1.0], 2.0)
                .geq(&[1.0, 1.0 + 1e-9], 2.0)
                .geq(&[1.0 + 1e-12, 1.0], 2.0),
            Optimal,
            Some(vec![1.0, 1.0]),
        ),
        case(
            "many rows active at one point",
            Problem::new(eye(3), vec![0.0; 3])
                .geq(&[1.0, 0.0, 0.0], 1.0)
                .geq(&[0.0, 1.0, 0.0], 1.0)
                .geq(&[0.0, 0.0, 1.0], 1.0)
                .geq(&[1.0, 1.0, 1.0], 3.0)
                .geq(&[1.0, 1.0, 0.0], 2.0)
                .geq(&[0.0, 1.0, 1.0], 2.0),
            Optimal,
            Some(vec![1.0, 1.0, 1.0]),
        ),
        case(
            "equalities, rows and bounds with dense P",
            Problem::new(
                vec![3.0, 1.0, 0.5, 1.0, 2.0, 0.2, 0.5, 0.2, 1.5],
                vec![-1.0, 2.0, -3.0],
            )
            .eq(&[1.0, 1.0, 1.0], 1.0)
            .leq(&[1.0, -1.0, 0.0], 0.2)
            .bounds(vec![0.0, 0.0, 0.0], vec![0.6, 1.0, 0.7]),
            Optimal,
            None,
        ),
        // x2 is free with minimiser 5; x1 is fixed at 1 by lb = ub.
        case(
            "fixed variable",
            Problem::new(eye(2), vec![-5.0, -5.0]).bounds(vec![1.0, -INF], vec![1.0, INF]),
            Optimal,
            Some(vec![1.0, 5.0]),
        ),
        case(
            "infinite rhs and bounds",
            Problem::new(eye(2), vec![-1.0, 2.0])
                .leq(&[1.0, 1.0], INF)
                .bounds(vec![-INF, -INF], vec![INF, INF]),
            Optimal,
            Some(vec![1.0, -2.0]),
        ),
        case(
            "redundant equalities",
            Problem::new(eye(2), vec![0.0; 2])
                .eq(&[1.0, 1.0], 1.0)
                .eq(&[1.0, 1.0], 1.0)
                .eq(&[2.0, 2.0], 2.0),
            Optimal,
            Some(vec![0.5, 0.5]),
        ),
        case(
            "zero row that fails",
            Problem::new(eye(2), vec![0.0; 2]).leq(&[0.0, 0.0], -1.0),
            Infeasible,
            None,
        ),
        case(
            "contradictory rows",
            Problem::new(eye(2), vec![0.0; 2])
                .leq(&[1.0, 0.0], -1.0)
                .geq(&[1.0, 0.0], 1.0),
            Infeasible,
            None,
        ),
        case(
            "row against bound",
            Problem::new(eye(2), vec![0.0; 2])
                .geq(&[1.0, 0.0], 2.0)
                .bounds(vec![-INF, -INF], vec![1.0, INF]),
            Infeasible,
            None,
        ),
        case(
            "inconsistent equalities",
            Problem::new(eye(2), vec![0.0; 2])
                .eq(&[1.0, 1.0], 1.0)
                .eq(&[1.0, 1.0], 2.0),
            Infeasible,
            None,
        ),
        case(
            "infeasible triangle",
            Problem::new(eye(2), vec![0.0; 2])
                .geq(&[1.0, 0.0], 1.0)
                .geq(&[0.0, 1.0], 1.0)
                .leq(&[1.0, 1.0], 1.0),
            Infeasible,
            None,
        ),
        case(
            "equality outside the box",
            Problem::new(eye(2), vec![0.0; 2])
                .eq(&[1.0, 0.0], 3.0)
                .bounds(vec![0.0, 0.0], vec![1.0, 1.0]),
            Infeasible,
            None,
        ),
        case("conflicting safety rows", safety_clash, Infeasible, None),
    ]
}

fn run_suite<S: QpSolver>(settings: S::Settings) {
    for c in suite() {
        let (info, sol) = c.prob.solve_with::<S>(settings.clone());
        check_outcome(c.name, &c.prob, &info, &sol, c.status);
        if let Some(x) = &c.x {
            assert!(
                same_x(x, &sol.x, 1e-7),
                "{}: x = {:?}, expected {x:?}",
                c.name,
                sol.x
            );
        }
    }
}

/// The suite run twice on one solver per case: the second solve (warm-started where the backend
/// can) must give the same answer as the first.
fn run_suite_twice<S: QpSolver>(settings: S::Settings) {
    for c in suite() {
        let mut solver = S::new(c.prob.dims(), settings.clone()).unwrap();
        let mut first = qp_backends::QpSolution::new(c.prob.dims());
        let mut second = first.clone();
        let i1 = solver.solve(&c.prob.as_ref(), &mut first).unwrap();
        let i2 = solver.solve(&c.prob.as_ref(), &mut second).unwrap();
        assert_eq!(i1.status, i2.status, "{}", c.name);
        assert!(
            same_x(&first.x, &second.x, 1e-9),
            "{}: {:?} vs {:?}",
            c.name,
            first.x,
            second.x
        );
    }
}

#[cfg(feature = "active-set")]
mod active_set {
    use super::*;
    use qp_backends::ActiveSetSolver;

    #[test]
    fn passes_the_suite() {
        run_suite::<ActiveSetSolver>(Default::default());
    }

    #[test]
    fn passes_the_suite_cold() {
        let settings = qp_backends::ActiveSetSettings {
            warm_start: false,
            ..Default::default()
        };
        run_suite::<ActiveSetSolver>(settings);
    }

    #[test]
    fn warm_start_repeats_the_answer() {
        run_suite_twice::<ActiveSetSolver>(Default::default());
    }
}

#[cfg(feature = "clarabel")]
mod clarabel {
    use super::*;
    use qp_backends::ClarabelSolver;

    #[test]
    fn passes_the_suite() {
        run_suite::<ClarabelSolver>(Default::default());
    }

    #[test]
    fn repeats_the_answer() {
        run_suite_twice::<ClarabelSolver>(Default::default());
    }

    /// The kept Clarabel solver does not stop the backend from moving to another thread (a
    /// controller running in its own thread owns one).
    #[test]
    fn is_send() {
        fn send<T: Send>() {}
        send::<ClarabelSolver>();
        send::<qp_backends::AnySolver>();
    }

    /// One solver through a sequence of the controller's QPs, each answer against a fresh
    /// solver's (same status, `x` within `1e-7 (1 + |x|)`) and the KKT conditions, and the builds
    /// counted: new numbers are updated in place, an entry turning zero or back (already in the
    /// pattern) too; an entry never nonzero before grows the pattern and a row switched off or
    /// on changes the rows handed over, and those solves build the Clarabel solver again.
    #[test]
    fn updates_in_place_and_rebuilds_on_a_new_structure() {
        let base = controller_problem(0.0);
        let n = base.n;
        let with = |f: &dyn Fn(&mut Problem)| {
            let mut p = common::controller_problem_moved(2e-3, 1e-4);
            f(&mut p);
            p
        };
        // Row 7 is the first task row (its slack is column 7); row 8 the second.
        let steps: Vec<(&str, Problem, u64)> = vec![
            ("first solve", base.clone(), 1),
            ("moved", common::controller_problem_moved(1e-3, 1e-4), 1),
            (
                "moved again",
                common::controller_problem_moved(2e-3, 1e-4),
                1,
            ),
            ("an entry turns zero", with(&|p| p.g[7 * n + 3] = 0.0), 1),
            ("the entry back", with(&|_| {}), 1),
            (
                "an entry new to the pattern",
                with(&|p| p.g[7 * n + 8] = -0.5),
                2,
            ),
            ("that entry zero again", with(&|_| {}), 2),
            ("a row switched off", with(&|p| p.h[8] = f64::INFINITY), 3),
            (
                "still off, moved",
                {
                    let mut p = common::controller_problem_moved(3e-3, 2e-4);
                    p.h[8] = f64::INFINITY;
                    p
                },
                3,
            ),
            ("the row back on", with(&|_| {}), 4),
            ("P changed", with(&|p| p.p[(n - 1) * n + n - 1] *= 3.0), 4),
            ("back to the start", base.clone(), 4),
        ];
        let mut solver = ClarabelSolver::new(base.dims(), Default::default()).unwrap();
        let mut sol = qp_backends::QpSolution::new(base.dims());
        for (what, prob, builds) in &steps {
            let info = solver.solve(&prob.as_ref(), &mut sol).unwrap();
            let (fresh_info, fresh) = prob.solve_with::<ClarabelSolver>(Default::default());
            assert_eq!(fresh_info.status, QpStatus::Optimal, "{what}");
            check_outcome(what, prob, &info, &sol, fresh_info.status);
            assert!(
                same_x(&sol.x, &fresh.x, 1e-7),
                "{what}: {:?} vs {:?}",
                sol.x,
                fresh.x
            );
            assert_eq!(solver.solver_builds(), *builds, "{what}");
        }
    }
}

#[cfg(all(feature = "active-set", feature = "clarabel"))]
#[test]
fn backends_agree_on_x_and_objective() {
    use qp_backends::{ActiveSetSolver, ClarabelSolver};
    for c in suite()
        .into_iter()
        .filter(|c| c.status == QpStatus::Optimal)
    {
        let (ia, sa) = c.prob.solve_with::<ActiveSetSolver>(Default::default());
        let (ic, sc) = c.prob.solve_with::<ClarabelSolver>(Default::default());
        common::assert_agree(
            c.name,
            &c.prob,
            (ia.objective, &sa.x),
            (ic.objective, &sc.x),
        );
    }
}
