//! Scenario features beyond the default: a URDF robot instead of the built-in Panda, and the
//! Runge-Kutta integrator.

use sim::limits::Quantity;
use sim::scenario::{embedded, Scenario};
use sim::simulate::{run_scenario, NoObserver, RunOptions, RunOutput};
use std::path::{Path, PathBuf};

fn conflict_text() -> &'static str {
    embedded("conflict")
        .expect("embedded conflict scenario")
        .toml
}

fn run_text(text: &str, name: &str) -> RunOutput {
    let scenario =
        Scenario::from_toml(text, name, PathBuf::from("."), name).expect("valid scenario");
    run_scenario(&scenario, &RunOptions::default(), &mut NoObserver).expect("runs")
}

fn max_q_difference(a: &RunOutput, b: &RunOutput) -> f64 {
    assert_eq!(a.trace.len(), b.trace.len());
    (0..a.trace.len())
        .flat_map(|k| {
            a.trace
                .q(k)
                .iter()
                .zip(b.trace.q(k))
                .map(|(x, y)| (x - y).abs())
                .collect::<Vec<_>>()
        })
        .fold(0.0, f64::max)
}

/// The Panda loaded from robot-kin's URDF fixture (written from the data sheet) runs the same
/// closed loop as the built-in one: configurations agree to 1e-9 rad over 10 s. Its summary
/// reports no Panda limit check (`franka_limits_ok` is null for a URDF robot) but checks the
/// URDF's velocity limits (`limits_ok`), and no acceleration or jerk (a URDF has none).
#[test]
fn urdf_panda_runs_like_the_builtin_one() {
    let urdf = Path::new(env!("CARGO_MANIFEST_DIR")).join("../robot-kin/tests/fixtures/panda.urdf");
    let from_urdf = conflict_text().replacen(
        "builtin = \"panda\"",
        &format!(
            "urdf = {:?}\nbase = \"panda_link0\"\ntip = \"panda_link8\"",
            urdf.display().to_string()
        ),
        1,
    );
    let (builtin, loaded) = (
        run_text(conflict_text(), "builtin"),
        run_text(&from_urdf, "urdf"),
    );
    let worst = max_q_difference(&builtin, &loaded);
    assert!(worst < 1e-9, "max |q_builtin - q_urdf| = {worst}");
    assert_eq!(builtin.summary.franka_limits_ok, Some(true));
    assert!(builtin.summary.limits_ok);
    assert_eq!(builtin.summary.limits, sim::franka::limits());
    assert_eq!(loaded.summary.franka_limits_ok, None);
    assert!(loaded.summary.limits_ok);
    let limits = &loaded.summary.limits;
    assert_eq!(limits.velocity, robot_kin::panda::VELOCITY_LIMITS);
    assert_eq!((&limits.acceleration, &limits.jerk), (&None, &None));
}

/// Any robot: robot-kin's `exotic.urdf` fixture (revolute, prismatic and continuous joints) with
/// a posture task 0.25 m away on the prismatic joint and 3 rad on the continuous one. The URDF's
/// velocity limits (2, 2, 0.5 m/s, none, 3) are checked: the first command already asks
/// `alpha |e| / 2 = 1.25 m/s` of the prismatic joint (minimum-norm `u` for `h = -|e|^2` with the
/// row `dh/dt >= -alpha h`, alpha = 10 /s), and the continuous joint, faster still, has no limit.
/// In `summary.json` the missing limit is `null`.
#[test]
fn any_urdf_robot_is_checked_against_its_velocity_limits() {
    let urdf =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../robot-kin/tests/fixtures/exotic.urdf");
    let text = format!(
        r#"dt = 0.001
duration = 0.05
l = 1000.0
kappa = 10.0
[robot]
urdf = {:?}
base = "world"
tip = "tool"
q0 = [0.0, 0.0, 0.0, 0.0, 0.0]
[[tasks]]
name = "posture"
kind = "joint_posture"
gain = 1.0
alpha = 10.0
target = [0.1, 0.1, 0.25, 3.0, 0.1]
[[events]]
t = 0.0
kind = "insert"
task = "posture"
tau = 0.0
"#,
        urdf.display().to_string()
    );
    let out = run_text(&text, "exotic");
    let s = &out.summary;
    assert_eq!(s.franka_limits_ok, None);
    assert_eq!(s.limits.velocity, [2.0, 2.0, 0.5, f64::INFINITY, 3.0]);
    assert_eq!((&s.limits.acceleration, &s.limits.jerk), (&None, &None));
    assert!(!s.limits_ok);
    let v = s
        .first_limit_violation
        .expect("the prismatic joint is too fast");
    assert_eq!((v.t, v.joint, v.quantity), (0.0, 2, Quantity::Velocity));
    assert!((v.value - 1.25).abs() < 0.05, "u_2(0) = {}", v.value);
    assert!(
        s.max_abs_qdot[3] > s.max_abs_qdot[2],
        "the continuous joint is faster, unlimited"
    );
    let json = serde_json::to_value(s).expect("json");
    assert_eq!(json["limits"]["velocity"][3], serde_json::Value::Null);
    assert_eq!(json["limits"]["velocity"][2], 0.5);
}

