//! The warm-start fast path: check a remembered working set with one equality-constrained solve.
//!
//! For a working set `W` (the equalities plus the rows active in the previous solve) with unit
//! normals `N` and right-hand sides `b_W`, the minimiser of the cost subject to `N' x = b_W` is
//!
//! ```text
//! V = J0' N,   (V'V) lambda = b_W - N' x0,   x = x0 + J0 V lambda          (J0 J0' = P^{-1})
//! ```
//!
//! If `V'V` is safely positive definite, every multiplier of an inequality is `>= -dual_tol`, the
//! rows of `W` hold to the primal tolerance and no other row is violated, then `x` is the optimum
//! (the KKT conditions hold) and the solve is over: `O(k^2 n)` work for `k` rows, no Givens
//! rotations. Every row, those of `W` included, is checked on the computed `x` by the caller
//! ([`Constraints::all_hold`]): the residual of the `k x k` system would be the same in exact
//! arithmetic (`N' J0 = V'`), but it misses the rounding of forming `x = x0 + X lambda`, which
//! for large multipliers (nearly parallel or opposed rows, `V'V` ill-conditioned) can move `x` far
//! beyond the tolerance. Otherwise nothing is kept and the dual method runs from scratch
//! (preferring the rows of `W` when it picks the next violated row), so a wrong guess costs time,
//! never accuracy.
//!
//! `V`, `X = J0 V` and the Cholesky factor `C` of `V'V` depend only on the normals and on `P`, and
//! row `i` of `C` only on the first `i + 1` columns of `V`. They are kept between solves: the
//! leading rows whose constraint ids and normals (the constraints' stamps) are unchanged, under an
//! unchanged `P`, are reused, and only the rest is computed. The caller orders the guessed rows by
//! stamp (least recently changed first), so that in a control loop the rows that do not move
//! (bounds, priority rows) form the reused prefix and only the task rows, whose Jacobians move
//! every step, are factored again; a loop whose rows do not change at all pays `O(k^2 + k n)` for
//! the right-hand sides only.
//!
//! Sparse rows cost what their non-zeros cost. Under a diagonal `P`, `V = J0' N` and `X = J0 V`
//! keep the zeros of `N`, so a bound's column of `V` has one entry and a row with two non-zero
//! entries (a priority row `sigma_i - kappa^-1 sigma_j`) two: their products with other columns,
//! and their part of `X lambda`, take one or two multiplications. And a row of `C` is zero
//! before the first column where it is not (its envelope: `C_im = 0` for `m < lo_i`, as
//! `(V'V)_im` is), so the factor's substitutions start at the later of two rows' envelopes and
//! the forward solve for `lambda` at the row's own. A chain of priority rows has a bidiagonal
//! `C`: a task row's entries against it cost `O(1)` each instead of `O(k)`. Every term left out
//! is an exact zero, so the numbers are those of the dense loops (up to the sign of a zero: a
//! sum that starts at `-0.0` and only meets zero terms may end at `+0.0` in one and `-0.0` in
//! the other).

use super::constraints::Constraints;
use super::factor::Normal;
use super::hessian::Hessian;
use super::kernels::{axpy, dot, pair_dot, unit_dot};

/// Relative size below which a pivot of `V'V` means the guessed rows are (nearly) dependent.
const GRAM_PIVOT_REL_TOL: f64 = 1e-10;

/// Where a column of `V` (and the same column of `X = J0 V`) can be non-zero.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Support {
    Dense,
    /// A bound under a diagonal `P`.
    One(usize),
    /// A row with two non-zero entries under a diagonal `P`.
    Two([usize; 2]),
}

impl Support {
    /// The support of constraint `id`'s column of `V`.
    fn of(hessian: &Hessian, cons: &Constraints, id: usize) -> Self {
        if !hessian.is_diagonal() {
            return Support::Dense;
        }
        match (cons.normal(id), cons.pair(id)) {
            (Normal::Unit { index, .. }, _) => Support::One(index),
            (Normal::Dense(_), Some(pair)) => Support::Two(pair),
            (Normal::Dense(_), None) => Support::Dense,
        }
    }
}

