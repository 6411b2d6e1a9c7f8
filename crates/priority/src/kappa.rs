//! The validated priority ratio `kappa > 1`.

use crate::error::PriorityError;

/// `kappa`, finite and `> 1`: a task one level higher is relaxed at most `1 / kappa` as much.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Kappa(f64);

impl Kappa {
    /// Checks `value`.
    pub(crate) fn new(value: f64) -> Result<Self, PriorityError> {
        if value.is_finite() && value > 1.0 {
            Ok(Self(value))
        } else {
            Err(PriorityError::InvalidKappa { value })
        }
    }

    /// `1 / kappa`, in `(0, 1)`.
    pub(crate) fn inverse(self) -> f64 {
        1.0 / self.0
    }
}
