//! Plain-loop kernels over contiguous slices. At the sizes of a control QP (n ~ 10) these beat
//! calling a general dense routine, whose dispatch costs more than the arithmetic.

/// `a . b` for slices of equal length (the pairwise tail pairs the last entries of each).
#[inline]
pub(super) fn dot(a: &[f64], b: &[f64]) -> f64 {
    debug_assert_eq!(a.len(), b.len(), "dot of slices of different lengths");
    let mut acc = [0.0_f64; 2];
    let mut ca = a.chunks_exact(2);
    let mut cb = b.chunks_exact(2);
    for (x, y) in (&mut ca).zip(&mut cb) {
        acc[0] += x[0] * y[0];
        acc[1] += x[1] * y[1];
    }
    let tail = match (ca.remainder(), cb.remainder()) {
        ([x], [y]) => x * y,
        _ => 0.0,
    };
    (acc[0] + acc[1]) + tail
}

/// `a . b` when `a` is zero outside its entries `pair`: the same number as [`dot`], bit for bit
/// (the two products are the only terms that can be non-zero, and `dot` adds them to `+0`).
#[inline]
pub(super) fn pair_dot(a: &[f64], b: &[f64], [i, j]: [usize; 2]) -> f64 {
    (0.0 + a[i] * b[i]) + a[j] * b[j]
}

/// `a . b` when `a` is zero outside its entry `i`: the same number as [`dot`], bit for bit.
#[inline]
pub(super) fn unit_dot(a: &[f64], b: &[f64], i: usize) -> f64 {
    0.0 + a[i] * b[i]
}

/// Whether `a` and `b` hold bit-identical numbers (no NaN semantics: a NaN equals the same NaN,
/// `0.0` differs from `-0.0`). Compared as `u64` words by the platform's `memcmp`, to which the
/// standard library hands `[u64]` equality: already at the length of one row (n ~ 10) it costs
/// less than half an inline loop's instructions.
#[inline]
pub(super) fn bits_equal(a: &[f64], b: &[f64]) -> bool {
    let (a, b) = (
        bytemuck::cast_slice::<f64, u64>(a),
        bytemuck::cast_slice::<f64, u64>(b),
    );
    a == b
}

/// `y += alpha * x`.
#[inline]
pub(super) fn axpy(alpha: f64, x: &[f64], y: &mut [f64]) {
    for (yi, &xi) in y.iter_mut().zip(x) {
        *yi += alpha * xi;
    }
}

/// A plane (Givens) rotation `[c s; -s c]` that maps `(a, b)` to `(r, 0)`.
#[derive(Debug, Clone, Copy)]
pub(super) struct Givens {
    c: f64,
    s: f64,
}

impl Givens {
    /// The rotation zeroing `b` against `a`, and `r = sqrt(a^2 + b^2)`; `None` when `b == 0`.
    #[inline]
    pub(super) fn zeroing(a: f64, b: f64) -> Option<(Self, f64)> {
        if b == 0.0 {
            return None;
        }
        let r = (a * a + b * b).sqrt();
        Some((Self { c: a / r, s: b / r }, r))
    }

    /// Applies the rotation to the pair of vectors `(u, v)`: `u <- c u + s v`, `v <- -s u + c v`.
    #[inline]
    pub(super) fn apply(self, u: &mut [f64], v: &mut [f64]) {
        for (ui, vi) in u.iter_mut().zip(v.iter_mut()) {
            let (a, b) = (*ui, *vi);
            *ui = self.c * a + self.s * b;
            *vi = self.c * b - self.s * a;
        }
    }

    /// Applies the rotation to one pair of numbers.
    #[inline]
    pub(super) fn apply_pair(self, a: &mut f64, b: &mut f64) {
        let (x, y) = (*a, *b);
        *a = self.c * x + self.s * y;
        *b = self.c * y - self.s * x;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dot_matches_naive_sum_for_every_tail_length() {
        for len in 0..11 {
            let a: Vec<f64> = (0..len).map(|i| i as f64 + 0.5).collect();
            let b: Vec<f64> = (0..len).map(|i| 2.0 - i as f64).collect();
            let naive: f64 = a.iter().zip(&b).map(|(x, y)| x * y).sum();
            assert!((dot(&a, &b) - naive).abs() < 1e-12);
        }
    }

    /// `pair_dot` and `unit_dot` give `dot`'s number bit for bit when `a` is zero (of either
    /// sign) outside their entries, whatever the parity of the entries and the length's tail,
    /// including sums that cancel to zero and products that are zeros of either sign.
    #[test]
    fn sparse_dots_match_dot_bit_for_bit() {
        let values = [1.5, -2.25, 0.0, -0.0, 3.0e-300, -7.0];
        for len in 1..9 {
            let b: Vec<f64> = (0..len)
                .map(|k| values[(k * 5 + 1) % values.len()])
                .collect();
            for i in 0..len {
                for (&vi, &vj) in values.iter().zip(values.iter().rev()) {
                    let mut a = vec![-0.0; len];
                    a[i] = vi;
                    assert_eq!(unit_dot(&a, &b, i).to_bits(), dot(&a, &b).to_bits());
                    for j in i + 1..len {
                        a[j] = vj;
                        let (pair, dense) = (pair_dot(&a, &b, [i, j]), dot(&a, &b));
                        assert_eq!(pair.to_bits(), dense.to_bits(), "{a:?} . {b:?}");
                        // A pair whose products cancel.
                        let mut c = a.clone();
                        (c[i], c[j]) = (b[j], -b[i]);
                        assert_eq!(pair_dot(&c, &b, [i, j]).to_bits(), dot(&c, &b).to_bits());
                        a[j] = 0.0;
                    }
                }
            }
        }
    }

    #[test]
    fn bits_equal_compares_bit_patterns() {
        assert!(bits_equal(&[1.0, f64::NAN, -0.0], &[1.0, f64::NAN, -0.0]));
        assert!(!bits_equal(&[1.0, 0.0], &[1.0, -0.0]));
        assert!(!bits_equal(&[1.0, 2.0], &[1.0, 2.0 + f64::EPSILON * 2.0]));
        assert!(!bits_equal(&[1.0], &[1.0, 1.0]));
        assert!(bits_equal(&[], &[]));
    }

    #[test]
    fn givens_zeroes_the_second_entry_and_keeps_the_norm() {
        let (g, r) = Givens::zeroing(3.0, -4.0).unwrap();
        assert!((r - 5.0).abs() < 1e-15);
        let (mut a, mut b) = (3.0, -4.0);
        g.apply_pair(&mut a, &mut b);
        assert!((a - 5.0).abs() < 1e-15 && b.abs() < 1e-15);
    }
}
