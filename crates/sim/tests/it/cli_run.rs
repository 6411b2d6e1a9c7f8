//! `cbf run` end to end on the embedded `conflict` scenario: the files of docs/cli.md with their
//! fields, `--dump-qps` (each dumped QP solved again by `cbf qp solve` gives the same `x`),
//! byte-identical traces with `--no-timing`, `--list` and `--help`; outputs that leave every
//! other file alone (a user's file in `--out`, `--out .`, the dump inside `--out`), that stay
//! whole when a run fails, is killed or cannot write, and refusals of unusable paths; the limit
//! check of a URDF robot against a computation from `trace.csv`.

use serde_json::Value;
use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn cbf(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_cbf"))
        .args(args)
        .output()
        .expect("run cbf")
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("sim-run-{name}-{}", std::process::id()));
    let _ = fs::remove_dir_all(&dir);
    fs::create_dir_all(&dir).expect("scratch dir");
    dir
}

fn run_conflict(out: &Path, extra: &[&str]) {
    let mut args = vec![
        "run",
        "--scenario-name",
        "conflict",
        "--out",
        out.to_str().expect("utf-8 path"),
    ];
    args.extend_from_slice(extra);
    let result = cbf(&args);
    assert!(
        result.status.success(),
        "cbf run failed: {}",
        String::from_utf8_lossy(&result.stderr)
    );
}

/// The file names in `dir`, sorted.
fn listing(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = fs::read_dir(dir)
        .expect("read dir")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

/// Every file of `dir` with its bytes.
fn snapshot(dir: &Path) -> Vec<(String, Vec<u8>)> {
    listing(dir)
        .into_iter()
        .map(|name| {
            let bytes = fs::read(dir.join(&name)).expect("read file");
            (name, bytes)
        })
        .collect()
}

const CONFLICT: &str = include_str!("../../scenarios/conflict.toml");

/// The `conflict` scenario run for `duration` seconds (without its swap at 5 s if shorter), as a
/// file in `dir`.
fn short_conflict(dir: &Path, duration: &str) -> PathBuf {
    let path = dir.join(format!("conflict-{duration}.toml"));
    let mut text = CONFLICT.replacen("duration = 10.0", &format!("duration = {duration}"), 1);
    assert_ne!(text, CONFLICT);
    if duration.parse::<f64>().expect("a number") < 5.0 {
        text.truncate(text.find("[[events]]\nt = 5.0").expect("the swap"));
    }
    fs::write(&path, text).expect("write scenario");
    path
}

fn path_str(p: &Path) -> &str {
    p.to_str().expect("utf-8 path")
}

/// A results directory that already holds the user's `thesis.tex` gets the run's files and the
/// QP dump (inside it) next to it; `thesis.tex` is untouched and no temporary file is left.
#[test]
fn run_writes_the_cli_files_and_a_replayable_qp_dump() {
    let dir = scratch("files");
    let out = dir.join("results");
    fs::create_dir(&out).expect("results dir");
    let thesis = b"\\documentclass{article} % the user's, not cbf's\n";
    fs::write(out.join("thesis.tex"), thesis).expect("user file");
    let dump = out.join("qps.jsonl");
    run_conflict(&out, &["--dump-qps", path_str(&dump)]);
    assert_eq!(
        listing(&out),
        [
            "fig3.png",
            "fig3.svg",
            "qps.jsonl",
            "replay.html",
            "scenario.toml",
            "summary.json",
            "thesis.tex",
            "trace.csv"
        ]
    );
    assert_eq!(fs::read(out.join("thesis.tex")).expect("thesis"), thesis);
    assert_eq!(
        fs::read_to_string(out.join("scenario.toml")).expect("scenario"),
        CONFLICT,
        "the scenario recorded as it was read"
    );
    let png = fs::read(out.join("fig3.png")).expect("png");
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");

    let summary: Value =
        serde_json::from_str(&fs::read_to_string(out.join("summary.json")).expect("summary"))
            .expect("json");
    for field in [
        "scenario",
        "backend",
        "switch",
        "dt",
        "steps",
        "wall_time_s",
        "step_time_us",
        "tasks",
        "events",
        "max_abs_qdot",
        "max_abs_qddot",
        "max_abs_qdddot",
        "franka_limits_ok",
        "limits_ok",
        "first_limit_violation",
        "limits",
    ] {
        assert!(summary.get(field).is_some(), "summary.json has {field}");
    }
    // The Panda: its data-sheet limits, all three quantities, within them.
    assert_eq!(summary["franka_limits_ok"], true);
    assert_eq!(summary["limits_ok"], true);
    assert_eq!(summary["first_limit_violation"], Value::Null);
    assert_eq!(summary["limits"]["acceleration"][1], 7.5);
    assert_eq!(summary["limits"]["jerk"][6], 10000.0);
    assert_eq!(summary["scenario"], "conflict");
    assert_eq!(summary["steps"], 10_001);
    for stat in ["p50", "p99", "max"] {
        assert!(summary["step_time_us"][stat].as_f64().is_some());
    }
    for stat in ["h_min", "h_max", "h_final", "delta_max"] {
        assert!(summary["tasks"]["left"][stat].as_f64().is_some());
    }
    assert_eq!(summary["events"][2]["kind"], "swap");

    let trace = fs::read_to_string(out.join("trace.csv")).expect("trace");
    let header = trace.lines().next().expect("header");
    assert!(header.starts_with("t,q0,q1,q2,q3,q4,q5,q6,u0,u1,u2,u3,u4,u5,u6,h_limits,h_left,h_right,delta_limits,delta_left,delta_right,solver_iterations,solve_us"));
    assert_eq!(trace.lines().count(), 10_002);

    // The dumped QP at t = 6 s, solved again alone, gives the dumped x (tolerance 1e-6).
    let text = fs::read_to_string(&dump).expect("dump");
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 10_001, "one QP per step");
    let qp: Value = serde_json::from_str(lines[6000]).expect("a JSON line");
    assert!((qp["t"].as_f64().expect("t") - 6.0).abs() < 1e-9);
    assert_eq!(qp["n_u"], 7);
    let mut problem = qp.clone();
    let object = problem.as_object_mut().expect("object");
    let dumped_x: Vec<f64> = serde_json::from_value(object.remove("x").expect("x")).expect("x");
    object.remove("t");
    object.remove("n_u");
    let single = dir.join("one.json");
    fs::write(&single, serde_json::to_string(&problem).expect("json")).expect("write");
    let solved = cbf(&["qp", "solve", single.to_str().expect("utf-8 path")]);
    assert!(
        solved.status.success(),
        "{}",
        String::from_utf8_lossy(&solved.stderr)
    );
    let solved: Value = serde_json::from_slice(&solved.stdout).expect("json");
    let x: Vec<f64> = serde_json::from_value(solved["x"].clone()).expect("x");
    assert_eq!(x.len(), dumped_x.len());
    for (a, b) in x.iter().zip(&dumped_x) {
        assert!(
            (a - b).abs() < 1e-6,
            "re-solved {x:?} vs dumped {dumped_x:?}"
        );
    }
    fs::remove_dir_all(&dir).expect("cleanup");
}

