//! The configuration-time check that `K` is well-formed (docs/method.md#priorities-the-matrix-k), by the priority
//! crate's LP.

use crate::error::ConfigError;

/// Checks that some `d > 0` has `K d <= 0` for `K` (row-major `n_rows x n_tasks`) read at time `t`.
pub(crate) fn check_k(k: &[f64], n_rows: usize, n_tasks: usize, t: f64) -> Result<(), ConfigError> {
    priority::check_well_formed(k, n_rows, n_tasks)
        .map(|_| ())
        .map_err(|source| ConfigError::IllFormedK { t, source })
}
