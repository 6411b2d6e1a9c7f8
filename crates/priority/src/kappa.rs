//! The validated priority ratio `kappa > 1`, and its cap for deep stacks.

use crate::error::PriorityError;

/// The largest ratio between the slacks of the highest and the lowest level of a stack that the
/// QP is asked for: `kappa^(levels - 1) <= MAX_CHAIN_RATIO`.
///
/// At rest, the rows of a chain of `L` levels ask the slacks for `delta_top <= delta_bottom /
/// kappa^(L - 1)`; the QP then weighs slacks whose squares span `kappa^(2 (L - 1))`, on top of
/// the conflict damping's scaling of a slack by up to `1e6`. Measured on 6 to 16 conflicting
/// position tasks of the Panda, one per level, 10 s runs: the active-set backend solves every QP
/// up to a chain ratio of `1e8`; Clarabel fails on some steps from `1e4` and on most steps of the
/// deep stacks from `1e5`, and solves them at `1e3` (`docs/method.md`, *Deep stacks*). Stacks
/// of up to three levels with `kappa <= 31.6`, the paper's two levels with any `kappa <= 1000`,
/// are never capped.
pub const MAX_CHAIN_RATIO: f64 = 1e3;

/// `kappa`, finite and `> 1`: a task one level higher is relaxed at most `1 / kappa` as much.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Kappa(f64);

impl Kappa {
    /// Checks `value`.
    pub(crate) fn new(value: f64) -> Result<Self, PriorityError> {
        if value.is_finite() && value > 1.0 {
            Ok(Self(value))
        } else {
            Err(PriorityError::InvalidKappa { value })
        }
    }

    /// The ratio used for stacks of at most `levels` levels: `kappa`, or the `(levels - 1)`-th
    /// root of [`MAX_CHAIN_RATIO`] when that is smaller, so that the ratio across the whole chain
    /// stays within the bound (still `> 1`: the order of the priorities is kept).
    pub(crate) fn capped_for(self, levels: usize) -> Self {
        Self(self.0.min(chain_cap(levels)))
    }

    /// The value.
    pub(crate) fn value(self) -> f64 {
        self.0
    }

    /// `1 / kappa`, in `(0, 1)`.
    pub(crate) fn inverse(self) -> f64 {
        1.0 / self.0
    }
}

/// The largest per-level ratio a chain of `levels` levels may use: `MAX_CHAIN_RATIO^(1 /
/// (levels - 1))`, infinite for one level or none.
pub(crate) fn chain_cap(levels: usize) -> f64 {
    if levels < 2 {
        f64::INFINITY
    } else {
        // levels - 1 <= usize::MAX fits an f64 well enough for a root.
        #[allow(clippy::cast_precision_loss)]
        let depth = (levels - 1) as f64;
        MAX_CHAIN_RATIO.powf(1.0 / depth)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_cap_keeps_the_chain_within_the_bound_and_small_stacks_untouched() {
        let kappa = Kappa::new(30.0).unwrap();
        assert_eq!(kappa.capped_for(0).value(), 30.0);
        assert_eq!(kappa.capped_for(1).value(), 30.0);
        assert_eq!(kappa.capped_for(2).value(), 30.0);
        assert_eq!(kappa.capped_for(3).value(), 30.0); // 30^2 = 900
        for levels in [4, 5, 8, 12, 16, 64] {
            let capped = kappa.capped_for(levels).value();
            assert!(capped > 1.0 && capped < 30.0, "{levels}: {capped}");
            let chain = capped.powi(i32::try_from(levels - 1).unwrap());
            assert!(
                (chain / MAX_CHAIN_RATIO - 1.0).abs() < 1e-12,
                "{levels}: {chain}"
            );
        }
        assert!((kappa.capped_for(16).value() - 10f64.powf(3.0 / 15.0)).abs() < 1e-12);
    }
}
