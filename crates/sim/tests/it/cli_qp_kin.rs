//! `cbf qp solve` and `cbf kin` end to end: published optima, finite differences, exit statuses.

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn cbf(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_cbf"))
        .args(args)
        .output()
        .expect("run cbf")
}

fn json_of(out: &Output) -> Value {
    assert!(
        out.status.success(),
        "cbf failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("one JSON object on stdout")
}

fn manifest(path: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(path)
}

fn scratch_file(name: &str, text: &str) -> PathBuf {
    let path = std::env::temp_dir().join(format!("sim-cli-{name}-{}", std::process::id()));
    std::fs::write(&path, text).expect("write temp file");
    path
}

/// HS21 (Hock-Schittkowski): published optimum x = (2, 0), f = -99.96, i.e. 0.04 without the
/// constant. Tolerance 1e-6 (both backends solve it to far better than that).
#[test]
fn qp_solve_hs21_on_every_backend() {
    let file = manifest("examples/qp/hs21.json");
    for backend in qp_backends::available_backends() {
        let v = json_of(&cbf(&[
            "qp",
            "solve",
            file.to_str().expect("utf-8 path"),
            "--backend",
            backend,
        ]));
        assert_eq!(v["status"], "optimal", "{backend}");
        let x: Vec<f64> = serde_json::from_value(v["x"].clone()).expect("x");
        assert!(
            (x[0] - 2.0).abs() < 1e-6 && x[1].abs() < 1e-6,
            "{backend}: x = {x:?}"
        );
        let objective = v["objective"].as_f64().expect("objective");
        assert!(
            (objective - 0.04).abs() < 1e-6,
            "{backend}: objective {objective}"
        );
        assert!(v["iterations"].as_u64().is_some() && v["solve_us"].as_f64().is_some());
    }
}

#[test]
fn qp_solve_reports_infeasible_as_a_status() {
    let file = scratch_file(
        "infeasible.json",
        r#"{"P": [[1]], "q": [0], "G": [[1], [-1]], "h": [-1, -1]}"#,
    );
    let v = json_of(&cbf(&["qp", "solve", file.to_str().expect("utf-8 path")]));
    assert_eq!(v["status"], "infeasible");
    std::fs::remove_file(file).expect("cleanup");
}

#[test]
fn qp_solve_bad_input_exits_2_with_one_line() {
    let indefinite = scratch_file(
        "indefinite.json",
        r#"{"P": [[1, 0], [0, -1]], "q": [0, 0]}"#,
    );
    let ragged = scratch_file("ragged.json", r#"{"P": [[1, 0], [0]], "q": [0, 0]}"#);
    for (file, needle) in [(&indefinite, "positive definite"), (&ragged, "P[1]")] {
        let out = cbf(&[
            "qp",
            "solve",
            file.to_str().expect("utf-8 path"),
            "--backend",
            "active-set",
        ]);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{stderr}");
        assert_eq!(stderr.trim_end().lines().count(), 1, "{stderr}");
        assert!(
            stderr.contains(needle) && stderr.contains(&*file.to_string_lossy()),
            "{stderr}"
        );
        std::fs::remove_file(file).expect("cleanup");
    }
    let out = cbf(&["qp", "solve", "hs21.json", "--backend", "no-such"]);
    assert_eq!(out.status.code(), Some(2));
}

fn vec_of(v: &Value) -> Vec<f64> {
    serde_json::from_value(v.clone()).expect("a list of numbers")
}

fn mat_of(v: &Value) -> Vec<Vec<f64>> {
    serde_json::from_value(v.clone()).expect("a list of rows")
}

/// The printed Jacobian against central differences of the printed poses, at a configuration
/// away from the ready pose: linear rows from positions, angular rows from
/// `(R(q + h e_j) - R(q - h e_j)) R(q)^T / 2h` (a skew matrix). Step 1e-6 rad, tolerance 1e-6.
#[test]
fn kin_jacobian_matches_finite_differences_of_its_own_poses() {
    let urdf = manifest("../robot-kin/tests/fixtures/panda.urdf");
    let q0 = [0.3, -0.5, 0.2, -2.0, 0.4, 1.8, -0.6];
    let h = 1e-6;
    let mut qs = vec![q0.to_vec()];
    for j in 0..7 {
        for sign in [1.0, -1.0] {
            let mut q = q0.to_vec();
            q[j] += sign * h;
            qs.push(q);
        }
    }
    let q_file = scratch_file("qs.json", &serde_json::to_string(&qs).expect("json"));
    let v = json_of(&cbf(&[
        "kin",
        "--urdf",
        urdf.to_str().expect("utf-8 path"),
        "--base",
        "panda_link0",
        "--tip",
        "panda_link8",
        "--q-file",
        q_file.to_str().expect("utf-8 path"),
    ]));
    std::fs::remove_file(&q_file).expect("cleanup");
    assert_eq!(v["joints"].as_array().map(Vec::len), Some(7));
    let frames = v["frames"].as_array().expect("frames");
    assert_eq!(frames.len(), 15);
    let jac = mat_of(&frames[0]["jacobian"]);
    let r0 = mat_of(&frames[0]["rotation"]);
    for j in 0..7 {
        let (plus, minus) = (&frames[1 + 2 * j], &frames[2 + 2 * j]);
        let (pp, pm) = (vec_of(&plus["position"]), vec_of(&minus["position"]));
        let (rp, rm) = (mat_of(&plus["rotation"]), mat_of(&minus["rotation"]));
        // W = dR/dq R^T, omega = (W[2][1], W[0][2], W[1][0]).
        let w = |a: usize, b: usize| {
            (0..3)
                .map(|k| (rp[a][k] - rm[a][k]) / (2.0 * h) * r0[b][k])
                .sum::<f64>()
        };
        let fd = [
            (pp[0] - pm[0]) / (2.0 * h),
            (pp[1] - pm[1]) / (2.0 * h),
            (pp[2] - pm[2]) / (2.0 * h),
            w(2, 1),
            w(0, 2),
            w(1, 0),
        ];
        for (row, &expected) in fd.iter().enumerate() {
            assert!(
                (jac[row][j] - expected).abs() < 1e-6,
                "J[{row}][{j}] = {} vs fd {expected}",
                jac[row][j]
            );
        }
    }
}

/// At the ready pose the flange is at x = 0.30689 m, z = 0.5903 m (DH table by hand, docs/method.md#the-pandas-data).
#[test]
fn kin_single_configuration_and_the_ready_pose() {
    let urdf = manifest("../robot-kin/tests/fixtures/panda.urdf");
    let q = "0,-0.7853981633974483,0,-2.356194490192345,0,1.5707963267948966,0.7853981633974483";
    let v = json_of(&cbf(&[
        "kin",
        "--urdf",
        urdf.to_str().expect("utf-8 path"),
        "--base",
        "panda_link0",
        "--tip",
        "panda_link8",
        "--q",
        q,
    ]));
    let p = vec_of(&v["frames"][0]["position"]);
    assert!(
        (p[0] - 0.30689).abs() < 1e-4 && p[1].abs() < 1e-9 && (p[2] - 0.5903).abs() < 1e-4,
        "{p:?}"
    );
}

#[test]
fn kin_bad_input_exits_2() {
    let urdf = manifest("../robot-kin/tests/fixtures/panda.urdf");
    let urdf = urdf.to_str().expect("utf-8 path");
    let wrong_length = cbf(&[
        "kin",
        "--urdf",
        urdf,
        "--base",
        "panda_link0",
        "--tip",
        "panda_link8",
        "--q",
        "0,0",
    ]);
    assert_eq!(wrong_length.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&wrong_length.stderr).contains("--q"));
    let missing = cbf(&[
        "kin",
        "--urdf",
        "/no/such.urdf",
        "--base",
        "a",
        "--tip",
        "b",
        "--q",
        "0",
    ]);
    assert_eq!(missing.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&missing.stderr).contains("/no/such.urdf"));
    let bad_tip = cbf(&[
        "kin",
        "--urdf",
        urdf,
        "--base",
        "panda_link0",
        "--tip",
        "nope",
        "--q",
        "0",
    ]);
    assert_eq!(bad_tip.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&bad_tip.stderr).contains("nope"));
}

/// The controller-shaped example (a step of the `conflict` scenario): the two backends agree on
/// x to 1e-6 and on the objective to 1e-7 (relative).
#[test]
fn qp_solve_controller_step_backends_agree() {
    let file = manifest("examples/qp/conflict-step.json");
    let solve = |backend: &str| {
        json_of(&cbf(&[
            "qp",
            "solve",
            file.to_str().expect("utf-8 path"),
            "--backend",
            backend,
        ]))
    };
    let reference = solve("active-set");
    assert_eq!(reference["status"], "optimal");
    for backend in qp_backends::available_backends() {
        let v = solve(backend);
        assert_eq!(v["status"], "optimal", "{backend}");
        let (x, x0) = (vec_of(&v["x"]), vec_of(&reference["x"]));
        assert!(
            x.iter().zip(&x0).all(|(a, b)| (a - b).abs() < 1e-6),
            "{backend}: {x:?} vs {x0:?}"
        );
        let (f, f0) = (
            v["objective"].as_f64().expect("objective"),
            reference["objective"].as_f64().expect("objective"),
        );
        assert!((f - f0).abs() <= 1e-7 * f0.abs(), "{backend}: {f} vs {f0}");
    }
}
