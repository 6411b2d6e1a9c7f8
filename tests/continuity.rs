//! The design card's property, on the whole chain (scenario -> Panda kinematics -> CBF rows ->
//! K(t), rho(t) -> QP -> integration): the commanded joint velocity u(t) stays continuous while
//! priorities change, tasks are inserted and events overlap, *when* K(t) moves by rotation
//! (Prop. 6 and 7; docs/method.md#time-varying-priorities), and it does not when K jumps.
//!
//! Each case perturbs the paper's experiment (docs/method.md#the-experiment): a random start near the ready
//! pose, the position task inserted at a random time, the swap at a random later time (often
//! while the insertion is still ramping), random transition times and profiles. The runs are
//! short (a few seconds at 1 kHz) so that the property test stays quick.

#![allow(clippy::print_stdout)] // the ignored test prints the measured peaks for docs/benchmarks.md

use priority::{Profile, TransitionMethod};
use proptest::prelude::*;
use sim::scenario::{default_scenario, Event, EventAction, Scenario};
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
    profile: Profile,
}

fn case() -> impl Strategy<Value = Case> {
    (
        prop::array::uniform7(-0.15..0.15_f64),
        0.2..1.0_f64,
        0.3..1.0_f64,
        0.1..1.5_f64,
        0.3..1.0_f64,
        prop_oneof![
            Just(Profile::Linear),
            Just(Profile::Smoothstep),
            Just(Profile::Quintic)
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
fn scenario(case: &Case, switch: TransitionMethod, dt: f64) -> Scenario {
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

// Continuity is judged without a hand-made bound: the same case is run at dt and at dt / 4. If u is
// Lipschitz in t, the largest change of u between two steps shrinks with the period: by 4 once
// dt / 4 resolves u's fastest transient, and by more than 2 for transients of a few milliseconds
// (the start of a linear insertion ramp makes u' jump, see the regression case below). If u jumps,
// the change across the jump stays the size of the jump (ratio ~ 1).
/// At least this ratio of the peak step changes at dt and dt / 4 counts as Lipschitz.
const LIPSCHITZ_RATIO: f64 = 2.0;

/// The peak step changes of `case` under `rotate` at dt and at dt / 4, after checking that both
/// runs solve every QP and keep the joint limits.
fn rotate_peaks(case: &Case) -> Result<(f64, f64), TestCaseError> {
    let dt = 1e-3;
    let coarse = run(&scenario(case, TransitionMethod::Rotate, dt));
    let fine = run(&scenario(case, TransitionMethod::Rotate, dt / 4.0));
    for out in [&coarse, &fine] {
        prop_assert_eq!(out.summary.non_optimal_steps, 0);
        let limits_h = out.summary.tasks["limits"].h_min;
        prop_assert!(
            limits_h > 0.0,
            "joint limits violated: h_min = {}",
            limits_h
        );
    }
    let end = f64::INFINITY;
    let peaks = (
        peak_step_change(&coarse, dt, 0.0, end),
        peak_step_change(&fine, dt / 4.0, 0.0, end),
    );
    prop_assert!(peaks.0.is_finite() && peaks.1.is_finite());
    Ok(peaks)
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 10,
        failure_persistence: None,
        rng_seed: proptest::test_runner::RngSeed::Fixed(0x5eed_0010),
        ..ProptestConfig::default()
    })]

    #[test]
    fn rotate_keeps_the_command_continuous_and_jump_does_not(case in case()) {
        let dt = 1e-3;
        let (c, f) = rotate_peaks(&case)?;
        prop_assert!(c / f > LIPSCHITZ_RATIO, "rotate: peak |du| per step {} at dt, {} at dt/4: not Lipschitz", c, f);

        // The jump at the swap, once the inserted task is fully in (both tasks active, conflicting).
        let t_swap = case.t_insert + case.gap;
        if case.gap > case.tau_insert {
            let (from, to) = (t_swap - 0.002, t_swap + 0.002);
            let coarse = run(&scenario(&case, TransitionMethod::Jump, dt));
            let fine = run(&scenario(&case, TransitionMethod::Jump, dt / 2.0));
            let (jc, jf) = (peak_step_change(&coarse, dt, from, to), peak_step_change(&fine, dt / 2.0, from, to));
            prop_assert!(jc / jf < 1.3, "jump: |du| across the swap {} at dt, {} at dt/2: no jump seen", jc, jf);
        }
    }
}

/// A case proptest found (with an unseeded runner) when the refinement was dt / 2: the visual task's
/// linear insertion ramp at t = 0 makes u' jump at the start (u itself starts at 0 and moves on
/// the same curve at every period), and the steepest 0.5 ms of that transient read 1.53 times
/// less than the steepest 1 ms, short of a halving. At dt / 4 the ratio clears the bound.
#[test]
fn a_kink_at_the_start_of_a_linear_ramp_is_not_a_jump() {
    let case = Case {
        dq0: [
            -0.10131744229231461,
            0.0,
            0.0,
            -0.11484951172466405,
            -0.1220962905778568,
            0.0,
            0.0,
        ],
        t_insert: 0.2,
        tau_insert: 0.3,
        gap: 0.1,
        tau_swap: 0.3,
        profile: Profile::Linear,
    };
    let (c, f) = rotate_peaks(&case).expect("every QP solved, limits kept");
    assert!(
        c / f > LIPSCHITZ_RATIO,
        "peak |du| per step {c} at dt, {f} at dt/4"
    );
}

/// The three behaviours of docs/method.md#time-varying-priorities on the paper's run itself, printed for
/// docs/benchmarks.md:
/// `cargo test --release --test continuity -- --ignored --nocapture`.
#[test]
#[ignore = "prints the measured peaks of the default scenario"]
fn print_peaks_of_the_default_scenario() {
    for switch in [
        TransitionMethod::Jump,
        TransitionMethod::Linear,
        TransitionMethod::Rotate,
    ] {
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
