//! A backend that continues from its own last solve (`QpSolver::continues_from_last_solve`) is
//! not handed its solution back after a solved step; the steps must be bit for bit those of a
//! controller that hands it back every time, and a fallback must still reset the warm start.
//! With the builder's warm-start switch off, or on a backend that does not support warm starts
//! (`QpSolver::supports_warm_start`), every solve starts cold and no solution is handed back.

use crate::common;

use std::cell::Cell;
use std::rc::Rc;

use cbf_core::{Controller, StepOutcome, VelocityResolved};
use common::{ball_and_three_targets, ball_and_three_targets_warm, ConstPriority};
use priority::{FixedPriority, InsertionForm};
use qp_backends::{
    ActiveSetSettings, ActiveSetSolver, QpDims, QpError, QpInfo, QpRef, QpSolution, QpSolver,
    QpStatus,
};

/// Counts of the warm-start calls a controller made.
#[derive(Debug, Default)]
struct Calls {
    hand_backs: Cell<usize>,
    resets: Cell<usize>,
}

#[derive(Debug, Clone, Default)]
struct Settings {
    inner: ActiveSetSettings,
    /// Whether to say the solver continues from its last solve (as the active-set one does).
    continues: bool,
    /// Whether to say the solver supports warm starts (as the active-set one does).
    supports: bool,
    calls: Rc<Calls>,
}

/// The active-set solver, counting the warm-start calls it receives; solve number 250 of every
/// 500 fails (a status other than optimal, the inner solver not called), so that the
/// controller falls back and must start the next solve cold.
struct Counting {
    inner: ActiveSetSolver,
    continues: bool,
    supports: bool,
    calls: Rc<Calls>,
    solves: usize,
}

impl QpSolver for Counting {
    type Settings = Settings;
    const NAME: &'static str = "counting active-set";
    fn new(dims: QpDims, settings: Settings) -> Result<Self, QpError> {
        Ok(Self {
            inner: ActiveSetSolver::new(dims, settings.inner)?,
            continues: settings.continues,
            supports: settings.supports,
            calls: settings.calls,
            solves: 0,
        })
    }
    fn dims(&self) -> QpDims {
        self.inner.dims()
    }
    fn solve(&mut self, qp: &QpRef<'_>, out: &mut QpSolution) -> Result<QpInfo, QpError> {
        self.solves += 1;
        if self.solves % 500 == 250 {
            out.x.fill(0.0);
            return Ok(QpInfo {
                status: QpStatus::NumericalTrouble,
                iterations: 0,
                objective: 0.0,
            });
        }
        self.inner.solve(qp, out)
    }
    fn supports_warm_start(&self) -> bool {
        self.supports && self.inner.supports_warm_start()
    }
    fn warm_start_from(&mut self, guess: &QpSolution) {
        self.calls.hand_backs.set(self.calls.hand_backs.get() + 1);
        self.inner.warm_start_from(guess);
    }
    fn reset_warm_start(&mut self) {
        self.calls.resets.set(self.calls.resets.get() + 1);
        self.inner.reset_warm_start();
    }
    fn continues_from_last_solve(&self) -> bool {
        self.continues && self.inner.continues_from_last_solve()
    }
}

fn controller(
    continues: bool,
) -> (
    Controller<VelocityResolved, Counting, ConstPriority>,
    Rc<Calls>,
) {
    controller_with(continues, true, true)
}

/// [`controller`] with the backend's answer to `supports_warm_start` and the builder's switch.
fn controller_with(
    continues: bool,
    supports: bool,
    switch: bool,
) -> (
    Controller<VelocityResolved, Counting, ConstPriority>,
    Rc<Calls>,
) {
    let fixed = FixedPriority::new(
        common::numbered(3),
        &[["t1"], ["t2"], ["t3"]],
        10.0,
        InsertionForm::Inert,
    )
    .unwrap();
    let calls = Rc::new(Calls::default());
    let settings = Settings {
        inner: ActiveSetSettings::default(),
        continues,
        supports,
        calls: Rc::clone(&calls),
    };
    let ctl = if switch {
        ball_and_three_targets(ConstPriority::read_from(&fixed), settings)
    } else {
        ball_and_three_targets_warm(ConstPriority::read_from(&fixed), settings, false)
    };
    (ctl, calls)
}

