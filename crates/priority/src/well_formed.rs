//! The well-formedness check of a prioritization matrix: is there `d > 0` with `K d <= 0`?
//!
//! It is the linear program
//!
//! ```text
//! maximize t   subject to   K d <= 0,   t - d_i <= 0 (every i),   sum_i d_i <= 1,   d >= 0, t >= 0
//! ```
//!
//! whose origin is a feasible vertex (no phase 1 needed) and whose optimum `t*` is positive exactly
//! when `K` is well-formed; then `d / t*` is a certificate with every entry `>= 1`. When `t* = 0`
//! the LP multipliers `y >= 0` of the `K` rows satisfy `y' K >= 0`, `y' K != 0`, so the rows with
//! `y_r > 0` alone admit no `d > 0`; the error lists them. Solved by a dense tableau simplex with
//! Bland's rule (which cannot cycle). Sizes here are small (tens of tasks), so dense is right.

use crate::error::PriorityError;

/// `t*` below this (the LP's `t` is at most `1 / n_tasks`) is read as zero: not well-formed.
const MARGIN_TOL: f64 = 1e-10;
/// Pivot and reduced-cost tolerance of the simplex.
const PIVOT_TOL: f64 = 1e-12;
/// Relative tolerance of the final check `K d <= tol * sum_j |K_rj| d_j`.
const CHECK_TOL: f64 = 1e-9;

/// Checks that `K` (row-major, `n_rows x n_tasks`) is well-formed: some `d > 0` satisfies
/// `K d <= 0` (docs/method.md#priorities-the-matrix-k), which keeps the QP of paper eq. (10) feasible for any task data.
///
/// Returns a certificate `d` (length `n_tasks`, every entry `>= 1`, `K d <= 0` up to a relative
/// `1e-9`).
///
/// # Errors
/// [`PriorityError::Dimension`] when `k.len() != n_rows * n_tasks`, [`PriorityError::NonFiniteEntry`]
/// for a NaN or infinite entry, [`PriorityError::NotWellFormed`] (naming rows that conflict) when no
/// such `d` exists.
///
/// ```
/// // T0 above T1 above T2 (kappa = 2): well-formed.
/// let k = [1.0, -0.5, 0.0, 0.0, 1.0, -0.5];
/// let d = priority::check_well_formed(&k, 2, 3).unwrap();
/// assert!(d[0] - 0.5 * d[1] <= 1e-9 && d[1] - 0.5 * d[2] <= 1e-9);
/// // A cycle T0 > T1 > T0 is not.
/// let cycle = [1.0, -0.5, -0.5, 1.0];
/// assert!(priority::check_well_formed(&cycle, 2, 2).is_err());
/// ```
pub fn check_well_formed(
    k: &[f64],
    n_rows: usize,
    n_tasks: usize,
) -> Result<Vec<f64>, PriorityError> {
    let expected = n_rows.saturating_mul(n_tasks);
    if k.len() != expected {
        return Err(PriorityError::Dimension {
            what: "K",
            expected,
            got: k.len(),
        });
    }
    if let Some(i) = k.iter().position(|v| !v.is_finite()) {
        return Err(PriorityError::NonFiniteEntry {
            row: i / n_tasks,
            col: i % n_tasks,
            value: k[i],
        });
    }
    if n_tasks == 0 {
        return Ok(Vec::new());
    }
    let lp = Tableau::for_margin(k, n_rows, n_tasks).solved();
    let margin = lp.value(n_tasks);
    if margin > MARGIN_TOL {
        let d: Vec<f64> = (0..n_tasks).map(|i| lp.value(i) / margin).collect();
        if satisfies(k, n_tasks, &d) {
            return Ok(d);
        }
    }
    let rows = (0..n_rows)
        .filter(|&r| lp.multiplier(r) > PIVOT_TOL)
        .collect();
    Err(PriorityError::NotWellFormed {
        n_rows,
        n_tasks,
        rows,
    })
}

/// `K d <= CHECK_TOL * sum_j |K_rj| d_j` for every row.
fn satisfies(k: &[f64], n_tasks: usize, d: &[f64]) -> bool {
    k.chunks_exact(n_tasks).all(|row| {
        let (value, scale) = row.iter().zip(d).fold((0.0, 0.0), |(v, s), (kij, dj)| {
            (v + kij * dj, s + kij.abs() * dj)
        });
        value <= CHECK_TOL * scale
    })
}

/// A dense simplex tableau for `maximize c'x s.t. A x <= b, x >= 0` with `b >= 0`.
///
/// Columns: the structural variables, then one slack per row, then the right-hand side. The
/// last row holds the reduced costs `-c` (entering candidates are negative entries).
struct Tableau {
    m: usize,
    n_struct: usize,
    width: usize,
    a: Vec<f64>,
    basis: Vec<usize>,
}

