//! Piecewise ramps over time, precomputed at build time and evaluated without allocating.
//!
//! Segment `k` covers `[starts[k], starts[k + 1])` (the first starts at `-inf`, the last never
//! ends) and holds `value(t) = base_k + slope_k * sigma_k((t - t0_k) / dur_k)` for a vector of
//! `width` entries. A lookup is a binary search on `starts`.

use crate::profile::{polynomial, Profile};
use std::ops::Range;

/// How segment `k` maps time to the fraction `sigma` in `[0, 1]`.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Ramp {
    t0: f64,
    /// `1 / duration`, or 0 for a constant segment (then `sigma = 0` and `slope = 0`).
    inv_dur: f64,
    /// The profile's polynomial coefficients ([`Profile::coefficients`]).
    coefficients: [f64; 5],
}

impl Ramp {
    fn new(t0: f64, duration: f64, profile: Profile) -> Self {
        Self {
            t0,
            inv_dur: 1.0 / duration,
            coefficients: profile.coefficients(),
        }
    }

    /// Whether the segment holds a constant.
    fn is_hold(&self) -> bool {
        self.inv_dur == 0.0
    }

    fn hold(t0: f64) -> Self {
        Self {
            t0,
            inv_dur: 0.0,
            coefficients: [0.0; 5],
        }
    }
}

/// The base of a hold segment: `value` with every `-0` made `+0`. Evaluating a hold adds
/// `0 * sigma` with `sigma = +-0` (`f64::max(-0, 0)`, the profile's clamp of `(t - t0) * 0` for
/// `t < t0`, may return either zero), which would turn a `-0` base into `+0` at some times only;
/// with no `-0` the sum is the base itself at every time.
fn held(value: &[f64]) -> Vec<f64> {
    value.iter().map(|v| v + 0.0).collect()
}

/// A sequence of segments of vectors of a fixed width.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Timeline {
    width: usize,
    starts: Vec<f64>,
    ramps: Vec<Ramp>,
    base: Vec<f64>,
    slope: Vec<f64>,
}

impl Timeline {
    /// A timeline holding `initial` for all time.
    pub(crate) fn constant(initial: &[f64]) -> Self {
        let width = initial.len();
        Self {
            width,
            starts: vec![f64::NEG_INFINITY],
            ramps: vec![Ramp::hold(0.0)],
            base: held(initial),
            slope: vec![0.0; width],
        }
    }

    /// From `start` on: the ramp from `from` to `to` over `[start, start + duration]` with `profile`.
    /// `duration = 0` holds `to`. A segment starting where the last one starts replaces it.
    pub(crate) fn push_ramp(
        &mut self,
        start: f64,
        duration: f64,
        profile: Profile,
        from: &[f64],
        to: &[f64],
    ) {
        if duration > 0.0 {
            let slope: Vec<f64> = to.iter().zip(from).map(|(b, a)| b - a).collect();
            self.push(start, Ramp::new(start, duration, profile), from, &slope);
        } else {
            self.push_hold(start, to);
        }
    }

    /// From `start` on: the constant `value`.
    pub(crate) fn push_hold(&mut self, start: f64, value: &[f64]) {
        let zeros = vec![0.0; self.width];
        self.push(start, Ramp::hold(start), &held(value), &zeros);
    }

    fn push(&mut self, start: f64, ramp: Ramp, base: &[f64], slope: &[f64]) {
        debug_assert_eq!(base.len(), self.width);
        let last = self.starts.len() - 1;
        debug_assert!(
            start >= self.starts[last],
            "segments must be pushed in time order"
        );
        if start == self.starts[last] {
            self.ramps[last] = ramp;
            self.base[last * self.width..].copy_from_slice(base);
            self.slope[last * self.width..].copy_from_slice(slope);
        } else {
            self.starts.push(start);
            self.ramps.push(ramp);
            self.base.extend_from_slice(base);
            self.slope.extend_from_slice(slope);
        }
    }

    /// Drops every segment that starts at or after `t` (the first segment, from `-inf`, stays):
    /// what a new transition starting at `t` supersedes. The value at `t` is then the last kept
    /// segment's, evaluated at `t`.
    pub(crate) fn truncate_from(&mut self, t: f64) {
        let keep = self.starts.partition_point(|&s| s < t).max(1);
        self.starts.truncate(keep);
        self.ramps.truncate(keep);
        self.base.truncate(keep * self.width);
        self.slope.truncate(keep * self.width);
    }

