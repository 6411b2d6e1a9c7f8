//! Contract checks shared by every backend: sizes, finiteness, bound order, symmetry of `P`.
//!
//! The checks are written to be cheap on the hot path: finiteness of a whole slice is one pass of
//! multiply-by-zero sums (`v * 0.0` is `0.0` for finite `v` and NaN otherwise), and the entry at
//! fault is only searched for when that pass fails.

use crate::problem::{QpDims, QpError, QpRef, QpSolution};

/// Checks that `qp` has the shape `dims` and that every entry that must be a number is one.
///
/// Rules: `P`, `q`, `G`, `A`, `b` finite; `h[i]` may be `+inf` (the row binds nothing) but not NaN
/// or `-inf`; `lb[i]` may be `-inf`, `ub[i]` may be `+inf`; `lb[i] <= ub[i]`.
/// Symmetry of `P` is checked separately ([`check_symmetric`]) so that a backend caching `P` can skip it.
///
/// # Errors
/// The first broken rule, as a [`QpError`] naming the field and the index.
pub fn check_problem(dims: QpDims, qp: &QpRef<'_>) -> Result<(), QpError> {
    check_shape(dims, qp)?;
    check_finite_matrix("P", qp.p.as_slice(), dims.n)?;
    check_finite_matrix("G", qp.g.as_slice(), dims.n)?;
    check_finite_matrix("A", qp.a.as_slice(), dims.n)?;
    check_vectors(dims, qp)
}

/// The size checks of [`check_problem`]: every matrix and vector has the length `dims` asks for.
///
/// # Errors
/// [`QpError::DimsMismatch`] or [`QpError::Dimension`] naming the field.
pub(crate) fn check_shape(dims: QpDims, qp: &QpRef<'_>) -> Result<(), QpError> {
    let got = qp.dims();
    if got != dims {
        return Err(QpError::DimsMismatch {
            expected: dims,
            got,
        });
    }
    let n = dims.n;
    check_matrix_cols("P", qp.p.ncols(), n)?;
    check_matrix_cols("G", qp.g.ncols(), n)?;
    check_matrix_cols("A", qp.a.ncols(), n)?;
    check_len("q", qp.q.len(), n)?;
    check_len("h", qp.h.len(), dims.m_ineq)?;
    check_len("b", qp.b.len(), dims.m_eq)
}

/// The value checks of [`check_problem`] on the vectors `q`, `b`, `h`, `lb`, `ub` (a backend
/// that caches validated matrices checks those itself); `qp` must have passed [`check_shape`].
///
/// # Errors
/// The first broken rule, as a [`QpError`] naming the field and the index.
pub(crate) fn check_vectors(dims: QpDims, qp: &QpRef<'_>) -> Result<(), QpError> {
    let n = dims.n;
    check_finite_vector("q", qp.q)?;
    check_finite_vector("b", qp.b)?;
    // `h_i > -inf` is false exactly for NaN and -inf: one branch-free pass, then the search.
    if !all_above(qp.h, f64::NEG_INFINITY) {
        if let Some((index, &value)) =
            qp.h.iter()
                .enumerate()
                .find(|(_, v)| v.is_nan() || **v == f64::NEG_INFINITY)
        {
            return Err(QpError::NonFiniteVector {
                what: "h",
                index,
                value,
            });
        }
    }
    check_bounds(qp.lb, qp.ub, n)
}

/// Whether every entry is `> floor` (false for NaN): a branch-free pass.
fn all_above(values: &[f64], floor: f64) -> bool {
    values.iter().fold(true, |ok, &v| ok & (v > floor))
}

/// Whether every entry is `< ceiling` (false for NaN): a branch-free pass.
fn all_below(values: &[f64], ceiling: f64) -> bool {
    values.iter().fold(true, |ok, &v| ok & (v < ceiling))
}

/// Checks the lengths of a caller's solution buffers against `dims`.
///
/// # Errors
/// [`QpError::Dimension`] naming the first buffer of the wrong length (`"x"`, `"y_ineq"`, ...).
pub fn check_solution(dims: QpDims, out: &QpSolution) -> Result<(), QpError> {
    check_len("x", out.x.len(), dims.n)?;
    check_len("y_ineq", out.y_ineq.len(), dims.m_ineq)?;
    check_len("y_eq", out.y_eq.len(), dims.m_eq)?;
    check_len("z_box", out.z_box.len(), dims.n)?;
    check_len("active_ineq", out.active_ineq.len(), dims.m_ineq)?;
    check_len("active_box", out.active_box.len(), dims.n)
}

/// Checks that the `n x n` row-major `p` is symmetric, entry by entry, up to a relative `1e-12`
/// of the larger magnitude (exact for data that is symmetric as written).
///
/// # Errors
/// [`QpError::NotSymmetric`] with the first offending pair.
pub fn check_symmetric(p: &[f64], n: usize) -> Result<(), QpError> {
    for row in 0..n {
        for col in row + 1..n {
            let upper = p[row * n + col];
            let lower = p[col * n + row];
            if (upper - lower).abs() > 1e-12 * upper.abs().max(lower.abs()) {
                return Err(QpError::NotSymmetric {
                    row,
                    col,
                    upper,
                    lower,
                });
            }
        }
    }
    Ok(())
}

fn check_len(what: &'static str, got: usize, expected: usize) -> Result<(), QpError> {
    if got == expected {
        Ok(())
    } else {
        Err(QpError::Dimension {
            what,
            expected,
            got,
        })
    }
}

