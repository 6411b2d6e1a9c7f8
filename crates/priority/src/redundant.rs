//! Rows of `K` that cannot bind: the QP may leave them out without changing its solution.
//!
//! A schedule keeps one row per pair of tasks so that every transition can turn it (crate docs),
//! but at rest a chain of `L` levels needs only its `L - 1` relations between neighbouring
//! levels: `delta_0 <= delta_1 / kappa` and `delta_1 <= delta_2 / kappa` already give `delta_0
//! <= delta_2 / kappa^2`, stronger than the pair's own row. [`RedundantRows`] finds, for any
//! `K`, the rows that are implied in this way, so that a controller hands the solver only the
//! rows that can bind (the solvers of `qp-backends` leave out a row whose right-hand side is
//! `+inf`).
//!
//! # Why the rows found are redundant
//!
//! Let every row of `K` have at most one positive entry (true of every `K` a [`crate::Schedule`]
//! or [`crate::LiveSchedule`] gives with [`crate::TransitionMethod::Rotate`] or `Jump`, and of
//! chain matrices). Then the QP's optimal slacks are `>= 0`: replacing `delta` by `max(delta, 0)`
//! keeps every soft row (`a . u + delta >= b` only grows), keeps every row of `K` (a row with its
//! positive entry at `i` and `delta_i <= 0` reads `sum_{j != i} K_rj max(delta_j, 0) <= 0`; with
//! `delta_i > 0` the negative terms only grow in magnitude), and lowers the cost unless nothing
//! changed. Over `delta >= 0`:
//!
//! * a row with no positive entry holds for every `delta >= 0`: it is redundant;
//! * a row with one positive entry `i` and one negative entry `j` reads `delta_i <= c_ij delta_j`,
//!   `c_ij = |K_rj| / K_ri`. It is redundant when a chain of *other* such rows `i -> m_1 -> ..
//!   -> j` has a product of ratios strictly below `c_ij` (in logarithms, a shortest path, by
//!   Floyd-Warshall over the tasks). Every row left out this way is implied by rows kept: a
//!   row on the implying chain that is itself left out is replaced by its own strictly shorter
//!   chain, and this ends because a well-formed `K` has no cycle of ratios whose product is
//!   below 1 (it would force the slacks on it to 0); when such a cycle is found, no pair row is
//!   left out.
//!
//! When some row has two or more positive entries (the `Linear` blend half-way through a swap),
//! nothing is left out.

/// The rows of `K` the QP may leave out; buffers sized once, no allocation per call.
#[derive(Debug, Clone)]
pub struct RedundantRows {
    n_rows: usize,
    n_tasks: usize,
    redundant: Vec<bool>,
    /// Per row: `(i, j, ln c_ij)` when it reads `delta_i <= c_ij delta_j`.
    pair: Vec<Option<(usize, usize, f64)>>,
    /// Shortest log-ratio of a chain from task `a` to task `b` (`n_tasks x n_tasks`).
    dist: Vec<f64>,
}

/// A chain must beat a row's log-ratio by this much to leave it out (rounding never does).
const STRICT: f64 = 1e-9;

impl RedundantRows {
    /// Buffers for `K` of `n_rows x n_tasks`.
    pub fn new(n_rows: usize, n_tasks: usize) -> Self {
        Self {
            n_rows,
            n_tasks,
            redundant: vec![false; n_rows],
            pair: vec![None; n_rows],
            dist: vec![f64::INFINITY; n_tasks * n_tasks],
        }
    }

