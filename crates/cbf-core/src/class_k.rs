//! Extended class-K functions `gamma` of the CBF condition `dh/dt + dh/dsigma sigma' + gamma(h) >= 0`
//! (paper Definition 3 / eq. 6): continuous, strictly increasing, `gamma(0) = 0`, defined on all of R.

use std::fmt;
use std::sync::Arc;

use crate::error::{check_positive, ConfigError};

/// A user-supplied extended class-K function.
pub type CustomClassK = Arc<dyn Fn(f64) -> f64 + Send + Sync>;

/// An extended class-K function `gamma: R -> R`. Build one with the checked constructors.
///
/// Units: `gamma(h)` has the units of `h` per second, so `alpha` of [`ClassK::linear`] is in 1/s.
#[derive(Clone)]
pub struct ClassK(Kind);

#[derive(Clone)]
enum Kind {
    Linear(f64),
    Power { alpha: f64, exponent: f64 },
    Custom(CustomClassK),
}

impl ClassK {
    /// `gamma(h) = alpha * h`, `alpha > 0` (1/s): exponential convergence / decay of `h`.
    ///
    /// # Errors
    /// [`ConfigError::NotPositive`] or [`ConfigError::NonFinite`] for a bad `alpha`.
    pub fn linear(alpha: f64) -> Result<Self, ConfigError> {
        check_positive("class-K alpha", alpha)?;
        Ok(Self(Kind::Linear(alpha)))
    }

    /// `gamma(h) = alpha * sign(h) * |h|^exponent`, `alpha > 0`, `exponent > 0`. With
    /// `exponent < 1` a drive-to-set task reaches its set in finite time.
    ///
    /// # Errors
    /// [`ConfigError::NotPositive`] or [`ConfigError::NonFinite`] for a bad parameter.
    pub fn power(alpha: f64, exponent: f64) -> Result<Self, ConfigError> {
        check_positive("class-K alpha", alpha)?;
        check_positive("class-K exponent", exponent)?;
        Ok(Self(Kind::Power { alpha, exponent }))
    }

    /// `gamma(h) = alpha * h^3`, `alpha > 0`.
    ///
    /// # Errors
    /// As [`ClassK::power`].
    pub fn cubic(alpha: f64) -> Result<Self, ConfigError> {
        Self::power(alpha, 3.0)
    }

    /// A user-supplied function. It is probed at configuration: `gamma(0)` must be 0 and
    /// `gamma` must be finite and increasing on a few points of `[-10, 10]`; it must never return NaN.
    ///
    /// # Errors
    /// [`ConfigError::NotClassK`] when a probe fails.
    pub fn custom(gamma: impl Fn(f64) -> f64 + Send + Sync + 'static) -> Result<Self, ConfigError> {
        const PROBES: [f64; 9] = [-10.0, -1.0, -0.1, -1e-3, 0.0, 1e-3, 0.1, 1.0, 10.0];
        let mut previous = f64::NEG_INFINITY;
        for at in PROBES {
            let value = gamma(at);
            let broken = !value.is_finite() || value <= previous || (at == 0.0 && value != 0.0);
            if broken {
                return Err(ConfigError::NotClassK { at, value });
            }
            previous = value;
        }
        Ok(Self(Kind::Custom(Arc::new(gamma))))
    }

    /// `gamma(h)`.
    #[inline]
    pub fn eval(&self, h: f64) -> f64 {
        match &self.0 {
            Kind::Linear(alpha) => alpha * h,
            Kind::Power { alpha, exponent } => alpha * h.signum() * h.abs().powf(*exponent),
            Kind::Custom(gamma) => gamma(h),
        }
    }
}

impl Default for ClassK {
    /// `gamma(h) = h` (linear, `alpha = 1` per second).
    fn default() -> Self {
        Self(Kind::Linear(1.0))
    }
}

impl fmt::Debug for ClassK {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match &self.0 {
            Kind::Linear(alpha) => write!(f, "ClassK::linear({alpha})"),
            Kind::Power { alpha, exponent } => write!(f, "ClassK::power({alpha}, {exponent})"),
            Kind::Custom(_) => f.write_str("ClassK::custom(..)"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn built_in_functions_are_odd_and_increasing() {
        let fs = [
            ClassK::linear(2.0).unwrap(),
            ClassK::power(1.5, 0.5).unwrap(),
            ClassK::cubic(3.0).unwrap(),
        ];
        for g in &fs {
            assert_eq!(g.eval(0.0), 0.0);
            let mut prev = f64::NEG_INFINITY;
            for i in -20..=20 {
                let h = f64::from(i) * 0.25;
                let v = g.eval(h);
                assert!(v > prev, "{g:?} not increasing at {h}");
                assert!((v + g.eval(-h)).abs() < 1e-12, "{g:?} not odd at {h}");
                prev = v;
            }
        }
        // Hand values: 2 * 0.5, 1.5 * sqrt(4), 3 * (-2)^3.
        assert_eq!(fs[0].eval(0.5), 1.0);
        assert!((fs[1].eval(4.0) - 3.0).abs() < 1e-15);
        assert!((fs[2].eval(-2.0) + 24.0).abs() < 1e-12);
    }

    #[test]
    fn bad_parameters_are_rejected() {
        assert!(matches!(
            ClassK::linear(0.0),
            Err(ConfigError::NotPositive { .. })
        ));
        assert!(matches!(
            ClassK::linear(f64::NAN),
            Err(ConfigError::NonFinite { .. })
        ));
        assert!(matches!(
            ClassK::power(1.0, -1.0),
            Err(ConfigError::NotPositive { .. })
        ));
        assert!(
            matches!(ClassK::custom(|h| h + 1.0), Err(ConfigError::NotClassK { at, .. }) if at == 0.0)
        );
        assert!(matches!(
            ClassK::custom(|h| -h),
            Err(ConfigError::NotClassK { .. })
        ));
        assert!(ClassK::custom(|h| h.atan()).is_ok());
    }
}
