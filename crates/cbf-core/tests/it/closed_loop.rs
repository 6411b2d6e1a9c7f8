//! Forward invariance and convergence in closed loop, against exact solutions of the CBF condition.
//!
//! With a linear `gamma(h) = alpha h`, a binding safety row gives `h' = -alpha h`, so
//! `h(t) = h0 exp(-alpha t)`; the condition `h' >= -alpha h` means `h(t) >= h0 exp(-alpha t)`.

use crate::common;

use cbf_core::{
    BoxSet, CbfTask, ClassK, ControlAffine, ControllerBuilder, StateSelection, Structure,
    VelocityResolved,
};
use common::{disc_safety, track, ConstPriority};
use qp_backends::ActiveSetSolver;
use test_kit::SplitMix64;

/// A double integrator in one axis: `x = (p, v)`, `u = a`: `f = (v, 0)`, `g = (0, 1)'`.
struct DoubleIntegrator;

impl ControlAffine for DoubleIntegrator {
    fn state_dim(&self) -> usize {
        2
    }
    fn input_dim(&self) -> usize {
        1
    }
    fn structure(&self) -> Structure {
        Structure::General
    }
    fn drift(&self, x: &[f64], f: &mut [f64]) {
        f[0] = x[1];
        f[1] = 0.0;
    }
    fn input_matrix(&self, _x: &[f64], g: &mut [f64]) {
        g[0] = 0.0;
        g[1] = 1.0;
    }
}

#[test]
fn keep_set_is_forward_invariant_from_random_starts_inside() {
    // Single integrator in the plane; safety: stay in the unit ball; soft: reach (3, -2), outside.
    let mut rng = SplitMix64::new(11);
    let dt = 1e-3;
    for _ in 0..8 {
        let ball = disc_safety(1.0, rng.uniform(0.5, 5.0));
        let mut ctl = ControllerBuilder::new(VelocityResolved::new(2))
            .task("ball", ball)
            .task(
                "reach",
                track(&[0, 1], &[3.0, -2.0], 1.0, rng.uniform(0.5, 5.0)),
            )
            .build::<ActiveSetSolver, _>(
                ConstPriority::none(1).named(&["reach"]),
                Default::default(),
            )
            .unwrap();
        let r = rng.uniform(0.0, 0.95);
        let phi = rng.uniform(0.0, std::f64::consts::TAU);
        let mut x = [r * phi.cos(), r * phi.sin()];
        let mut h_min = f64::INFINITY;
        for k in 0..2000 {
            assert!(ctl.step(&x, k as f64 * dt).unwrap().is_solved());
            h_min = h_min.min(ctl.report(0).unwrap().h[0]);
            for (xi, ui) in x.iter_mut().zip(ctl.u()) {
                *xi += dt * ui;
            }
        }
        // Explicit Euler on the circle overshoots by O(dt^2 |u|^2): allow 1e-4.
        assert!(h_min >= -1e-4, "h fell to {h_min}");
    }
}

#[test]
fn drive_to_set_converges_at_least_as_fast_as_gamma_says() {
    // Single integrator, a *safety* box [0.5, 1] entered from x = -1 (h < 0 outside).
    let alpha = 2.0;
    let task = CbfTask::safety(
        StateSelection::new([0]),
        BoxSet::new([0.5], [1.0], 1.0).unwrap(),
        ClassK::linear(alpha).unwrap(),
    );
    let mut ctl = ControllerBuilder::new(VelocityResolved::new(1))
        .task("enter", task)
        .build::<ActiveSetSolver, _>(ConstPriority::none(0), Default::default())
        .unwrap();
    let dt = 1e-4;
    let mut x = [-1.0];
    ctl.step(&x, 0.0).unwrap();
    let h0 = ctl.report(0).unwrap().h[0];
    assert!(h0 < 0.0);
    for k in 1..=30_000 {
        x[0] += dt * ctl.u()[0];
        let t = k as f64 * dt;
        assert!(ctl.step(&x, t).unwrap().is_solved());
        let h = ctl.report(0).unwrap().h[0];
        // At least as fast as h0 exp(-alpha t) (Euler error O(dt) relative).
        assert!(
            h >= h0 * (-alpha * t).exp() - 1e-3 * h0.abs(),
            "t = {t}: h = {h} below the class-K bound"
        );
    }
    // The minimum-norm command makes the row bind: h follows h0 exp(-alpha t) itself (1 %).
    let (h, bound) = (ctl.report(0).unwrap().h[0], h0 * (-alpha * 3.0_f64).exp());
    assert!(
        (h - bound).abs() <= 1e-2 * bound.abs(),
        "h(3 s) = {h}, exact {bound}"
    );
}

#[test]
fn double_integrator_keeps_its_velocity_box_and_is_not_an_arm() {
    // Output sigma = v; safety |v| <= 1 (h = (1 - v)(v + 1)); soft: track v = 2 (unreachable).
    let speed = CbfTask::safety(
        StateSelection::new([1]),
        BoxSet::new([-1.0], [1.0], 1.0).unwrap(),
        ClassK::linear(10.0).unwrap(),
    );
    let mut ctl = ControllerBuilder::new(DoubleIntegrator)
        .task("speed", speed)
        .task("fast", track(&[1], &[2.0], 1.0, 5.0))
        .build::<ActiveSetSolver, _>(ConstPriority::none(1).named(&["fast"]), Default::default())
        .unwrap();
    let dt = 1e-3;
    let mut x = [0.0, 0.0];
    for k in 0..5000 {
        assert!(ctl.step(&x, k as f64 * dt).unwrap().is_solved());
        let u = ctl.u()[0];
        x = [x[0] + dt * x[1], x[1] + dt * u];
        assert!(x[1] <= 1.0 + 1e-4, "v = {} left the box at step {k}", x[1]);
    }
    assert!(
        (x[1] - 1.0).abs() < 1e-2,
        "v converged to the boundary: {}",
        x[1]
    );
    // Without the safety task, the same soft task alone reaches v = 2: the drift path (a = dh/dx g)
    // is exercised by the position output too, whose row carries dh/dx f = dh/dp v.
    let reach = track(&[0], &[1.0], 1.0, 1.0);
    let mut ctl = ControllerBuilder::new(DoubleIntegrator)
        .task("p", reach)
        .build::<ActiveSetSolver, _>(ConstPriority::none(1).named(&["p"]), Default::default())
        .unwrap();
    ctl.step(&[0.0, 0.3], 0.0).unwrap();
    // Position output: dh/dx g = 0 (relative degree 2), so the row is 0.u + delta >= b with
    // b = -(dh/dp v + gamma(h)) = -(2 * 1 * 0.3 - 1) = 0.4: the slack takes it all, u = 0.
    assert!(ctl.u()[0].abs() < 1e-9);
    assert!((ctl.slacks()[0] - 0.4).abs() < 1e-8, "{}", ctl.slacks()[0]);
}