#[test]
fn no_timing_traces_are_byte_identical() {
    let dir = scratch("determinism");
    let (a, b) = (dir.join("a"), dir.join("b"));
    run_conflict(&a, &["--no-timing", "--no-plot"]);
    run_conflict(&b, &["--no-timing", "--no-plot"]);
    let read = |d: &Path| fs::read(d.join("trace.csv")).expect("trace");
    assert!(read(&a) == read(&b), "same scenario, same bytes");
    fs::remove_dir_all(&dir).expect("cleanup");
}

/// `--out .` in a scratch working directory writes there and keeps the other files; the dump and
/// the outputs go into directories that do not exist yet (created with their parents).
#[test]
fn out_dot_and_missing_directories() {
    let dir = scratch("dot");
    fs::write(dir.join("notes.txt"), "mine").expect("user file");
    let scenario = short_conflict(&dir, "0.5");
    let result = Command::new(env!("CARGO_BIN_EXE_cbf"))
        .current_dir(&dir)
        .args(["run", path_str(&scenario), "--out", ".", "--no-plot"])
        .args(["--dump-qps", "a/b/qps.jsonl"])
        .output()
        .expect("run cbf");
    assert!(
        result.status.success(),
        "{}",
        String::from_utf8_lossy(&result.stderr)
    );
    assert_eq!(
        listing(&dir),
        [
            "a",
            "conflict-0.5.toml",
            "notes.txt",
            "replay.html",
            "scenario.toml",
            "summary.json",
            "trace.csv"
        ]
    );
    assert_eq!(
        fs::read_to_string(dir.join("notes.txt")).expect("notes"),
        "mine"
    );
    assert_eq!(listing(&dir.join("a/b")), ["qps.jsonl"]);
    let dumped = fs::read_to_string(dir.join("a/b/qps.jsonl")).expect("dump");
    assert_eq!(dumped.lines().count(), 501, "one QP per step");

    let nested = dir.join("x/y/out");
    run_conflict(&nested, &["--no-plot", "--no-replay"]);
    assert_eq!(
        listing(&nested),
        ["scenario.toml", "summary.json", "trace.csv"]
    );
    fs::remove_dir_all(&dir).expect("cleanup");
}

