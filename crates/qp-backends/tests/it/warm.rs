//! Warm starts of the active-set backend: the same answers as cold solves along a control-loop
//! sequence, no dual iteration when the active set does not change, recovery from a wrong guess,
//! and the iteration cap as a status with a finite `x`.
#![cfg(feature = "active-set")]

use crate::common;

use common::{assert_kkt, controller_problem, controller_problem_moved, same_x, Problem};
use qp_backends::{
    ActiveSetSettings, ActiveSetSolver, AnySettings, AnySolver, Backend, BoundState, QpError,
    QpSolution, QpSolver, QpStatus,
};
use test_kit::SplitMix64;

/// A warm solve's `status` and `sol` against a fresh cold solve of `prob`: the same status, and
/// for an optimal one the KKT conditions and the same `x` (1e-9).
fn assert_matches_cold(what: &str, prob: &Problem, status: QpStatus, sol: &QpSolution) {
    let (info_c, sol_c) = prob.solve_with::<ActiveSetSolver>(cold());
    assert_eq!(status, info_c.status, "{what}");
    if status == QpStatus::Optimal {
        assert_kkt(what, prob, sol);
        assert!(
            same_x(&sol.x, &sol_c.x, 1e-9),
            "{what}: {:?} vs {:?}",
            sol.x,
            sol_c.x
        );
    }
}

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
        assert_eq!(info.status, QpStatus::Optimal, "step {k}");
        assert_matches_cold(&format!("step {k}"), &prob, info.status, &sol);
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

/// A moving robot: the task rows' entries change a little along with the right-hand sides. The
/// warm start must still take the remembered working set with no dual iteration (its factor is
/// recomputed for the new normals: a stale factor would fail the check and cost iterations) and
/// agree with a cold solve.
#[test]
fn changed_rows_with_the_same_active_set_need_no_dual_iteration() {
    run_moving_robot(false);
}

/// The problem of step `k` of the moving robot.
fn moved(k: usize) -> Problem {
    controller_problem_moved(1e-3 * k as f64, 1e-4 * k as f64)
}

/// 49 steps of the moving robot from a solved start, each warm-started (with the last solution
/// handed back through `warm_start_from` when `hand_back`), each Optimal with no dual iteration
/// and the cold answer; returns the solver and the last solution.
fn run_moving_robot(hand_back: bool) -> (ActiveSetSolver, QpSolution) {
    let dims = controller_problem(0.0).dims();
    let mut solver = ActiveSetSolver::new(dims, ActiveSetSettings::default()).unwrap();
    let mut sol = QpSolution::new(dims);
    solver
        .solve(&controller_problem(0.0).as_ref(), &mut sol)
        .unwrap();
    for k in 1..50 {
        let prob = moved(k);
        if hand_back {
            solver.warm_start_from(&sol.clone());
        }
        let info = solver.solve(&prob.as_ref(), &mut sol).unwrap();
        assert_eq!(info.status, QpStatus::Optimal, "step {k}");
        assert_eq!(info.iterations, 0, "step {k}");
        assert_matches_cold(&format!("step {k}"), &prob, info.status, &sol);
    }
    (solver, sol)
}

