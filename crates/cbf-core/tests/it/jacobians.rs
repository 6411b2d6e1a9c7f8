//! Every task's `dh/dx` and `dh/dt` against central finite differences (test-kit), step 1e-6,
//! tolerance 1e-6 (relative to 1 + |value|).

use cbf_core::{
    AffineOutput, BallSet, BoxSet, CbfTask, ClassK, FnTarget, JointLimits, StateSelection, Task,
    TaskRowsMut, Tracking, VelocityResolved,
};
use test_kit::{central_jacobian, SplitMix64};

const STEP: f64 = 1e-6;
const TOL: f64 = 1e-6;

/// Evaluates `task` at `(x, t)` and returns `(h, dh_dx, dh_dt)`.
fn eval(
    task: &mut dyn Task<VelocityResolved>,
    sys: &VelocityResolved,
    x: &[f64],
    t: f64,
) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let m = task.n_rows();
    let (mut h, mut dh_dx, mut dh_dt) = (vec![0.0; m], vec![0.0; m * x.len()], vec![0.0; m]);
    task.evaluate(
        sys,
        x,
        t,
        TaskRowsMut {
            h: &mut h,
            dh_dx: &mut dh_dx,
            dh_dt: &mut dh_dt,
        },
    )
    .unwrap();
    (h, dh_dx, dh_dt)
}

fn check_task(
    name: &str,
    mut task: Box<dyn Task<VelocityResolved>>,
    n: usize,
    rng: &mut SplitMix64,
) {
    let sys = VelocityResolved::new(n);
    task.setup(&sys).unwrap();
    let m = task.n_rows();
    for _ in 0..20 {
        let x: Vec<f64> = (0..n).map(|_| rng.uniform(-1.0, 1.0)).collect();
        let t = rng.uniform(0.0, 5.0);
        let (_, dh_dx, dh_dt) = eval(task.as_mut(), &sys, &x, t);
        let fd = central_jacobian(
            |xs, out| out.copy_from_slice(&eval(task.as_mut(), &sys, xs, t).0),
            &x,
            m,
            STEP,
        );
        for (i, (a, b)) in dh_dx.iter().zip(&fd).enumerate() {
            assert!(
                (a - b).abs() <= TOL * (1.0 + b.abs()),
                "{name}: dh/dx[{i}] = {a}, finite difference {b}"
            );
        }
        let fd_t = central_jacobian(
            |ts, out| out.copy_from_slice(&eval(task.as_mut(), &sys, &x, ts[0]).0),
            &[t],
            m,
            STEP,
        );
        for (a, b) in dh_dt.iter().zip(&fd_t) {
            assert!(
                (a - b).abs() <= TOL * (1.0 + b.abs()),
                "{name}: dh/dt = {a}, finite difference {b}"
            );
        }
    }
}

#[test]
fn built_in_tasks_match_finite_differences() {
    let mut rng = SplitMix64::new(3);
    let gamma = ClassK::linear(1.0).unwrap();
    let c: Vec<f64> = (0..12).map(|_| rng.uniform(-1.0, 1.0)).collect();
    // A moving target on a circle, with its exact derivative.
    let circle = FnTarget::new(3, |t, p, v| {
        p.copy_from_slice(&[t.cos(), t.sin(), 0.5 * t]);
        v.copy_from_slice(&[-t.sin(), t.cos(), 0.5]);
    });
    let tasks: Vec<(&str, Box<dyn Task<VelocityResolved>>)> = vec![
        (
            "tracking (affine output, moving target)",
            Box::new(CbfTask::soft(
                AffineOutput::new(c.clone(), [0.1, -0.2, 0.3]).unwrap(),
                Tracking::new(2.5, circle).unwrap(),
                gamma.clone(),
            )),
        ),
        (
            "box",
            Box::new(CbfTask::safety(
                AffineOutput::new(c.clone(), [0.0; 3]).unwrap(),
                BoxSet::new([-1.0, -2.0, -0.5], [1.0, 0.5, 3.0], 1.7).unwrap(),
                gamma.clone(),
            )),
        ),
        (
            "ball",
            Box::new(CbfTask::safety(
                StateSelection::new([3, 1]),
                BallSet::new([0.2, -0.1], 0.9, 3.0).unwrap(),
                gamma.clone(),
            )),
        ),
        (
            "joint limits",
            Box::new(
                JointLimits::new([-1.5, -2.0, -1.2, -3.0], [1.5, 1.0, 2.0, 0.5], 2.0, gamma)
                    .unwrap(),
            ),
        ),
    ];
    for (name, task) in tasks {
        check_task(name, task, 4, &mut rng);
    }
}