#[test]
fn skipping_the_hand_back_steps_bit_for_bit_as_handing_it_back() {
    assert!(ActiveSetSolver::new(
        QpDims {
            n: 1,
            m_ineq: 0,
            m_eq: 0
        },
        Default::default()
    )
    .unwrap()
    .continues_from_last_solve());
    let (mut skips, skipped) = controller(true);
    let (mut hands, handed) = controller(false);
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    let mut x = [0.1, -0.2];
    // Dual iterations of warm-started solves (after a solved step): the working set changes.
    let (mut warm_iterations, mut fallbacks, mut after_solved) = (0, 0, false);
    for k in 0..3000 {
        let t = k as f64 * 1e-3;
        let (a, b) = (skips.step(&x, t).unwrap(), hands.step(&x, t).unwrap());
        assert_eq!(a.outcome, b.outcome, "step {k}");
        assert_eq!(a.iterations, b.iterations, "step {k}");
        assert_eq!(bits(skips.u()), bits(hands.u()), "step {k}");
        assert_eq!(bits(skips.slacks()), bits(hands.slacks()), "step {k}");
        if after_solved {
            warm_iterations += a.iterations;
        }
        after_solved = a.is_solved();
        fallbacks += usize::from(matches!(a.outcome, StepOutcome::Fallback(_)));
        for (xi, ui) in x.iter_mut().zip(skips.u()) {
            *xi += 1e-3 * ui;
        }
    }
    assert_eq!(skipped.hand_backs.get(), 0);
    // Without skipping: before each step, a hand-back after a solved step, else a reset.
    assert_eq!(handed.hand_backs.get() + handed.resets.get(), 3000);
    assert!(
        handed.hand_backs.get() > 2900,
        "{}",
        handed.hand_backs.get()
    );
    // A reset before the first solve and after each fallback, with or without hand-backs.
    assert_eq!(skipped.resets.get(), handed.resets.get());
    assert_eq!(skipped.resets.get(), 1 + fallbacks);
    assert_eq!(fallbacks, 6);
    assert!(
        warm_iterations > 0,
        "the working set changes during the run"
    );
}

/// The 3,000 steps of the test above on `ctl` (the state driven by its own commands); returns
/// how many solved steps needed no dual iteration.
fn run(ctl: &mut Controller<VelocityResolved, Counting, ConstPriority>) -> usize {
    let mut x = [0.1, -0.2];
    let mut without_iterations = 0;
    for k in 0..3000 {
        let info = ctl.step(&x, k as f64 * 1e-3).unwrap();
        without_iterations += usize::from(info.is_solved() && info.iterations == 0);
        for (xi, ui) in x.iter_mut().zip(ctl.u()) {
            *xi += 1e-3 * ui;
        }
    }
    without_iterations
}

/// The switch off, or a backend that says it has no warm start: no solution is ever handed back,
/// the warm start is reset before every solve, and every solve starts cold (none of the 3,000
/// is solved without a dual iteration, where the warm-started controller solves 959 from its
/// guess). On a backend that supports warm starts and continues from its last solve, the switch
/// on resets only before the first solve and after the six fallbacks.
#[test]
fn without_warm_starts_every_solve_starts_cold() {
    let (mut warm, warm_calls) = controller_with(true, true, true);
    assert!(warm.warm_starts());
    let from_guess = run(&mut warm);
    assert!(from_guess > 900, "{from_guess} solves from the guess");
    assert_eq!(warm_calls.hand_backs.get(), 0);
    assert_eq!(warm_calls.resets.get(), 1 + 6);
    for (continues, supports, switch) in [(true, true, false), (false, false, true)] {
        let (mut cold, calls) = controller_with(continues, supports, switch);
        assert!(!cold.warm_starts());
        let what = format!("supports {supports}, switch {switch}");
        assert_eq!(run(&mut cold), 0, "{what}");
        assert_eq!(calls.hand_backs.get(), 0, "{what}");
        assert_eq!(calls.resets.get(), 3000, "{what}");
    }
}
