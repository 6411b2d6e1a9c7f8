//! Transition profiles `sigma: [0, 1] -> [0, 1]`, monotone, `sigma(0) = 0`, `sigma(1) = 1`.

/// The shape of a transition in time: the fraction `sigma(s)` of the way covered when a fraction
/// `s = (t - t_start) / tau` of the transition time has elapsed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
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
        let s = clamp_unit(s);
        match self {
            Profile::Linear => s,
            Profile::Smoothstep => s * s * (3.0 - 2.0 * s),
            Profile::Quintic => s * s * s * (10.0 + s * (-15.0 + 6.0 * s)),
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

/// Clamps to `[0, 1]`, mapping NaN to 0 (so that no NaN ever leaves a schedule).
#[inline]
pub(crate) fn clamp_unit(s: f64) -> f64 {
    if s >= 1.0 {
        1.0
    } else if s > 0.0 {
        s
    } else {
        0.0
    }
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
