//! Desired outputs over time: a constant, a smoothstep ramp, or a sine.

use super::schema::{TargetSpec, TrajectorySpec};
use super::tasks::check::{finite_all, positive};
use super::tasks::FieldResult;
use super::Problem;
use std::f64::consts::TAU;

/// A desired output `sigma_d(t)` and its time derivative, evaluated without allocating.
#[derive(Debug, Clone, PartialEq)]
pub enum Target {
    /// A constant value.
    Constant(Vec<f64>),
    /// `from` until `t0`, `to` from `t1` on, a smoothstep `3x^2 - 2x^3` in between.
    Ramp {
        /// Start value.
        from: Vec<f64>,
        /// End value.
        to: Vec<f64>,
        /// Start time, s.
        t0: f64,
        /// End time, s (`> t0`).
        t1: f64,
    },
    /// `center + amplitude sin(2 pi frequency t + phase)`.
    Sine {
        /// Mean.
        center: Vec<f64>,
        /// Amplitude.
        amplitude: Vec<f64>,
        /// Hz.
        frequency: f64,
        /// rad.
        phase: f64,
    },
}

impl Target {
    /// Number of components.
    pub fn dim(&self) -> usize {
        match self {
            Target::Constant(v) => v.len(),
            Target::Ramp { from, .. } => from.len(),
            Target::Sine { center, .. } => center.len(),
        }
    }

    /// Checks a target as written (`target = ...` of a task): finite values, a ramp's `to` as
    /// long as its `from` and `t1 > t0`, a sine's positive frequency, and, with `dim`, the
    /// number of components (`None`: only the robot knows it). Fields are relative to the task
    /// (`target.t1`).
    ///
    /// # Errors
    /// The field and the problem.
    pub(crate) fn check(spec: &TargetSpec, dim: Option<usize>) -> FieldResult<Target> {
        let check_len = |field: &str, v: &[f64], expected: usize| {
            if v.len() == expected {
                Ok(())
            } else {
                Err((
                    field.to_owned(),
                    Problem::Length {
                        expected,
                        got: v.len(),
                    },
                ))
            }
        };
        let target = match spec {
            TargetSpec::Constant(v) => {
                finite_all("target", v)?;
                Target::Constant(v.clone())
            }
            TargetSpec::Trajectory(TrajectorySpec::Ramp { from, to, t0, t1 }) => {
                finite_all("target.from", from)?;
                finite_all("target.to", to)?;
                check_len("target.to", to, from.len())?;
                finite_all("target.t0", &[*t0])?;
                if !(t1.is_finite() && t1 > t0) {
                    return Err(("target.t1".into(), Problem::EmptyRamp { t0: *t0, t1: *t1 }));
                }
                Target::Ramp {
                    from: from.clone(),
                    to: to.clone(),
                    t0: *t0,
                    t1: *t1,
                }
            }
            TargetSpec::Trajectory(TrajectorySpec::Sine {
                center,
                amplitude,
                frequency,
                phase,
            }) => {
                finite_all("target.center", center)?;
                finite_all("target.amplitude", amplitude)?;
                check_len("target.amplitude", amplitude, center.len())?;
                let frequency =
                    positive(*frequency).map_err(|p| ("target.frequency".to_owned(), p))?;
                finite_all("target.phase", &[*phase])?;
                Target::Sine {
                    center: center.clone(),
                    amplitude: amplitude.clone(),
                    frequency,
                    phase: *phase,
                }
            }
        };
        if let Some(expected) = dim {
            if target.dim() != expected {
                return Err((
                    "target".into(),
                    Problem::Length {
                        expected,
                        got: target.dim(),
                    },
                ));
            }
        }
        Ok(target)
    }

    /// The value at time `t` (s).
    pub fn value_at(&self, t: f64, out: &mut [f64]) {
        self.eval(t, out, false);
    }

    /// The time derivative at `t` (units per second).
    pub fn rate_at(&self, t: f64, out: &mut [f64]) {
        self.eval(t, out, true);
    }

    fn eval(&self, t: f64, out: &mut [f64], derivative: bool) {
        match self {
            Target::Constant(v) => {
                for (o, &x) in out.iter_mut().zip(v) {
                    *o = if derivative { 0.0 } else { x };
                }
            }
            Target::Ramp { from, to, t0, t1 } => {
                let x = ((t - t0) / (t1 - t0)).clamp(0.0, 1.0);
                let s = if derivative {
                    6.0 * x * (1.0 - x) / (t1 - t0)
                } else {
                    x * x * (3.0 - 2.0 * x)
                };
                for ((o, &a), &b) in out.iter_mut().zip(from).zip(to) {
                    *o = if derivative {
                        s * (b - a)
                    } else {
                        a + s * (b - a)
                    };
                }
            }
            Target::Sine {
                center,
                amplitude,
                frequency,
                phase,
            } => {
                let w = TAU * frequency;
                let arg = w * t + phase;
                for ((o, &c), &a) in out.iter_mut().zip(center).zip(amplitude) {
                    *o = if derivative {
                        a * w * arg.cos()
                    } else {
                        c + a * arg.sin()
                    };
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The rate is the derivative of the value: central differences, step 1e-6 s, tolerance 1e-6.
    #[test]
    fn rate_matches_finite_differences() {
        let targets = [
            Target::Constant(vec![1.0, -2.0]),
            Target::Ramp {
                from: vec![0.0, 1.0],
                to: vec![1.0, -1.0],
                t0: 0.5,
                t1: 2.5,
            },
            Target::Sine {
                center: vec![0.3, 0.0],
                amplitude: vec![0.1, 0.2],
                frequency: 0.7,
                phase: 0.4,
            },
        ];
        let h = 1e-6;
        for target in &targets {
            for &t in &[0.0, 0.7, 1.5, 2.2, 3.0] {
                let (mut plus, mut minus, mut rate) = ([0.0; 2], [0.0; 2], [0.0; 2]);
                target.value_at(t + h, &mut plus);
                target.value_at(t - h, &mut minus);
                target.rate_at(t, &mut rate);
                for k in 0..2 {
                    let fd = (plus[k] - minus[k]) / (2.0 * h);
                    assert!(
                        (fd - rate[k]).abs() < 1e-6,
                        "{target:?} at t = {t}: fd {fd} vs rate {}",
                        rate[k]
                    );
                }
            }
        }
    }

    #[test]
    fn ramp_ends_where_it_says() {
        let ramp = Target::Ramp {
            from: vec![2.0],
            to: vec![5.0],
            t0: 1.0,
            t1: 3.0,
        };
        let mut v = [0.0];
        ramp.value_at(0.0, &mut v);
        assert_eq!(v, [2.0]);
        ramp.value_at(2.0, &mut v);
        assert_eq!(v, [3.5]);
        ramp.value_at(9.0, &mut v);
        assert_eq!(v, [5.0]);
    }
}
