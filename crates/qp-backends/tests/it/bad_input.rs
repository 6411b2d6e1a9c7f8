//! Broken contracts come back as typed errors naming the field and the index, never as a panic
//! or a NaN in `x`; the same checks run for every backend.
// Every test here runs on a backend; without one the file is empty.
#![cfg(any(feature = "active-set", feature = "clarabel"))]

use crate::common;

use common::Problem;
use qp_backends::{QpDims, QpError, QpSolution, QpSolver, RowMajor};

fn base() -> Problem {
    Problem::new(vec![2.0, 0.5, 0.5, 1.0], vec![1.0, -1.0])
        .leq(&[1.0, 1.0], 1.0)
        .eq(&[1.0, -1.0], 0.0)
        .bounds(vec![-1.0, -1.0], vec![1.0, 1.0])
}

fn solve_err<S: QpSolver>(prob: &Problem) -> QpError {
    let mut solver = S::new(prob.dims(), S::Settings::default()).unwrap();
    let mut sol = QpSolution::new(prob.dims());
    let err = solver.solve(&prob.as_ref(), &mut sol).unwrap_err();
    assert!(sol.x.iter().all(|v| v.is_finite()));
    err
}

fn check_common_errors<S: QpSolver>() {
    let mut p = base();
    p.p[1] = f64::NAN;
    assert!(matches!(
        solve_err::<S>(&p),
        QpError::NonFiniteMatrix {
            what: "P",
            row: 0,
            col: 1,
            ..
        }
    ));
    let mut p = base();
    p.g[1] = f64::INFINITY;
    assert!(matches!(
        solve_err::<S>(&p),
        QpError::NonFiniteMatrix {
            what: "G",
            row: 0,
            col: 1,
            ..
        }
    ));
    let mut p = base();
    p.a[0] = f64::NEG_INFINITY;
    assert!(matches!(
        solve_err::<S>(&p),
        QpError::NonFiniteMatrix {
            what: "A",
            row: 0,
            col: 0,
            ..
        }
    ));
    let mut p = base();
    p.q[1] = f64::NAN;
    assert!(matches!(
        solve_err::<S>(&p),
        QpError::NonFiniteVector {
            what: "q",
            index: 1,
            ..
        }
    ));
    let mut p = base();
    p.h[0] = f64::NEG_INFINITY;
    assert!(matches!(
        solve_err::<S>(&p),
        QpError::NonFiniteVector {
            what: "h",
            index: 0,
            ..
        }
    ));
    let mut p = base();
    p.h[0] = f64::NAN;
    assert!(matches!(
        solve_err::<S>(&p),
        QpError::NonFiniteVector {
            what: "h",
            index: 0,
            ..
        }
    ));
    let mut p = base();
    p.b[0] = f64::INFINITY;
    assert!(matches!(
        solve_err::<S>(&p),
        QpError::NonFiniteVector {
            what: "b",
            index: 0,
            ..
        }
    ));
    let mut p = base();
    p.lb.as_mut().unwrap()[1] = f64::NAN;
    assert!(matches!(
        solve_err::<S>(&p),
        QpError::NonFiniteVector {
            what: "lb",
            index: 1,
            ..
        }
    ));
    let mut p = base();
    p.ub.as_mut().unwrap()[0] = f64::NEG_INFINITY;
    assert!(matches!(
        solve_err::<S>(&p),
        QpError::NonFiniteVector {
            what: "ub",
            index: 0,
            ..
        }
    ));
    let mut p = base();
    p.lb.as_mut().unwrap()[1] = 2.0;
    assert_eq!(
        solve_err::<S>(&p),
        QpError::InvertedBounds {
            index: 1,
            lower: 2.0,
            upper: 1.0
        }
    );
    let mut p = base();
    p.p[1] = 0.7;
    assert_eq!(
        solve_err::<S>(&p),
        QpError::NotSymmetric {
            row: 0,
            col: 1,
            upper: 0.7,
            lower: 0.5
        }
    );

    // Wrong vector lengths and a problem of another shape than the solver's.
    let p = base();
    let mut solver = S::new(p.dims(), S::Settings::default()).unwrap();
    let mut sol = QpSolution::new(p.dims());
    let mut qp = p.as_ref();
    qp.h = &[];
    assert_eq!(
        solver.solve(&qp, &mut sol).unwrap_err(),
        QpError::Dimension {
            what: "h",
            expected: 1,
            got: 0
        }
    );
    let short = [0.0];
    let mut qp = p.as_ref();
    qp.lb = Some(&short);
    assert_eq!(
        solver.solve(&qp, &mut sol).unwrap_err(),
        QpError::Dimension {
            what: "lb",
            expected: 2,
            got: 1
        }
    );
    let mut qp = p.as_ref();
    qp.g = RowMajor::empty(2);
    qp.h = &[];
    let got = QpDims {
        n: 2,
        m_ineq: 0,
        m_eq: 1,
    };
    assert_eq!(
        solver.solve(&qp, &mut sol).unwrap_err(),
        QpError::DimsMismatch {
            expected: p.dims(),
            got
        }
    );
    let mut small = QpSolution::new(QpDims {
        n: 1,
        m_ineq: 1,
        m_eq: 1,
    });
    assert_eq!(
        solver.solve(&p.as_ref(), &mut small).unwrap_err(),
        QpError::Dimension {
            what: "x",
            expected: 2,
            got: 1
        }
    );
    // The solver still works after refusing bad data.
    assert!(solver.solve(&p.as_ref(), &mut sol).is_ok());
}

