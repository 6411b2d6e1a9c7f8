//! The Hessian `P = L L'`: validated, factored once and cached while `P` is unchanged.
//!
//! The dual method needs `J0 = L^{-T}` (so that `J0 J0' = P^{-1}`) as the starting basis of its
//! working-set factorisation, and the unconstrained minimiser `x0 = -P^{-1} q = -J0 J0' q`.
//! A diagonal `P` (the controller's case) is detected and needs no Cholesky at all.

use faer::Mat;

use super::factor::Normal;
use super::kernels::{axpy, bits_equal, dot};
use crate::problem::QpError;
use crate::validate::check_symmetric;

/// Relative size below which a Cholesky pivot counts as zero (`P` not numerically definite).
const PIVOT_REL_TOL: f64 = 1e-14;

/// Cached factorisation of the last `P` seen.
#[derive(Debug, Clone)]
pub(super) struct Hessian {
    n: usize,
    /// Row-major copy of the `P` that `j0` belongs to.
    cached: Vec<f64>,
    /// Whether `cached` holds a validated, factored `P`.
    valid: bool,
    /// Incremented by every [`Hessian::refactor`]: equal epochs mean the same factor.
    epoch: u64,
    /// `L^{-T}`, upper triangular (diagonal when `P` is).
    j0: Mat<f64>,
    /// Whether the cached `P` is diagonal (then so is `j0`).
    diagonal: bool,
    /// The diagonal of `j0` (`1/sqrt(p_ii)` for a diagonal `P`).
    j0_diag: Vec<f64>,
    /// The diagonal of the cached `P`.
    p_diag: Vec<f64>,
    /// Cholesky factor `L` (lower triangular), used for a dense `P` only.
    l: Mat<f64>,
}

impl Hessian {
    /// Storage for `n x n` Hessians.
    pub(super) fn new(n: usize) -> Self {
        Self {
            n,
            cached: vec![0.0; n * n],
            valid: false,
            epoch: 0,
            j0: Mat::zeros(n, n),
            diagonal: false,
            j0_diag: vec![0.0; n],
            p_diag: vec![0.0; n],
            l: Mat::zeros(n, n),
        }
    }

    /// The factor's epoch: it changes with every [`Hessian::refactor`].
    pub(super) fn epoch(&self) -> u64 {
        self.epoch
    }

    /// Whether the factored `P` is diagonal (then `J0' n` and `J0 v` keep the zeros of `n`, `v`).
    pub(super) fn is_diagonal(&self) -> bool {
        self.diagonal
    }

    /// Whether the cache holds a validated, factored `P` bit-identical to `p`.
    pub(super) fn holds(&self, p: &[f64]) -> bool {
        self.valid && bits_equal(&self.cached, p)
    }

    /// Validates (symmetry, definiteness) and factors `p` (row-major `n x n`, checked finite).
    ///
    /// # Errors
    /// [`QpError::NotSymmetric`] or [`QpError::NotPositiveDefinite`]; the cache is then invalid.
    pub(super) fn refactor(&mut self, p: &[f64], backend: &'static str) -> Result<(), QpError> {
        self.valid = false;
        self.epoch = self.epoch.wrapping_add(1);
        check_symmetric(p, self.n)?;
        self.diagonal = is_diagonal(p, self.n);
        if self.diagonal {
            self.factor_diagonal(p, backend)?;
        } else {
            self.factor_dense(p, backend)?;
        }
        self.cached.copy_from_slice(p);
        for (i, (d, row)) in self
            .p_diag
            .iter_mut()
            .zip(p.chunks_exact(self.n))
            .enumerate()
        {
            *d = row[i];
        }
        self.valid = true;
        Ok(())
    }

