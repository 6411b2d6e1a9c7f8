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

// Issue 16: the keys of the new task kinds, of [[obstacles]] and of [robot] spheres. Each bad
// value exits with status 2 and names its field.

/// The default scenario with `task` (a `[[tasks]]` body) appended as tasks[3].
fn with_task(task: &str) -> String {
    format!("{DEFAULT}\n[[tasks]]\n{task}\n")
}

/// The default scenario with `text` (tables) appended at the end.
fn with_tables(text: &str) -> String {
    format!("{DEFAULT}\n{text}\n")
}

/// `[robot]` with the line `line` after `q0`.
fn with_robot_line(line: &str) -> String {
    let q0 = DEFAULT
        .lines()
        .find(|l| l.starts_with("q0 = "))
        .expect("a q0 line");
    replaced(q0, &format!("{q0}\n{line}"))
}

#[test]
fn link_must_be_on_the_chain() {
    assert_rejected(
        "link-position",
        &replaced(
            "target = [0.7, -0.2, 0.35]",
            "target = [0.7, -0.2, 0.35]\nlink = \"panda_hand\"",
        ),
        "tasks[2].link",
        "'panda_hand' is not a link of the chain (its links: panda_link0, panda_link1",
    );
    assert_rejected(
        "link-keep-set",
        &with_task(
            "name = \"ball\"\nkind = \"keep_set\"\ngain = 1.0\nalpha = 1.0\ncenter = [0.0, 0.0, 0.5]\nradius = 1.0\nlink = \"elbow\"",
        ),
        "tasks[3].link",
        "'elbow' is not a link of the chain",
    );
    assert_rejected(
        "link-orientation",
        &with_task(
            "name = \"o\"\nkind = \"ee_orientation\"\ngain = 1.0\nalpha = 1.0\ntarget = [3.1, 0.0, 0.0]\nlink = \"nope\"",
        ),
        "tasks[3].link",
        "'nope' is not a link of the chain",
    );
    assert_rejected(
        "link-pose",
        &with_task(
            "name = \"p\"\nkind = \"ee_pose\"\ngain = 1.0\nalpha = 1.0\ntarget = { xyz = [0.5, 0.0, 0.4], rpy = [3.1, 0.0, 0.0] }\nlink = \"nope\"",
        ),
        "tasks[3].link",
        "'nope' is not a link of the chain",
    );
}

const ORIENTATION: &str = "name = \"o\"\nkind = \"ee_orientation\"\ngain = 1.0\nalpha = 1.0";

#[test]
fn ee_orientation_keys() {
    assert_rejected(
        "orientation-missing",
        &with_task(ORIENTATION),
        "tasks[3].target",
        "required for kind = ee_orientation",
    );
    assert_rejected(
        "orientation-length",
        &with_task(&format!("{ORIENTATION}\ntarget = [3.1, 0.0]")),
        "tasks[3].target",
        "expected 3 values, got 2",
    );
    assert_rejected(
        "orientation-nan",
        &with_task(&format!("{ORIENTATION}\ntarget = [3.1, nan, 0.0]")),
        "tasks[3].target[1]",
        "must be finite, got NaN",
    );
    assert_rejected(
        "orientation-offset",
        &with_task(&format!(
            "{ORIENTATION}\ntarget = [3.1, 0.0, 0.0]\noffset = [0.0, 0.0, 0.1]"
        )),
        "tasks[3].offset",
        "not a field of kind = ee_orientation",
    );
}

const POSE: &str = "name = \"p\"\nkind = \"ee_pose\"\ngain = 1.0\nalpha = 1.0";

#[test]
fn ee_pose_keys() {
    assert_rejected(
        "pose-missing-rpy",
        &with_task(&format!("{POSE}\ntarget = {{ xyz = [0.5, 0.0, 0.4] }}")),
        "tasks[3].target",
        "missing field `rpy`",
    );
    assert_rejected(
        "pose-xyz-length",
        &with_task(&format!(
            "{POSE}\ntarget = {{ xyz = [0.5, 0.0], rpy = [3.1, 0.0, 0.0] }}"
        )),
        "tasks[3].target.xyz",
        "expected 3 values, got 2",
    );
    assert_rejected(
        "pose-rpy-ramp",
        &with_task(&format!(
            "{POSE}\ntarget = {{ xyz = [0.5, 0.0, 0.4], rpy = {{ kind = \"ramp\", from = [0.0, 0.0, 0.0], to = [1.0, 0.0, 0.0], t0 = 2.0, t1 = 1.0 }} }}"
        )),
        "tasks[3].target.rpy.t1",
        "t1 = 1 s must be after t0 = 2 s",
    );
    let target = "target = { xyz = [0.5, 0.0, 0.4], rpy = [3.1, 0.0, 0.0] }";
    assert_rejected(
        "pose-position-weight",
        &with_task(&format!("{POSE}\n{target}\nposition_weight = -1.0")),
        "tasks[3].position_weight",
        "must be a finite number > 0, got -1",
    );
    assert_rejected(
        "pose-orientation-weight",
        &with_task(&format!("{POSE}\n{target}\norientation_weight = 0.0")),
        "tasks[3].orientation_weight",
        "must be a finite number > 0, got 0",
    );
}