/// Runs that fail leave the previous outputs byte for byte and no file of their own: one whose
/// control step fails part-way (the observed point passes behind the camera: exit 1), one whose
/// outputs cannot be put in place at the end (a directory named `fig3.svg`: exit 1), and one
/// killed while it runs.
#[test]
fn failed_and_killed_runs_keep_the_previous_outputs() {
    let dir = scratch("keep");
    let out = dir.join("out");
    let dump = out.join("qps.jsonl");
    let short = short_conflict(&dir, "0.2");
    let first = cbf(&[
        "run",
        path_str(&short),
        "--out",
        path_str(&out),
        "--dump-qps",
        path_str(&dump),
    ]);
    assert!(
        first.status.success(),
        "{}",
        String::from_utf8_lossy(&first.stderr)
    );
    let before = snapshot(&out);
    assert_eq!(
        before.len(),
        7,
        "trace, summary, scenario, two figures, the replay, the dump"
    );
    let unchanged = |what: &str| {
        assert!(
            snapshot(&out) == before,
            "{what}: the previous outputs changed"
        );
    };

    // The flange is driven 7 cm down, through a point 5 mm in front of the camera.
    let paper = include_str!("../../scenarios/paper-fig3.toml");
    let mut behind = paper
        .replacen("point = [0.2, 0.4, 0.0]", "point = [0.3069, 0.0, 0.52]", 1)
        .replacen(
            "target = [0.7, -0.2, 0.35]",
            "target = [0.3069, 0.0, 0.45]",
            1,
        )
        .replacen(
            "t = 10.0\nkind = \"insert\"",
            "t = 0.0\nkind = \"insert\"",
            1,
        )
        .replacen("duration = 30.0", "duration = 2.0", 1);
    behind.truncate(behind.find("[[events]]\nt = 20.0").expect("the swap"));
    let behind_file = dir.join("behind.toml");
    fs::write(&behind_file, behind).expect("write scenario");
    let failed = cbf(&[
        "run",
        path_str(&behind_file),
        "--out",
        path_str(&out),
        "--dump-qps",
        path_str(&dump),
    ]);
    let stderr = String::from_utf8_lossy(&failed.stderr);
    assert_eq!(failed.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("not in front of the camera"), "{stderr}");
    unchanged("a failing step");

    let blocker = out.join("fig3.svg");
    fs::rename(&blocker, dir.join("fig3.svg.saved")).expect("move the figure away");
    fs::create_dir(&blocker).expect("a directory in the way");
    let blocked = cbf(&[
        "run",
        path_str(&short),
        "--out",
        path_str(&out),
        "--dump-qps",
        path_str(&dump),
    ]);
    let stderr = String::from_utf8_lossy(&blocked.stderr);
    assert_eq!(blocked.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("fig3.svg") && stderr.contains("is a directory"),
        "{stderr}"
    );
    fs::remove_dir(&blocker).expect("remove the blocker");
    fs::rename(dir.join("fig3.svg.saved"), &blocker).expect("figure back");
    unchanged("a directory in the way");

    // 600 s at 1 kHz with the dump takes seconds; killed once it has started writing.
    let long = short_conflict(&dir, "600.0");
    let mut child = Command::new(env!("CARGO_BIN_EXE_cbf"))
        .args([
            "run",
            path_str(&long),
            "--out",
            path_str(&out),
            "--dump-qps",
            path_str(&dump),
        ])
        .stderr(std::process::Stdio::null())
        .spawn()
        .expect("start cbf");
    let started = std::time::Instant::now();
    while listing(&out).len() == before.len() {
        assert!(
            started.elapsed().as_secs() < 60,
            "the run never started its dump"
        );
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    std::thread::sleep(std::time::Duration::from_millis(100));
    child.kill().expect("kill cbf");
    let status = child.wait().expect("wait");
    assert!(!status.success(), "killed part-way, not finished");
    // Its hidden temporary dump stays (a killed process cannot clean up); nothing else changed.
    let left: Vec<String> = listing(&out)
        .into_iter()
        .filter(|n| !before.iter().any(|(b, _)| b == n))
        .collect();
    assert!(
        left.len() == 1 && left[0].starts_with(".cbf-") && left[0].ends_with(".qps.jsonl"),
        "{left:?}"
    );
    fs::remove_file(out.join(&left[0])).expect("remove the temporary");
    unchanged("a killed run");
    fs::remove_dir_all(&dir).expect("cleanup");
}

/// An `--out` that is a file, lies under a file or cannot be written, and a `--dump-qps` that is
/// a directory or one of the outputs, are bad input: exit 2 and one line naming the flag and the
/// path, before the run, with nothing created.
#[test]
fn unusable_output_paths_are_refused_before_the_run() {
    let dir = scratch("refused");
    let file = dir.join("afile");
    fs::write(&file, "x").expect("a file");
    let refused = |args: &[&str], needles: &[&str]| {
        let mut all = vec!["run", "--scenario-name", "conflict", "--no-plot"];
        all.extend_from_slice(args);
        let result = cbf(&all);
        let stderr = String::from_utf8_lossy(&result.stderr);
        assert_eq!(result.status.code(), Some(2), "{args:?}: {stderr}");
        assert_eq!(stderr.trim_end().lines().count(), 1, "{args:?}: {stderr}");
        for needle in needles {
            assert!(
                stderr.contains(needle),
                "{args:?}: '{needle}' not in {stderr}"
            );
        }
    };
    let sub = file.join("sub");
    refused(
        &["--out", path_str(&file)],
        &["--out", "afile", "not a directory"],
    );
    refused(&["--out", path_str(&sub)], &["--out", "afile/sub"]);
    let out = dir.join("out");
    refused(
        &["--out", path_str(&out), "--dump-qps", path_str(&dir)],
        &["--dump-qps", "is a directory"],
    );
    let inside = out.join("trace.csv");
    refused(
        &["--out", path_str(&out), "--dump-qps", path_str(&inside)],
        &["--dump-qps", "trace.csv", "own outputs"],
    );

    let read_only = dir.join("read-only");
    fs::create_dir(&read_only).expect("dir");
    let mut permissions = fs::metadata(&read_only).expect("meta").permissions();
    permissions.set_readonly(true);
    fs::set_permissions(&read_only, permissions.clone()).expect("chmod");
    if fs::write(read_only.join("probe"), "").is_ok() {
        // Permissions are not enforced for this user (root): nothing to test.
        eprintln!("skipped the read-only --out check: the directory is writable anyway");
        fs::remove_file(read_only.join("probe")).expect("remove probe");
    } else {
        refused(
            &["--out", path_str(&read_only)],
            &["--out", "read-only", "ermission denied"],
        );
        let below = read_only.join("new");
        refused(&["--out", path_str(&below)], &["--out", "read-only/new"]);
    }
    #[allow(clippy::permissions_set_readonly_false)]
    // the test's own directory, made writable again
    permissions.set_readonly(false);
    fs::set_permissions(&read_only, permissions).expect("chmod back");
    assert_eq!(listing(&dir), ["afile", "read-only"], "nothing created");
    assert_eq!(fs::read_to_string(&file).expect("afile"), "x");
    fs::remove_dir_all(&dir).expect("cleanup");
}

#[test]
fn list_and_help() {
    let list = cbf(&["run", "--list"]);
    let text = String::from_utf8_lossy(&list.stdout);
    assert!(
        list.status.success() && text.contains("paper-fig3 (default)") && text.contains("conflict"),
        "{text}"
    );
    for sub in [
        &["--help"][..],
        &["run", "--help"],
        &["qp", "solve", "--help"],
        &["kin", "--help"],
        &["bench", "--help"],
    ] {
        let out = cbf(sub);
        assert!(out.status.success(), "{sub:?} --help");
        assert!(
            String::from_utf8_lossy(&out.stdout).contains("Usage"),
            "{sub:?}"
        );
    }
    // `--backend` lists the compiled-in backends, and only those.
    let help = String::from_utf8_lossy(&cbf(&["run", "--help"]).stdout).into_owned();
    let compiled = qp_backends::available_backends().join(", ");
    assert!(
        help.contains(&format!("[possible values: {compiled}]")),
        "{help}"
    );
    for backend in ["active-set", "clarabel"] {
        let listed = help.contains(backend);
        let built = qp_backends::available_backends().contains(&backend);
        assert_eq!(listed, built, "{backend} in --help: {help}");
    }
    assert!(help.contains("touches no other file"), "{help}");
}

#[test]
fn bench_prints_one_json_object_with_the_three_timings() {
    let out = cbf(&["bench", "--json", "--backend", "active-set"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: Value = serde_json::from_slice(&out.stdout).expect("one JSON object");
    let b = &v["backends"][0];
    assert_eq!(b["backend"], "active-set");
    assert_eq!(b["steps"], 30_001);
    for what in ["step_us", "solve_us", "kinematics_us"] {
        let (p50, p99, max) = (
            b[what]["p50"].as_f64(),
            b[what]["p99"].as_f64(),
            b[what]["max"].as_f64(),
        );
        let (p50, p99, max) = (p50.expect("p50"), p99.expect("p99"), max.expect("max"));
        assert!(
            0.0 < p50 && p50 <= p99 && p99 <= max,
            "{what}: {p50} {p99} {max}"
        );
    }
    let bad = cbf(&["bench", "--backend", "nope"]);
    assert_eq!(bad.status.code(), Some(2));
}

/// The first `(t, joint, quantity, value, limit)` of `trace.csv`'s commands that breaks a limit,
/// computed here from the file's text: `u_j` against `velocity[j]`, `(u_j(k) - u_j(k-1)) / dt`
/// against `acceleration[j]`, `(u_j(k) - 2 u_j(k-1) + u_j(k-2)) / dt^2` against `jerk[j]`, the
/// arm at rest before the first row.
fn first_violation_in_csv(
    csv: &str,
    dt: f64,
    velocity: &[f64],
    acceleration: Option<&[f64]>,
    jerk: Option<&[f64]>,
) -> Option<(f64, usize, &'static str, f64, f64)> {
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().expect("header").split(',').collect();
    let n = velocity.len();
    let u_col: Vec<usize> = (0..n)
        .map(|j| {
            let name = format!("u{j}");
            header.iter().position(|h| *h == name).expect("a u column")
        })
        .collect();
    let (mut u1, mut u2) = (vec![0.0; n], vec![0.0; n]);
    for line in lines {
        let row: Vec<f64> = line
            .split(',')
            .map(|x| x.parse().expect("a number"))
            .collect();
        let t = row[0];
        let u: Vec<f64> = u_col.iter().map(|&c| row[c]).collect();
        for j in 0..n {
            let candidates = [
                ("velocity", u[j], Some(velocity)),
                ("acceleration", (u[j] - u1[j]) / dt, acceleration),
                ("jerk", (u[j] - 2.0 * u1[j] + u2[j]) / (dt * dt), jerk),
            ];
            for (quantity, value, limits) in candidates {
                if let Some(limits) = limits {
                    if value.abs() > limits[j] {
                        return Some((t, j, quantity, value, limits[j]));
                    }
                }
            }
        }
        u2 = std::mem::replace(&mut u1, u);
    }
    None
}

/// A URDF robot (the Panda's URDF with joint 1's velocity limit lowered to 0.1 rad/s) is checked
/// against its own velocity limits only; with `[robot.limits]` against those velocities,
/// accelerations and jerks. Both times `summary.json`'s first violation is the one found from
/// `trace.csv` above, and `franka_limits_ok` is null (not the built-in Panda).
#[test]
fn a_urdf_robot_is_checked_against_its_own_limits() {
    let dir = scratch("urdf-limits");
    let fixture =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../robot-kin/tests/fixtures/panda.urdf");
    let joint1 = r#"<limit lower="-1.7628" upper="1.7628" effort="87" velocity="2.175"/>"#;
    let urdf_text = fs::read_to_string(fixture).expect("fixture");
    assert!(urdf_text.contains(joint1));
    let urdf = dir.join("slow-panda.urdf");
    fs::write(
        &urdf,
        urdf_text.replacen(joint1, &joint1.replace("2.175", "0.1"), 1),
    )
    .expect("urdf");
    let robot = "urdf = \"slow-panda.urdf\"\nbase = \"panda_link0\"\ntip = \"panda_link8\"";
    let base = CONFLICT.replacen("builtin = \"panda\"", robot, 1).replacen(
        "duration = 10.0",
        "duration = 2.0",
        1,
    );
    let base = &base[..base.find("[[events]]\nt = 5.0").expect("the swap")];
    let q0 = base.lines().find(|l| l.starts_with("q0 = ")).expect("q0");
    let own = [2.175, 0.1, 2.175, 2.175, 2.61, 2.61, 2.61];
    let given = (
        [3.0; 7],
        [15.0, 7.5, 10.0, 1.0, 15.0, 20.0, 20.0],
        [50.0, 3750.0, 5000.0, 6250.0, 7500.0, 10000.0, 10000.0],
    );
    let table = format!(
        "{q0}\n\n[robot.limits]\nvelocity = {:?}\nacceleration = {:?}\njerk = {:?}",
        given.0, given.1, given.2
    );
    let cases = [
        ("own", base.to_owned(), own.to_vec(), None, None),
        (
            "table",
            base.replacen(q0, &table, 1),
            given.0.to_vec(),
            Some(given.1.to_vec()),
            Some(given.2.to_vec()),
        ),
    ];
    for (name, text, velocity, acceleration, jerk) in cases {
        let file = dir.join(format!("{name}.toml"));
        fs::write(&file, text).expect("scenario");
        let out = dir.join(name);
        let run = cbf(&[
            "run",
            path_str(&file),
            "--out",
            path_str(&out),
            "--no-plot",
            "--no-timing",
        ]);
        assert!(
            run.status.success(),
            "{name}: {}",
            String::from_utf8_lossy(&run.stderr)
        );
        let summary: Value =
            serde_json::from_str(&fs::read_to_string(out.join("summary.json")).expect("summary"))
                .expect("json");
        assert_eq!(summary["franka_limits_ok"], Value::Null, "{name}");
        let listed: Vec<f64> =
            serde_json::from_value(summary["limits"]["velocity"].clone()).expect("velocity");
        assert_eq!(listed, velocity, "{name}");
        assert_eq!(
            summary["limits"]["acceleration"].is_null(),
            acceleration.is_none(),
            "{name}"
        );
        let csv = fs::read_to_string(out.join("trace.csv")).expect("trace");
        let expected = first_violation_in_csv(
            &csv,
            0.001,
            &velocity,
            acceleration.as_deref(),
            jerk.as_deref(),
        )
        .unwrap_or_else(|| panic!("{name}: the trace breaks a limit"));
        let v = &summary["first_limit_violation"];
        assert_eq!(summary["limits_ok"], false, "{name}");
        assert_eq!(v["t"].as_f64(), Some(expected.0), "{name}: {v}");
        assert_eq!(v["joint"].as_u64(), Some(expected.1 as u64), "{name}: {v}");
        assert_eq!(v["quantity"], expected.2, "{name}: {v}");
        let value = v["value"].as_f64().expect("value");
        assert!(
            (value - expected.3).abs() <= 1e-9 * expected.3.abs(),
            "{name}: {value} vs {}",
            expected.3
        );
        assert_eq!(v["limit"].as_f64(), Some(expected.4), "{name}: {v}");
        eprintln!("{name}: first violation {v}");
    }
    fs::remove_dir_all(&dir).expect("cleanup");
}

/// The JSON embedded in a replay page.
fn replay_data(page: &str) -> Value {
    let start = page
        .find(r#"<script type="application/json" id="cbf-data">"#)
        .expect("the data element");
    let body = &page[start..];
    let body = &body[body.find('>').expect("tag end") + 1..];
    let body = &body[..body.find("</script>").expect("the data's end")];
    serde_json::from_str(body).expect("the page's data is JSON")
}

/// `cbf run` writes replay.html with the trace's own numbers at the frames (q, u, h, delta, every
/// 20th row of 1 kHz and the last), the task geometry and the events; `cbf replay DIR` rebuilds
/// the same bytes from trace.csv and scenario.toml, and for a run without scenario.toml (an
/// older run) from the embedded scenario its summary names; `--out FILE` writes elsewhere. Bad
/// directories give one line naming the file, exit 2, no panic.
#[test]
fn replay_pages_hold_the_trace_and_are_rebuilt_by_cbf_replay() {
    let dir = scratch("replay");
    let out = dir.join("out");
    run_conflict(&out, &["--no-plot", "--no-timing"]);
    let page = fs::read_to_string(out.join("replay.html")).expect("replay.html");
    assert!(!page.contains("src=\"http"), "no external script");
    assert!(!page.contains("@DATA@") && !page.contains("@JS@"));
    let data = replay_data(&page);
    let trace_text = fs::read_to_string(out.join("trace.csv")).expect("trace");
    let rows: Vec<Vec<f64>> = trace_text
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|v| v.parse().expect("number")).collect())
        .collect();
    let frames = &data["frames"];
    let t = frames["t"].as_array().expect("t");
    assert_eq!(t.len(), 501, "10 s at 50 frames per second, both ends");
    for (i, t) in t.iter().enumerate() {
        let k = (i * 20).min(rows.len() - 1);
        let row = &rows[k];
        assert_eq!(t.as_f64(), Some(row[0]));
        let column = |key: &str, from: usize, len: usize| {
            let got: Vec<f64> = serde_json::from_value(frames[key][i].clone()).expect(key);
            assert_eq!(got, row[from..from + len], "{key} at row {k}");
        };
        column("q", 1, 7);
        column("u", 8, 7);
        column("h", 15, 3);
        column("delta", 18, 3);
    }
    assert_eq!(data["robot"]["links"].as_array().expect("links").len(), 9);
    assert_eq!(data["tasks"][1]["kind"], "ee_position");
    assert_eq!(
        data["tasks"][1]["target"][0],
        serde_json::json!([0.4, 0.15, 0.5])
    );
    assert_eq!(data["events"][2]["label"], "swap left / right");

    // cbf replay gives the same page, here or at --out.
    let replayed = dir.join("elsewhere/again.html");
    let result = cbf(&["replay", path_str(&out), "--out", path_str(&replayed)]);
    assert!(
        result.status.success(),
        "{}",
        String::from_utf8_lossy(&result.stderr)
    );
    assert!(
        fs::read_to_string(&replayed).expect("again") == page,
        "same page"
    );
    // An older run without scenario.toml: the embedded scenario of its summary.
    fs::remove_file(out.join("scenario.toml")).expect("rm");
    fs::remove_file(out.join("replay.html")).expect("rm");
    let result = cbf(&["replay", path_str(&out)]);
    assert!(
        result.status.success(),
        "{}",
        String::from_utf8_lossy(&result.stderr)
    );
    assert!(fs::read_to_string(out.join("replay.html")).expect("page") == page);

    // Bad input: exit 2, one line naming the file.
    let refused = |target: &Path, names: &str| {
        let result = cbf(&["replay", path_str(target)]);
        let stderr = String::from_utf8_lossy(&result.stderr);
        assert_eq!(result.status.code(), Some(2), "{stderr}");
        assert_eq!(stderr.lines().count(), 1, "{stderr}");
        assert!(
            stderr.starts_with("cbf: error: ") && stderr.contains(names),
            "{stderr}"
        );
        assert!(!stderr.contains("panicked"), "{stderr}");
        stderr.into_owned()
    };
    refused(&dir.join("missing"), "missing");
    let empty = dir.join("empty");
    fs::create_dir(&empty).expect("empty dir");
    refused(&empty, "trace.csv");
    let broken = dir.join("broken");
    fs::create_dir(&broken).expect("dir");
    fs::write(broken.join("trace.csv"), {
        let (head, rest) = trace_text.split_once('\n').expect("rows");
        format!("{head}\n{}", rest.replacen(',', ";", 3))
    })
    .expect("write");
    fs::write(broken.join("scenario.toml"), CONFLICT).expect("write");
    let e = refused(&broken, "trace.csv: line ");
    assert!(e.contains("line 2:"), "{e}");
    fs::write(broken.join("trace.csv"), "t,q0\n").expect("write");
    refused(&broken, "trace.csv: line 1");
    // A trace of another scenario (other tasks), and no scenario at all.
    fs::write(broken.join("trace.csv"), &trace_text).expect("write");
    let paper = include_str!("../../scenarios/paper-fig3.toml");
    fs::write(broken.join("scenario.toml"), paper).expect("write");
    refused(&broken, "does not match the scenario");
    fs::remove_file(broken.join("scenario.toml")).expect("rm");
    refused(&broken, "scenario.toml");
    fs::write(broken.join("scenario.toml"), "dt = [").expect("write");
    refused(&broken, "scenario.toml");
    fs::remove_dir_all(&dir).expect("cleanup");
}

const CHROMIUM: &str = "/usr/bin/chromium";

/// Opens `url` in headless Chromium at 1400 x 900: the DOM after the page's scripts ran, its
/// console output (stderr lines with `:CONSOLE`), and a screenshot at `png`.
fn chromium(url: &str, png: &Path, profile: &Path) -> (String, Vec<String>) {
    let output = Command::new(CHROMIUM)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-quic",
            "--no-first-run",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--enable-logging=stderr",
            "--v=0",
            "--force-device-scale-factor=1",
            "--hide-scrollbars",
            "--window-size=1400,900",
        ])
        .arg(format!("--user-data-dir={}", profile.display()))
        .arg(format!("--screenshot={}", png.display()))
        .arg("--dump-dom")
        .arg(url)
        .output()
        .expect("run chromium");
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(output.status.success(), "chromium failed: {stderr}");
    let console = stderr
        .lines()
        .filter(|l| l.contains(":CONSOLE"))
        .map(str::to_owned)
        .collect();
    (
        String::from_utf8_lossy(&output.stdout).into_owned(),
        console,
    )
}

