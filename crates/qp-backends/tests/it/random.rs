//! Property tests (proptest, fixed seed, shrinking) on random strictly convex problems:
//!
//! * the controller's shape: `u` in R^7..9, one slack per soft task (1..3), joint-limit rows on a
//!   single variable, task rows `a . u + delta_m >= b` with `|a|` up to ~500, a priority chain,
//!   vanishing-gradient task rows, all-zero rows that hold, duplicated and nearly parallel rows
//!   (5 to 30 rows in all). Feasible by construction (`u = 0`, large slacks along the chain);
//! * a general shape: dense `P = M M' + 0.1 I`, inequalities, equalities and bounds built around a
//!   random point that satisfies them all.
//!
//! Checked: `optimal`, the KKT conditions (tolerances in `common::assert_kkt`), slacks `>= -1e-9`
//! at the optimum of the controller's QP (docs/method.md#one-qp-for-all-tasks), warm-started solves equal to cold
//! ones (1e-8), and agreement between the backends when both are compiled in
//! (`common::assert_agree`: objective and `P`-norm distance).
// Every test here runs on a backend; without one the file is empty.
#![cfg(any(feature = "active-set", feature = "clarabel"))]

use crate::common;

use common::{assert_kkt, Controller, Problem};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed};

fn config(cases: u32, seed: u64) -> Config {
    Config {
        cases,
        rng_seed: RngSeed::Fixed(seed),
        failure_persistence: None,
        ..Config::default()
    }
}

/// A task's data: `a` (length n_u) and `b`, or a vanishing gradient (`a = 0`, `b = 0`).
type Task = (Vec<f64>, f64, bool);
/// A duplicated row: which row, a positive factor, a tiny perturbation of its `u` part.
type Dup = (usize, f64, f64);

prop_compose! {
    fn controller_problem()(n_u in 7_usize..=9, n_d in 1_usize..=3)(
        joints in prop::collection::vec((-1.0_f64..1.0, -3.0_f64..-0.05), n_u),
        tasks in prop::collection::vec((prop::collection::vec(-300.0_f64..300.0, n_u), -50.0_f64..50.0, prop::bool::weighted(0.2)), n_d),
        kappas in prop::collection::vec(1.5_f64..20.0, n_d - 1),
        l in 0.1_f64..100.0,
        dups in prop::collection::vec((0_usize..1000, prop::sample::select(vec![1.0, 2.5, 1e-2, 1e2]), -1e-9_f64..1e-9), 0..6),
        zeros in prop::collection::vec(0.0_f64..1.0, 0..3),
        n_u in Just(n_u), n_d in Just(n_d),
    ) -> (Problem, usize) {
        build_controller(n_u, n_d, l, &joints, &tasks, &kappas, &dups, &zeros)
    }
}

#[allow(clippy::too_many_arguments)]
fn build_controller(
    n_u: usize,
    n_d: usize,
    l: f64,
    joints: &[(f64, f64)],
    tasks: &[Task],
    kappas: &[f64],
    dups: &[Dup],
    zeros: &[f64],
) -> (Problem, usize) {
    let c = Controller { n_u, n_d, l };
    let mut p = c.base();
    for (i, &(a, b)) in joints.iter().enumerate() {
        let (row, h) = c.joint_row(i, a, b);
        p = p.leq(&row, h);
    }
    for (m, (a, b, vanishing)) in tasks.iter().enumerate() {
        let (row, h) = if *vanishing {
            c.task_row(&vec![0.0; n_u], m, 0.0)
        } else {
            c.task_row(a, m, *b)
        };
        p = p.leq(&row, h);
    }
    for (i, &kappa) in kappas.iter().enumerate() {
        p = p.leq(&c.priority_row(i, i + 1, kappa), 0.0);
    }
    let n = c.n();
    for &(which, factor, eps) in dups {
        let r = which % p.m_ineq();
        let mut row: Vec<f64> = p.g[r * n..(r + 1) * n].iter().map(|v| v * factor).collect();
        for (j, v) in row.iter_mut().enumerate().take(n_u) {
            *v += eps * (1.0 + j as f64);
        }
        let h = p.h[r] * factor;
        p = p.leq(&row, h);
    }
    for &h in zeros {
        p = p.leq(&vec![0.0; n], h);
    }
    (p, n_u)
}

