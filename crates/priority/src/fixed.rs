//! A constant prioritization: one `K` for all time.

use crate::error::PriorityError;
use crate::kappa::{Kappa, MAX_CHAIN_RATIO};
use crate::stack::{Stack, TaskSet};
use crate::well_formed::check_well_formed;
use crate::{InsertionForm, Prioritization};
use std::ops::Range;

/// A constant, well-formed `K` and constant `rho` (paper eq. (10) with `K delta <= 0`) over named
/// soft tasks.
#[derive(Debug, Clone, PartialEq)]
pub struct FixedPriority {
    tasks: TaskSet,
    k: Vec<f64>,
    n_rows: usize,
    rho: Vec<f64>,
    certificate: Vec<f64>,
    insertion_form: InsertionForm,
}

impl FixedPriority {
    /// The paper's chain matrix of the stack `levels` (names of `tasks`, highest level first;
    /// [`Stack::chain_matrix`]). Tasks in the stack have `rho = 1`; tasks of the set that the
    /// stack does not list have `rho = 0` (not inserted), exactly as in a [`crate::Schedule`]
    /// without events. As there, `kappa` is capped for a deep stack: `K` uses
    /// `min(kappa, MAX_CHAIN_RATIO^(1 / (levels - 1)))` ([`crate::MAX_CHAIN_RATIO`]).
    ///
    /// # Errors
    /// As [`TaskSet::stack`] for the levels; [`PriorityError::InvalidKappa`] unless `kappa` is
    /// finite and `> 1`.
    pub fn new<L, S>(
        tasks: TaskSet,
        levels: &[L],
        kappa: f64,
        insertion_form: InsertionForm,
    ) -> Result<Self, PriorityError>
    where
        L: AsRef<[S]>,
        S: AsRef<str>,
    {
        let stack = tasks.stack(levels)?;
        Self::from_stack(tasks, &stack, kappa, insertion_form)
    }

    /// As [`FixedPriority::new`], from a stack of task indices (columns of `tasks`).
    ///
    /// # Errors
    /// [`PriorityError::TaskCount`] when the stack is not over `tasks.len()` tasks;
    /// [`PriorityError::InvalidKappa`] unless `kappa` is finite and `> 1`.
    pub fn from_stack(
        tasks: TaskSet,
        stack: &Stack,
        kappa: f64,
        insertion_form: InsertionForm,
    ) -> Result<Self, PriorityError> {
        if stack.n_tasks() != tasks.len() {
            return Err(PriorityError::TaskCount {
                what: "stack",
                expected: tasks.len(),
                got: stack.n_tasks(),
            });
        }
        let kappa = Kappa::new(kappa)?.capped_for(stack.levels().len());
        let (k, n_rows) = stack.chain_matrix(kappa.value())?;
        let rho = (0..stack.n_tasks())
            .map(|t| f64::from(u8::from(stack.contains(t))))
            .collect();
        Self::checked(tasks, k, n_rows, rho, insertion_form)
    }

    /// A user-given `K` (row-major, `n_rows x tasks.len()`), checked well-formed and within
    /// [`crate::MAX_CHAIN_RATIO`] along every chain of its relations; every task has `rho = 1`.
    ///
    /// # Errors
    /// As [`check_well_formed`]; [`PriorityError::ChainTooDeep`] when the product of the rows'
    /// ratios along a chain exceeds the bound.
    pub fn from_matrix(
        tasks: TaskSet,
        k: Vec<f64>,
        n_rows: usize,
        insertion_form: InsertionForm,
    ) -> Result<Self, PriorityError> {
        let rho = vec![1.0; tasks.len()];
        Self::checked(tasks, k, n_rows, rho, insertion_form)
    }

    fn checked(
        tasks: TaskSet,
        k: Vec<f64>,
        n_rows: usize,
        rho: Vec<f64>,
        insertion_form: InsertionForm,
    ) -> Result<Self, PriorityError> {
        // First: a chain too deep for the bound is also too deep for the LP's own scaling,
        // which would report it as not well-formed.
        check_chain_ratio(&k, tasks.len())?;
        let certificate = check_well_formed(&k, n_rows, tasks.len())?;
        Ok(Self {
            tasks,
            k,
            n_rows,
            rho,
            certificate,
            insertion_form,
        })
    }

    /// The matrix, row-major `n_rows x n_tasks`.
    pub fn matrix(&self) -> &[f64] {
        &self.k
    }

    /// A `d` with every entry `>= 1` and `K d <= 0` (proof that `K` is well-formed).
    pub fn certificate(&self) -> &[f64] {
        &self.certificate
    }
}

impl Prioritization for FixedPriority {
    fn tasks(&self) -> &TaskSet {
        &self.tasks
    }

    fn n_rows(&self) -> usize {
        self.n_rows
    }

