//! `cbf sweep [SCENARIO.toml] --runs N [--seed S] [--shard i/n] [--out DIR] [--threads T]
//! [--switch M ...]`, and `cbf sweep --merge DIR... --out DIR`.

use crate::fail::Failure;
use crate::run::{backend_names, load_scenario};
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use sim::output::Staging;
use sim::scenario::{Scenario, SweepMethod};
use sim::simulate::{RunError, RunOptions};
use sim::sweep::{
    check_switch_list, merge, run_sweep, shard_range, stage_sweep, text_hash, ShardInfo, SweepMeta,
    SweepPlan, SweepTable,
};
use std::io::{self, IsTerminal};
use std::path::PathBuf;
use std::time::Instant;

#[derive(Debug, Args)]
pub struct SweepArgs {
    /// Scenario file (TOML); without it the embedded default `paper-fig3`. Its `[sweep]` table
    /// says what is drawn (docs/scenarios.md#sweep).
    #[arg(conflicts_with = "merge")]
    scenario: Option<PathBuf>,
    /// Run the embedded scenario NAME (see `cbf run --list`).
    #[arg(long, value_name = "NAME", conflicts_with_all = ["scenario", "merge"])]
    scenario_name: Option<String>,
    /// Number of randomized variants N of the whole sweep (each run once per switch method).
    #[arg(long, value_name = "N", required_unless_present = "merge")]
    runs: Option<u64>,
    /// The sweep's seed S: run k draws from its own seed, a hash of (S, k), printed in sweep.csv
    /// (`cbf run SCENARIO --seed SEED` re-runs it).
    #[arg(long, value_name = "S", default_value_t = 0)]
    seed: u64,
    /// Run only the i-th (1-based) of n contiguous parts of the N runs: run indices
    /// floor((i-1) N / n) to floor(i N / n) - 1. `cbf sweep --merge` joins the parts.
    #[arg(long, value_name = "i/n", conflicts_with = "merge")]
    shard: Option<String>,
    /// Output directory (created if missing): sweep.csv, sweep.json, sweep.png, written through
    /// hidden temporary files renamed at the end; no other file there is touched.
    #[arg(long, value_name = "DIR", default_value = "sweep-out")]
    out: PathBuf,
    /// Worker threads (default: all cores).
    #[arg(long, value_name = "T")]
    threads: Option<usize>,
    /// Methods to compare (repeat or comma-separate): a transition method of the slack
    /// controller, or hqp (the strict hierarchy of QPs); overrides `[sweep].switch`.
    #[arg(long, value_enum, value_delimiter = ',', num_args = 1..)]
    switch: Vec<Method>,
    /// QP backend (only the compiled-in ones are listed); overrides the scenario's.
    #[arg(long, value_name = "NAME", value_parser = backend_names())]
    backend: Option<String>,
    /// Write 0 in the timing columns (step_p50_us, step_p99_us, wall_s), for byte-identical
    /// sweep.csv files.
    #[arg(long)]
    no_timing: bool,
    /// Skip sweep.png.
    #[arg(long)]
    no_plot: bool,
    /// Join the sweep.csv and sweep.json of shard directories (the same scenario, seed, N and
    /// methods; every run exactly once) into --out.
    #[arg(long, value_name = "DIR", num_args = 1..)]
    merge: Vec<PathBuf>,
}

/// A method `--switch` names.
#[derive(Debug, Clone, Copy, clap::ValueEnum)]
enum Method {
    /// The slack controller, K jumping at the event.
    Jump,
    /// The slack controller, entrywise blend of K.
    Linear,
    /// The slack controller, K rotated through its non-binding directions.
    Rotate,
    /// The strict hierarchy of QPs (switched at the event).
    Hqp,
}

impl Method {
    fn spec(self) -> SweepMethod {
        match self {
            Method::Jump => SweepMethod::Jump,
            Method::Linear => SweepMethod::Linear,
            Method::Rotate => SweepMethod::Rotate,
            Method::Hqp => SweepMethod::Hqp,
        }
    }
}

/// The output directory, checked and ready for staged files, and a worker pool of `threads`
/// (`None`: all cores), for `cbf sweep` and `cbf compare`.
pub fn prepare_parallel(
    out: &std::path::Path,
    threads: Option<usize>,
) -> Result<(Staging, rayon::ThreadPool), Failure> {
    let mut staging = Staging::new();
    staging
        .prepare_dir(out)
        .map_err(|e| Failure::input(format!("--out: {e}")))?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads.unwrap_or(0))
        .build()
        .map_err(|e| Failure::runtime(format!("--threads: {e}")))?;
    Ok((staging, pool))
}

/// Parses `i/n` with `1 <= i <= n`.
fn parse_shard(text: &str) -> Result<(u64, u64), Failure> {
    let bad = |why: &str| Failure::input(format!("--shard '{text}': {why}"));
    let (i, n) = text
        .split_once('/')
        .ok_or_else(|| bad("expected i/n, such as 2/8"))?;
    let (i, n): (u64, u64) = match (i.trim().parse(), n.trim().parse()) {
        (Ok(i), Ok(n)) => (i, n),
        _ => return Err(bad("expected i/n with whole numbers, such as 2/8")),
    };
    if n == 0 || i == 0 || i > n {
        return Err(bad("i must be in 1..=n and n >= 1"));
    }
    Ok((i, n))
}

