//! The design card's property, on the whole chain (scenario -> Panda kinematics -> CBF rows ->
//! K(t), rho(t) -> QP -> integration): the commanded joint velocity u(t) stays continuous while
//! priorities change, tasks are inserted and events overlap, *when* K(t) moves by rotation
//! (Prop. 6 and 7; MATH.md section 5), and it does not when K jumps.
//!
//! Each case perturbs the paper's experiment (MATH.md section 8): a random start near the ready
//! pose, the position task inserted at a random time, the swap at a random later time (often
//! while the insertion is still ramping), random transition times and profiles. The runs are
//! short (a few seconds at 1 kHz) so that the property test stays quick.

#![allow(clippy::print_stdout)] // the ignored test prints the measured peaks for the README

use proptest::prelude::*;
use sim::scenario::{default_scenario, Event, EventAction, ProfileSpec, Scenario, SwitchSpec};
use sim::simulate::{run_scenario, NoObserver, RunOptions, RunOutput};

/// The largest |u_i(t_{k+1}) - u_i(t_k)| over the steps with `t_k` in `[from, to]` and all
/// joints, rad/s.
fn peak_step_change(run: &RunOutput, dt: f64, from: f64, to: f64) -> f64 {
    let trace = &run.trace;
    let first = ((from / dt).floor().max(0.0) as usize).max(1);
    let last = ((to / dt).ceil() as usize).min(trace.len() - 1);
    (first..=last)
        .flat_map(|k| {
            trace
                .u(k)
                .iter()
                .zip(trace.u(k - 1))
                .map(|(a, b)| (a - b).abs())
        })
        .fold(0.0, f64::max)
}

#[derive(Debug, Clone)]
struct Case {
    dq0: [f64; 7],
    t_insert: f64,
    tau_insert: f64,
    gap: f64,
    tau_swap: f64,
    profile: ProfileSpec,
}

fn case() -> impl Strategy<Value = Case> {
    (
        prop::array::uniform7(-0.15..0.15_f64),
        0.2..1.0_f64,
        0.3..1.0_f64,
        0.1..1.5_f64,
        0.3..1.0_f64,
        prop_oneof![
            Just(ProfileSpec::Linear),
            Just(ProfileSpec::Smoothstep),
            Just(ProfileSpec::Quintic)
        ],
    )
        .prop_map(|(dq0, t_insert, tau_insert, gap, tau_swap, profile)| Case {
            dq0,
            t_insert,
            tau_insert,
            gap,
            tau_swap,
            profile,
        })
}

/// The default scenario with `case`'s start, event times, taus and profile, `switch`, and period `dt`.
fn scenario(case: &Case, switch: SwitchSpec, dt: f64) -> Scenario {
    let mut s = default_scenario()
        .load()
        .expect("the embedded scenario loads");
    for (q, d) in s.q0.iter_mut().zip(case.dq0) {
        *q += d;
    }
    let t_swap = case.t_insert + case.gap;
    for event in &mut s.events {
        event.profile = case.profile;
        match event.action {
            EventAction::Insert { .. } if event.t > 0.0 => {
                event.t = case.t_insert;
                event.tau = case.tau_insert;
            }
            EventAction::Swap { .. } => {
                event.t = t_swap;
                event.tau = case.tau_swap;
            }
            _ => event.tau = 0.3,
        }
    }
    s.events.sort_by(|a: &Event, b: &Event| a.t.total_cmp(&b.t));
    s.switch = switch;
    s.dt = dt;
    s.duration = t_swap + case.tau_swap + 0.5;
    s.steps = (s.duration / s.dt).round() as usize + 1;
    s
}

fn run(s: &Scenario) -> RunOutput {
    run_scenario(s, &RunOptions::default(), &mut NoObserver).expect("a valid scenario runs")
}

// Continuity is judged without a hand-made bound: the same case is run at dt and at dt / 2. If u is
// Lipschitz in t, the largest change of u between two steps halves with the period (ratio ~ 2);
// if u jumps, the change across the jump stays the size of the jump (ratio ~ 1).
proptest! {
    #![proptest_config(ProptestConfig { cases: 10, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn rotate_keeps_the_command_continuous_and_jump_does_not(case in case()) {
        let dt = 1e-3;
        let end = f64::INFINITY;
        let coarse = run(&scenario(&case, SwitchSpec::Rotate, dt));
        let fine = run(&scenario(&case, SwitchSpec::Rotate, dt / 2.0));
        for out in [&coarse, &fine] {
            prop_assert_eq!(out.summary.non_optimal_steps, 0);
            let limits_h = out.summary.tasks["limits"].h_min;
            prop_assert!(limits_h > 0.0, "joint limits violated: h_min = {}", limits_h);
        }
        let (c, f) = (peak_step_change(&coarse, dt, 0.0, end), peak_step_change(&fine, dt / 2.0, 0.0, end));
        prop_assert!(c.is_finite() && f.is_finite());
        prop_assert!(c / f > 1.6, "rotate: peak |du| per step {} at dt, {} at dt/2: not Lipschitz", c, f);

        // The jump at the swap, once the inserted task is fully in (both tasks active, conflicting).
        let t_swap = case.t_insert + case.gap;
        if case.gap > case.tau_insert {
            let (from, to) = (t_swap - 0.002, t_swap + 0.002);
            let coarse = run(&scenario(&case, SwitchSpec::Jump, dt));
            let fine = run(&scenario(&case, SwitchSpec::Jump, dt / 2.0));
            let (jc, jf) = (peak_step_change(&coarse, dt, from, to), peak_step_change(&fine, dt / 2.0, from, to));
            prop_assert!(jc / jf < 1.3, "jump: |du| across the swap {} at dt, {} at dt/2: no jump seen", jc, jf);
        }
    }
}

/// The three behaviours of MATH.md section 5 on the paper's run itself, printed for the README:
/// `cargo test --release --test continuity -- --ignored --nocapture`.
#[test]
#[ignore = "prints the measured peaks of the default scenario"]
fn print_peaks_of_the_default_scenario() {
    for switch in [SwitchSpec::Jump, SwitchSpec::Linear, SwitchSpec::Rotate] {
        let mut s = default_scenario().load().expect("loads");
        s.switch = switch;
        let out = run(&s);
        println!(
            "{switch:?}: peak |du/dt| = {:.3} rad/s^2, max |qddot| per joint = {:?}, franka_limits_ok = {:?}",
            peak_step_change(&out, s.dt, 0.0, f64::INFINITY) / s.dt,
            out.summary.max_abs_qddot,
            out.summary.franka_limits_ok
        );
    }
}