prop_compose! {
    fn general_problem()(n in 2_usize..=12, m in 0_usize..=20, m_eq in 0_usize..=3)(
        m_entries in prop::collection::vec(-1.0_f64..1.0, n * n),
        q in prop::collection::vec(-10.0_f64..10.0, n),
        x_f in prop::collection::vec(-2.0_f64..2.0, n),
        g in prop::collection::vec(-5.0_f64..5.0, m * n),
        slack in prop::collection::vec(prop::sample::select(vec![0.0, 0.1, 1.0, 3.0]), m),
        a in prop::collection::vec(-1.0_f64..1.0, m_eq * n),
        bounds in prop::option::of(prop::collection::vec((0.0_f64..1.0, 0.0_f64..1.0), n)),
        n in Just(n), m in Just(m), m_eq in Just(m_eq),
    ) -> Problem {
        let mut p = vec![0.0; n * n];
        for i in 0..n {
            for j in 0..n {
                p[i * n + j] = (0..n).map(|k| m_entries[i * n + k] * m_entries[j * n + k]).sum::<f64>() + if i == j { 0.1 } else { 0.0 };
            }
        }
        let mut prob = Problem::new(p, q);
        for r in 0..m {
            let row = &g[r * n..(r + 1) * n];
            let gx: f64 = row.iter().zip(&x_f).map(|(a, b)| a * b).sum();
            prob = prob.leq(row, gx + slack[r]);
        }
        for r in 0..m_eq {
            let row = &a[r * n..(r + 1) * n];
            let ax: f64 = row.iter().zip(&x_f).map(|(a, b)| a * b).sum();
            prob = prob.eq(row, ax);
        }
        if let Some(b) = bounds {
            let lb = x_f.iter().zip(&b).map(|(x, (lo, _))| x - lo).collect();
            let ub = x_f.iter().zip(&b).map(|(x, (_, hi))| x + hi).collect();
            prob = prob.bounds(lb, ub);
        }
        prob
    }
}

#[cfg(feature = "active-set")]
mod active_set {
    use super::*;
    use common::same_x;
    use qp_backends::{ActiveSetSettings, ActiveSetSolver, QpSolution, QpSolver, QpStatus};

    fn cold() -> ActiveSetSettings {
        ActiveSetSettings {
            warm_start: false,
            ..Default::default()
        }
    }

    proptest! {
        #![proptest_config(config(192, 0x5eed_0001))]

        #[test]
        fn controller_shape_is_solved_to_kkt((prob, n_u) in controller_problem(), shift in -1.0_f64..1.0) {
            let (info, sol) = prob.solve_with::<ActiveSetSolver>(cold());
            prop_assert_eq!(info.status, QpStatus::Optimal);
            assert_kkt("controller", &prob, &sol);
            for &d in &sol.x[n_u..] {
                prop_assert!(d >= -1e-9, "negative slack {d}");
            }
            // Warm start: solve, perturb the task right-hand sides, solve again; compare with cold.
            let mut moved = prob.clone();
            for h in moved.h.iter_mut().filter(|h| **h != 0.0) {
                *h += 0.01 * shift;
            }
            let mut solver = ActiveSetSolver::new(prob.dims(), ActiveSetSettings::default()).unwrap();
            let mut warm = QpSolution::new(prob.dims());
            solver.solve(&prob.as_ref(), &mut warm).unwrap();
            let info_w = solver.solve(&moved.as_ref(), &mut warm).unwrap();
            let (info_c, cold_sol) = moved.solve_with::<ActiveSetSolver>(cold());
            prop_assert_eq!(info_w.status, info_c.status);
            prop_assert!(same_x(&warm.x, &cold_sol.x, 1e-8), "warm {:?} cold {:?}", warm.x, cold_sol.x);
        }
    }

    proptest! {
        #![proptest_config(config(192, 0x5eed_0002))]

        #[test]
        fn general_shape_is_solved_to_kkt(prob in general_problem()) {
            let (info, sol) = prob.solve_with::<ActiveSetSolver>(Default::default());
            prop_assert_eq!(info.status, QpStatus::Optimal);
            assert_kkt("general", &prob, &sol);
        }
    }
}

#[cfg(feature = "clarabel")]
mod clarabel {
    use super::*;
    use qp_backends::{ClarabelSolver, QpStatus};

    proptest! {
        #![proptest_config(config(48, 0x5eed_0004))]

        #[test]
        fn controller_shape_is_solved_to_kkt((prob, _n_u) in controller_problem()) {
            let (info, sol) = prob.solve_with::<ClarabelSolver>(Default::default());
            prop_assert_eq!(info.status, QpStatus::Optimal);
            assert_kkt("controller", &prob, &sol);
        }

        #[test]
        fn general_shape_is_solved_to_kkt(prob in general_problem()) {
            let (info, sol) = prob.solve_with::<ClarabelSolver>(Default::default());
            prop_assert_eq!(info.status, QpStatus::Optimal);
            assert_kkt("general", &prob, &sol);
        }
    }
}

#[cfg(all(feature = "active-set", feature = "clarabel"))]
mod agreement {
    use super::*;
    use qp_backends::{ActiveSetSolver, ClarabelSolver, QpStatus};

    fn agree(prob: &Problem) -> Result<(), TestCaseError> {
        let (ia, sa) = prob.solve_with::<ActiveSetSolver>(Default::default());
        let (ic, sc) = prob.solve_with::<ClarabelSolver>(Default::default());
        prop_assert_eq!(ia.status, QpStatus::Optimal);
        prop_assert_eq!(ic.status, QpStatus::Optimal);
        common::assert_agree("random", prob, (ia.objective, &sa.x), (ic.objective, &sc.x));
        Ok(())
    }

    proptest! {
        #![proptest_config(config(64, 0x5eed_0003))]

        #[test]
        fn backends_agree_on_the_controller_shape((prob, _n_u) in controller_problem()) {
            agree(&prob)?;
        }

        #[test]
        fn backends_agree_on_the_general_shape(prob in general_problem()) {
            agree(&prob)?;
        }
    }
}