pub fn sweep(args: &SweepArgs) -> Result<(), Failure> {
    if !args.merge.is_empty() {
        return merge_dirs(args);
    }
    let runs = args.runs.unwrap_or(0);
    if runs == 0 {
        return Err(Failure::input("--runs: must be at least 1"));
    }
    let shard = args.shard.as_deref().map(parse_shard).transpose()?;
    if args.threads == Some(0) {
        return Err(Failure::input("--threads: must be at least 1"));
    }
    let scenario = load_scenario(args.scenario.as_deref(), args.scenario_name.as_deref())?;
    let switch: Vec<SweepMethod> = if args.switch.is_empty() {
        scenario.sweep.switch.clone()
    } else {
        args.switch.iter().map(|s| s.spec()).collect()
    };
    check_switch_list(&switch).map_err(|p| Failure::input(format!("--switch: {p}")))?;
    let range = shard.map_or((0, runs), |(i, n)| shard_range(runs, i, n));
    let plan = SweepPlan {
        runs,
        seed: args.seed,
        range,
        switch: switch.clone(),
        options: RunOptions {
            backend: args.backend.clone(),
            timing: !args.no_timing,
            ..RunOptions::default()
        },
    };
    // Bad input before any run: the first variant of each method must build.
    check_first(&scenario, &plan)?;
    let (mut staging, pool) = prepare_parallel(&args.out, args.threads)?;
    let rows_total = (range.1 - range.0) * switch.len() as u64;
    let bar = if io::stderr().is_terminal() {
        let bar = ProgressBar::new(rows_total);
        if let Ok(style) =
            ProgressStyle::with_template("{bar:40} {pos}/{len} runs ({per_sec}, {eta} left)")
        {
            bar.set_style(style);
        }
        bar
    } else {
        ProgressBar::hidden()
    };
    let wall = Instant::now();
    let rows = pool.install(|| run_sweep(&scenario, &plan, &|| bar.inc(1)));
    bar.finish_and_clear();
    let rows = rows.map_err(|e| match *e.source {
        RunError::Scenario(_) => Failure::input(&e),
        _ => Failure::runtime(&e),
    })?;
    let elapsed = wall.elapsed().as_secs_f64();
    let meta = SweepMeta {
        scenario: scenario.name.clone(),
        origin: scenario.origin.clone(),
        scenario_hash: text_hash(&scenario.source),
        runs,
        seed: args.seed,
        shard: shard.map(|(index, count)| ShardInfo {
            index,
            count,
            first_run: range.0,
            end_run: range.1,
        }),
        switch: switch.iter().map(|s| s.word().to_owned()).collect(),
        backend: args.backend.clone(),
        merged_from: Vec::new(),
    };
    let table = SweepTable::from_rows(&rows);
    stage_sweep(&mut staging, &args.out, &meta, &table, !args.no_plot).map_err(Failure::runtime)?;
    staging.commit().map_err(Failure::runtime)?;
    report(&meta, &table, rows_total, Some(elapsed), &args.out);
    Ok(())
}

/// Builds run 0 of the plan with each method, so that a scenario or `[sweep]` that cannot run
/// is bad input (exit 2) found before anything is written.
fn check_first(scenario: &Scenario, plan: &SweepPlan) -> Result<(), Failure> {
    let seed = sim::sweep::run_seed(plan.seed, plan.range.0);
    let (variant, _) = sim::sweep::draw(scenario, seed).map_err(Failure::input)?;
    for &s in &plan.switch {
        let options = s.options(&plan.options);
        sim::simulate::Simulation::untraced(&variant, &options).map_err(|e| match e {
            RunError::Scenario(e) => Failure::input(e),
            other => Failure::runtime(other),
        })?;
    }
    Ok(())
}

fn merge_dirs(args: &SweepArgs) -> Result<(), Failure> {
    let (meta, table) = merge(&args.merge).map_err(Failure::input)?;
    let mut staging = Staging::new();
    staging
        .prepare_dir(&args.out)
        .map_err(|e| Failure::input(format!("--out: {e}")))?;
    stage_sweep(&mut staging, &args.out, &meta, &table, !args.no_plot).map_err(Failure::runtime)?;
    staging.commit().map_err(Failure::runtime)?;
    report(&meta, &table, table.rows.len() as u64, None, &args.out);
    Ok(())
}

/// One line per method on stdout.
#[allow(clippy::print_stdout)]
fn report(
    meta: &SweepMeta,
    table: &SweepTable,
    rows: u64,
    wall: Option<f64>,
    out: &std::path::Path,
) {
    let json: serde_json::Value = sim::sweep::sweep_json(meta, table)
        .ok()
        .and_then(|t| serde_json::from_str(&t).ok())
        .unwrap_or_default();
    let timing = wall.map_or_else(String::new, |w| format!(" in {w:.2} s"));
    let methods = meta.switch.len().max(1) as u64;
    println!(
        "{}: {} runs x {} (= {rows} closed loops){timing}, seed {}; wrote {}",
        meta.scenario,
        rows / methods,
        meta.switch.join(", "),
        meta.seed,
        out.display()
    );
    for m in json["methods"].as_array().into_iter().flatten() {
        println!(
            "  {}: {} runs, {} with a safety h < -1e-9, {} with non-optimal steps, {} chattering, {} within limits; peak |du/dt| p50 {:.4} p99 {:.4} max {:.4} rad/s^2",
            m["switch"].as_str().unwrap_or("?"),
            m["runs"],
            m["runs_unsafe"],
            m["runs_non_optimal"],
            m["runs_chattering"],
            m["runs_limits_ok"],
            m["peak_qddot"]["p50"].as_f64().unwrap_or(0.0),
            m["peak_qddot"]["p99"].as_f64().unwrap_or(0.0),
            m["peak_qddot"]["max"].as_f64().unwrap_or(0.0),
        );
    }
}
