//! The default scenario (the paper's Section IV experiment) and its properties (issue 6), run
//! through the library: joint limits kept, the visual task completed before the insertion of the
//! position task, the priority effect before and after the swap, the Panda's limits with
//! `rotate` and not with `jump`, agreement of the two backends, determinism, and recovery from a
//! start outside a joint limit.

use priority::TransitionMethod;
use sim::scenario::{default_scenario, Scenario};
use sim::simulate::{run_scenario, NoObserver, RunOptions, RunOutput};
use sim::trace::Trace;
use std::path::PathBuf;

fn run(switch: Option<TransitionMethod>, backend: Option<&str>) -> RunOutput {
    let scenario = default_scenario()
        .load()
        .expect("the default scenario parses");
    let options = RunOptions {
        switch,
        backend: backend.map(str::to_owned),
        ..RunOptions::default()
    };
    run_scenario(&scenario, &options, &mut NoObserver).expect("the default scenario runs")
}

fn column(trace: &Trace, name: &str) -> usize {
    trace
        .task_names()
        .iter()
        .position(|n| n == name)
        .unwrap_or_else(|| panic!("task {name}"))
}

/// `h` of task `m` at time `t` (the step nearest `t`).
fn h_at(trace: &Trace, m: usize, t: f64) -> f64 {
    let k = (0..trace.len())
        .min_by(|&a, &b| (trace.t(a) - t).abs().total_cmp(&(trace.t(b) - t).abs()))
        .expect("steps");
    trace.h(k)[m]
}

#[test]
fn default_scenario_has_the_papers_properties() {
    let out = run(None, None);
    let trace = &out.trace;
    let s = &out.summary;
    assert_eq!(s.steps, 30_001);
    assert_eq!(s.non_optimal_steps, 0, "every QP solved");
    let (limits, visual, position) = (
        column(trace, "limits"),
        column(trace, "visual"),
        column(trace, "position"),
    );

    // Joint limits: h > 0 over the whole run.
    assert!(
        s.tasks["limits"].h_min > 0.0,
        "h_limits min {}",
        s.tasks["limits"].h_min
    );
    assert!((0..trace.len()).all(|k| trace.h(k)[limits] > 0.0));

    // The visual task reaches near zero before t = 10 s: from h = -0.59 at t = 0 to above -1e-3
    // (|s - s_d| < 0.032, under 2 degrees off the image centre).
    assert!(h_at(trace, visual, 0.0) < -0.5);
    let h_v_before_10 = h_at(trace, visual, 9.99);
    assert!(h_v_before_10 > -1e-3, "h_visual at 10 s = {h_v_before_10}");

    // While T_v is above T_p (10..20 s) T_p cannot be completed: it stays over 5 cm short of its
    // target (h < -2.5e-3 m^2) while T_v stays met, and |h_p| > 10 |h_v| (the priority ratio).
    let (h_p_19, h_v_19) = (h_at(trace, position, 19.9), h_at(trace, visual, 19.9));
    assert!(
        h_p_19 < -2.5e-3,
        "h_position at 19.9 s = {h_p_19}: T_p should not be completed under T_v"
    );
    assert!(
        h_v_19 > -1e-3,
        "T_v stays met while on top: h_visual at 19.9 s = {h_v_19}"
    );
    assert!(
        h_p_19 < 10.0 * h_v_19,
        "|h_p| = {} vs |h_v| = {}",
        -h_p_19,
        -h_v_19
    );

    // After the swap T_p's error falls and T_v's rises.
    let (h_p_30, h_v_30) = (h_at(trace, position, 30.0), h_at(trace, visual, 30.0));
    assert!(
        h_p_30 > h_p_19 + 0.5 * h_p_19.abs(),
        "T_p's error falls after the swap: {h_p_19} -> {h_p_30}"
    );
    assert!(
        h_v_30 < h_at(trace, visual, 19.9) - 1e-3,
        "T_v's error rises after the swap (h_v at 30 s = {h_v_30})"
    );

    // A real Panda accepts the commands of the rotate transition.
    assert_eq!(
        s.franka_limits_ok,
        Some(true),
        "first violation: {:?}",
        s.first_limit_violation
    );
}

#[test]
fn jump_breaks_the_pandas_limits() {
    let out = run(Some(TransitionMethod::Jump), None);
    assert_eq!(out.summary.franka_limits_ok, Some(false));
    // The built-in Panda without `[robot.limits]`: the general check is the data sheet's.
    assert!(!out.summary.limits_ok);
    assert_eq!(out.summary.limits, sim::franka::limits());
    let v = out
        .summary
        .first_limit_violation
        .expect("a violation is reported");
    assert!(
        (20.0..20.1).contains(&v.t),
        "the violation is at the swap, got t = {}",
        v.t
    );
}

