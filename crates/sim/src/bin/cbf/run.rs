//! `cbf run [SCENARIO.toml] [--out DIR] [--backend NAME] [--switch jump|linear|rotate] [--dump-qps FILE]`.

use crate::fail::Failure;
use clap::{Args, ValueEnum};
use indicatif::{ProgressBar, ProgressStyle};
use qp_backends::QpRef;
use sim::scenario::{embedded, InsertionSpec, Scenario, SwitchSpec, DEFAULT_SCENARIO, EMBEDDED};
use sim::simulate::{run_scenario, write_outputs, Observer, OutputOptions, RunError, RunOptions};
use std::fs;
use std::io::{self, IsTerminal, Write};
use std::path::{Path, PathBuf};

#[derive(Debug, Args)]
pub struct RunArgs {
    /// Scenario file (TOML). Without it, the embedded default `paper-fig3` (the paper's
    /// Section IV experiment) runs.
    scenario: Option<PathBuf>,
    /// Output directory (replaced whole once every file is written).
    #[arg(long, default_value = "out")]
    out: PathBuf,
    /// QP backend (active-set, clarabel); overrides the scenario's.
    #[arg(long)]
    backend: Option<String>,
    /// How every priority change moves K(t); overrides the scenario's.
    #[arg(long, value_enum)]
    switch: Option<Switch>,
    /// How inserted tasks use rho(t); overrides the scenario's.
    #[arg(long, value_enum)]
    insertion: Option<Insertion>,
    /// Write every QP of the run to FILE, one JSON object per line (the QP format plus "t",
    /// "n_u" and the solution "x").
    #[arg(long, value_name = "FILE")]
    dump_qps: Option<PathBuf>,
    /// Run the embedded scenario NAME (see --list).
    #[arg(long, value_name = "NAME", conflicts_with = "scenario")]
    scenario_name: Option<String>,
    /// List the embedded scenarios and exit.
    #[arg(long)]
    list: bool,
    /// Skip fig3.png and fig3.svg.
    #[arg(long)]
    no_plot: bool,
    /// Write 0 in the timing columns (solve_us, step_us) so that trace.csv is byte-identical
    /// between runs of the same scenario.
    #[arg(long)]
    no_timing: bool,
}

#[derive(Debug, Clone, Copy, ValueEnum)]
enum Switch {
    /// K jumps at the event (discontinuous commands).
    Jump,
    /// Naive entrywise blend of K (passes through an ill-formed K).
    Linear,
    /// Pairwise rows turned through their non-binding directions (well-formed at every t).
    Rotate,
}

#[derive(Debug, Clone, Copy, ValueEnum)]
enum Insertion {
    /// The paper's a.u + delta >= rho b.
    Paper,
    /// rho a.u + delta >= rho b: no effect at all before insertion.
    Inert,
}

pub fn run(args: &RunArgs) -> Result<(), Failure> {
    if args.list {
        for s in EMBEDDED {
            let default = if s.name == DEFAULT_SCENARIO {
                " (default)"
            } else {
                ""
            };
            println!("{}{default}: {}", s.name, s.summary);
        }
        return Ok(());
    }
    let scenario = load(args)?;
    let options = RunOptions {
        backend: args.backend.clone(),
        switch: args.switch.map(|s| match s {
            Switch::Jump => SwitchSpec::Jump,
            Switch::Linear => SwitchSpec::Linear,
            Switch::Rotate => SwitchSpec::Rotate,
        }),
        insertion: args.insertion.map(|i| match i {
            Insertion::Paper => InsertionSpec::Paper,
            Insertion::Inert => InsertionSpec::Inert,
        }),
        timing: !args.no_timing,
    };
    let mut observer = CliObserver::new(scenario.steps, args.dump_qps.as_deref())?;
    let result = run_scenario(&scenario, &options, &mut observer);
    observer.finish_progress();
    let output = result.map_err(|e| match e {
        RunError::Scenario(e) => Failure::input(e),
        other => Failure::runtime(other),
    })?;
    let written = write_outputs(
        &args.out,
        &scenario,
        &output,
        &OutputOptions {
            plot: !args.no_plot,
        },
    )
    .map_err(Failure::runtime)?;
    observer.commit_dump()?;
    let s = &output.summary;
    let limits = match s.franka_limits_ok {
        Some(true) => "within the Panda's limits".to_owned(),
        Some(false) => s.first_limit_violation.map_or_else(String::new, |v| {
            format!(
                "Panda limit broken first at t = {:.3} s: joint {} {:?} {:.3} > {}",
                v.t,
                v.joint,
                v.quantity,
                v.value.abs(),
                v.limit
            )
        }),
        None => "no Panda limits checked".to_owned(),
    };
    let solver = match &s.first_fallback {
        None => "every QP solved".to_owned(),
        Some(first) => format!(
            "{} QPs not solved (zero-velocity fallback), the first at t = {:.3} s: {}",
            s.non_optimal_steps, first.t, first.reason
        ),
    };
    let timing = if args.no_timing {
        "timing off".to_owned()
    } else {
        format!(
            "in {:.3} s, step p50 {:.2} us, p99 {:.2} us",
            s.wall_time_s, s.step_time_us.p50, s.step_time_us.p99
        )
    };
    println!(
        "{}: {} steps ({timing}), {solver}, {limits}; wrote {}",
        s.scenario,
        s.steps,
        written.display()
    );
    Ok(())
}

