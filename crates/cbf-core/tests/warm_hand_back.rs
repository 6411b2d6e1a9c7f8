//! A backend that continues from its own last solve (`WarmStart::continues_from_last_solve`) is
//! not handed its solution back after a solved step; the steps must be bit for bit those of a
//! controller that hands it back every time, and a fallback must still reset the warm start.

mod common;

use std::cell::Cell;
use std::rc::Rc;

use cbf_core::{Controller, StepOutcome, VelocityResolved};
use common::{ball_and_three_targets, ConstPriority};
use priority::{FixedPriority, InsertionForm};
use qp_backends::{
    ActiveSetSettings, ActiveSetSolver, QpDims, QpError, QpInfo, QpRef, QpSolution, QpSolver,
    QpStatus, WarmStart,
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
    calls: Rc<Calls>,
}

/// The active-set solver, counting the warm-start calls it receives; solve number 250 of every
/// 500 fails (a status other than optimal, the inner solver not called), so that the
/// controller falls back and must start the next solve cold.
struct Counting {
    inner: ActiveSetSolver,
    continues: bool,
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
}

impl WarmStart for Counting {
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
        calls: Rc::clone(&calls),
    };
    (
        ball_and_three_targets(ConstPriority::read_from(&fixed), settings),
        calls,
    )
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
