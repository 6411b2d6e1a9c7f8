//! Speed of the backends on the controller's QP (7 joint velocities + 3 slacks, 7 joint-limit
//! rows, 3 task rows with norms in the hundreds, 2 priority rows):
//!
//! * `controller/active-set-warm`: solved again after a small change of data (each iteration
//!   alternates between two problems whose task right-hand sides differ by 1e-2), warm-started
//!   from the previous working set: the 1 kHz control loop;
//! * `controller/active-set-warm-moving`: the same, but the task rows' entries also change by
//!   ~1e-3 between the two problems, as a moving robot's Jacobians do (so no factor is reused);
//! * `controller/active-set-cold`: the same with warm start off;
//! * `controller/clarabel`: the same problems on Clarabel (interior point), for the ratio: one
//!   solver whose data is updated in place (the two problems share their rows and pattern);
//! * `kernel/*`: `d = J' n` at n = 10 written as plain loops vs faer's `matmul`, the measurement
//!   behind the crate's choice of plain-loop kernels.

#[path = "../tests/it/common/mod.rs"]
mod common;

use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;

#[cfg(feature = "active-set")]
fn solve_loop<S: qp_backends::QpSolver>(
    c: &mut Criterion,
    name: &str,
    turn: f64,
    settings: S::Settings,
) {
    use qp_backends::QpSolution;
    let problems = [
        common::controller_problem(0.0),
        common::controller_problem_moved(0.01, turn),
    ];
    let mut solver = S::new(problems[0].dims(), settings).unwrap();
    let mut sol = QpSolution::new(problems[0].dims());
    let mut k = 0_usize;
    c.bench_function(name, |b| {
        b.iter(|| {
            k += 1;
            let info = solver
                .solve(black_box(&problems[k % 2].as_ref()), &mut sol)
                .unwrap();
            black_box(info.status)
        })
    });
}

fn controller(c: &mut Criterion) {
    #[cfg(feature = "active-set")]
    {
        use qp_backends::{ActiveSetSettings, ActiveSetSolver};
        solve_loop::<ActiveSetSolver>(
            c,
            "controller/active-set-warm",
            0.0,
            ActiveSetSettings::default(),
        );
        solve_loop::<ActiveSetSolver>(
            c,
            "controller/active-set-warm-moving",
            1e-3,
            ActiveSetSettings::default(),
        );
        solve_loop::<ActiveSetSolver>(
            c,
            "controller/active-set-cold",
            0.0,
            ActiveSetSettings {
                warm_start: false,
                ..Default::default()
            },
        );
    }
    #[cfg(all(feature = "active-set", feature = "clarabel"))]
    solve_loop::<qp_backends::ClarabelSolver>(c, "controller/clarabel", 0.0, Default::default());
    let _ = c;
}

fn kernels(c: &mut Criterion) {
    use faer::{linalg::matmul::matmul, Accum, Col, Mat, Par};
    let n = 10;
    let j = Mat::<f64>::from_fn(n, n, |i, k| 1.0 / (1.0 + i as f64 + 2.0 * k as f64));
    let v = Col::<f64>::from_fn(n, |i| (i as f64).sin());
    let v_plain: Vec<f64> = v.iter().copied().collect();
    let mut d_plain = vec![0.0; n];
    let mut d = Col::<f64>::zeros(n);
    c.bench_function("kernel/jt_n-plain-loops", |b| {
        b.iter(|| {
            let v = black_box(&v_plain);
            for (k, dk) in d_plain.iter_mut().enumerate() {
                *dk = j.col_as_slice(k).iter().zip(v).map(|(a, b)| a * b).sum();
            }
            black_box(&d_plain);
        })
    });
    c.bench_function("kernel/jt_n-faer-matmul", |b| {
        b.iter(|| {
            matmul(
                d.as_mat_mut(),
                Accum::Replace,
                j.transpose(),
                black_box(&v).as_mat(),
                1.0,
                Par::Seq,
            );
            black_box(&d);
        })
    });
}

criterion_group!(benches, controller, kernels);
criterion_main!(benches);