    /// Finds the redundant rows of `k` (row-major `n_rows x n_tasks`, finite entries) and returns
    /// them, `true` for a row that cannot bind (module docs). Allocates nothing.
    ///
    /// # Panics
    /// When `k.len() != n_rows * n_tasks` (a caller's sizing bug).
    ///
    /// ```
    /// // T0 above T1 above T2 (kappa = 2), all three pairs: the pair (0, 2) is implied, and
    /// // the row [-1, -1] of a pair with no relation binds nothing.
    /// let k = [
    ///     1.0, -0.5, 0.0, // delta_0 <= delta_1 / 2
    ///     1.0, 0.0, -0.5, // delta_0 <= delta_2 / 2: implied (delta_0 <= delta_2 / 4)
    ///     0.0, 1.0, -0.5, // delta_1 <= delta_2 / 2
    ///     -1.0, 0.0, -1.0, // binds nothing
    /// ];
    /// let mut rows = priority::RedundantRows::new(4, 3);
    /// assert_eq!(rows.find(&k), &[false, true, false, true]);
    /// ```
    pub fn find(&mut self, k: &[f64]) -> &[bool] {
        let n = self.n_tasks;
        assert_eq!(
            k.len(),
            self.n_rows * n,
            "RedundantRows: K must be n_rows x n_tasks"
        );
        self.redundant.fill(false);
        if n == 0 {
            return &self.redundant;
        }
        for ((row, redundant), pair) in (k.chunks_exact(n))
            .zip(&mut self.redundant)
            .zip(&mut self.pair)
        {
            *pair = None;
            let (mut positive, mut negative) = (None, None);
            let (mut n_positive, mut n_negative) = (0, 0);
            for (j, &v) in row.iter().enumerate() {
                if v > 0.0 {
                    n_positive += 1;
                    positive = Some(j);
                } else if v < 0.0 {
                    n_negative += 1;
                    negative = Some(j);
                }
            }
            match (n_positive, n_negative, positive, negative) {
                (0, _, _, _) => *redundant = true,
                (1, 1, Some(i), Some(j)) => *pair = Some((i, j, (-row[j] / row[i]).ln())),
                (1, _, _, _) => {}
                // Two positive entries: slacks may go negative, nothing is safe to leave out.
                _ => {
                    self.redundant.fill(false);
                    return &self.redundant;
                }
            }
        }
        if n < 3 {
            return &self.redundant;
        }
        // Shortest chains (Floyd-Warshall on log-ratios).
        self.dist.fill(f64::INFINITY);
        for &(i, j, w) in self.pair.iter().flatten() {
            let d = &mut self.dist[i * n + j];
            *d = d.min(w);
        }
        for m in 0..n {
            for a in 0..n {
                let d_am = self.dist[a * n + m];
                if d_am == f64::INFINITY {
                    continue;
                }
                for b in 0..n {
                    let via = d_am + self.dist[m * n + b];
                    if via < self.dist[a * n + b] {
                        self.dist[a * n + b] = via;
                    }
                }
            }
        }
        if (0..n).any(|a| self.dist[a * n + a] < -STRICT) {
            return &self.redundant; // a cycle of ratios below 1: K is not well-formed
        }
        for (redundant, pair) in self.redundant.iter_mut().zip(&self.pair) {
            if let Some((i, j, w)) = *pair {
                let chain = (0..n)
                    .filter(|&m| m != i && m != j)
                    .map(|m| self.dist[i * n + m] + self.dist[m * n + j])
                    .fold(f64::INFINITY, f64::min);
                *redundant = chain < w - STRICT;
            }
        }
        &self.redundant
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_chain_keeps_its_neighbours_only() {
        // 4 tasks on 4 levels, all 6 pairs at rest (kappa = 3).
        let inv = 1.0 / 3.0;
        let mut k = vec![0.0; 6 * 4];
        let pairs = [(0, 1), (0, 2), (0, 3), (1, 2), (1, 3), (2, 3)];
        for (r, &(i, j)) in pairs.iter().enumerate() {
            k[r * 4 + i] = 1.0;
            k[r * 4 + j] = -inv;
        }
        let mut rows = RedundantRows::new(6, 4);
        assert_eq!(rows.find(&k), &[false, true, true, false, true, false]);
    }

    #[test]
    fn a_weak_chain_does_not_imply_a_strong_row() {
        // delta_0 <= 3 delta_1, delta_1 <= 3 delta_2 (rows half-way through a turn) do not give
        // delta_0 <= delta_2 / 2.
        let k = [1.0, -3.0, 0.0, 0.0, 1.0, -3.0, 1.0, 0.0, -0.5];
        let mut rows = RedundantRows::new(3, 3);
        assert_eq!(rows.find(&k), &[false, false, false]);
        // Equal products do not count (a strict improvement is needed): delta_0 <= delta_1,
        // delta_1 <= delta_2 and delta_0 <= delta_2 are all kept.
        let k = [1.0, -1.0, 0.0, 0.0, 1.0, -1.0, 1.0, 0.0, -1.0];
        assert_eq!(rows.find(&k), &[false, false, false]);
    }

    #[test]
    fn two_positive_entries_or_a_shrinking_cycle_leave_everything_in() {
        let k = [0.5, 0.5, 0.0, -1.0, -1.0, 0.0, 1.0, -0.5, -0.5];
        let mut rows = RedundantRows::new(3, 3);
        assert_eq!(rows.find(&k), &[false, false, false]);
        // delta_0 <= delta_1 / 2 <= delta_2 / 4 <= delta_0 / 8: not well-formed.
        let k = [1.0, -0.5, 0.0, 0.0, 1.0, -0.5, -0.5, 0.0, 1.0];
        assert_eq!(rows.find(&k), &[false, false, false]);
    }
}
