//! Transition profiles `sigma: [0, 1] -> [0, 1]`, monotone, `sigma(0) = 0`, `sigma(1) = 1`.

/// The shape of a transition in time: the fraction `sigma(s)` of the way covered when a fraction
/// `s = (t - t_start) / tau` of the transition time has elapsed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Deserialize),
    serde(rename_all = "snake_case")
)]
pub enum Profile {
    /// `sigma(s) = s`: Lipschitz (slope 1), so the command `u(t)` is Lipschitz (Prop. 6).
    Linear,
    /// `sigma(s) = 3 s^2 - 2 s^3`: C^1 with zero slope at both ends (largest slope 3/2).
    #[default]
    Smoothstep,
    /// `sigma(s) = 10 s^3 - 15 s^4 + 6 s^5`: C^2 with zero slope and curvature at both ends
    /// (largest slope 15/8).
    Quintic,
}

impl Profile {
    /// `sigma(s)` for `s` in `[0, 1]`; `s` outside is clamped, NaN reads as 0.
    #[inline]
    pub fn eval(self, s: f64) -> f64 {
        polynomial(&self.coefficients(), s)
    }

    /// `sigma(s) = c_1 s + c_2 s^2 + ... + c_5 s^5`: the coefficients `[c_1, .., c_5]`.
    /// (Segments store them, so evaluating any profile is the same branch-free Horner scheme.)
    pub(crate) fn coefficients(self) -> [f64; 5] {
        match self {
            Profile::Linear => [1.0, 0.0, 0.0, 0.0, 0.0],
            Profile::Smoothstep => [0.0, 3.0, -2.0, 0.0, 0.0],
            Profile::Quintic => [0.0, 0.0, 10.0, -15.0, 6.0],
        }
    }

    /// The largest slope `max |d sigma / d s|` on `[0, 1]`: 1, 3/2 and 15/8.
    pub fn max_slope(self) -> f64 {
        match self {
            Profile::Linear => 1.0,
            Profile::Smoothstep => 1.5,
            Profile::Quintic => 1.875,
        }
    }

    /// The lower-case name used in file formats (`linear`, `smoothstep`, `quintic`).
    pub fn as_str(self) -> &'static str {
        match self {
            Profile::Linear => "linear",
            Profile::Smoothstep => "smoothstep",
            Profile::Quintic => "quintic",
        }
    }
}

/// `sum_k c_k s^k` (k = 1..5) at `s` clamped to `[0, 1]`, NaN read as 0 (so that no NaN ever
/// leaves a schedule); branch-free.
#[inline]
pub(crate) fn polynomial(c: &[f64; 5], s: f64) -> f64 {
    // Not `clamp`, which keeps NaN: `f64::max` returns the non-NaN operand, so NaN becomes 0.
    #[allow(clippy::manual_clamp)]
    let s = s.max(0.0).min(1.0);
    s * (c[0] + s * (c[1] + s * (c[2] + s * (c[3] + s * c[4]))))
}

#[cfg(test)]
mod tests {
    use super::*;

    const ALL: [Profile; 3] = [Profile::Linear, Profile::Smoothstep, Profile::Quintic];

    #[test]
    fn endpoints_monotonicity_and_slope_bound() {
        for p in ALL {
            assert_eq!(p.eval(0.0), 0.0);
            assert_eq!(p.eval(1.0), 1.0);
            assert_eq!(p.eval(f64::NAN), 0.0);
            let n = 10_000;
            let mut max_slope: f64 = 0.0;
            for i in 0..n {
                let (a, b) = (i as f64 / n as f64, (i + 1) as f64 / n as f64);
                let slope = (p.eval(b) - p.eval(a)) / (b - a);
                assert!(slope >= 0.0, "{p:?} decreases at {a}");
                max_slope = max_slope.max(slope);
            }
            // The chord slopes approach the analytic maximum from below (within 1e-6).
            assert!(max_slope <= p.max_slope() + 1e-9, "{p:?}: {max_slope}");
            assert!(max_slope >= p.max_slope() - 1e-6, "{p:?}: {max_slope}");
        }
    }
}