const VELOCITY: &str = "name = \"v\"\nkind = \"velocity_limits\"";

#[test]
fn velocity_limits_keys() {
    assert_rejected(
        "velocity-scale",
        &with_task(&format!("{VELOCITY}\nscale = 1.5")),
        "tasks[3].scale",
        "must be in (0, 1], got 1.5",
    );
    assert_rejected(
        "velocity-scale-zero",
        &with_task(&format!("{VELOCITY}\nscale = 0.0")),
        "tasks[3].scale",
        "must be in (0, 1], got 0",
    );
    assert_rejected(
        "velocity-max-negative",
        &with_task(&format!(
            "{VELOCITY}\nmax = [2.0, 2.0, -2.0, 2.0, 2.0, 2.0, 2.0]"
        )),
        "tasks[3].max[2]",
        "must be a finite number > 0, got -2",
    );
    assert_rejected(
        "velocity-max-length",
        &with_task(&format!("{VELOCITY}\nmax = [2.0, 2.0, 2.0]")),
        "tasks[3].max",
        "expected 7 values, got 3",
    );
    for (key, line) in [
        ("gain", "gain = 1.0"),
        ("alpha", "alpha = 1.0"),
        ("safety", "safety = true"),
    ] {
        assert_rejected(
            &format!("velocity-{key}"),
            &with_task(&format!("{VELOCITY}\n{line}")),
            &format!("tasks[3].{key}"),
            "not a field of kind = velocity_limits",
        );
    }
    assert_rejected(
        "velocity-twice",
        &with_task(&format!(
            "{VELOCITY}\n\n[[tasks]]\nname = \"w\"\nkind = \"velocity_limits\""
        )),
        "tasks[4].kind",
        "one velocity_limits task at most (tasks[3] is one)",
    );
}

/// A joint without a velocity limit in its URDF (robot-kin's exotic fixture: `j4` is
/// continuous and has no `<limit>`) needs `max`.
#[test]
fn velocity_limits_of_a_joint_without_one_need_max() {
    let urdf =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../robot-kin/tests/fixtures/exotic.urdf");
    let text = format!(
        "dt = 0.01\nduration = 0.1\nl = 1000.0\nkappa = 30.0\n\n[robot]\nurdf = \"{}\"\nbase = \"base\"\ntip = \"tool\"\nq0 = [0.0, 0.0, 0.0, 0.0, 0.0]\n\n[[tasks]]\nname = \"v\"\nkind = \"velocity_limits\"\n",
        urdf.display()
    );
    assert_rejected(
        "velocity-unlimited",
        &text,
        "tasks[0].max",
        "joint 3 ('j4') has no velocity limit",
    );
}

const FOV: &str = "name = \"f\"\nkind = \"field_of_view\"\ngain = 1.0\nalpha = 1.0";

#[test]
fn field_of_view_keys() {
    let camera = "camera = { xyz = [0.0, 0.0, 0.05] }";
    assert_rejected(
        "fov-half-angle",
        &with_task(&format!(
            "{FOV}\n{camera}\npoint = [0.5, 0.0, 0.0]\nhalf_angle = 4.0"
        )),
        "tasks[3].half_angle",
        "must be in (0, pi), got 4",
    );
    assert_rejected(
        "fov-missing-half-angle",
        &with_task(&format!("{FOV}\n{camera}\npoint = [0.5, 0.0, 0.0]")),
        "tasks[3].half_angle",
        "required for kind = field_of_view",
    );
    assert_rejected(
        "fov-missing-camera",
        &with_task(&format!("{FOV}\npoint = [0.5, 0.0, 0.0]\nhalf_angle = 0.5")),
        "tasks[3].camera",
        "required for kind = field_of_view",
    );
    assert_rejected(
        "fov-point",
        &with_task(&format!(
            "{FOV}\n{camera}\npoint = [0.5, inf, 0.0]\nhalf_angle = 0.5"
        )),
        "tasks[3].point[1]",
        "must be finite, got inf",
    );
    assert_rejected(
        "fov-target",
        &with_task(&format!(
            "{FOV}\n{camera}\npoint = [0.5, 0.0, 0.0]\nhalf_angle = 0.5\ntarget = [0.0, 0.0]"
        )),
        "tasks[3].target",
        "not a field of kind = field_of_view",
    );
}

