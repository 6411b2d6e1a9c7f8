//! A fused `sin_cos` for joint angles: one range reduction and two short polynomials, inlined
//! in the forward pass (`f64::sin_cos` calls into libm).
//!
//! The kernels are fdlibm's `__kernel_sin` and `__kernel_cos` minimax polynomials on
//! `[-pi/4, pi/4]` (error below 1 ulp; Sun Microsystems, freely redistributable); the reduction
//! is Cody-Waite with `pi/2` split in a 33-bit head (so that `n * head` is exact for `|n| < 2^20`)
//! and a tail. For `|x| >= REDUCTION_LIMIT` it falls back to `f64::sin_cos`.

// The constants are written with fdlibm's published digits, so they can be checked against it.
#![allow(clippy::excessive_precision)]

use std::f64::consts::FRAC_2_PI;

/// Beyond this `|x|` the two-part reduction loses accuracy; use the standard library.
const REDUCTION_LIMIT: f64 = 1.0e5;
/// 1.5 * 2^52: adding and subtracting it rounds a double of magnitude below 2^51 to an integer.
const TO_INT: f64 = 6_755_399_441_055_744.0;
/// The first 33 bits of pi/2.
const PIO2_HEAD: f64 = 1.570_796_326_734_125_614_17e+00;
/// pi/2 - PIO2_HEAD.
const PIO2_TAIL: f64 = 6.077_100_506_506_192_249_32e-11;

const S1: f64 = -1.666_666_666_666_663_243_48e-01;
const S2: f64 = 8.333_333_333_322_489_461_24e-03;
const S3: f64 = -1.984_126_982_985_794_931_34e-04;
const S4: f64 = 2.755_731_370_707_006_767_89e-06;
const S5: f64 = -2.505_076_025_340_686_341_95e-08;
const S6: f64 = 1.589_690_995_211_550_102_21e-10;

const C1: f64 = 4.166_666_666_666_660_190_37e-02;
const C2: f64 = -1.388_888_888_887_410_957_49e-03;
const C3: f64 = 2.480_158_728_947_672_941_78e-05;
const C4: f64 = -2.755_731_435_139_066_330_35e-07;
const C5: f64 = 2.087_572_321_298_174_827_90e-09;
const C6: f64 = -1.135_964_755_778_819_482_65e-11;

/// `(sin x, cos x)` for finite `x`, within a few ulp of the correctly rounded values.
#[inline]
pub(crate) fn sin_cos(x: f64) -> (f64, f64) {
    if x.is_nan() || x.abs() >= REDUCTION_LIMIT {
        return x.sin_cos();
    }
    // Round to nearest by the 1.5 * 2^52 trick: `f64::round` is a libm call on baseline x86-64.
    let n = (x * FRAC_2_PI + TO_INT) - TO_INT;
    let r = (x - n * PIO2_HEAD) - n * PIO2_TAIL;
    let z = r * r;
    let w = z * z;
    let sr = S2 + z * (S3 + z * S4) + z * w * (S5 + z * S6);
    let s = r + z * r * (S1 + z * sr);
    let cr = z * (C1 + z * (C2 + z * C3)) + w * w * (C4 + z * (C5 + z * C6));
    let hz = 0.5 * z;
    let one_minus_hz = 1.0 - hz;
    let c = one_minus_hz + (((1.0 - one_minus_hz) - hz) + z * cr);
    // The quadrant: x = n pi/2 + r.
    match (n as i64) & 3 {
        0 => (s, c),
        1 => (c, -s),
        2 => (-s, -c),
        _ => (-c, s),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Against the standard library at 200 000 seeded points in [-50, 50], near multiples of
    /// pi/4, and beyond the reduction limit: absolute difference at most 4e-16 (a few ulp of
    /// values of magnitude <= 1).
    #[test]
    fn matches_std_sin_cos() {
        let mut rng = test_kit::SplitMix64::new(0x7219);
        let mut points: Vec<f64> = (0..200_000).map(|_| rng.uniform(-50.0, 50.0)).collect();
        for k in -64..=64 {
            let base = k as f64 * std::f64::consts::FRAC_PI_4;
            points.extend([
                base,
                base + 1e-9,
                base - 1e-12,
                f64::from_bits(base.to_bits() + 1),
            ]);
        }
        points.extend([
            0.0, -0.0, 1e-300, 3.7525, -2.8973, 99_999.9, 1e5, 1e7, -1e12,
        ]);
        for x in points {
            let (s, c) = sin_cos(x);
            let (es, ec) = x.sin_cos();
            assert!(
                (s - es).abs() <= 4e-16 && (c - ec).abs() <= 4e-16,
                "x = {x}: ({s}, {c}) vs ({es}, {ec})"
            );
        }
        assert_eq!(sin_cos(0.0), (0.0, 1.0));
    }
}
