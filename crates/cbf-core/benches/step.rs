//! Criterion bench of `Controller::step` for the paper's configuration (docs/method.md#the-experiment) with the
//! kinematics stubbed by fixed Jacobians, so it measures task evaluation + QP assembly + solve:
//! 7 joints, joint limits (safety, as bounds), a 3-D position task and a 2-D image-point task (soft,
//! image above position, kappa = 10) in `step_paper_config_7dof_2soft`; the same plus a soft posture
//! task (3 soft tasks) in `step_paper_config_7dof_3soft`. The configurations are in
//! `paper_config/mod.rs`, shared with `examples/profile_step.rs`.

mod paper_config;

use cbf_core::{Controller, VelocityResolved};
use criterion::{criterion_group, criterion_main, Criterion};
use paper_config::{controller, controller_with_posture, state};
use priority::FixedPriority;
use qp_backends::{ActiveSetSolver, QpDims, QpSolution, QpSolver};
use std::hint::black_box;

fn bench_step(c: &mut Criterion) {
    bench_step_of(c, "step_paper_config_7dof_2soft", controller());
    bench_step_of(c, "step_paper_config_7dof_3soft", controller_with_posture());
}

fn bench_step_of(
    c: &mut Criterion,
    name: &str,
    mut ctl: Controller<VelocityResolved, ActiveSetSolver, FixedPriority>,
) {
    let q = state();
    // Settle the warm start on the state's active set, as in a running control loop.
    ctl.step(&q, 0.0).unwrap();
    c.bench_function(name, |b| {
        b.iter(|| {
            let info = ctl.step(black_box(&q), black_box(0.001)).unwrap();
            black_box((info.iterations, ctl.u()[0]))
        })
    });
}

/// `step` followed by reading every task's row diagnostics (smallest row value, any row active),
/// which the step leaves to be computed on request: what a loop that logs them pays.
fn bench_step_and_reports(c: &mut Criterion) {
    let mut ctl = controller();
    let q = state();
    ctl.step(&q, 0.0).unwrap();
    c.bench_function("step_and_reports_paper_config", |b| {
        b.iter(|| {
            let info = ctl.step(black_box(&q), black_box(0.001)).unwrap();
            let rows: (f64, bool) = ctl.reports().fold((f64::INFINITY, false), |acc, r| {
                (acc.0.min(r.row_value_min()), acc.1 | r.any_active())
            });
            black_box((info.iterations, ctl.u()[0], rows))
        })
    });
}

/// The QP of the same step alone, solved by a second (warm-started) active-set solver: the share
/// of `step` spent in the backend.
fn bench_solve_only(c: &mut Criterion) {
    let mut ctl = controller();
    let q = state();
    ctl.step(&q, 0.0).unwrap();
    let qp = ctl.last_qp();
    let dims = QpDims {
        n: qp.p.nrows(),
        m_ineq: qp.g.nrows(),
        m_eq: 0,
    };
    let mut solver = ActiveSetSolver::new(dims, Default::default()).unwrap();
    let mut out = QpSolution::new(dims);
    solver.solve(&qp, &mut out).unwrap();
    c.bench_function("solve_only_paper_config", |b| {
        b.iter(|| black_box(solver.solve(black_box(&qp), &mut out).unwrap().iterations))
    });
}

criterion_group!(
    benches,
    bench_step,
    bench_step_and_reports,
    bench_solve_only
);
criterion_main!(benches);