/// `a . b` for columns with supports `sa`, `sb`: the number [`dot`] gives, bit for bit.
#[inline]
fn support_dot(a: &[f64], sa: Support, b: &[f64], sb: Support) -> f64 {
    match (sa, sb) {
        (Support::One(i), _) | (_, Support::One(i)) => unit_dot(a, b, i),
        (Support::Two(pair), _) | (_, Support::Two(pair)) => pair_dot(a, b, pair),
        (Support::Dense, Support::Dense) => dot(a, b),
    }
}

/// Scratch for the check (sized for at most `n` rows).
#[derive(Debug, Clone)]
pub(super) struct GuessCheck {
    n: usize,
    /// `V` column-major, column `j` is `J0' n_j`.
    v: Vec<f64>,
    /// `X = J0 V` column-major: the minimiser is `x = x0 + X lambda`.
    x_dir: Vec<f64>,
    /// Cholesky factor `C` of `V'V = C C'`, row-major lower triangle (row stride `n`).
    gram: Vec<f64>,
    /// `1 / C_ii` per row of `gram`: the substitutions and the factor's own rows multiply by it,
    /// so that no division lies on their chains of dependent operations.
    inv_pivot: Vec<f64>,
    /// Per row of `gram`: the first column where it is non-zero (its envelope).
    lo: Vec<usize>,
    /// Per column of `v` and `x_dir`: where it can be non-zero.
    support: Vec<Support>,
    /// The rows (ids and stamps) whose columns of `v`, `x_dir` and rows of `gram` are valid, in
    /// order, for the Hessian of epoch `factor_hessian`.
    factor_ids: Vec<usize>,
    factor_stamps: Vec<u64>,
    factor_hessian: Option<u64>,
    /// The constraint list's epoch when `factor_ids` were last all valid: while it is unchanged,
    /// so are their stamps.
    factor_epoch: Option<u64>,
}

/// What [`GuessCheck::try_solve`] needs besides the scratch.
pub(super) struct Tolerances {
    pub(super) dual: f64,
}

/// The starting point of the check.
pub(super) struct Start<'a> {
    /// The unconstrained minimiser `x0`.
    pub(super) x0: &'a [f64],
    /// Whether `x0 = 0` (then `b - N' x0 = b` needs no products).
    pub(super) x0_is_zero: bool,
}

impl GuessCheck {
    pub(super) fn new(n: usize) -> Self {
        Self {
            n,
            v: vec![0.0; n * n],
            x_dir: vec![0.0; n * n],
            gram: vec![0.0; n * n],
            inv_pivot: vec![0.0; n],
            lo: vec![0; n],
            support: vec![Support::Dense; n],
            factor_ids: Vec::with_capacity(n),
            factor_stamps: Vec::with_capacity(n),
            factor_hessian: None,
            factor_epoch: None,
        }
    }