/// RK4 (the QP re-solved at the stages) and Euler integrate the same closed loop: both end near
/// the same equilibrium and differ by at most 1e-3 rad (the Euler error is O(dt) = 1e-3 s times
/// velocities below 1 rad/s), with every QP solved.
#[test]
fn rk4_and_euler_agree() {
    let rk4 = conflict_text().replacen("dt = 0.001", "dt = 0.001\nintegrator = \"rk4\"", 1);
    let (euler, rk4) = (run_text(conflict_text(), "euler"), run_text(&rk4, "rk4"));
    assert_eq!(rk4.summary.non_optimal_steps, 0);
    let worst = max_q_difference(&euler, &rk4);
    assert!(worst < 1e-3, "max |q_euler - q_rk4| = {worst}");
    assert!(worst > 0.0, "the integrators differ at all");
}

/// `panda-fov`: the field-of-view barrier holds at every step (`h_view >= 0`: the point stays
/// within 0.7 rad of the optical axis), the run stays within the Panda's limits, and the flange
/// still ends within 5 cm of its target. The same scenario without the barrier turns the camera
/// farther away after the swap: the image point `s` then lies more than `tan(0.7)` from the
/// centre (`h_visual = -|s|^2 < -tan(0.7)^2`), so the barrier is what keeps the point in view.
#[test]
fn panda_fov_keeps_the_point_in_view() {
    let text = embedded("panda-fov").expect("embedded panda-fov").toml;
    let with = run_text(text, "panda-fov");
    let names = with.trace.task_names().to_vec();
    let col = |name: &str| names.iter().position(|n| n == name).expect(name);
    let (view, visual, position) = (col("view"), col("visual"), col("position"));
    let h = |out: &RunOutput, k: usize, c: usize| out.trace.h(k)[c];
    let min_view = (0..with.trace.len())
        .map(|k| h(&with, k, view))
        .fold(f64::INFINITY, f64::min);
    assert!(min_view >= 0.0, "h_view dips to {min_view}");
    assert_eq!(with.summary.franka_limits_ok, Some(true));
    let last = with.trace.len() - 1;
    assert!(
        h(&with, last, position) > -0.05 * 0.05,
        "{}",
        h(&with, last, position)
    );

    let start = text
        .find("[[tasks]]\nname = \"view\"")
        .expect("the view task");
    let end = text
        .find("[[tasks]]\nname = \"visual\"")
        .expect("the visual task");
    let without = run_text(&format!("{}{}", &text[..start], &text[end..]), "no-fov");
    let visual_without = without
        .trace
        .task_names()
        .iter()
        .position(|n| n == "visual");
    let visual_without = visual_without.expect("visual");
    let worst = (0..without.trace.len())
        .filter(|&k| without.trace.t(k) >= 20.0)
        .map(|k| h(&without, k, visual_without))
        .fold(f64::INFINITY, f64::min);
    let edge = -(0.7_f64.tan().powi(2));
    assert!(
        worst < edge,
        "without the barrier h_visual >= {worst} > {edge}"
    );
    let worst_with = (0..with.trace.len())
        .filter(|&k| with.trace.t(k) >= 20.0)
        .map(|k| h(&with, k, visual))
        .fold(f64::INFINITY, f64::min);
    assert!(worst_with >= edge - 1e-6, "{worst_with} vs {edge}");
}

/// `panda-pose`: every collision, self-collision and velocity-limit barrier holds at every step
/// (`h >= 0`: the spheres of links 5 to 8 keep the 2 cm margin from the ball), every QP is
/// solved, the run stays within the Panda's limits, and the pose task converges
/// (`h_pose > -1e-3` at the end, from -3.2).
#[test]
fn panda_pose_reaches_its_pose_past_the_ball() {
    let out = run_text(
        embedded("panda-pose").expect("embedded panda-pose").toml,
        "panda-pose",
    );
    let names = out.trace.task_names().to_vec();
    let col = |name: &str| names.iter().position(|n| n == name).expect(name);
    for name in ["limits", "velocity", "ball", "self"] {
        let c = col(name);
        let min = (0..out.trace.len())
            .map(|k| out.trace.h(k)[c])
            .fold(f64::INFINITY, f64::min);
        assert!(min >= 0.0, "h_{name} dips to {min}");
    }
    assert_eq!(out.summary.non_optimal_steps, 0);
    assert_eq!(out.summary.franka_limits_ok, Some(true));
    let pose = col("pose");
    assert!(out.trace.h(0)[pose] < -3.0);
    let end = out.trace.h(out.trace.len() - 1)[pose];
    assert!(end > -1e-3, "h_pose ends at {end}");
}