/// The centroid of the pixels of one pure colour (`want`, each channel within 5) in an RGB(A)
/// PNG, and how many there are: the tip marker is pure magenta, the probe's ring pure cyan,
/// and nothing else on the page has either colour.
fn centroid_of(png_path: &Path, want: [u8; 3]) -> (f64, f64, usize) {
    let decoder = png::Decoder::new(fs::File::open(png_path).expect("screenshot"));
    let mut reader = decoder.read_info().expect("png header");
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).expect("png frame");
    let channels = info.color_type.samples();
    assert!(channels >= 3, "an RGB screenshot");
    let (mut sx, mut sy, mut count) = (0.0, 0.0, 0);
    for y in 0..info.height as usize {
        for x in 0..info.width as usize {
            let p = &buf[(y * info.width as usize + x) * channels..][..3];
            if p.iter().zip(want).all(|(&a, b)| a.abs_diff(b) <= 5) {
                sx += x as f64 + 0.5;
                sy += y as f64 + 0.5;
                count += 1;
            }
        }
    }
    let n = count.max(1) as f64;
    (sx / n, sy / n, count)
}

/// The default run's replay.html (<= 5 MB) in a real browser, headless Chromium: at t = 0, 15
/// and 30 s no console message (no JavaScript error), the page is at that time with the tip of
/// the Rust kinematics for trace.csv's row at that time in its data, and in the screenshot the
/// tip it drew is where its camera projects that tip (the ring it draws for `#probe=x,y,z`). Skipped, saying so, without
/// /usr/bin/chromium, unless CBF_REQUIRE_BROWSER=1. The screenshots stay in
/// target/tmp/replay-screenshots/.
#[test]
fn the_replay_draws_the_arm_where_the_kinematics_put_it_in_a_real_browser() {
    let required = std::env::var("CBF_REQUIRE_BROWSER").is_ok_and(|v| v == "1");
    if !Path::new(CHROMIUM).exists() {
        assert!(
            !required,
            "CBF_REQUIRE_BROWSER=1 but {CHROMIUM} is missing (apt-get install -y chromium)"
        );
        eprintln!("SKIPPED: {CHROMIUM} is missing; the replay was not tested in a browser (apt-get install -y chromium; CBF_REQUIRE_BROWSER=1 makes this a failure)");
        return;
    }
    let dir = scratch("browser");
    let out = dir.join("out");
    let result = cbf(&["run", "--out", path_str(&out), "--no-plot", "--no-timing"]);
    assert!(
        result.status.success(),
        "{}",
        String::from_utf8_lossy(&result.stderr)
    );
    let page = out.join("replay.html");
    let size = fs::metadata(&page).expect("replay.html").len();
    assert!(size <= 5_000_000, "replay.html is {size} bytes");
    let trace =
        sim::trace::Trace::from_csv(&fs::read_to_string(out.join("trace.csv")).expect("trace"))
            .expect("trace.csv reads back");
    let chain = robot_kin::SerialChain::panda();
    let mut cache = robot_kin::KinematicsCache::new(&chain);
    let shots = Path::new(env!("CARGO_TARGET_TMPDIR")).join("replay-screenshots");
    fs::create_dir_all(&shots).expect("screenshot dir");

    let checks: Vec<_> = [0.0, 15.0, 30.0_f64]
        .into_iter()
        .map(|t| {
            let row = (t / 0.001).round() as usize;
            assert_eq!(trace.t(row), t);
            chain.forward(trace.q(row), &mut cache).expect("kinematics");
            let tip = cache.tip_pose().translation.vector;
            let url = format!(
                "file://{}#t={t}&probe={},{},{}",
                page.display(),
                tip.x,
                tip.y,
                tip.z
            );
            let png = shots.join(format!("replay-t{t}.png"));
            let profile = dir.join(format!("profile-{t}"));
            std::thread::spawn(move || {
                let (dom, console) = chromium(&url, &png, &profile);
                (t, tip, png, dom, console)
            })
        })
        .collect();
    for check in checks {
        let (t, tip, png, dom, console) = check.join().expect("browser thread");
        assert!(
            console.is_empty(),
            "console output at t = {t}: {console:#?}"
        );
        let start = dom
            .find(r#"<pre id="cbf-probe""#)
            .expect("the probe element");
        let body = &dom[start..];
        let body = &body[body.find('>').expect("tag end") + 1..body.find("</pre>").expect("end")];
        let probe: Value = serde_json::from_str(&body.replace("&amp;", "&")).expect("probe JSON");
        assert_eq!(probe["errors"], serde_json::json!([]), "t = {t}");
        assert_eq!(probe["t"].as_f64(), Some(t));
        let page_tip: Vec<f64> = serde_json::from_value(probe["tip"].clone()).expect("tip");
        for (a, b) in page_tip.iter().zip(tip.iter()) {
            assert!(
                (a - b).abs() < 2e-6,
                "the page's tip {page_tip:?} vs {tip:?} at t = {t}"
            );
        }
        // In the screenshot: the tip the page drew from its data (magenta) and the ring (cyan)
        // the page's camera puts at the projection of the tip of the Rust kinematics.
        let (x, y, drawn) = centroid_of(&png, [255, 0, 255]);
        let (px, py, ring) = centroid_of(&png, [0, 255, 255]);
        let shot = png.display();
        assert!(
            drawn >= 40,
            "the tip marker at t = {t}: {drawn} pixels in {shot}"
        );
        assert!(
            ring >= 60,
            "the probe ring at t = {t}: {ring} pixels in {shot}"
        );
        let miss = (x - px).hypot(y - py);
        assert!(
            miss < 1.0,
            "t = {t}: tip drawn at ({x:.2}, {y:.2}), the kinematics' tip projects to ({px:.2}, {py:.2}); {shot}"
        );
        eprintln!("t = {t} s: tip marker at ({x:.2}, {y:.2}) px, projection of the kinematics' tip ({px:.2}, {py:.2}), {miss:.3} px apart; {shot}");
    }
    fs::remove_dir_all(&dir).expect("cleanup");
}

/// The example conflict: no chattering with the default damping; with `conflict_damping =
/// "off"` the last line and `summary.json` name the chattering joints and the fighting tasks.
#[test]
fn chattering_and_its_conflict_are_reported() {
    let dir = scratch("chatter");
    let example = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/examples/scenarios/posture-conflict.toml"
    );
    let text = fs::read_to_string(example).expect("the example scenario");
    let off = dir.join("off.toml");
    fs::write(
        &off,
        text.replacen(
            "kappa = 30.0",
            "conflict_damping = \"off\"\nkappa = 30.0",
            1,
        ),
    )
    .expect("write");
    for (file, out, chatters) in [(example, "damped", false), (path_str(&off), "off", true)] {
        let out = dir.join(out);
        let result = cbf(&[
            "run",
            file,
            "--out",
            path_str(&out),
            "--no-plot",
            "--no-replay",
        ]);
        assert!(result.status.success(), "{result:?}");
        let line = String::from_utf8_lossy(&result.stdout);
        let summary: Value =
            serde_json::from_str(&fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
        let chatter = &summary["chatter"];
        assert_eq!(chatter["chattering"], Value::Bool(chatters), "{line}");
        let conflict = &summary["worst_conflict"];
        assert_eq!(conflict["task"], "posture", "{conflict}");
        assert_eq!(conflict["with"], "position", "{conflict}");
        assert!(conflict["cos"].as_f64().unwrap() < -0.9, "{conflict}");
        if chatters {
            assert!(line.contains("the command chatters: joints 0, 1"), "{line}");
            assert!(line.contains("posture against position"), "{line}");
            assert!(
                chatter["reversals"][1].as_u64().unwrap() > 1000,
                "{chatter}"
            );
            assert_eq!(summary["conflict_damping"], Value::Null);
        } else {
            assert!(line.contains("no chattering"), "{line}");
            assert_eq!(summary["conflict_damping"]["floor"], 1e-4);
            assert!(
                conflict["slack_weight"].as_f64().unwrap() < 1.0,
                "{conflict}"
            );
        }
    }
    fs::remove_dir_all(&dir).expect("cleanup");
}

/// `--controller hqp` runs the strict hierarchy (the summary says so) and refuses `--dump-qps`
/// (one QP per level, not the slack controller's one) before writing anything.
#[test]
fn the_hqp_controller_from_the_command_line() {
    let dir = scratch("hqp");
    let scenario = short_conflict(&dir, "0.5");
    let out = dir.join("out");
    let result = cbf(&[
        "run",
        path_str(&scenario),
        "--controller",
        "hqp",
        "--out",
        path_str(&out),
        "--no-plot",
        "--no-replay",
    ]);
    assert!(result.status.success(), "{result:?}");
    let summary: Value =
        serde_json::from_str(&fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["controller"], "hqp");
    assert_eq!(summary["non_optimal_steps"], 0);
    let refused = dir.join("refused");
    let result = cbf(&[
        "run",
        path_str(&scenario),
        "--controller",
        "hqp",
        "--dump-qps",
        path_str(&dir.join("qps.jsonl")),
        "--out",
        path_str(&refused),
    ]);
    assert_eq!(result.status.code(), Some(2), "{result:?}");
    let stderr = String::from_utf8_lossy(&result.stderr);
    assert!(stderr.contains("--dump-qps"), "{stderr}");
    assert!(!refused.exists() && !dir.join("qps.jsonl").exists());
    fs::remove_dir_all(&dir).expect("cleanup");
}

/// The `conflict` scenario shortened to 1 s (the swap at 0.5 s) with a `[sweep]` table, for fast
/// sweeps.
fn sweep_scenario(dir: &Path, sweep: &str) -> PathBuf {
    let path = dir.join("sweep.toml");
    let text = CONFLICT
        .replacen("duration = 10.0", "duration = 1.0", 1)
        .replacen("t = 5.0", "t = 0.5", 1);
    fs::write(&path, format!("{text}\n[sweep]\n{sweep}\n")).expect("write scenario");
    path
}

const SWEEP_TABLE: &str = "q0_spread = 0.2\nevent_jitter = 0.2\ntau = [0.1, 0.4]\nkappa = [10.0, 50.0]\nl = [100.0, 2000.0]";

fn sweep(args: &[&str]) -> Output {
    let mut all = vec!["sweep"];
    all.extend_from_slice(args);
    cbf(&all)
}

fn assert_ok(result: &Output) {
    assert!(
        result.status.success(),
        "cbf failed: {}",
        String::from_utf8_lossy(&result.stderr)
    );
    assert!(
        result.stderr.is_empty(),
        "no progress bar off a terminal: {}",
        String::from_utf8_lossy(&result.stderr)
    );
}

/// sweep.csv without the wall-clock columns.
fn untimed_csv(dir: &Path) -> Vec<Vec<String>> {
    let text = fs::read_to_string(dir.join("sweep.csv")).expect("sweep.csv");
    let rows: Vec<Vec<String>> = text
        .lines()
        .map(|l| l.split(',').map(str::to_owned).collect())
        .collect();
    let keep: Vec<bool> = rows[0]
        .iter()
        .map(|h| !["step_p50_us", "step_p99_us", "wall_s"].contains(&h.as_str()))
        .collect();
    rows.into_iter()
        .map(|r| {
            r.into_iter()
                .zip(&keep)
                .filter(|(_, k)| **k)
                .map(|(c, _)| c)
                .collect()
        })
        .collect()
}

fn cell<'a>(rows: &'a [Vec<String>], row: usize, name: &str) -> &'a str {
    let col = rows[0]
        .iter()
        .position(|h| h == name)
        .unwrap_or_else(|| panic!("no column {name}"));
    &rows[row][col]
}

