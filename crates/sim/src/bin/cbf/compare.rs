//! `cbf compare [--runs N] [--seed S] [--out DIR] [--threads T]`: the slack controller with
//! `rotate` and with `jump` against the strict hierarchy of QPs (`hqp`), on the embedded
//! `conflict` and `paper-fig3` scenarios, each as written and over N randomized variants (their
//! `[sweep]` tables); one Markdown table, printed and written to DIR/comparison.md.

use crate::fail::Failure;
use crate::sweep::prepare_parallel;
use clap::Args;
use sim::build::final_levels;
use sim::scenario::{embedded, Scenario, SweepMethod};
use sim::simulate::{RunError, RunOptions};
use sim::sweep::{run_sweep, run_variant, Quantiles, RunFigures, RunRow, SweepPlan};
use std::fmt::Write as _;
use std::path::PathBuf;

#[derive(Debug, Args)]
pub struct CompareArgs {
    /// Randomized variants of each scenario (each run with every method).
    #[arg(long, value_name = "N", default_value_t = 1000)]
    runs: u64,
    /// The sweeps' seed.
    #[arg(long, value_name = "S", default_value_t = 0)]
    seed: u64,
    /// Output directory (created if missing): comparison.md, written through a hidden temporary
    /// file renamed at the end; no other file there is touched.
    #[arg(long, value_name = "DIR", default_value = "compare-out")]
    out: PathBuf,
    /// Worker threads (default: all cores).
    #[arg(long, value_name = "T")]
    threads: Option<usize>,
}

const SCENARIOS: [&str; 2] = ["conflict", "paper-fig3"];
const METHODS: [SweepMethod; 3] = [SweepMethod::Rotate, SweepMethod::Jump, SweepMethod::Hqp];

pub fn compare(args: &CompareArgs) -> Result<(), Failure> {
    if args.runs == 0 {
        return Err(Failure::input("--runs: must be at least 1"));
    }
    if args.threads == Some(0) {
        return Err(Failure::input("--threads: must be at least 1"));
    }
    let (mut staging, pool) = prepare_parallel(&args.out, args.threads)?;
    let options = RunOptions {
        timing: true,
        ..RunOptions::default()
    };
    let mut table = String::new();
    let _ = writeln!(
        table,
        "| scenario | method | higher \\|h\\| at the end | lower \\|h\\| at the end | peak \\|du/dt\\| rad/s^2 (at t s) | Panda limits | {n} variants: higher \\|h\\| p50 | lower \\|h\\| p50 | peak \\|du/dt\\| p50 / p99 | within the Panda's limits | a safety h < -1e-9, non-optimal steps | step us p50 / p99 |",
        n = args.runs
    );
    let _ = writeln!(table, "|---|---|---|---|---|---|---|---|---|---|---|---|");
    for name in SCENARIOS {
        let scenario = embedded(name)
            .expect("an embedded scenario")
            .load()
            .map_err(Failure::input)?;
        let levels = final_levels(&scenario);
        let (Some(top), Some(bottom)) = (
            levels.first().and_then(|l| l.first().copied()),
            levels.last().and_then(|l| l.first().copied()),
        ) else {
            return Err(Failure::input(format!("{name}: no soft task at the end")));
        };
        let soft_index = |task: usize| scenario.tasks[..task].iter().filter(|t| !t.safety).count();
        let (top, bottom) = (soft_index(top), soft_index(bottom));
        let plan = SweepPlan {
            runs: args.runs,
            seed: args.seed,
            range: (0, args.runs),
            switch: METHODS.to_vec(),
            options: options.clone(),
        };
        let rows = pool
            .install(|| run_sweep(&scenario, &plan, &|| {}))
            .map_err(|e| Failure::runtime(&e))?;
        for method in METHODS {
            let nominal =
                run_variant(&scenario, &method.options(&options)).map_err(|e: RunError| {
                    Failure::runtime(format!("{name} ({}): {e}", method.word()))
                })?;
            let mine: Vec<&RunRow> = rows.iter().filter(|r| r.switch == method.word()).collect();
            row(&mut table, &scenario, method, &nominal, &mine, top, bottom);
        }
    }
    let path = args.out.join("comparison.md");
    let text = format!(
        "Measured with `cbf compare --runs {} --seed {}` (slack controller with `rotate` and `jump`, \
         the strict hierarchy `hqp`; each scenario as written, then over its randomized variants).\n\n{table}",
        args.runs, args.seed
    );
    staging
        .write(&path, |w| std::io::Write::write_all(w, text.as_bytes()))
        .map_err(Failure::runtime)?;
    staging.commit().map_err(Failure::runtime)?;
    print!("{table}");
    println!("wrote {}", path.display());
    Ok(())
}

/// One row: the scenario as written (`nominal`) and its variants (`rows`).
fn row(
    table: &mut String,
    scenario: &Scenario,
    method: SweepMethod,
    nominal: &RunFigures,
    rows: &[&RunRow],
    top: usize,
    bottom: usize,
) {
    let h = |f: &RunFigures, i: usize| f.soft_h_final[i].1.abs();
    let panda = |f: &RunFigures| f.franka_limits_ok.unwrap_or(f.limits_ok);
    let mut higher: Vec<f64> = rows.iter().map(|r| h(&r.figures, top)).collect();
    let mut lower: Vec<f64> = rows.iter().map(|r| h(&r.figures, bottom)).collect();
    let mut peak: Vec<f64> = rows.iter().map(|r| r.figures.peak_qddot.value).collect();
    let mut p50: Vec<f64> = rows.iter().map(|r| r.figures.step_p50_us).collect();
    let mut p99: Vec<f64> = rows.iter().map(|r| r.figures.step_p99_us).collect();
    let ok = rows.iter().filter(|r| panda(&r.figures)).count();
    let unsafe_runs = (rows.iter())
        .filter(|r| (r.figures.safety_h_min.iter()).any(|&(_, h, _)| h.is_nan() || h < -1e-9))
        .count();
    let failed_runs = (rows.iter())
        .filter(|r| r.figures.non_optimal_steps > 0)
        .count();
    // Nearest-rank quantiles, as sweep.json's.
    let q = |v: &mut Vec<f64>, p: f64| {
        let of = Quantiles::of(v);
        if p >= 0.99 {
            of.p99
        } else {
            of.p50
        }
    };
    let _ = writeln!(
        table,
        "| {} | {} | {:.2e} ({}) | {:.2e} ({}) | {:.3} ({:.3}) | {} | {:.2e} | {:.2e} | {:.3} / {:.3} | {} / {} | {} runs, {} runs | {:.2} / {:.2} |",
        scenario.name,
        if method == SweepMethod::Hqp { "hqp".to_owned() } else { format!("slack, {}", method.word()) },
        h(nominal, top),
        nominal.soft_h_final[top].0,
        h(nominal, bottom),
        nominal.soft_h_final[bottom].0,
        nominal.peak_qddot.value,
        nominal.peak_qddot.t,
        if panda(nominal) { "kept" } else { "broken" },
        q(&mut higher, 0.5),
        q(&mut lower, 0.5),
        q(&mut peak, 0.5),
        q(&mut peak, 0.99),
        ok,
        rows.len(),
        unsafe_runs,
        failed_runs,
        q(&mut p50, 0.5),
        q(&mut p99, 0.5),
    );
}