    /// # Panics
    /// When `k.len() != n_rows * n_tasks` (a caller's sizing bug, not user input).
    fn k_at(&self, _t: f64, k: &mut [f64]) {
        k.copy_from_slice(&self.k);
    }

    /// # Panics
    /// When `rho.len() != n_tasks` (a caller's sizing bug, not user input).
    fn rho_at(&self, _t: f64, rho: &mut [f64]) {
        rho.copy_from_slice(&self.rho);
    }

    fn insertion_form(&self) -> InsertionForm {
        self.insertion_form
    }

    /// All time: `K` and `rho` are fixed at construction.
    fn steady_span(&self, _t: f64) -> Option<Range<f64>> {
        Some(f64::NEG_INFINITY..f64::INFINITY)
    }
}

/// Fails when the rows of `k` (row-major, `n` columns, well-formed) ask for a ratio beyond
/// [`MAX_CHAIN_RATIO`] along a chain: a row with `K_ri > 0` asks `delta_i <= (|K_rj| / K_ri)
/// delta_j` of each task `j` with `K_rj < 0`, a ratio `K_ri / |K_rj|`; the products of these
/// ratios along paths are maximised (longest paths in logarithms, Bellman-Ford). A cycle whose
/// product exceeds 1 (`K` not well-formed) is left to [`check_well_formed`] to report.
fn check_chain_ratio(k: &[f64], n: usize) -> Result<(), PriorityError> {
    if n == 0 {
        return Ok(());
    }
    let mut edges = Vec::new();
    for row in k.chunks_exact(n) {
        for (i, &ki) in row.iter().enumerate().filter(|(_, &v)| v > 0.0) {
            for (j, &kj) in row.iter().enumerate().filter(|(_, &v)| v < 0.0) {
                edges.push((i, j, (ki / -kj).ln()));
            }
        }
    }
    // best[top * n + t]: the largest log-ratio of a chain from `top` to `t`, with its length.
    let mut best = vec![(f64::NEG_INFINITY, 0_usize); n * n];
    for t in 0..n {
        best[t * n + t] = (0.0, 0);
    }
    let mut changed = true;
    for _ in 0..=n {
        if !changed {
            break;
        }
        changed = false;
        for &(i, j, w) in &edges {
            for top in 0..n {
                let (via, length) = best[top * n + i];
                if via.is_finite() && via + w > best[top * n + j].0 + 1e-12 {
                    best[top * n + j] = (via + w, length + 1);
                    changed = true;
                }
            }
        }
    }
    if changed {
        return Ok(()); // still growing after n rounds: a cycle, not a chain
    }
    let ln_bound = MAX_CHAIN_RATIO.ln();
    let worst = (0..n * n)
        .filter(|&c| best[c].0.is_finite())
        .max_by(|&a, &b| best[a].0.total_cmp(&best[b].0));
    match worst {
        Some(c) if best[c].0 > ln_bound + 1e-9 => Err(PriorityError::ChainTooDeep {
            ratio: best[c].0.exp(),
            top: c / n,
            bottom: c % n,
            length: best[c].1,
            bound: MAX_CHAIN_RATIO,
        }),
        _ => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stack_and_matrix_forms() {
        let tasks = TaskSet::new(["a", "b", "c"]).unwrap();
        let stack = Stack::from_indices(vec![vec![1], vec![0]], 3).unwrap();
        let fixed =
            FixedPriority::from_stack(tasks.clone(), &stack, 3.0, InsertionForm::Paper).unwrap();
        assert_eq!(
            FixedPriority::new(tasks.clone(), &[["b"], ["a"]], 3.0, InsertionForm::Paper),
            Ok(fixed.clone())
        );
        assert_eq!((fixed.n_rows(), fixed.n_tasks()), (1, 3));
        let (mut k, mut rho) = (vec![0.0; 3], vec![0.0; 3]);
        fixed.k_at(0.0, &mut k);
        fixed.rho_at(0.0, &mut rho);
        assert_eq!(k, vec![-1.0 / 3.0, 1.0, 0.0]);
        assert_eq!(rho, vec![1.0, 1.0, 0.0]);
        assert_eq!(
            fixed.steady_span(-3.0),
            Some(f64::NEG_INFINITY..f64::INFINITY)
        );
        let two = TaskSet::new(["a", "b"]).unwrap();
        let e = FixedPriority::from_matrix(two.clone(), vec![1.0, 1.0], 1, InsertionForm::Inert)
            .unwrap_err();
        assert!(matches!(e, PriorityError::NotWellFormed { .. }));
        assert!(matches!(
            FixedPriority::from_stack(tasks, &stack, 1.0, InsertionForm::Inert),
            Err(PriorityError::InvalidKappa { .. })
        ));
        assert_eq!(
            FixedPriority::from_stack(two, &stack, 3.0, InsertionForm::Inert),
            Err(PriorityError::TaskCount {
                what: "stack",
                expected: 2,
                got: 3
            })
        );
    }
}
