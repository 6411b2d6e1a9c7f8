//! The working-set factorisation of the Goldfarb-Idnani method, kept in range-space form.
//!
//! With the `q` active normals as columns of `N` and `P = L L'` (`J0 = L^{-T}`), it keeps the
//! thin QR factorisation `L^{-1} N = Q1 R`: `Q1` (`n x q`, orthonormal columns) and `R` (`q x q`,
//! upper triangular). For a normal `n_p`, with `v = L^{-1} n_p = J0' n_p`:
//!
//! * `d1 = Q1' v`, and the residual `w = v - Q1 d1`, orthogonal to the active span, with
//!   `h = |w|` (modified Gram-Schmidt, repeated once when the first pass cancels more than half
//!   of the norm: "twice is enough" keeps `w` orthogonal to `Q1` to rounding);
//! * the primal step direction is `z = J0 w = P^{-1} n_p - J0 Q1 d1`, the part of `P^{-1} n_p`
//!   that keeps the active rows fixed, and `n_p' z = h^2`;
//! * the dual step direction is `r = R^{-1} d1`;
//! * adding `n_p` appends `w / h` to `Q1` and `d1, h` as a column of `R`;
//! * removing column `k` restores the triangle of `R` with Givens rotations applied to the rows
//!   of `R` and the columns of `Q1`.
//!
//! This is the classic method's `J = L^{-T} [Q1 Q2]` without the null-space block `Q2`: the
//! quantities above are the same (`d2` of the classic method has norm `h`, `J2 J2' n_p = z`), but
//! nothing `O(n^2)` is rotated when a row enters. Every step is `O(q n)` plus one product with
//! `J0'` and one with `J0` (`O(n)` for a diagonal `P`, `O(n^2 / 2)` otherwise); nothing allocates
//! after [`WorkingSet::new`].

use faer::Mat;

use super::hessian::Hessian;
use super::kernels::{axpy, dot, Givens};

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

/// What [`WorkingSet::project`] found out about a normal `n_p`.
#[derive(Debug, Clone, Copy)]
pub(super) struct Projection {
    /// `|v|^2 = |L^{-1} n_p|^2`.
    pub(super) v_norm2: f64,
    /// `h = |w|`, the length of the part of `v` outside the active span (`0` when `q = n`).
    pub(super) h: f64,
}

/// `Q1`, `R` and the vectors of the last projected normal.
#[derive(Debug, Clone)]
pub(super) struct WorkingSet {
    n: usize,
    q: usize,
    /// `Q1`, column-major in one buffer (column `c` at `c * n`), so that two columns can be
    /// borrowed at once by splitting the slice; room for `n` columns.
    q1: Vec<f64>,
    r: Mat<f64>,
    /// `d1 = Q1' v` in the first `q` entries.
    d: Vec<f64>,
    /// `v`, then the residual `w = v - Q1 d1`.
    w: Vec<f64>,
    /// The primal direction `z = J0 w`.
    z: Vec<f64>,
    r_dir: Vec<f64>,
}

impl WorkingSet {
    /// Storage for `n` variables (at most `n` active constraints).
    pub(super) fn new(n: usize) -> Self {
        Self {
            n,
            q: 0,
            q1: vec![0.0; n * n],
            r: Mat::zeros(n, n),
            d: vec![0.0; n],
            w: vec![0.0; n],
            z: vec![0.0; n],
            r_dir: vec![0.0; n],
        }
    }

    /// Empties the working set.
    pub(super) fn reset(&mut self) {
        self.q = 0;
    }

    /// Number of active constraints.
    pub(super) fn len(&self) -> usize {
        self.q
    }

    /// Projects `normal` onto the active span: computes `v`, `d1`, `w`, `h` and `z` (module docs).
    pub(super) fn project(&mut self, hessian: &Hessian, normal: Normal<'_>) -> Projection {
        let (n, q) = (self.n, self.q);
        hessian.j0t_times(normal, &mut self.w);
        let v_norm2 = dot(&self.w, &self.w);
        let basis = &self.q1[..q * n];
        let d1 = &mut self.d[..q];
        d1.fill(0.0);
        orthogonalise(basis, d1, &mut self.w);
        let mut w_norm2 = dot(&self.w, &self.w);
        if w_norm2 < 0.5 * v_norm2 {
            orthogonalise(basis, d1, &mut self.w);
            w_norm2 = dot(&self.w, &self.w);
        }
        hessian.j0_times(&self.w, &mut self.z);
        let h = if q == n { 0.0 } else { w_norm2.sqrt() };
        Projection { v_norm2, h }
    }

    /// The primal direction `z` of the last projected normal (scaled so that `n_p' z = h^2`).
    pub(super) fn primal_direction(&self) -> &[f64] {
        &self.z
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

    /// Appends the last projected normal, which must have `h > 0`: `R[:, q] = (d1, h)`,
    /// `Q1[:, q] = w / h`, `q += 1`.
    pub(super) fn push(&mut self, h: f64) {
        let (n, q) = (self.n, self.q);
        let col = self.r.col_as_slice_mut(q);
        col[..q].copy_from_slice(&self.d[..q]);
        col[q] = h;
        let inv_h = 1.0 / h;
        for (b, &w) in self.q1[q * n..(q + 1) * n].iter_mut().zip(&self.w) {
            *b = inv_h * w;
        }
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
                let (u, v) = two_columns(&mut self.q1, self.n, c);
                g.apply(u, v);
            }
        }
        self.q -= 1;
    }
}

/// One modified Gram-Schmidt pass over the orthonormal columns `b_c` of `basis` (column-major,
/// `d.len()` columns): for each, `w -= (b_c' w) b_c` and `d_c += b_c' w`.
fn orthogonalise(basis: &[f64], d: &mut [f64], w: &mut [f64]) {
    let n = w.len();
    for (dc, col) in d.iter_mut().zip(basis.chunks_exact(n)) {
        let c = dot(col, w);
        *dc += c;
        axpy(-c, col, w);
    }
}

/// Columns `c` and `c + 1` of the column-major `n`-row buffer `m`, both mutable.
#[inline]
fn two_columns(m: &mut [f64], n: usize, c: usize) -> (&mut [f64], &mut [f64]) {
    let (u, v) = m[c * n..(c + 2) * n].split_at_mut(n);
    (u, v)
}
