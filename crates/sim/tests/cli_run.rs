//! `cbf run` end to end on the embedded `conflict` scenario: the files of CLI.md with their
//! fields, `--dump-qps` (each dumped QP solved again by `cbf qp solve` gives the same `x`),
//! byte-identical traces with `--no-timing`, `--list` and `--help`.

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

#[test]
fn run_writes_the_cli_files_and_a_replayable_qp_dump() {
    let dir = scratch("files");
    let out = dir.join("out");
    let dump = dir.join("qps.jsonl");
    run_conflict(&out, &["--dump-qps", dump.to_str().expect("utf-8 path")]);
    for file in ["trace.csv", "summary.json", "fig3.png", "fig3.svg"] {
        assert!(out.join(file).is_file(), "{file} written");
    }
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
    ] {
        assert!(summary.get(field).is_some(), "summary.json has {field}");
    }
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
