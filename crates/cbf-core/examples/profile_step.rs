//! Runs `Controller::step` of the bench's configuration (`benches/paper_config/mod.rs`: 7 joints,
//! joint limits as bounds, position + image soft tasks, image > position, kappa = 10; with a second
//! argument `posture`, a posture task below them) many times at the bench's state and time. Meant
//! for instruction counting, which stays repeatable on a loaded machine:
//!
//! ```text
//! cargo build --release -p cbf-core --all-features --example profile_step
//! valgrind --tool=callgrind --callgrind-out-file=/tmp/cbf.20000 target/release/examples/profile_step 20000
//! valgrind --tool=callgrind --callgrind-out-file=/tmp/cbf.10000 target/release/examples/profile_step 10000
//! callgrind_annotate --inclusive=yes /tmp/cbf.20000 | grep -E 'src/controller.rs:.*Controller<S,Q,P>::step$|active_set/mod.rs:<.*ActiveSetSolver as .*::solve$'
//! ```
//!
//! The argument is the number of steps (default 10000). Dividing the difference of two runs'
//! totals by the difference of their step counts gives instructions per step without the set-up;
//! the inclusive count of the backend's `solve` splits off the solver's share (docs/benchmarks.md
//! lists the figures).

// A command-line tool: it reports on stdout and stderr.
#![allow(clippy::print_stdout, clippy::print_stderr)]

#[path = "../benches/paper_config/mod.rs"]
mod paper_config;

use std::hint::black_box;

fn main() {
    let count: usize = match std::env::args().nth(1).map(|s| s.parse()) {
        None => 10_000,
        Some(Ok(k)) => k,
        Some(Err(e)) => {
            eprintln!("profile_step: bad step count: {e}");
            std::process::exit(2);
        }
    };
    let mut ctl = match std::env::args().nth(2).as_deref() {
        None => paper_config::controller(),
        Some("posture") => paper_config::controller_with_posture(),
        Some(other) => {
            eprintln!("profile_step: unknown configuration {other:?} (none or `posture`)");
            std::process::exit(2);
        }
    };
    let q = paper_config::state();
    // Settle the warm start on the state's active set, as the bench does.
    ctl.step(&q, 0.0).expect("valid state");
    let mut iterations = 0_u64;
    for _ in 0..count {
        let info = ctl
            .step(black_box(&q), black_box(0.001))
            .expect("valid state");
        assert!(info.is_solved(), "step fell back: {:?}", info.outcome);
        iterations += u64::from(info.iterations);
    }
    println!(
        "{count} steps, {iterations} dual iterations in all, u[0] = {}",
        ctl.u()[0]
    );
}