/// Same seed, same sweep.csv (but for timing), with 1 thread or 2; a row's seed re-run by
/// `cbf run --seed R --switch M` gives the row's figures, bit for bit.
#[test]
fn sweeps_are_reproducible_and_a_row_reruns_from_its_seed() {
    let dir = scratch("sweep-repro");
    let scenario = sweep_scenario(&dir, SWEEP_TABLE);
    let (a, b) = (dir.join("a"), dir.join("b"));
    for (out, threads) in [(&a, "1"), (&b, "2")] {
        let result = sweep(&[
            path_str(&scenario),
            "--runs",
            "8",
            "--seed",
            "3",
            "--threads",
            threads,
            "--out",
            path_str(out),
        ]);
        assert_ok(&result);
        assert_eq!(listing(out), ["sweep.csv", "sweep.json", "sweep.png"]);
    }
    let rows = untimed_csv(&a);
    assert_eq!(rows, untimed_csv(&b), "thread count changes nothing");
    assert_eq!(rows.len(), 1 + 8 * 2, "8 runs x rotate, jump");
    assert_eq!(cell(&rows, 1, "switch"), "rotate");
    assert_eq!(cell(&rows, 2, "switch"), "jump");
    assert_eq!(cell(&rows, 1, "seed"), cell(&rows, 2, "seed"), "same draws");
    assert_ne!(cell(&rows, 1, "kappa"), cell(&rows, 3, "kappa"));
    let json: Value =
        serde_json::from_str(&fs::read_to_string(a.join("sweep.json")).expect("json"))
            .expect("sweep.json parses");
    assert_eq!(json["runs"], 8);
    assert_eq!(json["methods"][0]["switch"], "rotate");
    assert_eq!(json["methods"][1]["runs"], 8);
    assert!(json["methods"][1]["peak_qddot"]["p90"].is_number());

    // Run 5 with jump: row 1 + 2 * 5 + 1.
    let row = 12;
    assert_eq!(cell(&rows, row, "run"), "5");
    let seed = cell(&rows, row, "seed");
    let out = dir.join("one");
    run_conflict_file(&scenario, &out, &["--seed", seed, "--switch", "jump"]);
    let summary: Value =
        serde_json::from_str(&fs::read_to_string(out.join("summary.json")).expect("summary"))
            .expect("summary parses");
    assert_eq!(summary["sweep_seed"].to_string(), seed);
    let num = |name: &str| cell(&rows, row, name).parse::<f64>().expect("a number");
    let max = |key: &str| {
        summary[key]
            .as_array()
            .expect("array")
            .iter()
            .map(|v| v.as_f64().expect("number"))
            .fold(0.0, f64::max)
    };
    let task = |name: &str, key: &str| summary["tasks"][name][key].as_f64().expect("number");
    assert_eq!(
        num("h_min.limits").to_bits(),
        task("limits", "h_min").to_bits()
    );
    assert_eq!(
        num("h_final.left").to_bits(),
        task("left", "h_final").to_bits()
    );
    assert_eq!(
        num("h_final.right").to_bits(),
        task("right", "h_final").to_bits()
    );
    assert_eq!(num("peak_qddot").to_bits(), max("max_abs_qddot").to_bits());
    assert_eq!(num("peak_qdot").to_bits(), max("max_abs_qdot").to_bits());
    assert_eq!(
        cell(&rows, row, "non_optimal_steps"),
        summary["non_optimal_steps"].to_string()
    );
    assert_eq!(
        cell(&rows, row, "limits_ok"),
        summary["limits_ok"].to_string()
    );
    assert_eq!(
        cell(&rows, row, "franka_limits_ok"),
        summary["franka_limits_ok"].to_string()
    );
    assert_eq!(
        cell(&rows, row, "chattering"),
        summary["chatter"]["chattering"].to_string()
    );
    // The drawn start pose is the trace's first row.
    let trace = fs::read_to_string(out.join("trace.csv")).expect("trace");
    let first: Vec<&str> = trace.lines().nth(1).expect("row 0").split(',').collect();
    for j in 0..7 {
        assert_eq!(
            first[1 + j].parse::<f64>().expect("q"),
            num(&format!("q0.{j}")),
            "q0.{j}"
        );
    }
    fs::remove_dir_all(&dir).expect("cleanup");
}

