//! Adversarial warm-start sequences for the active-set backend: the caches and shortcuts of the
//! warm path (the constraint list refreshed in place, the guess taken from the previous working
//! set's ids, the warm-start check's Gram factor reused while the list's epoch is unchanged) must
//! never turn into a wrong answer. Every `Optimal` answer is checked on the returned `x` against
//! the documented contract (every row within `primal_tol * (1 + |b|)` on the normalised rows,
//! evaluated here on the original rows), against the KKT conditions on the original data
//! (`common::assert_kkt`), against a fresh cold solve and, for well-conditioned data, against
//! Clarabel.
#![cfg(feature = "active-set")]
#![allow(clippy::needless_range_loop)] // index loops mirror the formulas.

use crate::common;

use common::{assert_kkt, same_x, Problem};
use qp_backends::{ActiveSetSettings, ActiveSetSolver, QpSolution, QpSolver, QpStatus};
use test_kit::SplitMix64;

/// The backend's default `primal_tol`, which the contract is stated in.
const PRIMAL_TOL: f64 = 1e-9;

/// The default settings without warm start.
fn cold() -> ActiveSetSettings {
    ActiveSetSettings {
        warm_start: false,
        ..Default::default()
    }
}

/// Euclidean norm.
fn norm(v: &[f64]) -> f64 {
    v.iter().map(|a| a * a).sum::<f64>().sqrt()
}
/// Dot product.
fn dotp(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// The largest violation of the documented contract by `x` and the row it is on, as a multiple of
/// the allowed slack `tol * (1 + |b|)` of the normalised row (`c'x <= h` normalised is
/// `c'x/|c| <= h/|c|`); the evaluation here is allowed `4 n eps (1 + |x|_inf)` of rounding.
fn contract_ratio(prob: &Problem, x: &[f64], tol: f64) -> (f64, String) {
    let n = prob.n;
    let xs = x.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    let round = 4.0 * n as f64 * f64::EPSILON * (1.0 + xs);
    let mut worst = (0.0_f64, String::new());
    let mut consider = |viol: f64, b: f64, what: String| {
        let r = (viol - round).max(0.0) / (tol * (1.0 + b.abs()));
        if r > worst.0 {
            worst = (r, what);
        }
    };
    for i in 0..prob.m_ineq() {
        if !prob.h[i].is_finite() {
            continue;
        }
        let g = &prob.g[i * n..(i + 1) * n];
        let nn = norm(g);
        if nn == 0.0 {
            continue;
        }
        consider(
            (dotp(g, x) - prob.h[i]) / nn,
            prob.h[i] / nn,
            format!("G{i}"),
        );
    }
    for i in 0..prob.m_eq() {
        let a = &prob.a[i * n..(i + 1) * n];
        let nn = norm(a);
        if nn == 0.0 {
            continue;
        }
        consider(
            ((dotp(a, x) - prob.b[i]) / nn).abs(),
            prob.b[i] / nn,
            format!("A{i}"),
        );
    }
    if let Some(lb) = &prob.lb {
        for i in 0..n {
            if lb[i].is_finite() {
                consider(lb[i] - x[i], lb[i], format!("lb{i}"));
            }
        }
    }
    if let Some(ub) = &prob.ub {
        for i in 0..n {
            if ub[i].is_finite() {
                consider(x[i] - ub[i], ub[i], format!("ub{i}"));
            }
        }
    }
    worst
}

/// A random unit vector of length `n`.
fn random_unit(rng: &mut SplitMix64, n: usize) -> Vec<f64> {
    let v: Vec<f64> = (0..n).map(|_| rng.uniform(-1.0, 1.0)).collect();
    let s = norm(&v);
    v.iter().map(|a| a / s).collect()
}

/// `u` turned by `angle` towards a random direction orthogonal to it.
fn turned(rng: &mut SplitMix64, u: &[f64], angle: f64) -> Vec<f64> {
    let mut w = random_unit(rng, u.len());
    let c = dotp(&w, u);
    for (wi, ui) in w.iter_mut().zip(u) {
        *wi -= c * ui;
    }
    let s = norm(&w);
    u.iter()
        .zip(&w)
        .map(|(ui, wi)| angle.cos() * ui + angle.sin() * wi / s)
        .collect()
}

const SCALES: [f64; 5] = [1e-6, 1e-3, 1.0, 1e3, 1e6];
const ANGLES: [f64; 5] = [1e-6, 1e-7, 1e-8, 1e-9, 1e-10];

/// A random strictly convex problem (4 to 9 variables; `P` diagonal or dense, it and `q` scaled by
/// 1e-6 to 1e6, which scales the multipliers against the absolute `dual_tol`) whose `2..=5` base
/// rows pass through one point `xc` and are violated at the unconstrained minimiser, so that they
/// bind. When `hard`, a base row may get a companion turned by 1e-6 to 1e-10 rad, or a nearly
/// opposed one (1e-3 to 1e-5 rad, a thin wedge whose apex needs huge multipliers), and every row
/// is scaled by 1e-6 to 1e6; otherwise the only companions are exact duplicates, all of norm 1
/// (well-conditioned data, for the comparison with Clarabel). The problems get 0 to 2 equalities
/// through `xc` (when `hard`, each may get a companion turned by 1e-2 to 1e-6 rad), half get some
/// finite bounds. Also returns whether `x` is well determined: not so with nearly parallel
/// equalities, along whose intersection answers within the primal tolerance may differ by
/// `primal_tol / angle`.
fn random_problem(rng: &mut SplitMix64, hard: bool) -> (Problem, bool) {
    let n = 4 + (rng.next_u64() % 6) as usize;
    let dense = rng.next_u64().is_multiple_of(2);
    let mut p = vec![0.0; n * n];
    if dense {
        let m: Vec<f64> = (0..n * n).map(|_| rng.uniform(-1.0, 1.0)).collect();
        for i in 0..n {
            for j in 0..n {
                p[i * n + j] = (0..n).map(|k| m[i * n + k] * m[j * n + k]).sum::<f64>();
            }
            p[i * n + i] += 0.5;
        }
    } else {
        for i in 0..n {
            p[i * n + i] = rng.uniform(0.5, 5.0);
        }
    }
    let xc: Vec<f64> = (0..n).map(|_| rng.uniform(-1.0, 1.0)).collect();
    // x0 far from xc: the rows through xc bind.
    let far: Vec<f64> = (0..n).map(|i| xc[i] + rng.uniform(-5.0, 5.0)).collect();
    let q: Vec<f64> = (0..n)
        .map(|i| -(0..n).map(|j| p[i * n + j] * far[j]).sum::<f64>())
        .collect();
    let f = 10f64.powi((rng.next_u64() % 13) as i32 - 6);
    let p: Vec<f64> = p.iter().map(|v| v * f).collect();
    let q: Vec<f64> = q.iter().map(|v| v * f).collect();
    let mut prob = Problem::new(p, q);
    let m_base = 2 + (rng.next_u64() % 4) as usize;
    let mut units = Vec::new();
    for _ in 0..m_base {
        let u = random_unit(rng, n);
        // Oriented so that `far` violates it: u.(far - xc) > 0 means far is outside u.x <= u.xc.
        let d: Vec<f64> = far.iter().zip(&xc).map(|(a, b)| a - b).collect();
        let u = if dotp(&u, &d) < 0.0 {
            u.iter().map(|v| -v).collect()
        } else {
            u
        };
        units.push(u);
    }
    let mut rows: Vec<(Vec<f64>, f64)> = Vec::new();
    for u in &units {
        rows.push((u.clone(), rng.uniform(-0.3, 0.1)));
        match rng.next_u64() % 5 {
            0 | 2 if !hard => {}
            0 => {
                let a = ANGLES[(rng.next_u64() % 5) as usize];
                rows.push((turned(rng, u, a), rng.uniform(-1e-9, 1e-9) * 1e3 * a));
            }
            1 => rows.push((u.clone(), 0.0)),
            2 => {
                let a = ANGLES[(rng.next_u64() % 3) as usize] * 1e3;
                let m: Vec<f64> = u.iter().map(|v| -v).collect();
                rows.push((turned(rng, &m, a), rng.uniform(0.0, 1e-3)));
            }
            _ => {}
        }
    }
    for (u, off) in rows {
        let s = if hard {
            SCALES[(rng.next_u64() % 5) as usize]
        } else {
            1.0
        };
        let g: Vec<f64> = u.iter().map(|v| v * s).collect();
        let h = s * (dotp(&u, &xc) + off);
        prob = prob.leq(&g, h);
    }
    let mut x_determined = true;
    for _ in 0..rng.next_u64() % 3 {
        let u = random_unit(rng, n);
        prob = prob.eq(&u, dotp(&u, &xc));
        if hard && rng.next_u64().is_multiple_of(3) {
            // A nearly parallel equality through the same point.
            let a = ANGLES[(rng.next_u64() % 5) as usize] * 1e4;
            let w = turned(rng, &u, a);
            prob = prob.eq(&w, dotp(&w, &xc));
            x_determined = false;
        }
    }
    if rng.next_u64().is_multiple_of(2) {
        let lb: Vec<f64> = (0..n)
            .map(|i| {
                if rng.next_u64().is_multiple_of(3) {
                    xc[i] - 0.1
                } else {
                    f64::NEG_INFINITY
                }
            })
            .collect();
        let ub: Vec<f64> = (0..n)
            .map(|i| {
                if rng.next_u64().is_multiple_of(3) {
                    xc[i] + 0.1
                } else {
                    f64::INFINITY
                }
            })
            .collect();
        prob = prob.bounds(lb, ub);
    }
    (prob, x_determined)
}

/// One random change between two solves; returns its kind: 0 a right-hand side moves by 1e-9 to
/// 1e-3 of its row's norm, 1 the right-hand sides switch between `base`'s and `alt`, 2 a row's
/// entries change by up to 1e-7 relative, 3 `P` becomes `D P D`, 4 a row turns all-zero (with a
/// right-hand side that holds) or back to `base`'s, 5 `q` moves, 6 (only when `hard`) a row and
/// its right-hand side are rescaled to norm 1e-6 to 1e6, 7 nothing, 8 a row keeps one entry only or
/// gets its entries back, 9 `P` switches between `base`'s and its diagonal, 10 a variable is fixed
/// by its bounds (`lb = ub`) or gets `base`'s back.
fn mutate(
    rng: &mut SplitMix64,
    prob: &mut Problem,
    (base, alt): (&Problem, &[f64]),
    hard: bool,
) -> usize {
    let n = prob.n;
    let kind = (rng.next_u64() % 11) as usize;
    let m = prob.m_ineq();
    let pick = |rng: &mut SplitMix64, len: usize| (rng.next_u64() % len as u64) as usize;
    match kind {
        0 => {
            let i = pick(rng, m);
            let g = norm(&prob.g[i * n..(i + 1) * n]);
            let eps = [1e-9, 1e-6, 1e-3][pick(rng, 3)];
            prob.h[i] += g * rng.uniform(-eps, eps);
        }
        1 => {
            let src = if prob.h == alt {
                base.h.clone()
            } else {
                alt.to_vec()
            };
            prob.h.copy_from_slice(&src);
        }
        2 => {
            let i = pick(rng, m);
            for j in 0..n {
                prob.g[i * n + j] *= 1.0 + rng.uniform(-1e-7, 1e-7);
            }
        }
        3 => {
            // P -> D P D with D = I except D_ii = f: still symmetric positive definite.
            let (i, f) = (pick(rng, n), rng.uniform(0.9, 1.1));
            for j in 0..n {
                prob.p[i * n + j] *= f;
                prob.p[j * n + i] *= f;
            }
        }
        4 => {
            let i = pick(rng, m);
            let row = &mut prob.g[i * n..(i + 1) * n];
            if row.iter().any(|&v| v != 0.0) {
                row.fill(0.0);
                prob.h[i] = prob.h[i].abs();
            } else {
                row.copy_from_slice(&base.g[i * n..(i + 1) * n]);
                prob.h[i] = base.h[i];
            }
        }
        5 => {
            let i = pick(rng, n);
            prob.q[i] += rng.uniform(-0.1, 0.1);
        }
        6 if hard => {
            let i = pick(rng, m);
            let s = SCALES[pick(rng, 5)] / norm(&prob.g[i * n..(i + 1) * n]).max(1e-300);
            if s.is_finite() && prob.g[i * n..(i + 1) * n].iter().any(|&v| v != 0.0) {
                prob.g[i * n..(i + 1) * n].iter_mut().for_each(|v| *v *= s);
                prob.h[i] *= s;
            }
        }
        8 => {
            // A row keeps one entry only (a single-variable row) or gets its entries back.
            let i = pick(rng, m);
            let j = pick(rng, n);
            let row = &mut prob.g[i * n..(i + 1) * n];
            if row.iter().filter(|&&v| v != 0.0).count() > 1 {
                for (k, v) in row.iter_mut().enumerate() {
                    if k != j {
                        *v = 0.0;
                    }
                }
            } else {
                row.copy_from_slice(&base.g[i * n..(i + 1) * n]);
                prob.h[i] = base.h[i];
            }
        }
        9 => {
            // P switches between base's and its diagonal.
            if prob.p == base.p {
                for r in 0..n {
                    for c in 0..n {
                        if r != c {
                            prob.p[r * n + c] = 0.0;
                        }
                    }
                }
            } else {
                prob.p.copy_from_slice(&base.p);
            }
        }
        10 => {
            // A variable fixed by its bounds (lb = ub), or its bounds back to base's.
            let i = pick(rng, n);
            match (&mut prob.lb, &mut prob.ub) {
                (Some(lb), Some(ub)) if lb[i] == ub[i] => {
                    lb[i] = base.lb.as_ref().unwrap()[i];
                    ub[i] = base.ub.as_ref().unwrap()[i];
                }
                (Some(lb), Some(ub)) => {
                    let v = rng.uniform(-1.0, 1.0);
                    (lb[i], ub[i]) = (v, v);
                }
                _ => {}
            }
        }
        _ => {}
    }
    kind
}

/// Asserts the documented contract for an `Optimal` answer: every row within
/// `primal_tol * (1 + |b|)` (normalised); and the KKT conditions on the original data
/// (`common::assert_kkt`), with the rows of `G` and `A` divided by their norms (and their
/// multipliers multiplied by them: the same problem, the same stationarity and complementarity),
/// since `assert_kkt`'s primal tolerance is absolute in the units of `h` and a row of norm 1e6 is
/// allowed a violation of `1e-9 * 1e6` by the contract.
fn assert_optimal_answer(what: &str, prob: &Problem, sol: &QpSolution) {
    let (ratio, row) = contract_ratio(prob, &sol.x, PRIMAL_TOL);
    assert!(
        ratio <= 1.0,
        "{what}: row {row} violated by {ratio:.3e} x primal_tol (1 + |b|), x = {:?}",
        sol.x
    );
    if inf_norm(&sol.x) <= 1e6 {
        let (prob, sol) = rows_normalised(prob, sol);
        assert_kkt(what, &prob, &sol);
    }
}

/// `prob` with every non-zero row of `G` and `A` (and its right-hand side) divided by the row's
/// norm, and `sol` with those rows' multipliers multiplied by it.
fn rows_normalised(prob: &Problem, sol: &QpSolution) -> (Problem, QpSolution) {
    let (mut p, mut s) = (prob.clone(), sol.clone());
    let n = prob.n;
    let rows = (p.g.chunks_exact_mut(n).zip(&mut p.h).zip(&mut s.y_ineq))
        .chain(p.a.chunks_exact_mut(n).zip(&mut p.b).zip(&mut s.y_eq));
    for ((row, rhs), y) in rows {
        let r = norm(row);
        if r > 0.0 {
            row.iter_mut().for_each(|v| *v /= r);
            *rhs /= r;
            *y *= r;
        }
    }
    (p, s)
}

/// A second set of right-hand sides 1e-4 (times the row's norm) away from `prob`'s: alternating
/// between the two switches the active set back and forth.
fn alternative_rhs(prob: &Problem) -> Vec<f64> {
    let n = prob.n;
    (prob.h.iter().enumerate())
        .map(|(i, &h)| h + 1e-4 * norm(&prob.g[i * n..(i + 1) * n]) * [1.0, -1.0][i % 2])
        .collect()
}

/// `|x|_inf`.
fn inf_norm(x: &[f64]) -> f64 {
    x.iter().fold(0.0_f64, |m, v| m.max(v.abs()))
}

/// A warm solve's `status` and `sol` against a fresh cold solve of `prob`: every `Optimal` answer,
/// warm or cold, meets the contract and the KKT conditions ([`assert_optimal_answer`]); the
/// statuses agree unless the `Optimal` side's `|x|_inf` exceeds 1e6 (thin wedges of nearly
/// opposed rows whose apex lies ~1e16 away, where both answers are at the edge of double
/// precision); where `x` is well determined (see `random_problem`) it agrees to
/// `1e-5 (1 + |x|_inf)` (answers within the primal tolerance of rows at angles down to 1e-10 rad
/// may legitimately differ by more than the tolerance; 1e-6 was the largest difference seen in
/// 200,000 solves).
fn assert_matches_cold(
    what: &str,
    prob: &Problem,
    x_determined: bool,
    status: QpStatus,
    sol: &QpSolution,
) {
    let (info_c, sol_c) = prob.solve_with::<ActiveSetSolver>(cold());
    if status == QpStatus::Optimal {
        assert_optimal_answer(what, prob, sol);
    }
    if info_c.status == QpStatus::Optimal {
        assert_optimal_answer(&format!("{what} (cold)"), prob, &sol_c);
    }
    match (status, info_c.status) {
        (QpStatus::Optimal, QpStatus::Optimal) => assert!(
            !x_determined || same_x(&sol.x, &sol_c.x, 1e-5),
            "{what}: warm {:?} vs cold {:?}",
            sol.x,
            sol_c.x
        ),
        (QpStatus::Optimal, other) => {
            assert!(
                inf_norm(&sol.x) > 1e6,
                "{what}: warm optimal, cold {other:?}"
            )
        }
        (other, QpStatus::Optimal) => {
            assert!(
                inf_norm(&sol_c.x) > 1e6,
                "{what}: warm {other:?}, cold optimal"
            )
        }
        (a, b) => assert_eq!(a, b, "{what}"),
    }
}

/// Runs `count` random warm-started sequences of 40 solves (see `random_problem` and `mutate`)
/// from seeds `seed0..seed0 + count`, each solve checked by [`assert_matches_cold`]. Returns how
/// many warm solves were `Optimal` from the guess (no dual iteration).
fn run_sequences(seed0: u64, count: u64) -> usize {
    let mut guesses = 0;
    for seed in seed0..seed0 + count {
        let mut rng = SplitMix64::new(0xadd0_0000 + seed);
        let (base, x_determined) = random_problem(&mut rng, true);
        let alt = alternative_rhs(&base);
        let mut prob = base.clone();
        let mut warm = ActiveSetSolver::new(prob.dims(), ActiveSetSettings::default()).unwrap();
        let mut sol = QpSolution::new(prob.dims());
        for step in 0..40 {
            let kind = if step == 0 {
                None
            } else {
                Some(mutate(&mut rng, &mut prob, (&base, &alt), true))
            };
            let what = format!("seed {seed} step {step} change {kind:?}");
            let info = warm.solve(&prob.as_ref(), &mut sol).unwrap();
            if info.status == QpStatus::Optimal {
                guesses += usize::from(info.iterations == 0);
            }
            assert_matches_cold(&what, &prob, x_determined, info.status, &sol);
        }
    }
    guesses
}

/// Random warm-started sequences over problems with nearly parallel rows (angles 1e-6 to 1e-10
/// rad), thin wedges of nearly opposed rows (multipliers up to 1e16), duplicated rows, rows of norm
/// 1e-6 to 1e6, equalities (nearly parallel ones too) and bounds; between solves a right-hand side
/// moves by 1e-9 to 1e-3 of the row's norm, the right-hand sides alternate between two sets, a
/// row's entries change by 1e-7, `P` changes (`D P D`, or dense to diagonal and back), a row turns
/// all-zero (also while active) or single-variable or back, `q` moves, a row is rescaled by 1e-6
/// to 1e6, a variable is fixed by `lb = ub`. Guards the warm-start check: with the guessed rows' slacks taken from the `k x k`
/// system instead of the computed `x`, solves came back `Optimal` with rows violated by up to
/// 2.8e5 times the tolerance (41 of 8,000 solves of an earlier version of these sequences); with
/// the Gram factor of a shorter guess taken as valid for a longer one at the same epoch, one was
/// `Optimal` with `x` off by 2.2.
#[test]
fn random_warm_sequences_keep_the_contract() {
    let guesses = run_sequences(0, 200);
    // The sequences must exercise the guess (the fast path under test), not only the dual method.
    assert!(
        guesses > 2500,
        "only {guesses} of 8000 solves took the guess"
    );
}

/// The same over 5,000 sequences (200,000 solves; about 2 s in release).
#[test]
#[ignore]
fn random_warm_sequences_keep_the_contract_long() {
    run_sequences(200, 5000);
}

/// An equality row that was all-zero (so not in the constraint list) and then gets entries while
/// every right-hand side keeps its pattern must enter the list. Guards the in-place refresh of the
/// list: it took a missing equality for an all-zero one without looking at the row again, so
/// `x1 = 1` was reported `Infeasible` (as a violated all-zero row), and `x1 = 0` was ignored and
/// the unconstrained minimiser returned as `Optimal`.
#[test]
fn an_all_zero_equality_that_gets_entries_enters_the_problem() {
    let zero = Problem::diagonal(&[1.0, 2.0, 1.0], vec![-2.0, 0.0, 1.0])
        .eq(&[0.0; 3], 0.0)
        .leq(&[0.0, 1.0, 1.0], 5.0)
        .bounds(vec![-10.0; 3], vec![10.0; 3]);
    let mut warm = ActiveSetSolver::new(zero.dims(), ActiveSetSettings::default()).unwrap();
    let mut sol = QpSolution::new(zero.dims());
    for (b, x1) in [(0.0, 0.0), (1.0, 1.0), (0.0, 0.0)] {
        let info = warm.solve(&zero.as_ref(), &mut sol).unwrap();
        assert_eq!(info.status, QpStatus::Optimal);
        assert_optimal_answer("all-zero equality", &zero, &sol);
        let mut row = zero.clone();
        row.a.copy_from_slice(&[1.0, 0.0, 0.0]);
        row.b[0] = b;
        let info = warm.solve(&row.as_ref(), &mut sol).unwrap();
        let what = format!("x1 = {b}");
        assert_eq!(info.status, QpStatus::Optimal, "{what}");
        assert_optimal_answer(&what, &row, &sol);
        // By hand: x1 = b, x2 = 0, x3 = -1 (the minimiser of the rest).
        assert!(
            same_x(&sol.x, &[x1, 0.0, -1.0], 1e-12),
            "{what}: {:?}",
            sol.x
        );
    }
}

/// The warm-start check's Gram factor must only be reused for rows it was checked against. A
/// guess that becomes empty (its one row turned all-zero, so the list is rebuilt with new ids)
/// marked the whole remembered factor valid for the new epoch, although only its first zero rows
/// were checked; the next guess, a row that took over the old row's id, then reused the old row's
/// factor column. With the guessed rows' slacks taken from the `k x k` system, the answer was
/// `Optimal` with the minimiser over the old row; with every row checked on `x`, the guess fails
/// and costs dual iterations. Here it must be taken (no dual iteration) and be right.
#[test]
fn a_guess_never_reuses_the_factor_of_a_row_that_left() {
    let n = 3;
    let first = Problem::diagonal(&[1.0, 1.0, 1.0], vec![-3.0, -3.0, 0.0])
        .leq(&[1.0, 0.1, 0.0], 1.0)
        .leq(&[0.0; 3], 1.0);
    let mut second = first.clone();
    second.g[..n].fill(0.0);
    second.g[n..].copy_from_slice(&[0.1, 1.0, 0.0]);
    let mut warm = ActiveSetSolver::new(first.dims(), ActiveSetSettings::default()).unwrap();
    let mut sol = QpSolution::new(first.dims());
    for (what, prob, guessed) in [
        ("first", &first, false),
        ("first again", &first, true),
        ("second", &second, false),
        ("second again", &second, true),
    ] {
        let info = warm.solve(&prob.as_ref(), &mut sol).unwrap();
        assert_eq!(info.status, QpStatus::Optimal, "{what}");
        assert_optimal_answer(what, prob, &sol);
        let (_, sol_c) = prob.solve_with::<ActiveSetSolver>(cold());
        assert!(
            same_x(&sol.x, &sol_c.x, 1e-12),
            "{what}: {:?} vs {:?}",
            sol.x,
            sol_c.x
        );
        if guessed {
            assert_eq!(
                info.iterations, 0,
                "{what}: the remembered working set holds"
            );
        }
    }
}

/// Well-conditioned random warm sequences (rows of norm 1, exact duplicates, no nearly parallel
/// rows; the same changes between solves as above except rescaling): every warm `Optimal` answer
/// agrees with Clarabel's on the objective and on `x` in the `P`-norm (`common::assert_agree`),
/// and the statuses agree.
#[cfg(feature = "clarabel")]
#[test]
fn well_conditioned_warm_sequences_agree_with_clarabel() {
    use qp_backends::ClarabelSolver;
    let mut compared = 0;
    for seed in 0..40 {
        let mut rng = SplitMix64::new(0xc1a7_0000 + seed);
        let (base, _) = random_problem(&mut rng, false);
        let alt = alternative_rhs(&base);
        let mut prob = base.clone();
        let mut warm = ActiveSetSolver::new(prob.dims(), ActiveSetSettings::default()).unwrap();
        let mut sol = QpSolution::new(prob.dims());
        for step in 0..20 {
            if step > 0 {
                mutate(&mut rng, &mut prob, (&base, &alt), false);
            }
            let what = format!("seed {seed} step {step}");
            let info = warm.solve(&prob.as_ref(), &mut sol).unwrap();
            let (info_c, sol_c) = prob.solve_with::<ClarabelSolver>(Default::default());
            assert_eq!(info.status, info_c.status, "{what}");
            if info.status == QpStatus::Optimal {
                assert_optimal_answer(&what, &prob, &sol);
                common::assert_agree(
                    &what,
                    &prob,
                    (info.objective, &sol.x),
                    (info_c.objective, &sol_c.x),
                );
                compared += 1;
            }
        }
    }
    assert!(compared > 400, "only {compared} optimal solves compared");
}

/// The Clarabel backend's in-place updates along the well-conditioned random sequences (every
/// change of `mutate` except rescaling: right-hand sides, row entries, `P`, `q`, rows turning
/// all-zero or single-variable and back, variables fixed by their bounds): one solver through the
/// whole sequence against a fresh one per problem: the same status and, when optimal, the KKT
/// conditions and the same `x` in the sense of `common::assert_agree` (objectives within
/// `1e-6 (1 + |f|)`, `1/2 |dx|_P^2 <= 1e-7 (1 + |f|)`). Both are Clarabel's answers to the same
/// data within its tolerances; the kept solver reuses the equilibration of its last build, so it
/// may stop an iteration earlier or later. Where the cost is small the two `x` may then differ
/// well beyond Clarabel's tolerances in the Euclidean norm (5.6e-4 in one entry at seed 2, step 1,
/// whose optimal cost is -1.6e-4), but not in the `P`-norm, which the duality gap controls.
/// Most solves must update in place, and some must rebuild (the rows or the pattern changed).
#[cfg(feature = "clarabel")]
#[test]
fn clarabel_updated_in_place_agrees_with_fresh_solves() {
    use qp_backends::ClarabelSolver;
    let (mut solves, mut builds, mut worst) = (0, 0, 0.0_f64);
    for seed in 0..40 {
        let mut rng = SplitMix64::new(0xc1a8_0000 + seed);
        let (base, _) = random_problem(&mut rng, false);
        let alt = alternative_rhs(&base);
        let mut prob = base.clone();
        let mut kept = ClarabelSolver::new(prob.dims(), Default::default()).unwrap();
        let mut sol = QpSolution::new(prob.dims());
        for step in 0..20 {
            let kind = if step == 0 {
                None
            } else {
                Some(mutate(&mut rng, &mut prob, (&base, &alt), false))
            };
            let what = format!("seed {seed} step {step} change {kind:?}");
            let info = kept.solve(&prob.as_ref(), &mut sol).unwrap();
            let (info_f, sol_f) = prob.solve_with::<ClarabelSolver>(Default::default());
            assert_eq!(info.status, info_f.status, "{what}");
            if info.status == QpStatus::Optimal {
                let dist = common::half_p_dist2(&prob, &sol.x, &sol_f.x);
                worst = worst.max(dist / (1.0 + info_f.objective.abs()));
                common::assert_agree(
                    &what,
                    &prob,
                    (info.objective, &sol.x),
                    (info_f.objective, &sol_f.x),
                );
                let (info_a, sol_a) = prob.solve_with::<ActiveSetSolver>(cold());
                assert_eq!(info_a.status, QpStatus::Optimal, "{what}");
                common::assert_agree(
                    &what,
                    &prob,
                    (info.objective, &sol.x),
                    (info_a.objective, &sol_a.x),
                );
            }
            solves += 1;
        }
        builds += kept.solver_builds();
    }
    eprintln!("{builds} builds in {solves} solves, worst {worst:e}");
    assert!(builds > 40, "{builds} builds: some changes must rebuild");
    assert!(builds < solves / 2, "{builds} builds in {solves} solves");
}

/// Warm solves interleaved with rejected input and with arbitrary warm-start guesses: a solve that
/// fails validation (a NaN in a row of `G` or `A` part-way through the rows, in `h`, a `P` that is
/// not positive definite) may have updated some caches before it stopped, and a guess given by
/// [`QpSolver::warm_start_from`] may claim any rows active (dependent ones, more than `n`, rows
/// switched off). Every following good solve must still meet the contract and agree with a cold
/// one ([`assert_matches_cold`]).
#[test]
fn rejected_input_and_arbitrary_guesses_leave_no_trace() {
    use qp_backends::BoundState;
    for seed in 0..150 {
        let mut rng = SplitMix64::new(0xbad0_0000 + seed);
        let (base, x_determined) = random_problem(&mut rng, true);
        let alt = alternative_rhs(&base);
        let mut prob = base.clone();
        let mut warm = ActiveSetSolver::new(prob.dims(), ActiveSetSettings::default()).unwrap();
        let mut sol = QpSolution::new(prob.dims());
        for step in 0..30 {
            let kind = mutate(&mut rng, &mut prob, (&base, &alt), true);
            let what = format!("seed {seed} step {step} change {kind}");
            match rng.next_u64() % 6 {
                0 => {
                    let mut bad = prob.clone();
                    let i = (rng.next_u64() % bad.g.len() as u64) as usize;
                    bad.g[i] = f64::NAN;
                    // Rows after the bad one change too: the solve stops in the middle of them.
                    for v in &mut bad.g[i + 1..] {
                        *v *= 1.5;
                    }
                    assert!(warm.solve(&bad.as_ref(), &mut sol).is_err(), "{what}");
                }
                1 => {
                    let mut bad = prob.clone();
                    bad.h[0] = f64::NAN;
                    for (g, b) in bad.g.iter_mut().zip(&base.g) {
                        *g = 0.5 * (*g + b);
                    }
                    assert!(warm.solve(&bad.as_ref(), &mut sol).is_err(), "{what}");
                }
                2 => {
                    // Twice P with its last pivot negative: found after the others were factored.
                    let mut bad = prob.clone();
                    bad.p.iter_mut().for_each(|v| *v *= 2.0);
                    let last = bad.p.len() - 1;
                    bad.p[last] = -1.0;
                    assert!(warm.solve(&bad.as_ref(), &mut sol).is_err(), "{what}");
                }
                3 => {
                    let mut guess = QpSolution::new(prob.dims());
                    for a in &mut guess.active_ineq {
                        *a = rng.next_u64().is_multiple_of(2);
                    }
                    for b in &mut guess.active_box {
                        *b = [BoundState::Free, BoundState::Lower, BoundState::Upper]
                            [(rng.next_u64() % 3) as usize];
                    }
                    warm.warm_start_from(&guess);
                }
                _ => {}
            }
            let info = warm.solve(&prob.as_ref(), &mut sol).unwrap();
            assert_matches_cold(&what, &prob, x_determined, info.status, &sol);
        }
    }
}
/// A thin wedge: two rows of norm 1e-3 at 1e-5 rad from opposite (found by a seeded search), both
/// active at the optimum with multipliers of 2e11. Solved twice, the second time from the guess.
/// Guards the warm-start check: with the guessed rows' slacks taken from the `k x k` system, the
/// guess was accepted with `G0` violated by 17.5 times the tolerance (`x` off by ~3e-4 in
/// `|x| ~ 2e3`), because the rounding of forming `x = x0 + X lambda` with `|lambda| ~ 1e11` was
/// not seen.
#[test]
fn a_thin_wedge_with_huge_multipliers_is_checked_on_x() {
    let diag = [
        1.9163345287835643,
        2.5341347935865666,
        1.1948163077736296,
        1.7966503201213349,
        2.35812576804797,
        1.7877524371424147,
    ];
    let q = vec![
        -0.09149392332386697,
        0.8630732933151162,
        0.5044513964860362,
        0.1615626341031129,
        -0.532931867983395,
        0.1710236001293537,
    ];
    let g0 = [
        0.000159195581932504,
        -0.0004428275500505588,
        0.0005793592369142711,
        -4.762266602477783e-5,
        -0.00036190823550283157,
        -0.0005564691482619897,
    ];
    let g1 = [
        -0.00015919317034066474,
        0.00044284008888862493,
        -0.0005793652191317295,
        4.7642221043702326e-5,
        0.0003618915426582594,
        0.0005564628138311617,
    ];
    let prob = Problem::diagonal(&diag, q)
        .leq(&g0, 0.0)
        .leq(&g1, -8.991769416397307e-5);
    let mut warm = ActiveSetSolver::new(prob.dims(), ActiveSetSettings::default()).unwrap();
    let mut sol = QpSolution::new(prob.dims());
    for what in ["first solve", "second solve (from the guess)"] {
        let info = warm.solve(&prob.as_ref(), &mut sol).unwrap();
        assert_eq!(info.status, QpStatus::Optimal, "{what}");
        assert!(
            sol.active_ineq.iter().all(|&a| a),
            "{what}: both rows active"
        );
        assert_matches_cold(what, &prob, true, info.status, &sol);
    }
}