#[test]
fn row_major_refuses_a_wrong_length() {
    let e = RowMajor::new("G", &[1.0, 2.0, 3.0], 2, 2).unwrap_err();
    assert_eq!(
        e,
        QpError::Dimension {
            what: "G",
            expected: 4,
            got: 3
        }
    );
}

#[cfg(feature = "active-set")]
mod active_set {
    use super::*;
    use qp_backends::{ActiveSetSettings, ActiveSetSolver};

    #[test]
    fn typed_errors() {
        check_common_errors::<ActiveSetSolver>();
    }

    #[test]
    fn refuses_a_hessian_that_is_not_positive_definite() {
        let mut p = base();
        p.p = vec![1.0, 2.0, 2.0, 1.0];
        assert!(matches!(
            solve_err::<ActiveSetSolver>(&p),
            QpError::NotPositiveDefinite {
                backend: "active-set",
                pivot: 1,
                ..
            }
        ));
        p.p = vec![1.0, 0.0, 0.0, 0.0];
        assert!(matches!(
            solve_err::<ActiveSetSolver>(&p),
            QpError::NotPositiveDefinite {
                pivot: 1,
                value: 0.0,
                ..
            }
        ));
    }

    /// Only changed rows are checked again after a good solve: a NaN arriving in a later row
    /// must be reported at that row and column.
    #[test]
    fn a_bad_entry_in_a_later_row_is_named_after_a_good_solve() {
        let good = base().leq(&[0.5, 2.0], 3.0).leq(&[-1.0, 0.25], 2.0);
        let mut solver = ActiveSetSolver::new(good.dims(), Default::default()).unwrap();
        let mut sol = QpSolution::new(good.dims());
        solver.solve(&good.as_ref(), &mut sol).unwrap();
        let mut bad = good.clone();
        bad.g[2 * 2 + 1] = f64::NAN;
        assert!(matches!(
            solver.solve(&bad.as_ref(), &mut sol),
            Err(QpError::NonFiniteMatrix {
                what: "G",
                row: 2,
                col: 1,
                ..
            })
        ));
        assert!(sol.x.iter().all(|v| v.is_finite()));
    }

