//! A time-invariant prioritization (a fixed stack) is read once by the builder; the steps must be
//! those of a controller that reads the same `K` and `rho` at every step, bit for bit.

mod common;

use cbf_core::VelocityResolved;
use cbf_core::{BallSet, CbfTask, ClassK, Controller, ControllerBuilder, StateSelection};
use common::{track, ConstPriority};
use priority::{FixedPriority, InsertionForm, Prioritization, Stack};
use qp_backends::ActiveSetSolver;

fn controller<P: Prioritization>(
    prioritization: P,
) -> Controller<VelocityResolved, ActiveSetSolver, P> {
    // A ball to stay in (safety) and three soft targets pulling apart.
    let ball = CbfTask::safety(
        StateSelection::new([0, 1]),
        BallSet::new([0.0, 0.0], 1.0, 1.0).unwrap(),
        ClassK::linear(5.0).unwrap(),
    );
    let mut ctl = ControllerBuilder::new(VelocityResolved::new(2))
        .task("ball", ball)
        .task("t1", track(&[0, 1], &[2.0, 0.0], 1.0, 1.0))
        .task("t2", track(&[0, 1], &[-2.0, 0.0], 1.0, 1.0))
        .task("t3", track(&[0, 1], &[0.0, 2.0], 1.0, 1.0))
        .build::<ActiveSetSolver, _>(prioritization, Default::default())
        .unwrap();
    ctl.enable_warm_start();
    ctl
}

#[test]
fn reading_a_fixed_stack_once_steps_bit_for_bit_as_reading_it_every_step() {
    for form in [InsertionForm::Inert, InsertionForm::Paper] {
        // T1 > T3, T2 left out of the stack: its rho is 0, not the buffer's initial 1.
        let stack = Stack::from_indices(vec![vec![0], vec![2]], 3).unwrap();
        let fixed = FixedPriority::from_stack(&stack, 10.0, form).unwrap();
        assert!(fixed.is_time_invariant());
        let mut once = controller(fixed.clone());
        let mut every = controller(ConstPriority::read_from(&fixed));
        let mut x = [0.1, -0.2];
        for k in 0..2000 {
            let t = k as f64 * 1e-3;
            assert!(once.step(&x, t).unwrap().is_solved(), "step {k}");
            assert!(every.step(&x, t).unwrap().is_solved(), "step {k}");
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(once.u()), bits(every.u()), "{form:?}, step {k}");
            assert_eq!(
                bits(once.slacks()),
                bits(every.slacks()),
                "{form:?}, step {k}"
            );
            let (a, b) = (once.last_qp(), every.last_qp());
            assert_eq!(bits(a.g.as_slice()), bits(b.g.as_slice()), "G, step {k}");
            assert_eq!(bits(a.h), bits(b.h), "h, step {k}");
            for (ra, rb) in once.reports().zip(every.reports()) {
                assert_eq!(ra.rho.to_bits(), rb.rho.to_bits());
            }
            assert_eq!(once.report(2).unwrap().rho, 0.0, "T2 is not in the stack");
            for (xi, ui) in x.iter_mut().zip(once.u()) {
                *xi += 1e-3 * ui;
            }
        }
        // T1 and T3 conflict with the ball: the run ends with both relaxed.
        let d = once.slacks();
        assert!(d[0] > 1e-6 && d[2] > 1e-6, "{d:?}");
    }
}