fn load(args: &RunArgs) -> Result<Scenario, Failure> {
    match (&args.scenario, &args.scenario_name) {
        (Some(path), _) => Scenario::from_file(path).map_err(Failure::input),
        (None, name) => {
            let name = name.as_deref().unwrap_or(DEFAULT_SCENARIO);
            let names: Vec<&str> = EMBEDDED.iter().map(|s| s.name).collect();
            let e = embedded(name).ok_or_else(|| {
                Failure::input(format!(
                    "--scenario-name: no embedded scenario '{name}' (embedded: {})",
                    names.join(", ")
                ))
            })?;
            Scenario::from_toml(e.toml, &e.origin(), PathBuf::from("."), e.name)
                .map_err(Failure::input)
        }
    }
}

/// Progress bar on a terminal, and the `--dump-qps` file (written next to its target, renamed at the end).
struct CliObserver {
    bar: Option<ProgressBar>,
    dump: Option<(io::BufWriter<fs::File>, PathBuf, PathBuf)>,
}

impl CliObserver {
    fn new(steps: usize, dump: Option<&Path>) -> Result<Self, Failure> {
        let bar = (io::stderr().is_terminal() && steps >= 20_000).then(|| {
            let bar = ProgressBar::new(steps as u64);
            if let Ok(style) = ProgressStyle::with_template("{bar:40} {pos}/{len} steps ({eta})") {
                bar.set_style(style);
            }
            bar
        });
        let dump = match dump {
            None => None,
            Some(target) => {
                let partial = PathBuf::from(format!("{}.partial", target.display()));
                let file = fs::File::create(&partial).map_err(|e| {
                    Failure::runtime(format!("{}: cannot create: {e}", partial.display()))
                })?;
                Some((io::BufWriter::new(file), partial, target.to_owned()))
            }
        };
        Ok(Self { bar, dump })
    }

    fn finish_progress(&mut self) {
        if let Some(bar) = self.bar.take() {
            bar.finish_and_clear();
        }
    }

    fn commit_dump(&mut self) -> Result<(), Failure> {
        if let Some((mut w, partial, target)) = self.dump.take() {
            let fail = |e: io::Error| Failure::runtime(format!("{}: {e}", target.display()));
            w.flush().map_err(fail)?;
            fs::rename(&partial, &target).map_err(fail)?;
        }
        Ok(())
    }
}

impl Drop for CliObserver {
    fn drop(&mut self) {
        if let Some((_, partial, _)) = self.dump.take() {
            let _ = fs::remove_file(partial);
        }
    }
}

impl Observer for CliObserver {
    fn wants_qps(&self) -> bool {
        self.dump.is_some()
    }

    fn qp(&mut self, t: f64, n_u: usize, qp: &QpRef<'_>, x: &[f64]) -> io::Result<()> {
        if let Some((w, _, _)) = self.dump.as_mut() {
            let mut value = sim::qp_file::to_json_value(qp);
            value["t"] = t.into();
            value["n_u"] = n_u.into();
            value["x"] = x.into();
            serde_json::to_writer(&mut *w, &value)?;
            w.write_all(b"\n")?;
        }
        Ok(())
    }

    fn progress(&mut self, step: usize) {
        if let Some(bar) = &self.bar {
            if step.is_multiple_of(1000) {
                bar.set_position(step as u64);
            }
        }
    }
}
