//! Task outputs `sigma = k(x)` with their Jacobians `J = dk/dx` (MATH.md section 1).
//!
//! Robot outputs (an end-effector position, a point feature in a camera) are in the `robot` module.

use crate::error::{check_finite, ConfigError, EvalError};
use crate::system::ControlAffine;

/// An output map `sigma = k(x)` of a system `S`, with its Jacobian.
pub trait Output<S: ?Sized> {
    /// Dimension of `sigma`.
    fn dim(&self) -> usize;
    /// Checks, once at configuration, that the output fits `system`.
    ///
    /// # Errors
    /// A dimension or index mismatch.
    fn setup(&mut self, system: &S) -> Result<(), ConfigError>;
    /// Writes `sigma` (length `dim`) and `J = d sigma / dx` (row-major `dim x n_x`) at state `x`.
    /// Must not allocate (scratch sized in `setup` may be kept in `self`).
    ///
    /// # Errors
    /// The output is undefined at `x`.
    fn evaluate(
        &mut self,
        system: &S,
        x: &[f64],
        sigma: &mut [f64],
        jacobian: &mut [f64],
    ) -> Result<(), EvalError>;
}

/// `sigma = (x[i_0], x[i_1], ...)`: selected state entries (for example a joint's angle, or the
/// position part of a double integrator's state).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct StateSelection {
    indices: Vec<usize>,
}

impl StateSelection {
    /// Selects the state entries `indices`, in that order.
    pub fn new(indices: impl Into<Vec<usize>>) -> Self {
        Self {
            indices: indices.into(),
        }
    }

    /// The selected state indices.
    pub fn indices(&self) -> &[usize] {
        &self.indices
    }
}

impl<S: ControlAffine + ?Sized> Output<S> for StateSelection {
    fn dim(&self) -> usize {
        self.indices.len()
    }
    fn setup(&mut self, system: &S) -> Result<(), ConfigError> {
        let size = system.state_dim();
        match self.indices.iter().find(|&&i| i >= size) {
            Some(&index) => Err(ConfigError::IndexOutOfRange {
                what: "state selection",
                index,
                size,
            }),
            None => Ok(()),
        }
    }
    fn evaluate(
        &mut self,
        _system: &S,
        x: &[f64],
        sigma: &mut [f64],
        jacobian: &mut [f64],
    ) -> Result<(), EvalError> {
        let n_x = x.len();
        jacobian.fill(0.0);
        for (k, &i) in self.indices.iter().enumerate() {
            sigma[k] = x[i];
            jacobian[k * n_x + i] = 1.0;
        }
        Ok(())
    }
}

/// An affine output `sigma = C x + d`, `C` row-major `dim x n_x`.
#[derive(Debug, Clone, PartialEq)]
pub struct AffineOutput {
    c: Vec<f64>,
    d: Vec<f64>,
}

impl AffineOutput {
    /// `sigma = C x + d` with `C` row-major `d.len() x (c.len() / d.len())`.
    ///
    /// # Errors
    /// Non-finite entries; `c.len()` not a positive multiple of `d.len()`.
    pub fn new(c: impl Into<Vec<f64>>, d: impl Into<Vec<f64>>) -> Result<Self, ConfigError> {
        let (c, d) = (c.into(), d.into());
        check_finite("affine output C", &c)?;
        check_finite("affine output d", &d)?;
        if d.is_empty() || c.is_empty() || c.len() % d.len() != 0 {
            return Err(ConfigError::Dimension {
                what: "affine output C entries (a multiple of dim d)",
                expected: d.len().max(1),
                got: c.len(),
            });
        }
        Ok(Self { c, d })
    }
}

impl<S: ControlAffine + ?Sized> Output<S> for AffineOutput {
    fn dim(&self) -> usize {
        self.d.len()
    }
    fn setup(&mut self, system: &S) -> Result<(), ConfigError> {
        let expected = self.d.len() * system.state_dim();
        if self.c.len() == expected {
            Ok(())
        } else {
            Err(ConfigError::Dimension {
                what: "affine output C entries (dim x n_x)",
                expected,
                got: self.c.len(),
            })
        }
    }
    fn evaluate(
        &mut self,
        _system: &S,
        x: &[f64],
        sigma: &mut [f64],
        jacobian: &mut [f64],
    ) -> Result<(), EvalError> {
        for ((s, &d), row) in sigma
            .iter_mut()
            .zip(&self.d)
            .zip(self.c.chunks_exact(x.len()))
        {
            *s = d + row.iter().zip(x).map(|(c, x)| c * x).sum::<f64>();
        }
        jacobian.copy_from_slice(&self.c);
        Ok(())
    }
}
