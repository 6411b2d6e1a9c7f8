//! Bad scenario files make `cbf run` exit with status 2 and one line on stderr that names the
//! file, the field and the reason, and leave no output directory behind.

use std::fs;
use std::path::{Path, PathBuf};
use std::process::Command;

const DEFAULT: &str = include_str!("../../scenarios/paper-fig3.toml");

/// A fresh directory for one test.
fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("sim-bad-{name}-{}", std::process::id()));
    let _ = fs::remove_dir_all(&dir);
    fs::create_dir_all(&dir).expect("scratch dir");
    dir
}

/// Writes `text` as `dir/scenario.toml`, runs `cbf run` on it with `--out dir/out`, and checks
/// the failure: exit status 2, one stderr line holding the file, `field` and `reason`, no `out`.
fn assert_rejected(name: &str, text: &str, field: &str, reason: &str) {
    let dir = scratch(name);
    let file = dir.join("scenario.toml");
    fs::write(&file, text).expect("write scenario");
    let out = dir.join("out");
    let result = Command::new(env!("CARGO_BIN_EXE_cbf"))
        .arg("run")
        .arg(&file)
        .arg("--out")
        .arg(&out)
        .arg("--no-plot")
        .output()
        .expect("run cbf");
    let stderr = String::from_utf8_lossy(&result.stderr);
    assert_eq!(result.status.code(), Some(2), "{name}: stderr: {stderr}");
    assert_eq!(
        stderr.trim_end().lines().count(),
        1,
        "{name}: one line expected, got: {stderr}"
    );
    for needle in [file.display().to_string().as_str(), field, reason] {
        assert!(
            stderr.contains(needle),
            "{name}: '{needle}' missing from: {stderr}"
        );
    }
    assert!(!out.exists(), "{name}: output directory left behind");
    assert_eq!(
        fs::read_dir(&dir).expect("dir").count(),
        1,
        "{name}: only the scenario file remains"
    );
    fs::remove_dir_all(&dir).expect("cleanup");
}

fn replaced(from: &str, to: &str) -> String {
    assert!(
        DEFAULT.contains(from),
        "the default scenario holds '{from}'"
    );
    DEFAULT.replacen(from, to, 1)
}

#[test]
fn unknown_key() {
    assert_rejected(
        "unknown-key",
        &replaced("alpha = 5.0", "alpha = 5.0\ngian = 2.0"),
        "tasks[0].gian",
        "unknown field `gian`",
    );
}

#[test]
fn wrong_type() {
    assert_rejected(
        "wrong-type",
        &replaced("dt = 0.001", "dt = \"fast\""),
        "dt",
        "invalid type",
    );
}

#[test]
fn negative_gain() {
    let text = replaced(
        "name = \"visual\"\nkind = \"visual_point\"\ngain = 1.0",
        "name = \"visual\"\nkind = \"visual_point\"\ngain = -1.0",
    );
    assert_rejected(
        "negative-gain",
        &text,
        "tasks[1].gain",
        "must be a finite number > 0, got -1",
    );
}

#[test]
fn removal_before_insertion() {
    let text = replaced(
        "[[events]]\nt = 0.0",
        "[[events]]\nt = 0.0\nkind = \"remove\"\ntask = \"position\"\n\n[[events]]\nt = 0.0",
    );
    assert_rejected(
        "removal",
        &text,
        "events[0].task",
        "'position' is not in the stack at t = 0 s",
    );
}

#[test]
fn duplicate_task_name() {
    assert_rejected(
        "duplicate",
        &replaced("name = \"position\"", "name = \"visual\""),
        "tasks[2].name",
        "'visual' is used by tasks[1]",
    );
}

#[test]
fn urdf_not_found() {
    let text = replaced(
        "builtin = \"panda\"",
        "urdf = \"no-such-robot.urdf\"\nbase = \"panda_link0\"\ntip = \"panda_link8\"",
    );
    assert_rejected("urdf", &text, "robot.urdf", "no-such-robot.urdf");
}