fn run_conflict_file(scenario: &Path, out: &Path, extra: &[&str]) {
    let mut args = vec![
        "run",
        path_str(scenario),
        "--out",
        path_str(out),
        "--no-plot",
        "--no-replay",
    ];
    args.extend_from_slice(extra);
    let result = cbf(&args);
    assert!(
        result.status.success(),
        "cbf run failed: {}",
        String::from_utf8_lossy(&result.stderr)
    );
}

/// Exit status 2, one line on stderr naming `needle`, and `out` not created.
fn assert_refused(result: &Output, needle: &str, out: &Path) {
    let stderr = String::from_utf8_lossy(&result.stderr);
    assert_eq!(result.status.code(), Some(2), "{needle}: {stderr}");
    assert_eq!(stderr.trim_end().lines().count(), 1, "one line: {stderr}");
    assert!(stderr.contains(needle), "'{needle}' in: {stderr}");
    assert!(!out.exists(), "{needle}: nothing written");
}

/// Three shards merged are the unsharded sweep (but for timing); merges of shards that do not
/// make one sweep are refused.
#[test]
fn shards_merge_into_the_unsharded_sweep() {
    let dir = scratch("sweep-shards");
    let scenario = sweep_scenario(&dir, SWEEP_TABLE);
    let s = path_str(&scenario);
    let whole = dir.join("whole");
    assert_ok(&sweep(&[
        s,
        "--runs",
        "8",
        "--seed",
        "9",
        "--out",
        path_str(&whole),
    ]));
    let shard = |i: usize, seed: &str| {
        let out = dir.join(format!("s{i}-{seed}"));
        let spec = format!("{i}/3");
        assert_ok(&sweep(&[
            s,
            "--runs",
            "8",
            "--seed",
            seed,
            "--shard",
            &spec,
            "--no-plot",
            "--out",
            path_str(&out),
        ]));
        out
    };
    let parts: Vec<PathBuf> = (1..=3).map(|i| shard(i, "9")).collect();
    // Runs 0..2, 2..5, 5..8.
    assert_eq!(untimed_csv(&parts[0]).len(), 1 + 2 * 2);
    assert_eq!(untimed_csv(&parts[1]).len(), 1 + 3 * 2);
    let merged = dir.join("merged");
    let mut args = vec!["--merge"];
    // Out of order on purpose.
    args.extend([&parts[2], &parts[0], &parts[1]].map(|p| path_str(p)));
    args.extend(["--out", path_str(&merged)]);
    assert_ok(&sweep(&args));
    assert_eq!(untimed_csv(&merged), untimed_csv(&whole));
    let json: Value =
        serde_json::from_str(&fs::read_to_string(merged.join("sweep.json")).expect("json"))
            .expect("json parses");
    assert_eq!(json["shard"], Value::Null);
    assert_eq!(json["rows"], 16);
    assert!(merged.join("sweep.png").is_file());

    let other_seed = shard(3, "10");
    let out = dir.join("refused");
    let cases: [(Vec<&Path>, &str); 3] = [
        (
            vec![&parts[0], &parts[0], &parts[1], &parts[2]],
            "more than one shard",
        ),
        (vec![&parts[0], &parts[2]], "run 2 (rotate) is missing"),
        (vec![&parts[0], &parts[1], &other_seed], "seed 10 differs"),
    ];
    for (dirs, needle) in cases {
        let mut args = vec!["--merge"];
        args.extend(dirs.iter().map(|p| path_str(p)));
        args.extend(["--out", path_str(&out)]);
        assert_refused(&sweep(&args), needle, &out);
    }
    fs::remove_dir_all(&dir).expect("cleanup");
}