impl Tableau {
    /// The margin LP of [`check_well_formed`]: structural variables `d_0..d_{n-1}, t`.
    fn for_margin(k: &[f64], n_rows: usize, n_tasks: usize) -> Self {
        let n_struct = n_tasks + 1;
        let m = n_rows + n_tasks + 1;
        let width = n_struct + m + 1;
        let mut a = vec![0.0; (m + 1) * width];
        for (r, row) in k.chunks_exact(n_tasks).enumerate() {
            // Scaling a row by a positive number keeps its constraint and conditions the pivots.
            let scale = row.iter().fold(0.0_f64, |s, v| s.max(v.abs()));
            if scale > 0.0 {
                for (j, v) in row.iter().enumerate() {
                    a[r * width + j] = v / scale;
                }
            }
        }
        for i in 0..n_tasks {
            let r = n_rows + i;
            a[r * width + i] = -1.0;
            a[r * width + n_tasks] = 1.0;
        }
        let r_sum = n_rows + n_tasks;
        for i in 0..n_tasks {
            a[r_sum * width + i] = 1.0;
        }
        a[r_sum * width + width - 1] = 1.0;
        for r in 0..m {
            a[r * width + n_struct + r] = 1.0;
        }
        a[m * width + n_tasks] = -1.0; // maximize t
        Self {
            m,
            n_struct,
            width,
            a,
            basis: (n_struct..n_struct + m).collect(),
        }
    }

    /// Runs Bland's rule to optimality (the margin LP is bounded: `t <= 1 / n_tasks`).
    fn solved(mut self) -> Self {
        let cap = 50 * (self.m + self.width);
        for _ in 0..cap {
            let obj = &self.a[self.m * self.width..];
            let Some(col) = (0..self.width - 1).find(|&j| obj[j] < -PIVOT_TOL) else {
                break;
            };
            let mut best: Option<(usize, f64)> = None;
            for r in 0..self.m {
                let coef = self.a[r * self.width + col];
                if coef > PIVOT_TOL {
                    let ratio = self.a[r * self.width + self.width - 1] / coef;
                    let better = match best {
                        None => true,
                        Some((br, bratio)) => {
                            ratio < bratio - PIVOT_TOL
                                || (ratio <= bratio + PIVOT_TOL && self.basis[r] < self.basis[br])
                        }
                    };
                    if better {
                        best = Some((r, ratio));
                    }
                }
            }
            match best {
                Some((row, _)) => self.pivot(row, col),
                None => break, // unbounded: impossible for the margin LP
            }
        }
        self
    }

    fn pivot(&mut self, row: usize, col: usize) {
        let w = self.width;
        let p = self.a[row * w + col];
        for v in &mut self.a[row * w..(row + 1) * w] {
            *v /= p;
        }
        let pivot_row: Vec<f64> = self.a[row * w..(row + 1) * w].to_vec();
        for r in 0..=self.m {
            if r == row {
                continue;
            }
            let f = self.a[r * w + col];
            if f != 0.0 {
                for (v, pv) in self.a[r * w..(r + 1) * w].iter_mut().zip(&pivot_row) {
                    *v -= f * pv;
                }
            }
        }
        self.basis[row] = col;
    }

    /// Value of structural variable `j` at the current vertex.
    fn value(&self, j: usize) -> f64 {
        self.basis
            .iter()
            .position(|&b| b == j)
            .map_or(0.0, |r| self.a[r * self.width + self.width - 1])
    }

    /// The multiplier of constraint row `r` (the reduced cost of its slack), `>= 0` at optimality.
    fn multiplier(&self, r: usize) -> f64 {
        self.a[self.m * self.width + self.n_struct + r]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn empty_and_trivial_matrices() {
        assert_eq!(check_well_formed(&[], 0, 0).unwrap(), Vec::<f64>::new());
        assert_eq!(check_well_formed(&[], 0, 3).unwrap().len(), 3);
        // A zero row binds nothing.
        assert!(check_well_formed(&[0.0, 0.0], 1, 2).is_ok());
    }

    #[test]
    fn rows_forcing_slacks_to_zero_are_rejected_and_named() {
        // delta_0 + delta_1 <= 0 (the naive blend's half-way row) forces both to 0.
        let e = check_well_formed(&[0.0, 0.0, 1.0, 1.0], 2, 2).unwrap_err();
        assert_eq!(
            e,
            PriorityError::NotWellFormed {
                n_rows: 2,
                n_tasks: 2,
                rows: vec![1]
            }
        );
        // A three-cycle 0 > 1 > 2 > 0 plus a harmless row.
        let k = [
            1.0, -0.5, 0.0, 0.0, 1.0, -0.5, -0.5, 0.0, 1.0, -1.0, -1.0, -1.0,
        ];
        let e = check_well_formed(&k, 4, 3).unwrap_err();
        assert_eq!(
            e,
            PriorityError::NotWellFormed {
                n_rows: 4,
                n_tasks: 3,
                rows: vec![0, 1, 2]
            }
        );
    }

    #[test]
    fn cycle_with_ratio_product_one_is_well_formed() {
        // delta_0 <= 2 delta_1, delta_1 <= 0.5 delta_0: product of ratios 1, d = (2, 1) works.
        let d = check_well_formed(&[1.0, -2.0, -0.5, 1.0], 2, 2).unwrap();
        assert!((d[0] / d[1] - 2.0).abs() < 1e-9, "{d:?}");
    }

    #[test]
    fn bad_input_is_typed() {
        assert_eq!(
            check_well_formed(&[1.0], 1, 2),
            Err(PriorityError::Dimension {
                what: "K",
                expected: 2,
                got: 1
            })
        );
        assert!(matches!(
            check_well_formed(&[1.0, f64::NAN], 1, 2),
            Err(PriorityError::NonFiniteEntry { row: 0, col: 1, .. })
        ));
    }
}