/// The two backends give the same closed-loop trajectory: configurations within 1e-5 rad and
/// commands within 1e-4 rad/s at every step (interior-point tolerance 1e-8, integrated over 30 s).
#[test]
fn backends_agree_on_the_trace() {
    if !qp_backends::available_backends().contains(&"clarabel") {
        return;
    }
    let a = run(None, Some("active-set"));
    let b = run(None, Some("clarabel"));
    let (ta, tb) = (&a.trace, &b.trace);
    assert_eq!(ta.len(), tb.len());
    let mut worst_q = 0.0_f64;
    let mut worst_u = 0.0_f64;
    for k in 0..ta.len() {
        for j in 0..ta.n_joints() {
            worst_q = worst_q.max((ta.q(k)[j] - tb.q(k)[j]).abs());
            worst_u = worst_u.max((ta.u(k)[j] - tb.u(k)[j]).abs());
        }
    }
    assert!(
        worst_q < 1e-5 && worst_u < 1e-4,
        "max |dq| = {worst_q}, max |du| = {worst_u}"
    );
}

#[test]
fn runs_are_deterministic_to_the_byte() {
    let csv = |out: &RunOutput| {
        let mut bytes = Vec::new();
        out.trace.write_csv(&mut bytes).expect("in-memory CSV");
        bytes
    };
    let (a, b) = (run(None, None), run(None, None));
    assert!(
        csv(&a) == csv(&b),
        "two runs of the same scenario give the same trace.csv"
    );
}

/// Joint 7 starts 20 mrad above its upper limit (2.8973 rad): the joint-limit barrier is negative
/// and its row, `dh/dt >= -alpha h`, drives it back to the limit at least as fast as
/// `h(t) = h(0) e^(-alpha t)` (alpha = 5 /s), with bounded velocity and no failed QP. The
/// minimum-norm command stops at the boundary (h -> 0 from below, as a CBF does).
#[test]
fn a_start_outside_a_joint_limit_recovers() {
    let text = default_scenario()
        .toml
        .replacen("0.7853981633974483]", "2.9173]", 1);
    assert_ne!(text, default_scenario().toml);
    let scenario =
        Scenario::from_toml(&text, "outside-limit", PathBuf::from("."), "outside").expect("valid");
    let out = run_scenario(&scenario, &RunOptions::default(), &mut NoObserver).expect("runs");
    let trace = &out.trace;
    let limits = column(trace, "limits");
    let h0 = trace.h(0)[limits];
    assert!(h0 < -0.1, "starts outside: h = {h0}");
    assert_eq!(out.summary.non_optimal_steps, 0);
    let alpha = 5.0;
    for k in 0..trace.len() {
        let bound = h0 * (-alpha * trace.t(k)).exp();
        // Euler at 1 ms follows the exponential to within 1e-9 of h(0) per step.
        assert!(
            trace.h(k)[limits] >= bound - 1e-9,
            "t = {}: h = {} below {bound}",
            trace.t(k),
            trace.h(k)[limits]
        );
    }
    assert!(h_at(trace, limits, 5.0) > -1e-9, "back at the limit by 5 s");
    let velocity = robot_kin::panda::VELOCITY_LIMITS;
    for (j, (&v, &limit)) in out.summary.max_abs_qdot.iter().zip(&velocity).enumerate() {
        assert!(v <= limit, "joint {j}: |u| = {v} > {limit}");
    }
}

/// The strict hierarchy (`controller = "hqp"`) on the paper's scenario: every QP solved, the
/// higher task met at every stage, the lower one as near as what the higher leaves free, and
/// the command jumps at the events (the hierarchy switches at once), which the slack
/// controller's does not.
#[test]
fn the_strict_hierarchy_runs_the_paper_scenario() {
    use sim::scenario::ControllerSpec;
    let scenario = default_scenario().load().expect("parses");
    let options = RunOptions {
        controller: Some(ControllerSpec::Hqp),
        ..RunOptions::default()
    };
    let out = run_scenario(&scenario, &options, &mut NoObserver).expect("runs");
    let s = &out.summary;
    assert_eq!(s.controller, "hqp");
    assert_eq!(s.non_optimal_steps, 0);
    let (v, p) = (column(&out.trace, "visual"), column(&out.trace, "position"));
    assert!(h_at(&out.trace, v, 9.9).abs() < 2e-4);
    assert!(h_at(&out.trace, v, 19.9).abs() < 1e-4, "visual on top");
    assert!(
        h_at(&out.trace, p, 19.9).abs() < 1e-2,
        "position below, in what is left"
    );
    assert!(h_at(&out.trace, p, 29.9).abs() < 2e-3, "position on top");
    assert!(h_at(&out.trace, v, 29.9) < -1e-3, "visual below gives way");
    // The largest change of the command in one step, at the insertion at 10 s and the swap at
    // 20 s: the hierarchy jumps, the slack controller (rotate) moves by a small fraction.
    let jump = |trace: &Trace, t0: f64| {
        let k0 = (t0 / scenario.dt).round() as usize;
        (k0 - 2..k0 + 5)
            .map(|k| {
                (0..trace.n_joints())
                    .map(|j| (trace.u(k + 1)[j] - trace.u(k)[j]).abs())
                    .fold(0.0, f64::max)
            })
            .fold(0.0, f64::max)
    };
    let slack = run(None, None);
    for t0 in [10.0, 20.0] {
        let (hqp, smooth) = (jump(&out.trace, t0), jump(&slack.trace, t0));
        assert!(
            hqp > 0.05 && smooth < 0.1 * hqp,
            "at {t0} s: {hqp} vs {smooth}"
        );
    }
    assert_eq!(slack.summary.controller, "slack");
}
