//! Task outputs `sigma = k(x)` with their Jacobians `J = dk/dx` (docs/method.md#system-and-tasks).
//!
//! Robot outputs (an end-effector position, a point feature in a camera) are in the `robot` module.

use crate::error::{check_finite, is_finite, ConfigError, EvalError};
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
    /// The chain rule for one barrier row: writes `dh/dx = dh/dsigma J` (length `n_x`) from
    /// `dh/dsigma` (length `dim`) and the `jacobian` that [`Output::evaluate`] wrote at this state.
    ///
    /// The default is the dense product over the nonzero entries of `dh/dsigma` (starting from a
    /// zero row). An output whose `J` has structure (a selection of state entries) may override it
    /// with a faster computation that gives the same numbers, bit for bit.
    fn pull_back(&self, jacobian: &[f64], dh_dsigma: &[f64], dh_dx: &mut [f64]) {
        dh_dx.fill(0.0);
        for (&c, j_row) in dh_dsigma.iter().zip(jacobian.chunks_exact(dh_dx.len())) {
            if c != 0.0 {
                for (d, &j) in dh_dx.iter_mut().zip(j_row) {
                    *d += c * j;
                }
            }
        }
    }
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
    /// Row `k` of `J` is the unit vector at `indices[k]`, so `dh/dx` gathers `dh/dsigma` there:
    /// `0.0 + c * 1.0 = c` at that entry and adding `c * 0.0 = +-0` elsewhere changes nothing. A
    /// non-finite `c` takes the dense row product, which spreads it (`c * 0.0` is NaN) as the
    /// default does.
    fn pull_back(&self, jacobian: &[f64], dh_dsigma: &[f64], dh_dx: &mut [f64]) {
        let n_x = dh_dx.len();
        dh_dx.fill(0.0);
        for (k, (&c, &i)) in dh_dsigma.iter().zip(&self.indices).enumerate() {
            if c == 0.0 {
                continue;
            }
            if is_finite(c) {
                dh_dx[i] += c;
            } else {
                for (d, &j) in dh_dx.iter_mut().zip(&jacobian[k * n_x..(k + 1) * n_x]) {
                    *d += c * j;
                }
            }
        }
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::system::VelocityResolved;

    /// The selection's gathered `dh/dx` equals the dense product `dh/dsigma J` over the nonzero
    /// entries of `dh/dsigma` bit for bit, for zeros of both signs, repeated indices, infinities
    /// and NaN.
    #[test]
    fn selection_pull_back_is_the_dense_product_bit_for_bit() {
        let system = VelocityResolved::new(4);
        let mut selection = StateSelection::new([2, 0, 2]);
        selection.setup(&system).unwrap();
        let x = [0.5, -1.0, 2.0, 3.0];
        let (mut sigma, mut jacobian) = ([0.0; 3], [7.0; 12]);
        selection
            .evaluate(&system, &x, &mut sigma, &mut jacobian)
            .unwrap();
        assert_pull_back_is_the_accumulated_product(&selection, &jacobian);
    }

    /// The default pull-back (used by `AffineOutput`) equals the accumulation over the nonzero
    /// entries of `dh/dsigma` into a zeroed row bit for bit, signed zeros included (and NaN where
    /// the product has one).
    #[test]
    fn default_pull_back_is_the_accumulated_product_bit_for_bit() {
        #[rustfmt::skip]
        let jacobian = [
            -0.0, 0.0, 1.5, -2.0,
            0.0, -0.0, -0.0, 3.25,
            -1.0, 0.0, -0.0, 4.0,
        ];
        let affine = AffineOutput::new(jacobian, [0.0; 3]).unwrap();
        assert_pull_back_is_the_accumulated_product(&affine, &jacobian);
    }

    /// `output`'s pull-back through the 3 x 4 `jacobian` equals the accumulation over the nonzero
    /// entries of `dh/dsigma` into a zeroed row, bit for bit (any NaN matching any NaN), for every
    /// `dh/dsigma` made of zeros of both signs, finite values, an infinity and NaN.
    fn assert_pull_back_is_the_accumulated_product(
        output: &impl Output<VelocityResolved>,
        jacobian: &[f64; 12],
    ) {
        let values = [0.0, -0.0, 1.5, -2.25, f64::INFINITY, f64::NAN];
        for &c0 in &values {
            for &c1 in &values {
                for &c2 in &values {
                    let dh_dsigma = [c0, c1, c2];
                    let mut accumulated = [0.0; 4];
                    for (&c, j_row) in dh_dsigma.iter().zip(jacobian.chunks_exact(4)) {
                        if c != 0.0 {
                            for (d, &j) in accumulated.iter_mut().zip(j_row) {
                                *d += c * j;
                            }
                        }
                    }
                    let mut pulled = [9.0; 4];
                    output.pull_back(jacobian, &dh_dsigma, &mut pulled);
                    // Every NaN as one: the sign and payload of an arithmetic NaN are not
                    // specified (an optimised build folds the reference loop to other bits).
                    let bits =
                        |v: &[f64; 4]| v.map(|e| if e.is_nan() { u64::MAX } else { e.to_bits() });
                    assert_eq!(bits(&pulled), bits(&accumulated), "{dh_dsigma:?}");
                }
            }
        }
    }
}
