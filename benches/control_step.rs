//! The whole control step of the default scenario (the paper's experiment on the Panda):
//! kinematics (forward pass, tip and camera Jacobians, image Jacobian) + assembly of the QP
//! (paper eq. 12/13) + solve, per backend, in one criterion run so the ratio is like for like;
//! and the strict hierarchy of QPs on the same states (`hqp-<backend>`), the baseline.
//! `panda_pose_step/<backend>` is the same for the embedded `panda-pose` scenario (a pose task,
//! a posture, joint and velocity limits, 10 collision and the self-collision barriers).
//!
//! The states are those of a real closed-loop run: all 30,001 steps of the 30 s scenario at 1 kHz
//! (the three phases: visual task alone, both tasks, swapped), visited in order at their own
//! times, so that the solver's warm start sees what it sees in the control loop (consecutive
//! states 1 ms apart; the wrap from t = 30 s back to 0 happens once per 30,001 iterations).

use criterion::measurement::WallTime;
use criterion::{criterion_group, criterion_main, BenchmarkGroup, Criterion};
use sim::build::build;
use sim::scenario::{default_scenario, embedded, ControllerSpec, Scenario};
use sim::simulate::{run_scenario, NoObserver, RunOptions};
use std::hint::black_box;

fn control_step(c: &mut Criterion) {
    let scenario = default_scenario()
        .load()
        .expect("the embedded scenario loads");
    // One contiguous buffer (7 joint angles per step): the bench streams it, as a loop reads the
    // robot's state, without a separate heap block per state.
    let (states, dof) = run_states(&scenario);
    let n_states = states.len() / dof;

    let mut group = c.benchmark_group("control_step");
    bench_backends(&mut group, &scenario, &states, dof);
    // The strict hierarchy of QPs (the baseline) on the same states: one QP per level, its
    // levels switched at the events (a level change re-sizes its QPs, at the events only).
    for backend in qp_backends::available_backends() {
        let options = RunOptions {
            backend: Some((*backend).to_owned()),
            controller: Some(ControllerSpec::Hqp),
            ..RunOptions::default()
        };
        let mut built = build(&scenario, &options).expect("it builds");
        let mut k = 0;
        group.bench_function(format!("hqp-{backend}"), |b| {
            b.iter(|| {
                k = if k + 1 == n_states { 0 } else { k + 1 };
                let (t, q) = (k as f64 * scenario.dt, &states[k * dof..(k + 1) * dof]);
                if let Some(hierarchy) = &mut built.hierarchy {
                    hierarchy.advance(t);
                }
                black_box(built.step(q, t).expect("a valid state"))
            })
        });
    }
    group.finish();
}

/// The control step of the embedded `panda-pose` scenario on every backend, over the states of
/// its own closed-loop run visited in order.
fn panda_pose_step(c: &mut Criterion) {
    let scenario = embedded("panda-pose")
        .expect("panda-pose is embedded")
        .load()
        .expect("it loads");
    let (states, dof) = run_states(&scenario);
    let mut group = c.benchmark_group("panda_pose_step");
    bench_backends(&mut group, &scenario, &states, dof);
    group.finish();
}

/// One bench per backend in `group`: the scenario's controller stepped through `states` (`dof`
/// joint angles per step) in order, at their own times.
fn bench_backends(
    group: &mut BenchmarkGroup<'_, WallTime>,
    scenario: &Scenario,
    states: &[f64],
    dof: usize,
) {
    let n_states = states.len() / dof;
    for backend in qp_backends::available_backends() {
        let options = RunOptions {
            backend: Some((*backend).to_owned()),
            ..RunOptions::default()
        };
        let mut controller = build(scenario, &options).expect("it builds").controller;
        let mut k = 0;
        group.bench_function(*backend, |b| {
            b.iter(|| {
                // (A compare, not `%`: a 64-bit division would take tens of cycles per step.)
                k = if k + 1 == n_states { 0 } else { k + 1 };
                let (t, q) = (k as f64 * scenario.dt, &states[k * dof..(k + 1) * dof]);
                black_box(controller.step(q, t).expect("a valid state"))
            })
        });
    }
}

/// The joint angles of every step of `scenario`'s closed-loop run, in one buffer, and the
/// number of joints.
fn run_states(scenario: &Scenario) -> (Vec<f64>, usize) {
    let run = run_scenario(scenario, &RunOptions::default(), &mut NoObserver).expect("it runs");
    let dof = run.trace.q(0).len();
    let states = (0..run.trace.len())
        .flat_map(|k| run.trace.q(k).iter().copied())
        .collect();
    (states, dof)
}

criterion_group!(benches, control_step, panda_pose_step);
criterion_main!(benches);