#[test]
fn target_seen_from_behind() {
    // The camera looks down at q0; a point 2 m above the flange is behind it.
    assert_rejected(
        "behind",
        &replaced("point = [0.2, 0.4, 0.0]", "point = [0.3, 0.0, 2.5]"),
        "tasks[1].point",
        "from behind",
    );
}

#[test]
fn syntax_error_names_line() {
    let line = DEFAULT
        .lines()
        .position(|l| l.starts_with("dt = "))
        .expect("a dt line")
        + 1;
    assert_rejected(
        "syntax",
        &replaced("dt = 0.001", "dt = = 0.001"),
        &format!("line {line}"),
        "",
    );
}

#[test]
fn unknown_embedded_name_is_bad_input() {
    let result = Command::new(env!("CARGO_BIN_EXE_cbf"))
        .args(["run", "--scenario-name", "nope", "--out"])
        .arg(Path::new("/nonexistent/out"))
        .output()
        .expect("run cbf");
    assert_eq!(result.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&result.stderr).contains("--scenario-name"));
}

/// `[robot.limits]` after the Panda's `q0`.
fn with_limits(table: &str) -> String {
    let q0 = DEFAULT
        .lines()
        .find(|l| l.starts_with("q0 = "))
        .expect("a q0 line");
    replaced(q0, &format!("{q0}\n\n[robot.limits]\n{table}"))
}

#[test]
fn robot_limits_must_be_positive_and_finite() {
    assert_rejected(
        "limits-negative",
        &with_limits("acceleration = [15.0, 7.5, -10.0, 12.5, 15.0, 20.0, 20.0]"),
        "robot.limits.acceleration[2]",
        "must be a finite number > 0, got -10",
    );
    assert_rejected(
        "limits-nan",
        &with_limits("velocity = [2.0, 2.0, 2.0, 2.0, 2.0, 2.0, nan]"),
        "robot.limits.velocity[6]",
        "must be a finite number > 0, got NaN",
    );
}

#[test]
fn robot_limits_need_one_value_per_joint() {
    assert_rejected(
        "limits-length",
        &with_limits("jerk = [1000.0, 1000.0, 1000.0]"),
        "robot.limits.jerk",
        "expected 7 values, got 3",
    );
}

#[test]
fn robot_limits_unknown_key() {
    assert_rejected(
        "limits-key",
        &with_limits("velocty = [2.0, 2.0, 2.0, 2.0, 2.0, 2.0, 2.0]"),
        "robot.limits.velocty",
        "unknown field `velocty`",
    );
}

#[test]
fn conflict_damping_out_of_range_names_its_parameter() {
    for (value, field, reason) in [
        (
            "{ floor = 0.0 }",
            "conflict_damping.floor",
            "must be in (0, 1], got 0",
        ),
        (
            "{ onset = 1.5 }",
            "conflict_damping.onset",
            "must be in (0, 1], got 1.5",
        ),
        (
            "{ rate = -1.0 }",
            "conflict_damping.rate",
            "must be in (0, inf], got -1",
        ),
    ] {
        let text = replaced(
            "kappa = 30.0",
            &format!("conflict_damping = {value}\nkappa = 30.0"),
        );
        assert_rejected("conflict-damping", &text, field, reason);
    }
}

#[test]
fn conflict_damping_takes_off_or_a_table() {
    let text = replaced("kappa = 30.0", "conflict_damping = \"on\"\nkappa = 30.0");
    assert_rejected(
        "conflict-damping-word",
        &text,
        "conflict_damping",
        "did not match",
    );
    let text = replaced(
        "kappa = 30.0",
        "conflict_damping = { floor = 1e-3, sharpness = 2.0 }\nkappa = 30.0",
    );
    assert_rejected(
        "conflict-damping-key",
        &text,
        "conflict_damping",
        "did not match",
    );
}

#[test]
fn controller_is_slack_or_hqp() {
    let text = replaced("kappa = 30.0", "controller = \"pid\"\nkappa = 30.0");
    assert_rejected("controller", &text, "controller", "unknown variant `pid`");
}