    /// Drops every segment that ends at or before `t`: the segment in force at `t` becomes the
    /// first and reaches back to `-inf`. Values at times `>= t` are unchanged, bit for bit (a
    /// segment's ramp keeps its own start time); no allocation.
    pub(crate) fn forget_before(&mut self, t: f64) {
        let k = self.locate(t);
        if k == 0 {
            return;
        }
        self.starts.drain(..k);
        self.ramps.drain(..k);
        self.base.drain(..k * self.width);
        self.slope.drain(..k * self.width);
        self.starts[0] = f64::NEG_INFINITY;
    }

    /// Number of segments held (the first one included).
    pub(crate) fn n_segments(&self) -> usize {
        self.starts.len()
    }

    /// The segment in force at `t` as `(sigma, base, slope)`; NaN `t` reads as `-inf`.
    #[inline]
    pub(crate) fn at(&self, t: f64) -> (f64, &[f64], &[f64]) {
        let k = self.locate(t);
        let ramp = &self.ramps[k];
        let sigma = polynomial(&ramp.coefficients, (t - ramp.t0) * ramp.inv_dur);
        let range = k * self.width..(k + 1) * self.width;
        (sigma, &self.base[range.clone()], &self.slope[range])
    }

    /// The last segment starting at or before `t` (0 for NaN, as `starts[0] = -inf`). A binary
    /// search whose trip count depends only on the number of segments and whose step is a
    /// conditional move: no mispredicted branches for times that jump around.
    #[inline]
    fn locate(&self, t: f64) -> usize {
        let mut base = 0;
        let mut len = self.starts.len();
        while len > 1 {
            let half = len / 2;
            base = if self.starts[base + half] <= t {
                base + half
            } else {
                base
            };
            len -= half;
        }
        base
    }

    /// The segment in force at `t`, `[start, end)`, when it holds a constant (else `None`): over
    /// it [`Timeline::eval`] writes the same bits at every time (its `sigma` is `+-0`, its slope
    /// 0 and its base free of `-0`, see [`held`]).
    pub(crate) fn hold_span(&self, t: f64) -> Option<Range<f64>> {
        let k = self.locate(t);
        let end = self.starts.get(k + 1).copied().unwrap_or(f64::INFINITY);
        self.ramps[k].is_hold().then_some(self.starts[k]..end)
    }

    /// Writes the value at `t` into `out` (length `width`).
    #[inline]
    pub(crate) fn eval(&self, t: f64, out: &mut [f64]) {
        let (sigma, base, slope) = self.at(t);
        for ((o, b), s) in out.iter_mut().zip(base).zip(slope) {
            *o = b + s * sigma;
        }
    }

    /// The value at `t` as a new vector (build time only).
    pub(crate) fn value(&self, t: f64) -> Vec<f64> {
        let mut out = vec![0.0; self.width];
        self.eval(t, &mut out);
        out
    }

