//! The pairwise representation of `K`: one row per unordered pair of tasks, each row a point of
//! the *turning path* in the `(delta_i, delta_j)` plane selected by a phase `p` in `[-1, 1]`.
//!
//! The path is the polyline `V- -> V0 -> V+` with
//!
//! ```text
//! V+ = [1, -1/kappa]    (p = +1: i above j, delta_i <= delta_j / kappa)
//! V0 = [-1, -1]         (p =  0: no relation; binds nothing since delta >= 0)
//! V- = [-1/kappa, 1]    (p = -1: j above i)
//! ```
//!
//! and the row is `V0 + |p| (V_sign(p) - V0)`. On `0 <= p <= 1/2` both entries are `<= 0` (the row
//! binds nothing); on `1/2 < p <= 1` it reads `delta_i <= c(p) delta_j` with `c(p)` decreasing from
//! `+inf` to `1/kappa`, so it is never stronger than "i above j". Symmetrically for `p < 0`. The
//! direction of the row turns monotonically through the non-binding quadrant and never passes
//! `[1, 1]` (which would force both slacks to zero). Each entry is affine in `p` on each side of
//! 0 with slope at most 2 in magnitude.

use crate::kappa::Kappa;
use crate::stack::Stack;

/// The pairs `(i, j)`, `i < j`, in row order: `(0,1), (0,2), .., (0,n-1), (1,2), ..`.
pub(crate) fn all_pairs(n_tasks: usize) -> Vec<(usize, usize)> {
    (0..n_tasks)
        .flat_map(|i| (i + 1..n_tasks).map(move |j| (i, j)))
        .collect()
}

/// The row `[K_ri, K_rj]` of pair `(i, j)` at phase `p` (see the module docs).
pub(crate) fn path_row(p: f64, kappa: Kappa) -> [f64; 2] {
    let inv = kappa.inverse();
    if p == 1.0 {
        [1.0, -inv]
    } else if p == -1.0 {
        [-inv, 1.0]
    } else if p >= 0.0 {
        [-1.0 + 2.0 * p, -1.0 + p * (1.0 - inv)]
    } else {
        let q = -p;
        [-1.0 + q * (1.0 - inv), -1.0 + 2.0 * q]
    }
}

/// The rows of every pair at phases `phases`, two entries per pair.
pub(crate) fn path_rows(phases: &[f64], kappa: Kappa) -> Vec<f64> {
    phases.iter().flat_map(|&p| path_row(p, kappa)).collect()
}

/// The resting phase of every pair for `stack`: `+1` when `i` is above `j`, `-1` when below,
/// `0` when they share a level or either is absent.
pub(crate) fn stack_phases(stack: &Stack, pairs: &[(usize, usize)]) -> Vec<f64> {
    let level: Vec<Option<usize>> = (0..stack.n_tasks()).map(|t| stack.level_of(t)).collect();
    pairs
        .iter()
        .map(|&(i, j)| match (level[i], level[j]) {
            (Some(li), Some(lj)) if li < lj => 1.0,
            (Some(li), Some(lj)) if li > lj => -1.0,
            _ => 0.0,
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn path_hits_the_documented_points_and_is_continuous() {
        let kappa = Kappa::new(4.0).unwrap();
        assert_eq!(path_row(1.0, kappa), [1.0, -0.25]);
        assert_eq!(path_row(-1.0, kappa), [-0.25, 1.0]);
        assert_eq!(path_row(0.0, kappa), [-1.0, -1.0]);
        assert_eq!(path_row(-0.0, kappa), [-1.0, -1.0]);
        for p in [0.999_999_999_f64, -0.999_999_999, 1e-12, -1e-12] {
            let near = path_row(p.round(), kappa);
            let row = path_row(p, kappa);
            assert!(
                (row[0] - near[0]).abs() < 1e-8 && (row[1] - near[1]).abs() < 1e-8,
                "{p}"
            );
        }
        // Binds nothing for |p| <= 1/2; never both entries positive.
        for k in -1000..=1000 {
            let p = f64::from(k) / 1000.0;
            let [a, b] = path_row(p, kappa);
            if p.abs() <= 0.5 {
                assert!(a <= 0.0 && b <= 0.0, "{p}");
            }
            assert!(a <= 0.0 || b <= 0.0, "{p}");
        }
    }

    #[test]
    fn pairs_and_phases_of_a_stack() {
        assert_eq!(all_pairs(3), vec![(0, 1), (0, 2), (1, 2)]);
        let s = Stack::from_indices(vec![vec![2], vec![0, 3]], 4).unwrap();
        let pairs = all_pairs(4);
        // (0,1) absent, (0,2) below, (0,3) same level, (1,*) absent, (2,3) above.
        assert_eq!(
            stack_phases(&s, &pairs),
            vec![0.0, -1.0, 0.0, 0.0, 0.0, 1.0]
        );
    }
}
