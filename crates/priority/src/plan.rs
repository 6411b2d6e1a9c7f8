//! The transition engine shared by [`crate::Schedule`] (all events known up front) and
//! [`crate::LiveSchedule`] (events pushed while the controller runs): the segments of `K(t)`,
//! `rho(t)` and the pairs' phases, and what one transition does to them.
//!
//! A transition at time `t` toward a stack first drops every segment planned from `t` on (an
//! earlier transition still under way is superseded), reads the state at `t` and plans the ramps
//! from that state to the new stack's resting state (the crate docs state the semantics). A
//! schedule built up front and a live one fed the same events in time order therefore hold the
//! same segments, bit for bit, from the last time read on.

use crate::kappa::Kappa;
use crate::pairs::{all_pairs, path_rows, stack_phases};
use crate::stack::Stack;
use crate::timeline::Timeline;
use crate::{Profile, TransitionMethod};
use std::ops::Range;

/// The planned segments of `K(t)`, `rho(t)` and the phases.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Plan {
    pairs: Vec<(usize, usize)>,
    n_tasks: usize,
    kappa: Kappa,
    method: TransitionMethod,
    /// `K` row-major, dense (zeros stored: one fused multiply-add per entry at evaluation).
    k_line: Timeline,
    rho_line: Timeline,
    /// The phase of every pair (only moved by [`TransitionMethod::Rotate`], whose `K` it defines).
    phase_line: Timeline,
}

impl Plan {
    /// `initial` held for all time.
    pub(crate) fn new(initial: &Stack, kappa: Kappa, method: TransitionMethod) -> Self {
        let n_tasks = initial.n_tasks();
        let pairs = all_pairs(n_tasks);
        let phases = stack_phases(initial, &pairs);
        let k = dense(&pairs, n_tasks, &path_rows(&phases, kappa));
        Self {
            k_line: Timeline::constant(&k),
            rho_line: Timeline::constant(&presence(initial)),
            phase_line: Timeline::constant(&phases),
            pairs,
            n_tasks,
            kappa,
            method,
        }
    }

    /// `K` row-major for the phases `phases`.
    fn k_of(&self, phases: &[f64]) -> Vec<f64> {
        dense(&self.pairs, self.n_tasks, &path_rows(phases, self.kappa))
    }

    /// A transition starting at `t`, over `tau` seconds with `profile`, from the state at `t`
    /// (whatever it is) to the resting state of `target`; segments planned from `t` on are
    /// dropped first.
    pub(crate) fn transition(&mut self, t: f64, tau: f64, profile: Profile, target: &Stack) {
        for line in [&mut self.k_line, &mut self.rho_line, &mut self.phase_line] {
            line.truncate_from(t);
        }
        let rho_to = presence(target);
        let rho_from = self.rho_line.value(t);
        self.rho_line.push_ramp(t, tau, profile, &rho_from, &rho_to);
        self.rho_line
            .push_ramp(t + tau, 0.0, profile, &rho_to, &rho_to);

        let phases_to = stack_phases(target, &self.pairs);
        let k_to = self.k_of(&phases_to);
        match self.method {
            TransitionMethod::Jump => self.k_line.push_ramp(t, 0.0, profile, &k_to, &k_to),
            TransitionMethod::Linear => {
                let k_from = self.k_line.value(t);
                self.k_line.push_ramp(t, tau, profile, &k_from, &k_to);
                self.k_line.push_ramp(t + tau, 0.0, profile, &k_to, &k_to);
            }
            TransitionMethod::Rotate => {
                let from = self.phase_line.value(t);
                let mid = released(&from, &phases_to);
                let stages = [from != mid, mid != phases_to];
                let stage_tau = if stages[0] && stages[1] {
                    0.5 * tau
                } else {
                    tau
                };
                let mut start = t;
                for (on, a, b) in [(stages[0], &from, &mid), (stages[1], &mid, &phases_to)] {
                    if on {
                        let (k_a, k_b) = (self.k_of(a), self.k_of(b));
                        self.phase_line.push_ramp(start, stage_tau, profile, a, b);
                        self.k_line.push_ramp(start, stage_tau, profile, &k_a, &k_b);
                        start += stage_tau;
                    }
                }
                self.phase_line.push_hold(start, &phases_to);
                self.k_line.push_hold(start, &k_to);
            }
        }
    }