const COLLISION: &str = "name = \"c\"\nkind = \"collision\"\ngain = 1.0\nalpha = 5.0";

#[test]
fn collision_keys() {
    assert_rejected(
        "collision-margin",
        &with_task(&format!("{COLLISION}\nmargin = -0.1")),
        "tasks[3].margin",
        "must be a finite number >= 0, got -0.1",
    );
    assert_rejected(
        "collision-empty-obstacles",
        &with_task(&format!("{COLLISION}\nobstacles = []")),
        "tasks[3].obstacles",
        "list at least one name",
    );
    assert_rejected(
        "collision-twice",
        &with_task(&format!(
            "{COLLISION}\nlinks = [\"panda_link7\", \"panda_link7\"]"
        )),
        "tasks[3].links[1]",
        "'panda_link7' is listed twice",
    );
    assert_rejected(
        "self-collision-pair",
        &with_task(
            "name = \"s\"\nkind = \"self_collision\"\ngain = 1.0\nalpha = 5.0\npairs = [[\"panda_link1\", \"panda_link1\"]]",
        ),
        "tasks[3].pairs[0]",
        "a pair needs two different links",
    );
    assert_rejected(
        "self-collision-pair-twice",
        &with_task(
            "name = \"s\"\nkind = \"self_collision\"\ngain = 1.0\nalpha = 5.0\npairs = [[\"panda_link1\", \"panda_link5\"], [\"panda_link5\", \"panda_link1\"]]",
        ),
        "tasks[3].pairs[1]",
        "the pair ['panda_link5', 'panda_link1'] is pairs[0] already",
    );
    assert_rejected(
        "self-collision-margin",
        &with_task(
            "name = \"s\"\nkind = \"self_collision\"\ngain = 1.0\nalpha = 5.0\nmargin = nan",
        ),
        "tasks[3].margin",
        "must be a finite number >= 0, got NaN",
    );
}

#[test]
fn obstacle_keys() {
    let sphere = "[[obstacles]]\nname = \"ball\"\nkind = \"sphere\"";
    assert_rejected(
        "obstacle-kind",
        &with_tables("[[obstacles]]\nname = \"box\"\nkind = \"cube\""),
        "obstacles[0].kind",
        "unknown variant `cube`, expected `sphere` or `plane`",
    );
    assert_rejected(
        "obstacle-radius",
        &with_tables(&format!("{sphere}\ncenter = [0.5, 0.0, 0.3]\nradius = 0.0")),
        "obstacles[0].radius",
        "must be a finite number > 0, got 0",
    );
    assert_rejected(
        "obstacle-center",
        &with_tables(&format!("{sphere}\nradius = 0.1")),
        "obstacles[0].center",
        "required for kind = sphere",
    );
    assert_rejected(
        "obstacle-normal",
        &with_tables("[[obstacles]]\nname = \"floor\"\nkind = \"plane\"\nnormal = [0.0, 0.0, 2.0]\noffset = 0.0"),
        "obstacles[0].normal",
        "must have unit length (within 1e-9), got |normal| = 2",
    );
    assert_rejected(
        "obstacle-plane-center",
        &with_tables("[[obstacles]]\nname = \"floor\"\nkind = \"plane\"\nnormal = [0.0, 0.0, 1.0]\noffset = 0.0\ncenter = [0.0, 0.0, 0.0]"),
        "obstacles[0].center",
        "not a field of kind = plane",
    );
    assert_rejected(
        "obstacle-duplicate",
        &with_tables(&format!(
            "{sphere}\ncenter = [0.5, 0.0, 0.3]\nradius = 0.1\n\n{sphere}\ncenter = [0.5, 0.0, 0.3]\nradius = 0.1"
        )),
        "obstacles[1].name",
        "'ball' is used by obstacles[0] already",
    );
    assert_rejected(
        "obstacle-unknown-key",
        &with_tables(&format!("{sphere}\ncentre = [0.5, 0.0, 0.3]\nradius = 0.1")),
        "obstacles[0].centre",
        "unknown field `centre`",
    );
}

#[test]
fn robot_sphere_keys() {
    assert_rejected(
        "spheres-set",
        &with_robot_line("spheres = \"ur5\""),
        "robot.spheres",
        "unknown sphere set 'ur5' (known: panda)",
    );
    assert_rejected(
        "spheres-type",
        &with_robot_line("spheres = 3"),
        "robot.spheres",
        "expected \"panda\" or [[robot.spheres]] tables with link, xyz, radius",
    );
    assert_rejected(
        "spheres-radius",
        &with_tables(
            "[[robot.spheres]]\nlink = \"panda_link7\"\nxyz = [0.0, 0.0, 0.05]\nradius = -0.05",
        ),
        "robot.spheres[0].radius",
        "must be a finite number > 0, got -0.05",
    );
    assert_rejected(
        "spheres-xyz",
        &with_tables(
            "[[robot.spheres]]\nlink = \"panda_link7\"\nxyz = [0.0, nan, 0.05]\nradius = 0.05",
        ),
        "robot.spheres[0].xyz[1]",
        "must be finite, got NaN",
    );
}

