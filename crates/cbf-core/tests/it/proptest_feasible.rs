//! Property: with a well-formed `K` (any stack of levels from the priority crate, kappa > 1), random
//! soft tasks, gains and states, the QP is always solved, `u` is finite, the safety rows (joint
//! limits, state strictly inside) hold to solver tolerance, slacks are >= 0 and the priority rows
//! `K D delta <= 0` hold, `D = diag(sqrt(f_i))` the conflict damping's factors (`D = I`, the
//! paper's `K delta <= 0`, where no conflict is under way).

use cbf_core::{
    AffineOutput, CbfTask, ClassK, ControllerBuilder, FixedTarget, JointLimits, Tracking,
    VelocityResolved,
};
use priority::{FixedPriority, InsertionForm, Stack, TaskSet};
use proptest::prelude::*;
use qp_backends::ActiveSetSolver;
use test_kit::SplitMix64;

const N: usize = 5;
const TOL: f64 = 1e-7;

fn run_case(seed: u64, n_soft: usize, kappa: f64, l: f64, inert: bool) {
    let mut rng = SplitMix64::new(seed);
    let mut builder = ControllerBuilder::new(VelocityResolved::new(N))
        .task(
            "limits",
            JointLimits::new(
                [-1.0; N],
                [1.0; N],
                rng.uniform(0.1, 10.0),
                ClassK::linear(rng.uniform(0.1, 20.0)).unwrap(),
            )
            .unwrap(),
        )
        .slack_weight(l);
    for i in 0..n_soft {
        let dim = 1 + (rng.next_u64() % 3) as usize;
        let c: Vec<f64> = (0..dim * N).map(|_| rng.uniform(-2.0, 2.0)).collect();
        let d: Vec<f64> = (0..dim).map(|_| rng.uniform(-1.0, 1.0)).collect();
        let target: Vec<f64> = (0..dim).map(|_| rng.uniform(-3.0, 3.0)).collect();
        let gamma = match rng.next_u64() % 3 {
            0 => ClassK::linear(rng.uniform(0.1, 10.0)).unwrap(),
            1 => ClassK::power(rng.uniform(0.1, 10.0), rng.uniform(0.3, 2.0)).unwrap(),
            _ => ClassK::cubic(rng.uniform(0.1, 10.0)).unwrap(),
        };
        let task = CbfTask::soft(
            AffineOutput::new(c, d).unwrap(),
            Tracking::new(rng.uniform(0.1, 10.0), FixedTarget::new(target).unwrap()).unwrap(),
            gamma,
        );
        builder = builder.task(format!("t{i}"), task);
    }
    // A random stack: a random permutation cut into random levels (same-level tasks included).
    let mut order: Vec<usize> = (0..n_soft).collect();
    for i in (1..n_soft).rev() {
        order.swap(i, (rng.next_u64() % (i as u64 + 1)) as usize);
    }
    let mut levels: Vec<Vec<usize>> = Vec::new();
    for t in order {
        match levels.last_mut() {
            Some(level) if rng.unit() < 0.3 => level.push(t),
            _ => levels.push(vec![t]),
        }
    }
    let form = if inert {
        InsertionForm::Inert
    } else {
        InsertionForm::Paper
    };
    let stack = Stack::from_indices(levels, n_soft).unwrap();
    let names = TaskSet::new((0..n_soft).map(|i| format!("t{i}"))).unwrap();
    let prio = FixedPriority::from_stack(names, &stack, kappa, form).unwrap();
    // The matrix the controller reads (kappa capped for a deep stack: priority::MAX_CHAIN_RATIO).
    let (k, n_rows) = (
        prio.matrix().to_vec(),
        priority::Prioritization::n_rows(&prio),
    );
    let mut ctl = builder
        .build::<ActiveSetSolver, _>(prio, Default::default())
        .unwrap();
    for _ in 0..4 {
        let x: Vec<f64> = (0..N).map(|_| rng.uniform(-0.99, 0.99)).collect();
        let info = ctl.step(&x, rng.uniform(0.0, 10.0)).unwrap();
        assert!(info.is_solved(), "seed {seed}: {info:?}");
        assert!(ctl.u().iter().all(|v| v.is_finite()));
        let limits = ctl.report(0).unwrap();
        for (r, v) in limits.row_values().enumerate() {
            assert!(
                v >= -TOL * (1.0 + v.abs()),
                "seed {seed}: safety row {r} violated by {v}"
            );
        }
        let delta = ctl.slacks();
        assert!(
            delta.iter().all(|&d| d >= -TOL),
            "seed {seed}: negative slack {delta:?}"
        );
        // The scaled slacks sigma_i = sqrt(f_i) delta_i, f_i = l_i / l from the reports.
        let mut sigma = delta.to_vec();
        for report in ctl.reports() {
            if let Some(j) = report.slack_index {
                let f = report.slack_weight / l;
                assert!(f > 0.0 && f <= 1.0, "seed {seed}: factor {f}");
                sigma[j] *= f.sqrt();
            }
        }
        for r in 0..n_rows {
            let kd: f64 = (0..n_soft).map(|j| k[r * n_soft + j] * sigma[j]).sum();
            assert!(
                kd <= TOL * (1.0 + sigma.iter().sum::<f64>()),
                "seed {seed}: K row {r} = {kd}"
            );
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 96, rng_seed: proptest::test_runner::RngSeed::Fixed(7), ..ProptestConfig::default() })]

    #[test]
    fn always_feasible_with_a_well_formed_k(seed in any::<u64>(), n_soft in 1usize..5, kappa in 1.5f64..100.0, l in 0.01f64..100.0, inert in any::<bool>()) {
        run_case(seed, n_soft, kappa, l, inert);
    }
}