/// Bad [sweep] keys and ranges, shards and run counts: exit 2, one line naming the key, nothing
/// written.
#[test]
fn bad_sweep_input_is_refused() {
    let dir = scratch("sweep-bad");
    let out = dir.join("out");
    let o = path_str(&out);
    let good = sweep_scenario(&dir, "");
    let g = path_str(&good);
    for (args, needle) in [
        (vec![g, "--runs", "0"], "--runs"),
        (vec![g, "--runs", "4", "--shard", "0/0"], "--shard '0/0'"),
        (vec![g, "--runs", "4", "--shard", "3/2"], "--shard '3/2'"),
        (vec![g, "--runs", "4", "--shard", "x"], "--shard 'x'"),
        (vec![g, "--runs", "4", "--threads", "0"], "--threads"),
        (vec![g, "--runs", "4", "--switch", "jump,jump"], "--switch"),
    ] {
        let mut all = args.clone();
        all.extend(["--out", o]);
        assert_refused(&sweep(&all), needle, &out);
    }
    for (table, needle) in [
        ("q0_sprad = 0.1", "sweep.q0_sprad"),
        ("tau = [2.0, 1.0]", "sweep.tau"),
        ("q0_spread = -0.1", "sweep.q0_spread"),
        ("kappa = [0.5, 2.0]", "sweep.kappa"),
        ("l = [0.0, 2.0]", "sweep.l"),
        ("event_jitter = -1.0", "sweep.event_jitter"),
        ("switch = []", "sweep.switch"),
        (
            "target_spread = { nosuch = 0.1 }",
            "sweep.target_spread.nosuch",
        ),
        (
            "target_spread = { limits = 0.1 }",
            "sweep.target_spread.limits",
        ),
    ] {
        let bad = sweep_scenario(&dir, table);
        assert_refused(
            &sweep(&[path_str(&bad), "--runs", "2", "--out", o]),
            needle,
            &out,
        );
        assert_refused(&cbf(&["run", path_str(&bad), "--out", o]), needle, &out);
    }
    fs::remove_dir_all(&dir).expect("cleanup");
}

