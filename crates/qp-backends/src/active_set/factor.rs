//! The working-set factorisation of the Goldfarb-Idnani method.
//!
//! With the `q` active normals as columns of `N` and `P = L L'`, it keeps
//! `L^{-1} N = Q [R; 0]` as `J = L^{-T} Q` (`n x n`) and `R` (`q x q`, upper triangular):
//!
//! * `d = J' n_p` splits into `d1` (first `q`) and `d2` (the rest);
//! * the primal step direction is `z = J2 d2` (the `P`-projected part of `P^{-1} n_p` that keeps
//!   the active rows fixed) and `n_p' z = |d2|^2`;
//! * the dual step direction is `r = R^{-1} d1`;
//! * adding `n_p` rotates `d2` onto its first entry (Givens on `J2`, which only changes the basis
//!   of the null space) and appends `d1, |d2|` as a column of `R`;
//! * removing column `k` restores the triangle of `R` with Givens rotations applied to the rows
//!   of `R` and the columns of `J`.
//!
//! Every step is `O(n^2)`; nothing allocates after [`WorkingSet::new`].

use faer::Mat;

use super::kernels::{dot, Givens};

/// The normal of one internal constraint `n' x >= b`.
#[derive(Debug, Clone, Copy)]
pub(super) enum Normal<'a> {
    /// A dense unit-norm vector.
    Dense(&'a [f64]),
    /// `sign * e_index`.
    Unit {
        /// The variable.
        index: usize,
        /// `+1` or `-1`.
        sign: f64,
    },
}

impl Normal<'_> {
    /// `n' x`.
    #[inline]
    pub(super) fn dot(self, x: &[f64]) -> f64 {
        match self {
            Normal::Dense(row) => dot(row, x),
            Normal::Unit { index, sign } => sign * x[index],
        }
    }
}

/// `J`, `R` and the scratch vectors of one solve.
#[derive(Debug, Clone)]
pub(super) struct WorkingSet {
    n: usize,
    q: usize,
    /// `J`, column-major in one buffer (column `c` at `c * n`), so that two columns can be
    /// borrowed at once by splitting the slice.
    j: Vec<f64>,
    r: Mat<f64>,
    d: Vec<f64>,
    r_dir: Vec<f64>,
}

impl WorkingSet {
    /// Storage for `n` variables (at most `n` active constraints).
    pub(super) fn new(n: usize) -> Self {
        Self {
            n,
            q: 0,
            j: vec![0.0; n * n],
            r: Mat::zeros(n, n),
            d: vec![0.0; n],
            r_dir: vec![0.0; n],
        }
    }

    /// Empties the working set: `J = J0`, `q = 0`.
    pub(super) fn reset(&mut self, j0: &Mat<f64>) {
        let n = self.n;
        for (c, col) in self.j.chunks_exact_mut(n).enumerate() {
            col.copy_from_slice(j0.col_as_slice(c));
        }
        self.q = 0;
    }

    /// Number of active constraints.
    pub(super) fn len(&self) -> usize {
        self.q
    }

    /// Computes `d = J' n_p`, returns `|d|^2` (`= |L^{-1} n_p|^2`).
    pub(super) fn project(&mut self, normal: Normal<'_>) -> f64 {
        match normal {
            Normal::Dense(row) => {
                for (dc, col) in self.d.iter_mut().zip(self.j.chunks_exact(self.n)) {
                    *dc = dot(col, row);
                }
            }
            Normal::Unit { index, sign } => {
                for (dc, col) in self.d.iter_mut().zip(self.j.chunks_exact(self.n)) {
                    *dc = sign * col[index];
                }
            }
        }
        dot(&self.d, &self.d)
    }

    /// Rotates `d2` (entries `q..n` of `d`) onto its first entry, rotating the columns `q..n` of
    /// `J` alike, and returns that entry `h` (`|h| = |d2|`; `0` when `q = n`). Afterwards the
    /// primal direction is `z = h * J[:, q]` ([`WorkingSet::step_column`]).
    pub(super) fn rotate_null_space(&mut self) -> f64 {
        let (n, q) = (self.n, self.q);
        if q == n {
            return 0.0;
        }
        for c in (q + 1..n).rev() {
            let (a, b) = (self.d[c - 1], self.d[c]);
            if let Some((g, r)) = Givens::zeroing(a, b) {
                self.d[c - 1] = r;
                self.d[c] = 0.0;
                let (u, v) = two_columns(&mut self.j, n, c - 1);
                g.apply(u, v);
            }
        }
        self.d[q]
    }

    /// Column `q` of `J` (valid after [`WorkingSet::rotate_null_space`] with `q < n`).
    pub(super) fn step_column(&self) -> &[f64] {
        &self.j[self.q * self.n..(self.q + 1) * self.n]
    }

    /// The dual direction `r = R^{-1} d1` (length `q`), by back substitution over `R`'s columns.
    pub(super) fn dual_direction(&mut self) -> &[f64] {
        let q = self.q;
        let r_dir = &mut self.r_dir[..q];
        r_dir.copy_from_slice(&self.d[..q]);
        for c in (0..q).rev() {
            let col = &self.r.col_as_slice(c)[..=c];
            r_dir[c] /= col[c];
            let rc = r_dir[c];
            for (ri, &rij) in r_dir[..c].iter_mut().zip(col) {
                *ri -= rij * rc;
            }
        }
        r_dir
    }

    /// Appends the constraint whose `d` was last rotated: `R[:, q] = d[0..=q]`, `q += 1`.
    pub(super) fn push(&mut self) {
        let q = self.q;
        self.r.col_as_slice_mut(q)[..=q].copy_from_slice(&self.d[..=q]);
        self.q += 1;
    }

    /// Removes the active constraint at position `k` and re-triangularises `R`.
    pub(super) fn remove(&mut self, k: usize) {
        let q = self.q;
        for c in k..q - 1 {
            // Shift column c + 1 of R into c (rows 0..=c+1 are meaningful).
            let (left, right) = self.r.split_at_col_mut(c + 1);
            let dst = left
                .col_mut(c)
                .try_as_col_major_mut()
                .map(|col| col.as_slice_mut());
            let src = right.col(0).try_as_col_major().map(|col| col.as_slice());
            if let (Some(dst), Some(src)) = (dst, src) {
                dst[..=c + 1].copy_from_slice(&src[..=c + 1]);
            }
        }
        for c in k..q - 1 {
            // Column c now has a subdiagonal entry R[c+1, c]: rotate rows c, c+1 to zero it.
            let (a, b) = (self.r[(c, c)], self.r[(c + 1, c)]);
            if let Some((g, rr)) = Givens::zeroing(a, b) {
                self.r[(c, c)] = rr;
                self.r[(c + 1, c)] = 0.0;
                for cc in c + 1..q - 1 {
                    let (mut x, mut y) = (self.r[(c, cc)], self.r[(c + 1, cc)]);
                    g.apply_pair(&mut x, &mut y);
                    self.r[(c, cc)] = x;
                    self.r[(c + 1, cc)] = y;
                }
                let (u, v) = two_columns(&mut self.j, self.n, c);
                g.apply(u, v);
            }
        }
        self.q -= 1;
    }
}

/// Columns `c` and `c + 1` of the column-major `n`-row buffer `m`, both mutable.
#[inline]
fn two_columns(m: &mut [f64], n: usize, c: usize) -> (&mut [f64], &mut [f64]) {
    let (u, v) = m[c * n..(c + 2) * n].split_at_mut(n);
    (u, v)
}
