//! Solves the bench's controller QP (7 joint velocities + 3 slacks, 7 joint-limit rows, 3 task
//! rows, 2 priority rows) many times, alternating two problems whose task right-hand sides differ
//! by 1e-2, as `benches/solve.rs` does. Meant for instruction counting, which stays repeatable on a
//! loaded machine:
//!
//! ```text
//! cargo build --release -p qp-backends --example profile_solve
//! valgrind --tool=callgrind target/release/examples/profile_solve warm 10000
//! valgrind --tool=callgrind target/release/examples/profile_solve cold 10000
//! ```
//!
//! Arguments: `warm` (default), `moving` (warm, and the task rows' entries change by ~1e-3 too,
//! as a moving robot's Jacobians do) or `cold`, then the number of solves (default 10000). Dividing the
//! difference of two runs' totals by the difference of their solve counts gives instructions per
//! solve without the set-up.

// A command-line tool: it reports on stdout and stderr.
#![allow(clippy::print_stdout, clippy::print_stderr)]

#[path = "../tests/it/common/mod.rs"]
mod common;

use qp_backends::{ActiveSetSettings, ActiveSetSolver, QpSolution, QpSolver, QpStatus};
use std::hint::black_box;

fn main() {
    let mut args = std::env::args().skip(1);
    let (warm_start, turn) = match args.next().as_deref() {
        None | Some("warm") => (true, 0.0),
        Some("moving") => (true, 1e-3),
        Some("cold") => (false, 0.0),
        Some(other) => {
            eprintln!("profile_solve: expected `warm`, `moving` or `cold`, got `{other}`");
            std::process::exit(2);
        }
    };
    let count: usize = match args.next().map(|s| s.parse()) {
        None => 10_000,
        Some(Ok(k)) => k,
        Some(Err(e)) => {
            eprintln!("profile_solve: bad solve count: {e}");
            std::process::exit(2);
        }
    };
    let problems = [
        common::controller_problem(0.0),
        common::controller_problem_moved(0.01, turn),
    ];
    let settings = ActiveSetSettings {
        warm_start,
        ..Default::default()
    };
    let mut solver = ActiveSetSolver::new(problems[0].dims(), settings).expect("valid settings");
    let mut sol = QpSolution::new(problems[0].dims());
    let mut iterations = 0_u64;
    for k in 0..count {
        let info = solver
            .solve(black_box(&problems[k % 2].as_ref()), &mut sol)
            .expect("valid problem");
        assert_eq!(info.status, QpStatus::Optimal);
        iterations += u64::from(info.iterations);
    }
    println!(
        "{count} solves ({}), {iterations} dual iterations in all",
        match (warm_start, turn != 0.0) {
            (true, false) => "warm",
            (true, true) => "moving",
            (false, _) => "cold",
        }
    );
}