    /// The solver caches a validated `P` and normalised rows between solves; bad data arriving
    /// after good data must still be refused, and good data after bad solved afresh.
    #[test]
    fn caches_never_let_bad_data_through() {
        let good = base();
        let mut solver = ActiveSetSolver::new(good.dims(), Default::default()).unwrap();
        let mut sol = QpSolution::new(good.dims());
        let first = solver.solve(&good.as_ref(), &mut sol).unwrap();
        let x_first = sol.x.clone();
        let mut bad = good.clone();
        bad.p[3] = f64::NAN;
        assert!(matches!(
            solver.solve(&bad.as_ref(), &mut sol),
            Err(QpError::NonFiniteMatrix {
                what: "P",
                row: 1,
                col: 1,
                ..
            })
        ));
        let mut bad = good.clone();
        bad.p[1] = 0.4;
        assert!(matches!(
            solver.solve(&bad.as_ref(), &mut sol),
            Err(QpError::NotSymmetric { row: 0, col: 1, .. })
        ));
        let mut bad = good.clone();
        bad.p = vec![1.0, 2.0, 2.0, 1.0];
        assert!(matches!(
            solver.solve(&bad.as_ref(), &mut sol),
            Err(QpError::NotPositiveDefinite { pivot: 1, .. })
        ));
        let mut bad = good.clone();
        bad.g[0] = f64::NEG_INFINITY;
        assert!(matches!(
            solver.solve(&bad.as_ref(), &mut sol),
            Err(QpError::NonFiniteMatrix {
                what: "G",
                row: 0,
                col: 0,
                ..
            })
        ));
        let mut bad = good.clone();
        bad.a[1] = f64::NAN;
        assert!(matches!(
            solver.solve(&bad.as_ref(), &mut sol),
            Err(QpError::NonFiniteMatrix {
                what: "A",
                row: 0,
                col: 1,
                ..
            })
        ));
        let again = solver.solve(&good.as_ref(), &mut sol).unwrap();
        assert_eq!(again.status, first.status);
        // The second solve is warm-started from the first: the same x up to rounding (1e-12).
        assert!(
            common::same_x(&sol.x, &x_first, 1e-12),
            "{:?} vs {x_first:?}",
            sol.x
        );
    }

    #[test]
    fn refuses_bad_settings() {
        let dims = QpDims {
            n: 2,
            m_ineq: 0,
            m_eq: 0,
        };
        let s = ActiveSetSettings {
            primal_tol: f64::NAN,
            ..Default::default()
        };
        assert!(matches!(
            ActiveSetSolver::new(dims, s),
            Err(QpError::BadSetting {
                setting: "primal_tol",
                ..
            })
        ));
        let s = ActiveSetSettings {
            max_iter: 0,
            ..Default::default()
        };
        assert!(matches!(
            ActiveSetSolver::new(dims, s),
            Err(QpError::BadSetting {
                setting: "max_iter",
                ..
            })
        ));
    }
}

#[cfg(feature = "clarabel")]
mod clarabel {
    use super::*;
    use qp_backends::ClarabelSolver;

    #[test]
    fn typed_errors() {
        check_common_errors::<ClarabelSolver>();
    }
}

#[cfg(any(feature = "active-set", feature = "clarabel"))]
#[test]
fn backends_are_listed_and_found_by_name() {
    use qp_backends::{available_backends, AnySettings, AnySolver, Backend};
    let names = available_backends();
    assert!(!names.is_empty());
    assert_eq!(Backend::default().name(), names[0]);
    for &name in names {
        let b = Backend::from_name(name).unwrap();
        assert_eq!(b.name(), name);
        let solver = AnySolver::new(base().dims(), AnySettings::for_backend(b)).unwrap();
        assert_eq!(solver.backend(), b);
    }
    match Backend::from_name("qpOASES") {
        Err(QpError::UnknownBackend { name, available }) => {
            assert_eq!(name, "qpOASES");
            assert_eq!(available, names);
        }
        other => panic!("expected UnknownBackend, got {other:?}"),
    }
}