/// A control loop that hands every solution back with `warm_start_from` (as cbf-core's controller
/// does) gets the solver's own warm start: no dual iteration while the active set holds, and the
/// cold answers (this part passes whether or not the solver keeps its remembered ids: it checks
/// the behaviour, the bench the saving). A guess with one more row claimed active is another
/// working set and must be the one tried: on the same problem it fails its check and costs dual
/// iterations, where the remembered set would cost none.
#[test]
fn handing_back_the_last_solution_is_the_solvers_own_warm_start() {
    let (mut solver, mut sol) = run_moving_robot(true);
    let prob = moved(49);
    let mut guess = sol.clone();
    let inactive = guess.active_ineq.iter().position(|&a| !a).unwrap();
    guess.active_ineq[inactive] = true;
    solver.warm_start_from(&guess);
    let info = solver.solve(&prob.as_ref(), &mut sol).unwrap();
    assert_matches_cold("another guess", &prob, info.status, &sol);
    assert!(info.iterations > 0, "the handed-back guess was not tried");
    assert!(
        !sol.active_ineq[inactive],
        "row {inactive} is not active at the optimum"
    );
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

/// Switches a bound or right-hand side off (to the infinite `off`) when it is finite, else on.
fn toggle(value: &mut f64, off: f64, on: f64) {
    *value = if value.is_finite() { off } else { on };
}

/// The caches behind a warm solve (the constraint list refreshed in place, the guess's factor
/// reused) must follow every kind of change a caller can make between two solves. A random walk
/// over one problem (an equality, bounds, an all-zero row, dense and single-variable rows) changes
/// one thing per solve: a right-hand side, a row's entries, a bound, a row switched off (`h = inf`)
/// or on, a bound removed or restored, the all-zero row's sign, a row turned all-zero or back,
/// `P`. After every change the warm
/// solver must give the status and `x` of a fresh cold solve (1e-9).
#[test]
fn cached_structure_follows_every_kind_of_change() {
    let n = 5;
    let base = Problem::diagonal(&[2.0, 2.0, 2.0, 20.0, 20.0], vec![0.3, -0.2, 0.1, 0.0, 0.0])
        .eq(&[1.0, 1.0, 0.0, 0.0, 0.0], 0.4)
        .leq(&[-3.0, 1.0, -2.0, -1.0, 0.0], -2.0)
        .leq(&[0.0, 0.0, 0.0, 1.0, -0.1], 0.0)
        .leq(&[0.0, 0.0, -4.0, 0.0, 0.0], -1.0)
        .leq(&[0.0; 5], 1.0)
        .bounds(vec![-1.0; 5], vec![1.0; 5]);
    let dims = base.dims();
    let mut warm = ActiveSetSolver::new(dims, ActiveSetSettings::default()).unwrap();
    let mut sol = QpSolution::new(dims);
    let mut prob = base.clone();
    let mut rng = SplitMix64::new(0x5eed_cace);
    let mut kinds_seen = [0_u32; 9];
    for step in 0..600 {
        let kind = (rng.next_u64() % 9) as usize;
        kinds_seen[kind] += 1;
        let pick = |rng: &mut SplitMix64, len: usize| (rng.next_u64() % len as u64) as usize;
        let wiggle = |rng: &mut SplitMix64| (rng.next_u64() % 2001) as f64 / 1000.0 - 1.0;
        match kind {
            0 => {
                let i = pick(&mut rng, 3);
                prob.h[i] = base.h[i] + wiggle(&mut rng);
            }
            1 => prob.b[0] = base.b[0] + 0.5 * wiggle(&mut rng),
            2 => {
                let i = pick(&mut rng, n);
                prob.g[i] = base.g[i] + wiggle(&mut rng);
            }
            3 => {
                let i = pick(&mut rng, n);
                let on = -1.0 + 0.5 * wiggle(&mut rng);
                toggle(&mut prob.lb.as_mut().unwrap()[i], f64::NEG_INFINITY, on);
            }
            4 => {
                let i = pick(&mut rng, n);
                let on = 1.0 + 0.5 * wiggle(&mut rng);
                toggle(&mut prob.ub.as_mut().unwrap()[i], f64::INFINITY, on);
            }
            5 => {
                let i = pick(&mut rng, 3);
                toggle(&mut prob.h[i], f64::INFINITY, base.h[i]);
            }
            6 => prob.h[3] = if prob.h[3] >= 0.0 { -1.0 } else { 1.0 },
            7 => {
                let row = &mut prob.g[n..2 * n];
                if row.iter().any(|&v| v != 0.0) {
                    row.fill(0.0);
                } else {
                    row.copy_from_slice(&base.g[n..2 * n]);
                }
            }
            _ => {
                let i = pick(&mut rng, 3);
                prob.p[i * n + i] = 2.0 + wiggle(&mut rng);
            }
        }
        let info = warm.solve(&prob.as_ref(), &mut sol).unwrap();
        assert_matches_cold(
            &format!("step {step} (change {kind})"),
            &prob,
            info.status,
            &sol,
        );
    }
    assert!(kinds_seen.iter().all(|&k| k > 30), "{kinds_seen:?}");
}

/// A row that binds nothing (`h = +inf`) is left out without being normalised, but its entries
/// are still checked: a NaN in it is an error naming it. Whether its entries changed while it was
/// off or came back to the ones it had, and whether it was ever normalised before, the warm solve
/// that switches it back on gives the cold solve's status and `x`.
#[test]
fn rows_switched_off_are_checked_and_normalised_once_they_bind() {
    let base = Problem::diagonal(&[2.0, 2.0, 2.0, 20.0, 20.0], vec![0.3, -0.2, 0.1, 0.0, 0.0])
        .leq(&[-3.0, 1.0, -2.0, -1.0, 0.0], -2.0)
        .leq(&[0.0, 0.0, 0.0, 1.0, -0.1], 0.0)
        .leq(&[1.0, -2.0, 0.0, 0.0, 0.5], -0.5)
        .bounds(vec![-1.0; 5], vec![1.0; 5]);
    // (what, the change, whether the solve must fail)
    type Change = (&'static str, fn(&mut Problem), bool);
    let steps: [Change; 9] = [
        ("row 0 off", |p| p.h[0] = f64::INFINITY, false),
        (
            "row 0 changed while off",
            |p| p.g[..5].copy_from_slice(&[-1.0, 2.0, -2.0, 0.5, 0.0]),
            false,
        ),
        ("a NaN in row 0 while off", |p| p.g[2] = f64::NAN, true),
        ("row 0 changed back while off", |p| p.g[2] = -2.0, false),
        (
            "row 0 on with its entries of the last solve",
            |p| p.h[0] = -2.0,
            false,
        ),
        ("row 0 off again", |p| p.h[0] = f64::INFINITY, false),
        (
            "row 0 changed while off",
            |p| p.g[..5].copy_from_slice(&[0.5, 0.0, -3.0, 0.0, 1.0]),
            false,
        ),
        (
            "row 0 on with its entries changed",
            |p| p.h[0] = -1.5,
            false,
        ),
        (
            "row 2 on, never normalised before",
            |p| p.h[2] = -0.5,
            false,
        ),
    ];
    let mut prob = base.clone();
    prob.h[2] = f64::INFINITY;
    let mut warm = ActiveSetSolver::new(prob.dims(), ActiveSetSettings::default()).unwrap();
    let mut sol = QpSolution::new(prob.dims());
    let info = warm.solve(&prob.as_ref(), &mut sol).unwrap();
    assert_matches_cold("row 2 off from the start", &prob, info.status, &sol);
    for (what, change, fails) in steps {
        change(&mut prob);
        match warm.solve(&prob.as_ref(), &mut sol) {
            Err(QpError::NonFiniteMatrix {
                what: "G",
                row: 0,
                col: 2,
                ..
            }) if fails => {}
            Ok(info) if !fails => assert_matches_cold(what, &prob, info.status, &sol),
            other => panic!("{what}: {other:?}"),
        }
    }
}

/// `continues_from_last_solve` says what `run_moving_robot(false)` shows: with `warm_start` on,
/// the solver starts from its own last working set unasked (no dual iteration on any of the 49
/// moving steps). With it off, it says it does not, and indeed the same sequence then costs dual
/// iterations. `AnySolver` answers for the backend it runs (Clarabel has no warm start).
#[test]
fn continues_from_last_solve_says_whether_warm_start_is_on() {
    let (solver, _) = run_moving_robot(false);
    assert!(solver.continues_from_last_solve());
    let dims = controller_problem(0.0).dims();
    let mut off = ActiveSetSolver::new(dims, cold()).unwrap();
    assert!(!off.continues_from_last_solve());
    let mut sol = QpSolution::new(dims);
    off.solve(&controller_problem(0.0).as_ref(), &mut sol)
        .unwrap();
    let info = off.solve(&moved(1).as_ref(), &mut sol).unwrap();
    assert_eq!(info.status, QpStatus::Optimal);
    assert!(
        info.iterations > 0,
        "a solve without warm start starts cold"
    );

    let any = |settings: AnySettings| AnySolver::new(dims, settings).unwrap();
    let active_set = AnySettings::for_backend(Backend::ActiveSet);
    assert!(any(active_set.clone()).continues_from_last_solve());
    let active_set_cold = AnySettings {
        active_set: cold(),
        ..active_set
    };
    assert!(!any(active_set_cold).continues_from_last_solve());
    #[cfg(feature = "clarabel")]
    assert!(!any(AnySettings::for_backend(Backend::Clarabel)).continues_from_last_solve());
}

/// `supports_warm_start`: the active-set backend takes a guess whatever its own `warm_start`
/// setting (a guess handed to a solver with the setting off turns a cold solve into one without
/// dual iterations); `AnySolver` answers per backend, Clarabel `false`, and the warm-start calls
/// on Clarabel change nothing (the same answer bit for bit as a solver never handed a guess).
#[test]
fn supports_warm_start_says_whether_a_guess_is_used() {
    let dims = controller_problem(0.0).dims();
    let mut sol = QpSolution::new(dims);
    let mut off = ActiveSetSolver::new(dims, cold()).unwrap();
    assert!(off.supports_warm_start());
    off.solve(&moved(1).as_ref(), &mut sol).unwrap();
    let guess = sol.clone();
    off.solve(&controller_problem(0.0).as_ref(), &mut sol)
        .unwrap();
    off.warm_start_from(&guess);
    let handed = off.solve(&moved(1).as_ref(), &mut sol).unwrap();
    assert_eq!((handed.status, handed.iterations), (QpStatus::Optimal, 0));
    let cold_again = off.solve(&moved(1).as_ref(), &mut sol).unwrap();
    assert!(
        cold_again.iterations > 0,
        "the setting off: no memory of its own"
    );

    let any = |backend| AnySolver::new(dims, AnySettings::for_backend(backend)).unwrap();
    assert!(any(Backend::ActiveSet).supports_warm_start());
    #[cfg(feature = "clarabel")]
    {
        let mut clarabel = any(Backend::Clarabel);
        assert!(!clarabel.supports_warm_start());
        let mut plain = any(Backend::Clarabel);
        let mut plain_sol = QpSolution::new(dims);
        for k in 0..3 {
            let prob = moved(k);
            clarabel.warm_start_from(&guess);
            if k == 1 {
                clarabel.reset_warm_start();
            }
            let a = clarabel.solve(&prob.as_ref(), &mut sol).unwrap();
            let b = plain.solve(&prob.as_ref(), &mut plain_sol).unwrap();
            assert_eq!(a, b, "step {k}");
            assert_eq!(sol, plain_sol, "step {k}");
        }
    }
}

/// The controller's QP for a chain of `n_task` soft tasks (each on its own level): task rows that
/// pull `u` apart (their directions turn with `phase`), the chain's priority rows
/// `delta_i - delta_{i+1} / kappa <= 0`, the other pairs switched off (`h = +inf`, as the
/// controller writes the rows the chain implies), and bounds on `u`. `coupling` adds off-diagonal
/// entries to `P`'s `u` block (a dense `P`).
fn chain_problem(n_task: usize, phase: f64, coupling: f64) -> Problem {
    let c = common::Controller {
        n_u: 7,
        n_d: n_task,
        l: 1000.0,
    };
    let mut p = c.base();
    for i in 0..c.n_u - 1 {
        p.p[i * c.n() + i + 1] = coupling;
        p.p[(i + 1) * c.n() + i] = coupling;
    }
    for m in 0..n_task {
        let angle = phase + 2.0 * std::f64::consts::PI * m as f64 / n_task as f64;
        let a: Vec<f64> = (0..c.n_u)
            .map(|j| (angle + 0.7 * j as f64).sin() * (1.0 + 0.1 * j as f64))
            .collect();
        let (row, h) = c.task_row(&a, m, 0.05 + 0.005 * m as f64);
        p = p.leq(&row, h);
    }
    for i in 0..n_task {
        for j in i + 1..n_task {
            let h = if j == i + 1 { 0.0 } else { f64::INFINITY };
            p = p.leq(&c.priority_row(i, j, 2.7), h);
        }
    }
    let mut lb = vec![-0.4; c.n()];
    let mut ub = vec![0.4; c.n()];
    for k in c.n_u..c.n() {
        (lb[k], ub[k]) = (f64::NEG_INFINITY, f64::INFINITY);
    }
    p.bounds(lb, ub)
}

/// A deep chain of priority rows moving step by step: the warm path (its guess of about `n`
/// rows, most of them two-entry priority rows and bounds, factored with their sparse columns and
/// the factor's envelope) gives the cold answers, under a diagonal `P` (sparse columns) and a
/// dense one (dense columns), and takes the guess on most steps.
#[test]
fn deep_chains_of_priority_rows_warm_solve_as_cold_ones() {
    for (coupling, what) in [(0.0, "diagonal P"), (0.3, "dense P")] {
        let dims = chain_problem(8, 0.0, coupling).dims();
        let mut warm = ActiveSetSolver::new(dims, ActiveSetSettings::default()).unwrap();
        let mut sol = QpSolution::new(dims);
        let mut guessed = 0;
        for k in 0..120 {
            let prob = chain_problem(8, 2e-3 * k as f64, coupling);
            let info = warm.solve(&prob.as_ref(), &mut sol).unwrap();
            assert_eq!(info.status, QpStatus::Optimal, "{what}, step {k}");
            // The chain's slacks grow by kappa per level: x spans three decades, and the two
            // paths agree to the primal tolerance relative to the largest entry.
            let (info_c, sol_c) = prob.solve_with::<ActiveSetSolver>(cold());
            assert_eq!(info_c.status, QpStatus::Optimal, "{what}, step {k}");
            assert_kkt(&format!("{what}, step {k}"), &prob, &sol);
            assert!(
                same_x(&sol.x, &sol_c.x, 1e-8),
                "{what}, step {k}: {:?} vs {:?}",
                sol.x,
                sol_c.x
            );
            let active = sol.active_ineq.iter().filter(|&&a| a).count()
                + sol
                    .active_box
                    .iter()
                    .filter(|&&b| b != BoundState::Free)
                    .count();
            if info.iterations == 0 && active >= 8 {
                guessed += 1;
            }
        }
        assert!(
            guessed >= 100,
            "{what}: {guessed} of 120 steps took the guess"
        );
    }
}