/// What the collision tasks need from the rest of the file: spheres on the robot, obstacles,
/// and names that exist.
#[test]
fn collision_tasks_need_spheres_obstacles_and_known_names() {
    let ball = "[[obstacles]]\nname = \"ball\"\nkind = \"sphere\"\ncenter = [0.5, 0.3, 0.4]\nradius = 0.05";
    let with_spheres = |text: &str| {
        let q0 = text
            .lines()
            .find(|l| l.starts_with("q0 = "))
            .expect("a q0 line");
        text.replacen(q0, &format!("{q0}\nspheres = \"panda\""), 1)
    };
    assert_rejected(
        "collision-no-spheres",
        &with_tables(&format!("{ball}\n\n[[tasks]]\n{COLLISION}")),
        "robot.spheres",
        "the collision task tasks[3] needs spheres on the robot",
    );
    assert_rejected(
        "collision-no-obstacles",
        &with_spheres(&with_task(COLLISION)),
        "obstacles",
        "the collision task tasks[3] needs [[obstacles]]",
    );
    assert_rejected(
        "collision-unknown-obstacle",
        &with_spheres(&with_tables(&format!(
            "{ball}\n\n[[tasks]]\n{COLLISION}\nobstacles = [\"ball\", \"wall\"]"
        ))),
        "tasks[3].obstacles[1]",
        "no obstacle is named 'wall' (obstacles: ball)",
    );
    assert_rejected(
        "collision-unknown-link",
        &with_spheres(&with_tables(&format!(
            "{ball}\n\n[[tasks]]\n{COLLISION}\nlinks = [\"panda_hand\"]"
        ))),
        "tasks[3].links[0]",
        "'panda_hand' is not a link of the chain",
    );
    assert_rejected(
        "sphere-unknown-link",
        &with_tables(&format!(
            "{ball}\n\n[[tasks]]\n{COLLISION}\n\n[[robot.spheres]]\nlink = \"panda_hand\"\nradius = 0.05"
        )),
        "robot.spheres[0].link",
        "'panda_hand' is not a link of the chain",
    );
    let floor =
        "[[obstacles]]\nname = \"floor\"\nkind = \"plane\"\nnormal = [0.0, 0.0, 1.0]\noffset = 0.0";
    // The Panda's spheres on panda_link0 (fixed) and panda_link1 (on joint 1's axis) reach
    // below the mount plane, and no joint lifts them: every QP would be infeasible.
    assert_rejected(
        "collision-fixed-sphere-under-the-floor",
        &with_spheres(&with_tables(&format!("{floor}\n\n[[tasks]]\n{COLLISION}"))),
        "tasks[3].links",
        "a sphere on panda_link0 is -0.0019 m from obstacle floor (margin 0 m) and no joint moves it away",
    );
    assert_rejected(
        "collision-sphere-on-the-axis-under-the-floor",
        &with_spheres(&with_tables(&format!(
            "{floor}\n\n[[tasks]]\n{COLLISION}\nlinks = [\"panda_link1\", \"panda_link7\"]"
        ))),
        "tasks[3].links",
        "a sphere on panda_link1 is",
    );
    assert_rejected(
        "collision-link-without-sphere",
        &with_tables(&format!(
            "{ball}\n\n[[tasks]]\n{COLLISION}\nlinks = [\"panda_link7\", \"panda_link3\"]\n\n[[robot.spheres]]\nlink = \"panda_link7\"\nradius = 0.05"
        )),
        "tasks[3].links[1]",
        "no robot sphere is on panda_link3",
    );
    assert_rejected(
        "self-collision-no-spheres",
        &with_task("name = \"s\"\nkind = \"self_collision\"\ngain = 1.0\nalpha = 5.0"),
        "robot.spheres",
        "the self_collision task tasks[3] needs spheres on the robot",
    );
    assert_rejected(
        "self-collision-pair-link",
        &with_spheres(&with_task(
            "name = \"s\"\nkind = \"self_collision\"\ngain = 1.0\nalpha = 5.0\npairs = [[\"panda_link1\", \"panda_link9\"]]",
        )),
        "tasks[3].pairs[0]",
        "'panda_link9' is not a link of the chain",
    );
}