    /// Solves over the rows `ids` (equalities first, `n_eq` of them) from `start`: writes the
    /// minimiser into `x`, the multipliers into `lambda` and returns `true` when the Gram factor
    /// exists, every multiplier is finite and no inequality's is below `-tol.dual`. The caller then
    /// checks every row on `x`.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn try_solve(
        &mut self,
        hessian: &Hessian,
        cons: &Constraints,
        ids: &[usize],
        n_eq: usize,
        tol: &Tolerances,
        start: &Start<'_>,
        x: &mut [f64],
        lambda: &mut Vec<f64>,
    ) -> bool {
        let (n, k) = (self.n, ids.len());
        if k > n {
            return false;
        }
        if !self.factor(hessian, cons, ids) {
            return false;
        }
        // lambda = (C C')^{-1} (b - N' x0): forward substitution ...
        lambda.clear();
        // (C's entries before a row's envelope are zero and left out).
        for (i, &id) in ids.iter().enumerate() {
            let lo = self.lo[i];
            let row = &self.gram[i * n + lo..i * n + i];
            let b = cons.get(id).rhs;
            let mut s = if start.x0_is_zero {
                b
            } else {
                -cons.slack(id, start.x0)
            };
            for (&c, &l) in row.iter().zip(&lambda[lo..]) {
                s -= c * l;
            }
            lambda.push(s * self.inv_pivot[i]);
        }
        // ... then back substitution with C'.
        for i in (0..k).rev() {
            let (head, tail) = lambda.split_at_mut(i + 1);
            let mut s = head[i];
            for (m, &lm) in tail.iter().enumerate() {
                s -= self.gram[(i + 1 + m) * n + i] * lm;
            }
            head[i] = s * self.inv_pivot[i];
        }
        // A non-finite multiplier fails here too (the caller relies on it).
        let acceptable = |(i, &l): (usize, &f64)| l.is_finite() && (i < n_eq || l >= -tol.dual);
        if !lambda.iter().enumerate().all(acceptable) {
            return false;
        }
        // x = x0 + X lambda.
        x.copy_from_slice(start.x0);
        for ((col, &l), &support) in self
            .x_dir
            .chunks_exact(n)
            .zip(lambda.iter())
            .zip(&self.support)
        {
            match support {
                Support::One(i) => x[i] += l * col[i],
                Support::Two([i, j]) => {
                    x[i] += l * col[i];
                    x[j] += l * col[j];
                }
                Support::Dense => axpy(l, col, x),
            }
        }
        true
    }

    /// Brings `V`, `X = J0 V` and the Cholesky factor of `V'V` up to date for the rows `ids` (at
    /// most `n`), computing only what follows the longest still-valid prefix; `false` when a pivot
    /// shows the rows (nearly) dependent.
    fn factor(&mut self, hessian: &Hessian, cons: &Constraints, ids: &[usize]) -> bool {
        let (n, k) = (self.n, ids.len());
        if self.factor_hessian != Some(hessian.epoch()) {
            self.factor_ids.clear();
            self.factor_stamps.clear();
            self.factor_hessian = Some(hessian.epoch());
            self.factor_epoch = None;
        }
        if self.factor_epoch == Some(cons.epoch()) && self.factor_ids.get(..k) == Some(ids) {
            return true;
        }
        self.factor_epoch = None;
        let valid = self
            .factor_ids
            .iter()
            .zip(&self.factor_stamps)
            .zip(ids)
            .take_while(|((&fid, &stamp), &id)| fid == id && stamp == cons.stamp(id))
            .count();
        // Rows past `valid` were not checked against their stamps: they must not outlive this
        // epoch as if they were (a later, longer guess would take them from the shortcut above).
        self.factor_ids.truncate(valid);
        self.factor_stamps.truncate(valid);
        if valid == k {
            self.factor_epoch = Some(cons.epoch());
            return true;
        }
        for (j, &id) in ids.iter().enumerate().skip(valid) {
            let (v, x_dir) = (
                &mut self.v[j * n..(j + 1) * n],
                &mut self.x_dir[j * n..(j + 1) * n],
            );
            hessian.j0t_and_back(cons.normal(id), v, x_dir);
            self.support[j] = Support::of(hessian, cons, id);
        }
        // Rows `valid..k` of the Cholesky factor of the Gram matrix V'V (row-major lower triangle).
        for (i, &id) in ids.iter().enumerate().skip(valid) {
            // Row i's envelope so far: its first non-zero column (`i` while there is none).
            self.lo[i] = i;
            for j in 0..=i {
                let (vi, vj) = (&self.v[i * n..(i + 1) * n], &self.v[j * n..(j + 1) * n]);
                let mut s = support_dot(vi, self.support[i], vj, self.support[j]);
                let diag = s;
                for m in self.lo[i].max(self.lo[j])..j {
                    s -= self.gram[i * n + m] * self.gram[j * n + m];
                }
                if i == j {
                    if s.is_nan() || s <= GRAM_PIVOT_REL_TOL * diag {
                        return false;
                    }
                    let pivot = s.sqrt();
                    self.gram[i * n + i] = pivot;
                    self.inv_pivot[i] = 1.0 / pivot;
                } else {
                    let c = s * self.inv_pivot[j];
                    self.gram[i * n + j] = c;
                    if c != 0.0 && self.lo[i] == i {
                        self.lo[i] = j;
                    }
                }
            }
            self.factor_ids.push(id);
            self.factor_stamps.push(cons.stamp(id));
        }
        self.factor_epoch = Some(cons.epoch());
        true
    }
}
