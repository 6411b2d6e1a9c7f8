//! Detecting a chattering command from the successive commands of a control loop.

use thiserror::Error;

/// Bad input to a [`ChatterDetector`].
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum ChatterError {
    /// The threshold is negative or not finite.
    #[error("chatter threshold must be finite and >= 0, got {value}")]
    BadThreshold {
        /// The value given.
        value: f64,
    },
    /// A command of the wrong length.
    #[error("command length: expected {expected}, got {got}")]
    Dimension {
        /// The detector's `n_u`.
        expected: usize,
        /// The length given.
        got: usize,
    },
    /// A command with a NaN or infinite entry (the detector is left as it was).
    #[error("command[{index}] is not finite ({value})")]
    NonFinite {
        /// Index of the entry.
        index: usize,
        /// Its value.
        value: f64,
    },
}

/// Counts, per input, the *reversals* of a command sequence `u_0, u_1, ...`: steps `k` at which
/// the change `du_k = u_k - u_{k-1}` and the previous change `du_{k-1}` have opposite signs and
/// both exceed `threshold` in size (units of `u`, per step). A smooth command (one that a
/// finer time step would resolve) reverses its change only where it turns, and by amounts that
/// shrink with the step; a chattering one, flipping between two branches of a nearly
/// discontinuous solution, reverses on almost every step by a finite amount. The detector also
/// keeps the largest `|u|` per input and the time of the first reversal.
///
/// ```
/// use cbf_core::ChatterDetector;
/// let mut det = ChatterDetector::new(1, 0.01)?;
/// for k in 0..100 {
///     let u = if k % 2 == 0 { 1.0 } else { -1.0 }; // flips every step
///     det.push(k as f64 * 1e-3, &[u])?;
/// }
/// assert_eq!(det.reversals()[0], 98);
/// assert!(det.is_chattering(10));
/// assert_eq!(det.max_abs_u()[0], 1.0);
/// # Ok::<(), cbf_core::ChatterError>(())
/// ```
#[derive(Debug, Clone)]
pub struct ChatterDetector {
    threshold: f64,
    steps: usize,
    last_u: Vec<f64>,
    last_du: Vec<f64>,
    reversals: Vec<usize>,
    max_abs_u: Vec<f64>,
    first_reversal: Vec<Option<f64>>,
}

impl ChatterDetector {
    /// The threshold of the chattering reports: 0.01 rad/s per step.
    pub const DEFAULT_THRESHOLD: f64 = 0.01;

    /// A detector for commands of length `n_u`, counting reversals of changes larger than
    /// `threshold` (units of `u`; for a joint-velocity command at 1 kHz, 0.01 rad/s per step is
    /// 10 rad/s^2).
    ///
    /// # Errors
    /// [`ChatterError::BadThreshold`] for a negative or non-finite threshold.
    pub fn new(n_u: usize, threshold: f64) -> Result<Self, ChatterError> {
        if !(threshold.is_finite() && threshold >= 0.0) {
            return Err(ChatterError::BadThreshold { value: threshold });
        }
        Ok(Self {
            threshold,
            steps: 0,
            last_u: vec![0.0; n_u],
            last_du: vec![0.0; n_u],
            reversals: vec![0; n_u],
            max_abs_u: vec![0.0; n_u],
            first_reversal: vec![None; n_u],
        })
    }

    /// Takes the command `u` of the step at time `t` (s). Allocates nothing.
    ///
    /// # Errors
    /// [`ChatterError::Dimension`] or [`ChatterError::NonFinite`]; the detector is unchanged.
    pub fn push(&mut self, t: f64, u: &[f64]) -> Result<(), ChatterError> {
        if u.len() != self.last_u.len() {
            return Err(ChatterError::Dimension {
                expected: self.last_u.len(),
                got: u.len(),
            });
        }
        if let Some(index) = u.iter().position(|v| !v.is_finite()) {
            return Err(ChatterError::NonFinite {
                index,
                value: u[index],
            });
        }
        for (j, &uj) in u.iter().enumerate() {
            self.max_abs_u[j] = self.max_abs_u[j].max(uj.abs());
            if self.steps > 0 {
                let du = uj - self.last_u[j];
                let prev = self.last_du[j];
                if self.steps > 1
                    && du.abs() > self.threshold
                    && prev.abs() > self.threshold
                    && (du > 0.0) != (prev > 0.0)
                {
                    self.reversals[j] += 1;
                    self.first_reversal[j].get_or_insert(t);
                }
                self.last_du[j] = du;
            }
            self.last_u[j] = uj;
        }
        self.steps += 1;
        Ok(())
    }