    /// Drops the segments that end at or before `t` (values from `t` on are kept bit for bit).
    pub(crate) fn forget_before(&mut self, t: f64) {
        for line in [&mut self.k_line, &mut self.rho_line, &mut self.phase_line] {
            line.forget_before(t);
        }
    }

    /// The pairs `(i, j)` of the rows of `K`.
    pub(crate) fn pairs(&self) -> &[(usize, usize)] {
        &self.pairs
    }

    /// The ratio between the slacks of consecutive levels.
    pub(crate) fn kappa(&self) -> f64 {
        self.kappa.value()
    }

    /// The transition method.
    pub(crate) fn method(&self) -> TransitionMethod {
        self.method
    }

    /// Writes `K(t)` (length `n_rows * n_tasks`).
    ///
    /// # Panics
    /// When `k.len() != n_rows * n_tasks` (a caller's sizing bug, not user input).
    #[inline]
    pub(crate) fn k_at(&self, t: f64, k: &mut [f64]) {
        assert_eq!(
            k.len(),
            self.pairs.len() * self.n_tasks,
            "k_at: K buffer must be n_rows x n_tasks"
        );
        self.k_line.eval(t, k);
    }

    /// Writes `rho(t)`, clamped into `[0, 1]` (a ramp between values in `[0, 1]` can leave the
    /// interval by one rounding error).
    ///
    /// # Panics
    /// When `rho.len() != n_tasks` (a caller's sizing bug, not user input).
    #[inline]
    pub(crate) fn rho_at(&self, t: f64, rho: &mut [f64]) {
        assert_eq!(
            rho.len(),
            self.n_tasks,
            "rho_at: rho buffer must have n_tasks entries"
        );
        self.rho_line.eval(t, rho);
        for r in rho.iter_mut() {
            *r = r.clamp(0.0, 1.0);
        }
    }

    /// The intersection of the constant segments of `K` and `rho` at `t` (`None` in a transition).
    pub(crate) fn steady_span(&self, t: f64) -> Option<Range<f64>> {
        let (k, rho) = (self.k_line.hold_span(t)?, self.rho_line.hold_span(t)?);
        Some(k.start.max(rho.start)..k.end.min(rho.end))
    }

    /// Every segment start of `K` and `rho`, sorted, without repeats.
    pub(crate) fn breakpoints(&self) -> Vec<f64> {
        let mut breakpoints: Vec<f64> = (self.k_line.breakpoints().iter())
            .chain(self.rho_line.breakpoints())
            .copied()
            .collect();
        breakpoints.sort_by(f64::total_cmp);
        breakpoints.dedup();
        breakpoints
    }

    /// Segments held by the three timelines together (bounded memory is tested through it).
    pub(crate) fn n_segments(&self) -> usize {
        self.k_line.n_segments() + self.rho_line.n_segments() + self.phase_line.n_segments()
    }
}

/// `rho` at rest for `stack`: 1 for its tasks, 0 for the others.
fn presence(stack: &Stack) -> Vec<f64> {
    (0..stack.n_tasks())
        .map(|t| f64::from(u8::from(stack.contains(t))))
        .collect()
}

/// `K` row-major from two entries per pair (`K[r][i]`, `K[r][j]` for pair `r = (i, j)`).
fn dense(pairs: &[(usize, usize)], n: usize, pair_entries: &[f64]) -> Vec<f64> {
    let mut k = vec![0.0; pairs.len() * n];
    for (r, &(i, j)) in pairs.iter().enumerate() {
        k[r * n + i] = pair_entries[2 * r];
        k[r * n + j] = pair_entries[2 * r + 1];
    }
    k
}

/// The phases after the release stage: every pair whose relation must end or flip sign goes to 0,
/// the others keep their phase.
fn released(from: &[f64], to: &[f64]) -> Vec<f64> {
    from.iter()
        .zip(to)
        .map(|(&p, &q)| {
            if p != 0.0 && (q == 0.0 || (p > 0.0) != (q > 0.0)) {
                0.0
            } else {
                p
            }
        })
        .collect()
}
