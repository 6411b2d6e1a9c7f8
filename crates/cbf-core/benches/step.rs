//! Criterion bench of `Controller::step` for the paper's configuration (MATH.md section 8) with the
//! kinematics stubbed by fixed Jacobians, so it measures task evaluation + QP assembly + solve:
//! 7 joints, joint limits (safety, as bounds), a 3-D position task and a 2-D image-point task (soft,
//! image above position, kappa = 10), plus a soft posture task (3 soft tasks). The configuration is
//! in `paper_config/mod.rs`, shared with `examples/profile_step.rs`.

mod paper_config;

use criterion::{criterion_group, criterion_main, Criterion};
use paper_config::{controller, state};
use qp_backends::{ActiveSetSolver, QpDims, QpSolution, QpSolver};
use std::hint::black_box;

fn bench_step(c: &mut Criterion) {
    let mut ctl = controller();
    let q = state();
    // Settle the warm start on the state's active set, as in a running control loop.
    ctl.step(&q, 0.0).unwrap();
    c.bench_function("step_paper_config_7dof_3soft", |b| {
        b.iter(|| {
            let info = ctl.step(black_box(&q), black_box(0.001)).unwrap();
            black_box((info.iterations, ctl.u()[0]))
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

criterion_group!(benches, bench_step, bench_solve_only);
criterion_main!(benches);
