//! `cbf`: the command-line program of cbf-stack (docs/cli.md). Exit status 0 on success, 2 on bad input
//! (one line on stderr naming the file, the field and what is wrong; for `cbf run` also an
//! `--out` or `--dump-qps` that is not a directory, lies under a file or cannot be written,
//! found before the run starts), 1 when a run fails part-way or its outputs cannot be put in
//! place at the end; nothing is left half-written, and no file but the program's own outputs is
//! ever replaced or deleted.
#![allow(clippy::print_stdout)] // a command-line program prints its results

mod bench;
mod compare;
mod fail;
mod kin;
mod qp;
mod replay;
mod run;
mod sweep;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

/// Multi-task robot control with control barrier functions and time-varying priorities
/// (Notomista et al., ICRA 2020).
#[derive(Debug, Parser)]
#[command(name = "cbf", version, propagate_version = true)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Run a closed-loop scenario and write trace.csv, summary.json, scenario.toml, fig3.png,
    /// fig3.svg and replay.html.
    Run(run::RunArgs),
    /// Run N randomized variants of a scenario across all cores and write sweep.csv, sweep.json
    /// and sweep.png (or join the shards of one with --merge).
    Sweep(sweep::SweepArgs),
    /// The slack controller (rotate, jump) against the strict hierarchy of QPs on the conflict
    /// and paper-fig3 scenarios and N variants of each: one Markdown table (comparison.md).
    Compare(compare::CompareArgs),
    /// Rebuild replay.html (the run in 3-D in a browser) from a run's output directory.
    Replay(replay::ReplayArgs),
    /// Work with single QPs.
    Qp {
        #[command(subcommand)]
        command: qp::QpCommand,
    },
    /// Forward kinematics and geometric Jacobian of a URDF chain.
    Kin(kin::KinArgs),
    /// Time the control step of the default scenario on this machine.
    Bench(bench::BenchArgs),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Run(args) => run::run(&args),
        Command::Sweep(args) => sweep::sweep(&args),
        Command::Compare(args) => compare::compare(&args),
        Command::Replay(args) => replay::replay(&args),
        Command::Qp {
            command: qp::QpCommand::Solve(args),
        } => qp::solve(&args),
        Command::Kin(args) => kin::kin(&args),
        Command::Bench(args) => bench::bench(&args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(failure) => failure.report(),
    }
}
