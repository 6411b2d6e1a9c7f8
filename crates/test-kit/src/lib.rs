//! Test helpers shared by the workspace's crates (not published):
//!
//! * [`CountingAllocator`]: a global allocator that counts allocations *per thread*, so a test can
//!   prove that a hot path allocates nothing even while other tests run in parallel;
//! * [`central_jacobian`]: central finite differences, the independent reference for Jacobians;
//! * [`SplitMix64`]: a tiny seeded generator for reproducible random data outside proptest.
#![allow(unsafe_code)] // the allocator shim has to implement the unsafe `GlobalAlloc` trait.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

thread_local! {
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

/// Wraps the system allocator and counts `alloc`/`realloc` calls made by the current thread.
///
/// Install it in a test binary with
/// `#[global_allocator] static ALLOC: test_kit::CountingAllocator = test_kit::CountingAllocator;`
/// and measure with [`allocations_during`].
pub struct CountingAllocator;

fn bump() {
    // `try_with` so that allocations during thread teardown are simply not counted.
    let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
}

// SAFETY: every call is forwarded unchanged to `System`, which upholds the `GlobalAlloc` contract;
// the counter is a thread-local `Cell` with const initialisation, which never allocates.
unsafe impl GlobalAlloc for CountingAllocator {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        bump();
        // SAFETY: forwarded with the caller's guarantees.
        unsafe { System.alloc(layout) }
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        bump();
        // SAFETY: forwarded with the caller's guarantees.
        unsafe { System.alloc_zeroed(layout) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: forwarded with the caller's guarantees.
        unsafe { System.dealloc(ptr, layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        bump();
        // SAFETY: forwarded with the caller's guarantees.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

/// Runs `f` and returns its result with the number of heap allocations the current thread made
/// meanwhile. Meaningful only in a binary whose global allocator is [`CountingAllocator`]
/// (elsewhere it always reports 0, so assert that it counts, see [`allocator_is_counting`]).
pub fn allocations_during<R>(f: impl FnOnce() -> R) -> (R, usize) {
    let before = ALLOCATIONS.with(Cell::get);
    let r = f();
    let after = ALLOCATIONS.with(Cell::get);
    (r, after - before)
}

/// True when [`CountingAllocator`] is installed (a boxed value is seen being allocated).
/// Call it in allocation tests so that a missing `#[global_allocator]` cannot make them pass vacuously.
pub fn allocator_is_counting() -> bool {
    let (_b, n) = allocations_during(|| std::hint::black_box(Box::new(1_u64)));
    n > 0
}

/// Central finite-difference Jacobian of `f: R^n -> R^m` at `x`, step `step`, row-major `m x n`.
///
/// Truncation error is `O(step^2)`; with `step = 1e-6` expect agreement to about `1e-8` for
/// well-scaled smooth maps.
pub fn central_jacobian(
    mut f: impl FnMut(&[f64], &mut [f64]),
    x: &[f64],
    m: usize,
    step: f64,
) -> Vec<f64> {
    let n = x.len();
    let mut jac = vec![0.0; m * n];
    let mut xp = x.to_vec();
    let mut fp = vec![0.0; m];
    let mut fm = vec![0.0; m];
    for j in 0..n {
        xp[j] = x[j] + step;
        f(&xp, &mut fp);
        xp[j] = x[j] - step;
        f(&xp, &mut fm);
        xp[j] = x[j];
        for i in 0..m {
            jac[i * n + j] = (fp[i] - fm[i]) / (2.0 * step);
        }
    }
    jac
}

/// SplitMix64: a small, fast, seeded generator for reproducible test data.
#[derive(Debug, Clone)]
pub struct SplitMix64(u64);

impl SplitMix64 {
    /// A generator started from `seed`.
    pub fn new(seed: u64) -> Self {
        Self(seed)
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in `[0, 1)`.
    pub fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1_u64 << 53) as f64
    }

    /// Uniform in `[lo, hi)`.
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn central_jacobian_matches_analytic_derivative() {
        // f(x, y) = (x^2 y, sin y): J = [[2xy, x^2], [0, cos y]].
        let f = |x: &[f64], out: &mut [f64]| {
            out[0] = x[0] * x[0] * x[1];
            out[1] = x[1].sin();
        };
        let j = central_jacobian(f, &[1.5, -0.7], 2, 1e-6);
        let expected = [2.0 * 1.5 * -0.7, 1.5 * 1.5, 0.0, (-0.7_f64).cos()];
        for (a, b) in j.iter().zip(expected) {
            assert!((a - b).abs() < 1e-8, "{a} vs {b}");
        }
    }

    #[test]
    fn splitmix_is_reproducible_and_in_range() {
        let mut a = SplitMix64::new(7);
        let mut b = SplitMix64::new(7);
        for _ in 0..1000 {
            let (x, y) = (a.uniform(-2.0, 3.0), b.uniform(-2.0, 3.0));
            assert_eq!(x, y);
            assert!((-2.0..3.0).contains(&x));
        }
    }
}