    /// Segment start times after the initial `-inf`.
    pub(crate) fn breakpoints(&self) -> &[f64] {
        &self.starts[1..]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn locate_matches_a_linear_scan() {
        let mut line = Timeline::constant(&[0.0]);
        let starts = [0.0, 0.5, 0.5001, 1.0, 2.0, 2.5, 7.0];
        for &s in &starts {
            line.push_hold(s, &[s]);
        }
        for i in -20..200 {
            let t = f64::from(i) * 0.04;
            let expected = starts.iter().filter(|&&s| s <= t).count();
            assert_eq!(line.locate(t), expected, "t = {t}");
        }
        assert_eq!(line.locate(f64::NAN), 0);
        assert_eq!(line.locate(f64::INFINITY), starts.len());
    }

    #[test]
    fn ramps_holds_and_replacement() {
        let mut line = Timeline::constant(&[0.0]);
        line.push_ramp(1.0, 2.0, Profile::Linear, &[0.0], &[4.0]);
        line.push_hold(3.0, &[4.0]);
        line.push_ramp(5.0, 0.0, Profile::Linear, &[4.0], &[7.0]);
        let v = |line: &Timeline, t: f64| line.value(t)[0];
        assert_eq!(v(&line, f64::NAN), 0.0);
        assert_eq!(v(&line, 0.5), 0.0);
        assert_eq!(v(&line, 1.0), 0.0);
        assert_eq!(v(&line, 2.0), 2.0);
        assert_eq!(v(&line, 3.0), 4.0);
        assert_eq!(v(&line, 5.0), 7.0);
        assert_eq!(v(&line, f64::INFINITY), 7.0);
        assert_eq!(line.breakpoints(), &[1.0, 3.0, 5.0]);
        line.push_hold(5.0, &[9.0]);
        assert_eq!(v(&line, 6.0), 9.0);
        assert_eq!(line.breakpoints().len(), 3);
    }

    #[test]
    fn truncation_and_forgetting_keep_the_values_they_promise() {
        let mut line = Timeline::constant(&[0.0]);
        line.push_ramp(1.0, 2.0, Profile::Smoothstep, &[0.0], &[4.0]);
        line.push_hold(3.0, &[4.0]);
        line.push_ramp(5.0, 1.0, Profile::Linear, &[4.0], &[1.0]);
        line.push_hold(6.0, &[1.0]);
        let before: Vec<u64> = (0..80)
            .map(|i| line.value(f64::from(i) * 0.1)[0].to_bits())
            .collect();
        let mut forgot = line.clone();
        forgot.forget_before(3.5);
        assert_eq!(forgot.n_segments(), 3);
        assert_eq!(forgot.breakpoints(), &[5.0, 6.0]);
        for i in 35..80 {
            let t = f64::from(i) * 0.1;
            assert_eq!(forgot.value(t)[0].to_bits(), before[i as usize], "t = {t}");
        }
        // Before the kept segments: the oldest kept segment's value.
        assert_eq!(forgot.value(0.0), vec![4.0]);
        forgot.forget_before(f64::NAN);
        assert_eq!(forgot.n_segments(), 3);

        let mut cut = line.clone();
        cut.truncate_from(5.0);
        assert_eq!(cut.breakpoints(), &[1.0, 3.0]);
        assert_eq!(cut.value(7.0), vec![4.0]);
        cut.truncate_from(2.0);
        assert_eq!(cut.breakpoints(), &[1.0]);
        assert_eq!(cut.value(2.0), line.value(2.0));
        cut.truncate_from(-1.0);
        assert_eq!((cut.n_segments(), cut.value(9.0)), (1, vec![0.0]));
    }

    #[test]
    fn hold_spans_are_the_constant_segments_and_hold_the_same_bits() {
        let mut line = Timeline::constant(&[-0.0, 2.0]);
        line.push_ramp(1.0, 2.0, Profile::Smoothstep, &[-0.0, 2.0], &[-0.0, 4.0]);
        line.push_hold(3.0, &[-0.0, 4.0]);
        assert_eq!(line.hold_span(-5.0), Some(f64::NEG_INFINITY..1.0));
        assert_eq!(line.hold_span(0.999), Some(f64::NEG_INFINITY..1.0));
        assert_eq!(line.hold_span(1.0), None);
        assert_eq!(line.hold_span(2.999), None);
        assert_eq!(line.hold_span(3.0), Some(3.0..f64::INFINITY));
        // The hold bases store +0 for -0 (whatever `f64::max(-0, 0)` returns on this target,
        // the sum in `eval` is then the base itself) ...
        let mut hold_bases = line.base[..2].iter().chain(&line.base[4..]);
        assert!(hold_bases.all(|v| v.to_bits() != (-0.0_f64).to_bits()));
        // ... and within each span, on both sides of its ramp's t0 = 0, eval gives the same bits.
        let bits = |t: f64| -> Vec<u64> { line.value(t).iter().map(|v| v.to_bits()).collect() };
        for (inside, span_at) in [
            ([-4.0, -1e-300, 0.0, 0.5, 0.999], -5.0),
            ([3.0, 7.0, 1e9, 1e300, 3.5], 3.0),
        ] {
            let span = line.hold_span(span_at).unwrap();
            for t in inside {
                assert!(span.contains(&t));
                assert_eq!(bits(t), bits(span_at), "t = {t}");
            }
        }
        assert_eq!(bits(-1.0)[0], 0.0_f64.to_bits());
    }
}