    /// Reversals per input so far.
    pub fn reversals(&self) -> &[usize] {
        &self.reversals
    }

    /// The largest `|u_j|` per input so far.
    pub fn max_abs_u(&self) -> &[f64] {
        &self.max_abs_u
    }

    /// The time of the first reversal per input (`None`: none yet).
    pub fn first_reversal(&self) -> &[Option<f64>] {
        &self.first_reversal
    }

    /// Commands taken so far.
    pub fn steps(&self) -> usize {
        self.steps
    }

    /// The largest reversal count over the inputs.
    pub fn max_reversals(&self) -> usize {
        self.reversals.iter().copied().max().unwrap_or(0)
    }

    /// The inputs with at least `min_reversals` reversals.
    pub fn chattering_inputs(&self, min_reversals: usize) -> impl Iterator<Item = usize> + '_ {
        (self.reversals.iter().enumerate())
            .filter(move |&(_, &n)| n >= min_reversals.max(1))
            .map(|(j, _)| j)
    }

    /// Whether some input has at least `min_reversals` reversals (at least 1).
    pub fn is_chattering(&self, min_reversals: usize) -> bool {
        self.chattering_inputs(min_reversals).next().is_some()
    }

    /// Forgets everything (for a new run).
    pub fn reset(&mut self) {
        self.steps = 0;
        self.reversals.fill(0);
        self.max_abs_u.fill(0.0);
        self.first_reversal.fill(None);
        self.last_du.fill(0.0);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_smooth_sine_does_not_chatter_a_flipping_one_does() {
        let dt = 1e-3;
        let mut smooth = ChatterDetector::new(2, 0.01).unwrap();
        let mut flip = ChatterDetector::new(2, 0.01).unwrap();
        for k in 0..5000 {
            let t = k as f64 * dt;
            let s = (2.0 * t).sin();
            smooth.push(t, &[s, -s]).unwrap();
            let f = if k >= 2000 && k % 2 == 1 { 0.05 } else { 0.0 };
            flip.push(t, &[s, s + f]).unwrap();
        }
        assert_eq!(smooth.reversals(), [0, 0]);
        assert!(!smooth.is_chattering(1));
        assert_eq!(flip.reversals()[0], 0);
        assert!(flip.reversals()[1] > 2900, "{:?}", flip.reversals());
        assert_eq!(flip.chattering_inputs(10).collect::<Vec<_>>(), [1]);
        let first = flip.first_reversal()[1].unwrap();
        assert!((first - 2.002).abs() < 1.5e-3, "{first}");
        assert!((flip.max_abs_u()[1] - 1.05).abs() < 1e-3);
    }

    #[test]
    fn small_reversals_are_below_the_threshold() {
        let mut det = ChatterDetector::new(1, 0.01).unwrap();
        for k in 0..100 {
            det.push(k as f64, &[if k % 2 == 0 { 0.004 } else { -0.004 }])
                .unwrap();
        }
        assert_eq!(det.reversals(), [0]);
    }

    #[test]
    fn bad_input_is_refused_and_changes_nothing() {
        assert!(matches!(
            ChatterDetector::new(1, -1.0),
            Err(ChatterError::BadThreshold { .. })
        ));
        assert!(ChatterDetector::new(1, f64::NAN).is_err());
        let mut det = ChatterDetector::new(2, 0.0).unwrap();
        det.push(0.0, &[1.0, 2.0]).unwrap();
        assert_eq!(
            det.push(1.0, &[1.0]),
            Err(ChatterError::Dimension {
                expected: 2,
                got: 1
            })
        );
        let err = det.push(1.0, &[1.0, f64::NAN]).unwrap_err();
        assert!(err.to_string().contains("command[1]"), "{err}");
        assert_eq!(det.steps(), 1);
        assert_eq!(det.max_abs_u(), [1.0, 2.0]);
    }
}