    /// `out = J0' v` for the normal `v` (length `n`): `O(n)` for a diagonal `P`, else `O(n^2 / 2)`.
    pub(super) fn j0t_times(&self, v: Normal<'_>, out: &mut [f64]) {
        match v {
            Normal::Unit { index, sign } if self.diagonal => {
                out.fill(0.0);
                out[index] = sign * self.j0_diag[index];
            }
            Normal::Unit { index, sign } => {
                for (c, o) in out.iter_mut().enumerate() {
                    *o = if c < index {
                        0.0
                    } else {
                        sign * self.j0[(index, c)]
                    };
                }
            }
            Normal::Dense(row) if self.diagonal => {
                for ((o, &r), &jc) in out.iter_mut().zip(row).zip(&self.j0_diag) {
                    *o = jc * r;
                }
            }
            Normal::Dense(row) => {
                for (c, o) in out.iter_mut().enumerate() {
                    *o = dot(&self.j0.col_as_slice(c)[..=c], &row[..=c]);
                }
            }
        }
    }

    /// `v = J0' n` and `x = J0 v` (`= P^{-1} n`) for the normal `n`: one pass for a dense normal
    /// under a diagonal `P`.
    pub(super) fn j0t_and_back(&self, normal: Normal<'_>, v: &mut [f64], x: &mut [f64]) {
        match normal {
            Normal::Dense(row) if self.diagonal => {
                for (((vc, xc), &r), &jc) in v.iter_mut().zip(x).zip(row).zip(&self.j0_diag) {
                    *vc = jc * r;
                    *xc = jc * *vc;
                }
            }
            _ => {
                self.j0t_times(normal, v);
                self.j0_times(v, x);
            }
        }
    }

    /// `out = J0 w` (`J0` upper triangular, diagonal for a diagonal `P`).
    pub(super) fn j0_times(&self, w: &[f64], out: &mut [f64]) {
        if self.diagonal {
            for ((o, &wc), &jc) in out.iter_mut().zip(w).zip(&self.j0_diag) {
                *o = jc * wc;
            }
        } else {
            out.fill(0.0);
            for (c, &wc) in w.iter().enumerate() {
                axpy(wc, &self.j0.col_as_slice(c)[..=c], &mut out[..=c]);
            }
        }
    }

    /// The cost `1/2 x'Px + q'x` for the cached `P`: `O(n)` when it is diagonal, else `None`
    /// (the caller then evaluates it on the full matrix). `q_is_zero` skips `q'x`.
    pub(super) fn diagonal_objective(&self, q: &[f64], q_is_zero: bool, x: &[f64]) -> Option<f64> {
        self.diagonal.then(|| {
            let quadratic: f64 = x
                .iter()
                .zip(&self.p_diag)
                .map(|(&xi, &pii)| pii * xi * xi)
                .sum();
            let linear = if q_is_zero { 0.0 } else { dot(q, x) };
            0.5 * quadratic + linear
        })
    }

    /// Writes `x0 = -P^{-1} q = -J0 (J0' q)` into `x0`, using `tmp` (length `n`) as scratch, and
    /// returns whether `x0 = 0`: `q = 0` (the controller's case) costs one pass over `q`.
    pub(super) fn unconstrained_minimiser(
        &self,
        q: &[f64],
        tmp: &mut [f64],
        x0: &mut [f64],
    ) -> bool {
        if q.iter().fold(true, |zero, &v| zero & (v == 0.0)) {
            x0.fill(0.0);
            return true;
        }
        self.j0t_times(Normal::Dense(q), tmp);
        tmp.iter_mut().for_each(|t| *t = -*t);
        self.j0_times(tmp, x0);
        false
    }

    fn factor_diagonal(&mut self, p: &[f64], backend: &'static str) -> Result<(), QpError> {
        let n = self.n;
        let max_diag = (0..n).map(|i| p[i * n + i].abs()).fold(0.0, f64::max);
        self.j0.fill(0.0);
        for i in 0..n {
            let value = p[i * n + i];
            if value <= PIVOT_REL_TOL * max_diag || value <= 0.0 {
                return Err(QpError::NotPositiveDefinite {
                    backend,
                    pivot: i,
                    value,
                });
            }
            self.j0_diag[i] = 1.0 / value.sqrt();
            self.j0[(i, i)] = self.j0_diag[i];
        }
        Ok(())
    }

