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
//! rotations. Otherwise nothing is kept and the dual method runs from scratch (preferring the
//! rows of `W` when it picks the next violated row), so a wrong guess costs time, never accuracy.
//!
//! `V` and the Cholesky factor of `V'V` depend only on the normals and on `P`; they are kept and
//! reused while the guessed rows, the constraint list's epoch and the Hessian's epoch stay the
//! same (a control loop whose rows and active set do not change then pays `O(k^2 + k n)` for the
//! right-hand sides only).

use super::constraints::Constraints;
use super::hessian::Hessian;
use super::kernels::{axpy, dot};

/// Relative size below which a pivot of `V'V` means the guessed rows are (nearly) dependent.
const GRAM_PIVOT_REL_TOL: f64 = 1e-10;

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
    /// What `v`, `x_dir` and `gram` currently hold: the rows `factor_ids` of the constraint list
    /// at `factor_key` (list epoch, Hessian epoch); `None` when they hold nothing usable.
    factor_key: Option<(u64, u64)>,
    factor_ids: Vec<usize>,
}

/// What [`GuessCheck::try_solve`] needs besides the scratch.
pub(super) struct Tolerances {
    pub(super) primal: f64,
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
            factor_key: None,
            factor_ids: Vec::with_capacity(n),
        }
    }

    /// Solves over the rows `ids` (equalities first, `n_eq` of them; `in_guess[id]` marks them)
    /// from `start`; on success writes the minimiser into `x`, the multipliers into `lambda` and
    /// returns `true`.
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
        in_guess: &[bool],
    ) -> bool {
        let (n, k) = (self.n, ids.len());
        if k > n {
            return false;
        }
        let key = (cons.epoch(), hessian.epoch());
        if self.factor_key != Some(key) || self.factor_ids != ids {
            self.factor_key = None;
            if !self.factor(hessian, cons, ids) {
                return false;
            }
            self.factor_key = Some(key);
            self.factor_ids.clear();
            self.factor_ids.extend_from_slice(ids);
        }
        // lambda = (C C')^{-1} (b - N' x0): forward substitution ...
        lambda.clear();
        for (i, &id) in ids.iter().enumerate() {
            let row = &self.gram[i * n..i * n + i + 1];
            let mut s = if start.x0_is_zero {
                cons.get(id).rhs
            } else {
                -cons.slack(id, start.x0)
            };
            for (&c, &l) in row.iter().zip(lambda.iter()) {
                s -= c * l;
            }
            lambda.push(s / row[i]);
        }
        // ... then back substitution with C'.
        for i in (0..k).rev() {
            let (head, tail) = lambda.split_at_mut(i + 1);
            let mut s = head[i];
            for (m, &lm) in tail.iter().enumerate() {
                s -= self.gram[(i + 1 + m) * n + i] * lm;
            }
            head[i] = s / self.gram[i * n + i];
        }
        if lambda[n_eq..].iter().any(|&l| l < -tol.dual) {
            return false;
        }
        // x = x0 + X lambda.
        x.copy_from_slice(start.x0);
        for (col, &l) in self.x_dir.chunks_exact(n).zip(lambda.iter()) {
            axpy(l, col, x);
        }
        // Primal check: guessed rows hold with equality, every other row holds.
        cons.all_hold(x, tol.primal, in_guess)
    }

    /// Computes `V = J0' N`, `X = J0 V` and the Cholesky factor of `V'V` for the rows `ids` (at
    /// most `n`); `false` when a pivot shows the rows (nearly) dependent.
    fn factor(&mut self, hessian: &Hessian, cons: &Constraints, ids: &[usize]) -> bool {
        let (n, k) = (self.n, ids.len());
        for (j, &id) in ids.iter().enumerate() {
            let v = &mut self.v[j * n..(j + 1) * n];
            hessian.j0t_times(cons.normal(id), v);
            let x_dir = &mut self.x_dir[j * n..(j + 1) * n];
            x_dir.fill(0.0);
            hessian.add_j0_times(v, x_dir);
        }
        // Cholesky of the Gram matrix V'V, row-major lower triangle in `gram`.
        for i in 0..k {
            for j in 0..=i {
                let mut s = dot(&self.v[i * n..(i + 1) * n], &self.v[j * n..(j + 1) * n]);
                let diag = s;
                for m in 0..j {
                    s -= self.gram[i * n + m] * self.gram[j * n + m];
                }
                if i == j {
                    if s.is_nan() || s <= GRAM_PIVOT_REL_TOL * diag {
                        return false;
                    }
                    self.gram[i * n + i] = s.sqrt();
                } else {
                    self.gram[i * n + j] = s / self.gram[j * n + j];
                }
            }
        }
        true
    }
}
