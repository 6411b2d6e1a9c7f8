//! `cbf bench [--json] [--backend NAME]`.

use crate::fail::Failure;
use clap::Args;
use qp_backends::available_backends;
use sim::bench::bench_backend;
use sim::simulate::RunError;

#[derive(Debug, Args)]
pub struct BenchArgs {
    /// Print one JSON object instead of a table.
    #[arg(long)]
    json: bool,
    /// Time only this backend (default: every compiled-in backend, the ones listed).
    #[arg(long, value_name = "NAME", value_parser = crate::run::backend_names())]
    backend: Option<String>,
}

pub fn bench(args: &BenchArgs) -> Result<(), Failure> {
    let names: Vec<String> = match &args.backend {
        Some(name) => vec![name.clone()],
        None => available_backends()
            .iter()
            .map(|s| (*s).to_owned())
            .collect(),
    };
    let mut results = Vec::with_capacity(names.len());
    for name in &names {
        let times = bench_backend(name).map_err(|e| match e {
            RunError::Scenario(e) => Failure::input(format!("--backend: {e}")),
            other => Failure::runtime(other),
        })?;
        results.push(times);
    }
    if args.json {
        let json = serde_json::json!({ "scenario": sim::scenario::DEFAULT_SCENARIO, "unit": "us", "backends": results });
        println!("{json}");
    } else {
        println!("control step of the default scenario, microseconds (median / p99 / max)");
        println!(
            "{:<12} {:>8} {:>26} {:>26} {:>26}",
            "backend", "steps", "whole step", "solve", "kinematics"
        );
        for r in &results {
            let f =
                |s: &sim::summary::StepTime| format!("{:.2} / {:.2} / {:.1}", s.p50, s.p99, s.max);
            println!(
                "{:<12} {:>8} {:>26} {:>26} {:>26}",
                r.backend,
                r.steps,
                f(&r.step_us),
                f(&r.solve_us),
                f(&r.kinematics_us)
            );
        }
    }
    Ok(())
}
