//! Regression tests on classic problems of the Hock-Schittkowski collection (also in the
//! Maros-Meszaros QP set), written down from the published statements. Each test checks the
//! published optimal objective (the statements' constant terms added back) to `1e-6` relative,
//! the published minimiser where it is exact, and the KKT conditions.
// Every test here runs on a backend; without one the file is empty.
#![cfg(any(feature = "active-set", feature = "clarabel"))]

use crate::common;

use common::{assert_kkt, same_x, Problem};
use qp_backends::{QpSolver, QpStatus};

const INF: f64 = f64::INFINITY;

/// HS21: min 0.01 x1^2 + x2^2 - 100 s.t. 10 x1 - x2 >= 10, 2 <= x1 <= 50, -50 <= x2 <= 50.
/// Published: f* = -99.96 at x* = (2, 0).
fn hs21() -> (Problem, f64, f64, Vec<f64>) {
    let p = Problem::diagonal(&[0.02, 2.0], vec![0.0, 0.0])
        .geq(&[10.0, -1.0], 10.0)
        .bounds(vec![2.0, -50.0], vec![50.0, 50.0]);
    (p, -100.0, -99.96, vec![2.0, 0.0])
}

/// HS35: min 9 - 8x1 - 6x2 - 4x3 + 2x1^2 + 2x2^2 + x3^2 + 2x1x2 + 2x1x3
/// s.t. x1 + x2 + 2x3 <= 3, x >= 0. Published: f* = 1/9 at x* = (4/3, 7/9, 4/9).
fn hs35() -> (Problem, f64, f64, Vec<f64>) {
    let p = Problem::new(
        vec![4.0, 2.0, 2.0, 2.0, 4.0, 0.0, 2.0, 0.0, 2.0],
        vec![-8.0, -6.0, -4.0],
    )
    .leq(&[1.0, 1.0, 2.0], 3.0)
    .bounds(vec![0.0; 3], vec![INF; 3]);
    (p, 9.0, 1.0 / 9.0, vec![4.0 / 3.0, 7.0 / 9.0, 4.0 / 9.0])
}

/// HS76: min x1^2 + 0.5x2^2 + x3^2 + 0.5x4^2 - x1x3 + x3x4 - x1 - 3x2 + x3 - x4
/// s.t. x1 + 2x2 + x3 + x4 <= 5, 3x1 + x2 + 2x3 - x4 <= 4, x2 + 4x3 >= 1.5, x >= 0.
/// Published: f* = -4.681818181 (= -103/22) at x* = (3/11, 23/11, 0, 6/11).
fn hs76() -> (Problem, f64, f64, Vec<f64>) {
    let p = Problem::new(
        vec![
            2.0, 0.0, -1.0, 0.0, 0.0, 1.0, 0.0, 0.0, -1.0, 0.0, 2.0, 1.0, 0.0, 0.0, 1.0, 1.0,
        ],
        vec![-1.0, -3.0, 1.0, -1.0],
    )
    .leq(&[1.0, 2.0, 1.0, 1.0], 5.0)
    .leq(&[3.0, 1.0, 2.0, -1.0], 4.0)
    .geq(&[0.0, 1.0, 4.0, 0.0], 1.5)
    .bounds(vec![0.0; 4], vec![INF; 4]);
    (
        p,
        0.0,
        -4.681818181,
        vec![3.0 / 11.0, 23.0 / 11.0, 0.0, 6.0 / 11.0],
    )
}