/// `cbf compare` on a few variants: one row per scenario and method, the hierarchy and `jump`
/// break the Panda's limits at their switches while `rotate` keeps them; bad input is exit 2.
#[test]
fn compare_tabulates_the_three_methods() {
    let dir = scratch("compare");
    let out = dir.join("out");
    let result = cbf(&["compare", "--runs", "2", "--out", path_str(&out)]);
    assert!(result.status.success(), "{result:?}");
    let table = fs::read_to_string(out.join("comparison.md")).expect("comparison.md");
    let rows: Vec<&str> = table
        .lines()
        .filter(|l| l.starts_with("| conflict") || l.starts_with("| paper-fig3"))
        .collect();
    assert_eq!(rows.len(), 6, "{table}");
    for row in &rows {
        let cells: Vec<&str> = row.split(" | ").collect();
        let kept = cells[5] == "kept";
        assert_eq!(kept, row.contains("slack, rotate"), "{row}");
        assert_eq!(cells[9].starts_with('2'), kept, "{row}");
        assert_eq!(cells[10], "0 runs, 0 runs", "{row}");
    }
    assert_eq!(listing(&out), ["comparison.md"]);
    let bad = cbf(&["compare", "--runs", "0", "--out", path_str(&out)]);
    assert_eq!(bad.status.code(), Some(2));
    fs::remove_dir_all(&dir).expect("cleanup");
}
