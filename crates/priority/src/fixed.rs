//! A constant prioritization: one `K` for all time.

use crate::error::PriorityError;
use crate::stack::Stack;
use crate::well_formed::check_well_formed;
use crate::{InsertionForm, Prioritization};
use std::ops::Range;

/// A constant, well-formed `K` and constant `rho` (paper eq. (10) with `K delta <= 0`).
#[derive(Debug, Clone, PartialEq)]
pub struct FixedPriority {
    k: Vec<f64>,
    n_rows: usize,
    rho: Vec<f64>,
    certificate: Vec<f64>,
    insertion_form: InsertionForm,
}

impl FixedPriority {
    /// The paper's chain matrix of `stack` ([`Stack::chain_matrix`]). Tasks in the stack have
    /// `rho = 1`; tasks of the set that the stack does not list have `rho = 0` (not inserted),
    /// exactly as in a [`crate::Schedule`] without events.
    ///
    /// # Errors
    /// [`PriorityError::InvalidKappa`] unless `kappa` is finite and `> 1`.
    pub fn from_stack(
        stack: &Stack,
        kappa: f64,
        insertion_form: InsertionForm,
    ) -> Result<Self, PriorityError> {
        let (k, n_rows) = stack.chain_matrix(kappa)?;
        let rho = (0..stack.n_tasks())
            .map(|t| f64::from(u8::from(stack.contains(t))))
            .collect();
        Self::checked(k, n_rows, stack.n_tasks(), rho, insertion_form)
    }

    /// A user-given `K` (row-major, `n_rows x n_tasks`), checked well-formed; every task has
    /// `rho = 1`.
    ///
    /// # Errors
    /// As [`check_well_formed`].
    pub fn from_matrix(
        k: Vec<f64>,
        n_rows: usize,
        n_tasks: usize,
        insertion_form: InsertionForm,
    ) -> Result<Self, PriorityError> {
        Self::checked(k, n_rows, n_tasks, vec![1.0; n_tasks], insertion_form)
    }

    fn checked(
        k: Vec<f64>,
        n_rows: usize,
        n_tasks: usize,
        rho: Vec<f64>,
        insertion_form: InsertionForm,
    ) -> Result<Self, PriorityError> {
        let certificate = check_well_formed(&k, n_rows, n_tasks)?;
        Ok(Self {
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
    fn n_tasks(&self) -> usize {
        self.rho.len()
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stack_and_matrix_forms() {
        let stack = Stack::from_indices(vec![vec![1], vec![0]], 3).unwrap();
        let fixed = FixedPriority::from_stack(&stack, 3.0, InsertionForm::Paper).unwrap();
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
        let e = FixedPriority::from_matrix(vec![1.0, 1.0], 1, 2, InsertionForm::Inert).unwrap_err();
        assert!(matches!(e, PriorityError::NotWellFormed { .. }));
        assert!(matches!(
            FixedPriority::from_stack(&stack, 1.0, InsertionForm::Inert),
            Err(PriorityError::InvalidKappa { .. })
        ));
    }
}