    /// Cholesky `P = L L'` (plain loops: at n ~ 10 they beat a generic routine's set-up cost),
    /// then `J0 = L^{-T}` column by column: column `k` of `J0` is row `k` of `L^{-1}`.
    fn factor_dense(&mut self, p: &[f64], backend: &'static str) -> Result<(), QpError> {
        let n = self.n;
        let max_diag = (0..n).map(|i| p[i * n + i].abs()).fold(0.0, f64::max);
        let l = &mut self.l;
        l.fill(0.0);
        for j in 0..n {
            let mut pivot = p[j * n + j];
            for k in 0..j {
                pivot -= l[(j, k)] * l[(j, k)];
            }
            if pivot <= PIVOT_REL_TOL * max_diag || pivot <= 0.0 {
                return Err(QpError::NotPositiveDefinite {
                    backend,
                    pivot: j,
                    value: pivot,
                });
            }
            let ljj = pivot.sqrt();
            l[(j, j)] = ljj;
            for i in j + 1..n {
                let mut s = p[i * n + j];
                for k in 0..j {
                    s -= l[(i, k)] * l[(j, k)];
                }
                l[(i, j)] = s / ljj;
            }
        }
        // Row k of L^{-1} solves y' L = e_k', i.e. L' y = e_k (back substitution); y_i = 0 for i > k.
        self.j0.fill(0.0);
        for k in 0..n {
            let col = self.j0.col_as_slice_mut(k);
            for i in (0..=k).rev() {
                let mut s = if i == k { 1.0 } else { 0.0 };
                for (m, &cm) in col.iter().enumerate().take(k + 1).skip(i + 1) {
                    s -= l[(m, i)] * cm;
                }
                col[i] = s / l[(i, i)];
            }
        }
        Ok(())
    }
}

fn is_diagonal(p: &[f64], n: usize) -> bool {
    p.iter()
        .enumerate()
        .all(|(k, &v)| v == 0.0 || k / n == k % n)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `J0 J0'` must be `P^{-1}`, checked as `P (J0 J0') = I` (hand-made SPD matrix, 1e-12).
    #[test]
    fn j0_inverts_a_dense_spd_matrix() {
        let p = [4.0, 1.0, 0.5, 1.0, 3.0, -0.2, 0.5, -0.2, 2.0];
        let mut h = Hessian::new(3);
        h.refactor(&p, "test").unwrap();
        let j = &h.j0;
        for r in 0..3 {
            for c in 0..3 {
                let mut prod = 0.0;
                for k in 0..3 {
                    let pinv_kc: f64 = (0..3).map(|m| j[(k, m)] * j[(c, m)]).sum();
                    prod += p[r * 3 + k] * pinv_kc;
                }
                let want = if r == c { 1.0 } else { 0.0 };
                assert!((prod - want).abs() < 1e-12, "({r},{c}) = {prod}");
            }
        }
    }

    #[test]
    fn indefinite_matrix_reports_its_pivot() {
        // [[1, 2], [2, 1]] has second pivot 1 - 4 = -3.
        let mut h = Hessian::new(2);
        let e = h.refactor(&[1.0, 2.0, 2.0, 1.0], "test").unwrap_err();
        assert_eq!(
            e,
            QpError::NotPositiveDefinite {
                backend: "test",
                pivot: 1,
                value: -3.0
            }
        );
        let e = h.refactor(&[1.0, 0.0, 0.0, -1.0], "test").unwrap_err();
        assert_eq!(
            e,
            QpError::NotPositiveDefinite {
                backend: "test",
                pivot: 1,
                value: -1.0
            }
        );
    }
}
