//! `cbf qp solve FILE.json [--backend NAME]`.

use crate::fail::Failure;
use clap::{Args, Subcommand};
use qp_backends::{AnySettings, AnySolver, Backend, QpError, QpSolution, QpSolver};
use sim::qp_file::QpData;
use std::path::PathBuf;
use std::time::Instant;

#[derive(Debug, Subcommand)]
pub enum QpCommand {
    /// Solve one QP read from a JSON file (qpsolvers convention: minimize 1/2 x'Px + q'x
    /// subject to Gx <= h, Ax = b, lb <= x <= ub) and print the result as one JSON object.
    Solve(SolveArgs),
}

#[derive(Debug, Args)]
pub struct SolveArgs {
    /// The problem: {"P": [[..]], "q": [..], "G", "h", "A", "b", "lb", "ub"} (all but P and q optional;
    /// null bound entries mean unbounded).
    file: PathBuf,
    /// QP backend (only the compiled-in ones are listed).
    #[arg(long, value_name = "NAME", default_value = Backend::DEFAULT.name(), value_parser = crate::run::backend_names())]
    backend: String,
}

pub fn solve(args: &SolveArgs) -> Result<(), Failure> {
    let file = args.file.display();
    let backend =
        Backend::from_name(&args.backend).map_err(|e| Failure::input(format!("--backend: {e}")))?;
    let text = std::fs::read_to_string(&args.file)
        .map_err(|e| Failure::input(format!("{file}: cannot read: {e}")))?;
    let data = QpData::from_json(&text).map_err(|e| Failure::input(format!("{file}: {e}")))?;
    let bad = |e: QpError| Failure::input(format!("{file}: {e}"));
    let qp = data.view().map_err(bad)?;
    let mut solver = AnySolver::new(data.dims(), AnySettings::for_backend(backend)).map_err(bad)?;
    let mut solution = QpSolution::new(data.dims());
    let start = Instant::now();
    let info = solver.solve(&qp, &mut solution).map_err(bad)?;
    let solve_us = start.elapsed().as_secs_f64() * 1e6;
    let out = serde_json::json!({
        "status": info.status.as_str(),
        "x": solution.x,
        "objective": info.objective,
        "iterations": info.iterations,
        "solve_us": solve_us,
        "backend": backend.name(),
    });
    println!("{out}");
    Ok(())
}
