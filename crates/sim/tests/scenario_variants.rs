//! Scenario features beyond the default: a URDF robot instead of the built-in Panda, and the
//! Runge-Kutta integrator.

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
/// reports no Panda limit check (`franka_limits_ok` is null for a URDF robot).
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
    assert_eq!(loaded.summary.franka_limits_ok, None);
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