fn check_matrix_cols(what: &'static str, got: usize, n: usize) -> Result<(), QpError> {
    if got == n {
        Ok(())
    } else {
        Err(QpError::Dimension {
            what,
            expected: n,
            got,
        })
    }
}

/// True when every entry is finite: one branch-free pass (`v * 0.0` is NaN unless `v` is finite).
pub(crate) fn all_finite(values: &[f64]) -> bool {
    let mut acc = [0.0_f64; 2];
    let mut pairs = values.chunks_exact(2);
    for c in &mut pairs {
        acc[0] += c[0] * 0.0;
        acc[1] += c[1] * 0.0;
    }
    for &v in pairs.remainder() {
        acc[0] += v * 0.0;
    }
    (acc[0] + acc[1]) == 0.0
}

fn check_finite_vector(what: &'static str, values: &[f64]) -> Result<(), QpError> {
    if all_finite(values) {
        return Ok(());
    }
    match values.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        Some((index, &value)) => Err(QpError::NonFiniteVector { what, index, value }),
        None => Ok(()),
    }
}

/// Checks that every entry of the row-major matrix `values` (`ncols` columns) is finite.
///
/// # Errors
/// [`QpError::NonFiniteMatrix`] with the row and column of the first bad entry.
pub(crate) fn check_finite_matrix(
    what: &'static str,
    values: &[f64],
    ncols: usize,
) -> Result<(), QpError> {
    check_finite_rows(what, values, ncols, 0)
}

/// Checks that every entry of row `row` of the matrix `what` is finite.
///
/// # Errors
/// [`QpError::NonFiniteMatrix`] with the row and column of the first bad entry.
#[cfg(feature = "active-set")]
pub(crate) fn check_finite_row(
    what: &'static str,
    row: usize,
    values: &[f64],
) -> Result<(), QpError> {
    check_finite_rows(what, values, values.len(), row)
}

/// [`check_finite_matrix`] for rows `first_row..` of the matrix `what`, given as `values`.
fn check_finite_rows(
    what: &'static str,
    values: &[f64],
    ncols: usize,
    first_row: usize,
) -> Result<(), QpError> {
    if all_finite(values) {
        return Ok(());
    }
    match values.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        Some((k, &value)) => Err(QpError::NonFiniteMatrix {
            what,
            row: first_row + k / ncols.max(1),
            col: k % ncols.max(1),
            value,
        }),
        None => Ok(()),
    }
}

fn check_bounds(lb: Option<&[f64]>, ub: Option<&[f64]>, n: usize) -> Result<(), QpError> {
    // Both present and right (the common case): one branch-free pass; `l < inf`, `u > -inf` and
    // `l <= u` are all false for NaN. Otherwise the checks below name the fault.
    if let (Some(lb), Some(ub)) = (lb, ub) {
        if lb.len() == n && ub.len() == n {
            let fine = lb.iter().zip(ub).fold(true, |ok, (&l, &u)| {
                ok & (l < f64::INFINITY) & (u > f64::NEG_INFINITY) & (l <= u)
            });
            if fine {
                return Ok(());
            }
        }
    }
    if let Some(lb) = lb {
        check_len("lb", lb.len(), n)?;
        if !all_below(lb, f64::INFINITY) {
            if let Some((index, &value)) = lb
                .iter()
                .enumerate()
                .find(|(_, v)| v.is_nan() || **v == f64::INFINITY)
            {
                return Err(QpError::NonFiniteVector {
                    what: "lb",
                    index,
                    value,
                });
            }
        }
    }
    if let Some(ub) = ub {
        check_len("ub", ub.len(), n)?;
        if !all_above(ub, f64::NEG_INFINITY) {
            if let Some((index, &value)) = ub
                .iter()
                .enumerate()
                .find(|(_, v)| v.is_nan() || **v == f64::NEG_INFINITY)
            {
                return Err(QpError::NonFiniteVector {
                    what: "ub",
                    index,
                    value,
                });
            }
        }
    }
    if let (Some(lb), Some(ub)) = (lb, ub) {
        let ordered = lb.iter().zip(ub).fold(true, |ok, (&l, &u)| ok & (l <= u));
        if !ordered {
            if let Some((index, (&lower, &upper))) =
                lb.iter().zip(ub).enumerate().find(|(_, (l, u))| l > u)
            {
                return Err(QpError::InvertedBounds {
                    index,
                    lower,
                    upper,
                });
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn all_finite_detects_nan_and_inf_at_any_position() {
        for len in [0_usize, 1, 3, 4, 5, 9] {
            let v = vec![1.5; len];
            assert!(all_finite(&v));
            for k in 0..len {
                for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
                    let mut w = v.clone();
                    w[k] = bad;
                    assert!(!all_finite(&w), "len {len} k {k} {bad}");
                }
            }
        }
    }

    #[test]
    fn matrix_error_names_row_and_column() {
        let m = [0.0, 1.0, 2.0, 3.0, f64::NAN, 5.0];
        let e = check_finite_matrix("G", &m, 3).unwrap_err();
        assert!(matches!(
            e,
            QpError::NonFiniteMatrix {
                what: "G",
                row: 1,
                col: 1,
                ..
            }
        ));
    }

    #[test]
    fn asymmetric_p_is_reported_with_its_pair() {
        let p = [2.0, 1.0, 0.0, 2.0];
        let e = check_symmetric(&p, 2).unwrap_err();
        assert_eq!(
            e,
            QpError::NotSymmetric {
                row: 0,
                col: 1,
                upper: 1.0,
                lower: 0.0
            }
        );
    }
}