/// HS118 (15 variables):
///
/// ```text
/// min  sum_{k=0..4} 2.3 x_{3k+1} + 1e-4 x_{3k+1}^2 + 1.7 x_{3k+2} + 1e-4 x_{3k+2}^2 + 2.2 x_{3k+3} + 1.5e-4 x_{3k+3}^2
/// s.t. 0 <= x_{3j+1} - x_{3j-2} + 7 <= 13, 0 <= x_{3j+2} - x_{3j-1} + 7 <= 14,
///      0 <= x_{3j+3} - x_{3j} + 7 <= 13                                    (j = 1..4)
///      x1+x2+x3 >= 60, x4+x5+x6 >= 50, x7+x8+x9 >= 70, x10+x11+x12 >= 85, x13+x14+x15 >= 100
///      8 <= x1 <= 21, 43 <= x2 <= 57, 3 <= x3 <= 16,
///      0 <= x_{3k+1} <= 90, 0 <= x_{3k+2} <= 120, 0 <= x_{3k+3} <= 60      (k = 1..4)
/// ```
///
/// Published: f* = 664.8204500 at x* = (8, 49, 3, 1, 56, 0, 1, 63, 6, 3, 70, 12, 5, 77, 18).
fn hs118() -> (Problem, f64, f64, Vec<f64>) {
    let n = 15;
    let mut diag = vec![0.0; n];
    let mut q = vec![0.0; n];
    for k in 0..5 {
        diag[3 * k] = 2e-4;
        diag[3 * k + 1] = 2e-4;
        diag[3 * k + 2] = 3e-4;
        q[3 * k] = 2.3;
        q[3 * k + 1] = 1.7;
        q[3 * k + 2] = 2.2;
    }
    let mut p = Problem::diagonal(&diag, q);
    for j in 1..5 {
        for (off, upper) in [(0, 13.0), (1, 14.0), (2, 13.0)] {
            // 0 <= x_new - x_old + 7 <= upper, x_new = x[3j + off], x_old = x[3(j-1) + off].
            let mut row = vec![0.0; n];
            row[3 * j + off] = 1.0;
            row[3 * (j - 1) + off] = -1.0;
            p = p.geq(&row, -7.0).leq(&row, upper - 7.0);
        }
    }
    for (k, demand) in [60.0, 50.0, 70.0, 85.0, 100.0].into_iter().enumerate() {
        let mut row = vec![0.0; n];
        row[3 * k..3 * k + 3].fill(1.0);
        p = p.geq(&row, demand);
    }
    let mut lb = vec![0.0; n];
    let mut ub = vec![0.0; n];
    for k in 0..5 {
        ub[3 * k] = 90.0;
        ub[3 * k + 1] = 120.0;
        ub[3 * k + 2] = 60.0;
    }
    lb[..3].copy_from_slice(&[8.0, 43.0, 3.0]);
    ub[..3].copy_from_slice(&[21.0, 57.0, 16.0]);
    let x = vec![
        8.0, 49.0, 3.0, 1.0, 56.0, 0.0, 1.0, 63.0, 6.0, 3.0, 70.0, 12.0, 5.0, 77.0, 18.0,
    ];
    (p.bounds(lb, ub), 0.0, 664.82045, x)
}

fn check<S: QpSolver>(settings: S::Settings, x_tol: f64) {
    for (name, (prob, constant, f_star, x_star)) in [
        ("HS21", hs21()),
        ("HS35", hs35()),
        ("HS76", hs76()),
        ("HS118", hs118()),
    ] {
        let (info, sol) = prob.solve_with::<S>(settings.clone());
        assert_eq!(info.status, QpStatus::Optimal, "{name}");
        let f = info.objective + constant;
        assert!(
            (f - f_star).abs() <= 1e-6 * (1.0 + f_star.abs()),
            "{name}: f = {f}, published {f_star}"
        );
        assert!(
            same_x(&sol.x, &x_star, x_tol),
            "{name}: x = {:?}, published {x_star:?}",
            sol.x
        );
        assert_kkt(name, &prob, &sol);
    }
}

#[cfg(feature = "active-set")]
#[test]
fn active_set_matches_published_optima() {
    check::<qp_backends::ActiveSetSolver>(Default::default(), 1e-8);
}

#[cfg(feature = "clarabel")]
#[test]
fn clarabel_matches_published_optima() {
    check::<qp_backends::ClarabelSolver>(Default::default(), 1e-5);
}
