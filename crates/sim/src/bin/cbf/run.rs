//! `cbf run [SCENARIO.toml] [--out DIR] [--backend NAME] [--switch jump|linear|rotate] [--dump-qps FILE]
//! [--no-plot] [--no-replay]`.

use crate::fail::Failure;
use clap::builder::PossibleValuesParser;
use clap::{Args, ValueEnum};
use indicatif::{ProgressBar, ProgressStyle};
use priority::{InsertionForm, TransitionMethod};
use qp_backends::QpRef;
use sim::output::Staging;
use sim::scenario::{embedded, ControllerSpec, Scenario, DEFAULT_SCENARIO, EMBEDDED};
use sim::simulate::{
    stage_outputs, Observer, OutputOptions, RunError, RunOptions, Simulation, OUTPUT_FILES,
};
use sim::summary::Summary;
use std::fs;
use std::io::{self, IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::time::Instant;

#[derive(Debug, Args)]
pub struct RunArgs {
    /// Scenario file (TOML). Without it, the embedded default `paper-fig3` (the paper's
    /// Section IV experiment) runs.
    scenario: Option<PathBuf>,
    /// Output directory, created (with its parents) if missing. The run writes trace.csv,
    /// summary.json, scenario.toml (the scenario's text), fig3.png, fig3.svg and replay.html
    /// (the run in 3-D in a browser) there and touches no other file: each is written to a
    /// hidden temporary file next to it, flushed to disk, and renamed over the old one only once
    /// every output of the run is complete, so a run that fails or is killed leaves the previous
    /// outputs whole. With --no-plot, fig3.png and fig3.svg of an earlier run stay as they were,
    /// with --no-replay its replay.html.
    /// A DIR that is not a directory or cannot be written is refused before the run (exit 2).
    #[arg(long, value_name = "DIR", default_value = "out", verbatim_doc_comment)]
    out: PathBuf,
    /// QP backend (only the compiled-in ones are listed); overrides the scenario's.
    #[arg(long, value_name = "NAME", value_parser = backend_names())]
    backend: Option<String>,
    /// How every priority change moves K(t); overrides the scenario's.
    #[arg(long, value_enum)]
    switch: Option<Switch>,
    /// How inserted tasks use rho(t); overrides the scenario's.
    #[arg(long, value_enum)]
    insertion: Option<Insertion>,
    /// Which controller executes the tasks; overrides the scenario's `controller`.
    #[arg(long, value_enum)]
    controller: Option<ControllerKind>,
    /// Write every QP of the run to FILE, one JSON object per line (the QP format plus "t",
    /// "n_u" and the solution "x"). Any path, inside DIR too (its directory is created if
    /// missing); written like the outputs, to a temporary file renamed at the end.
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
    /// Skip replay.html (the 3-D replay; `cbf replay DIR` makes it later from the outputs).
    #[arg(long)]
    no_replay: bool,
    /// Write 0 in the timing columns (solve_us, step_us) so that trace.csv is byte-identical
    /// between runs of the same scenario.
    #[arg(long)]
    no_timing: bool,
    /// Apply the draws of run seed SEED (a `seed` of `cbf sweep`'s sweep.csv) to the scenario,
    /// as its `[sweep]` table says: the run is that row's variant (with the row's --switch, its
    /// figures are those of the row). summary.json records it as `sweep_seed`.
    #[arg(long, value_name = "SEED")]
    seed: Option<u64>,
}

#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum Switch {
    /// K jumps at the event (discontinuous commands).
    Jump,
    /// Naive entrywise blend of K (passes through an ill-formed K).
    Linear,
    /// Pairwise rows turned through their non-binding directions (well-formed at every t).
    Rotate,
}

impl Switch {
    /// The scenario's value of this flag.
    pub fn spec(self) -> TransitionMethod {
        match self {
            Switch::Jump => TransitionMethod::Jump,
            Switch::Linear => TransitionMethod::Linear,
            Switch::Rotate => TransitionMethod::Rotate,
        }
    }
}

#[derive(Debug, Clone, Copy, ValueEnum)]
enum ControllerKind {
    /// One QP with prioritized slacks (the paper's method).
    Slack,
    /// A strict hierarchy of QPs, one per priority level (the baseline; priority changes
    /// switch it at the event time).
    Hqp,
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
    let scenario = match args.seed {
        None => scenario,
        Some(seed) => sim::sweep::draw(&scenario, seed).map_err(Failure::input)?.0,
    };
    let options = RunOptions {
        backend: args.backend.clone(),
        switch: args.switch.map(Switch::spec),
        insertion: args.insertion.map(|i| match i {
            Insertion::Paper => InsertionForm::Paper,
            Insertion::Inert => InsertionForm::Inert,
        }),
        controller: args.controller.map(|c| match c {
            ControllerKind::Slack => ControllerSpec::Slack,
            ControllerKind::Hqp => ControllerSpec::Hqp,
        }),
        timing: !args.no_timing,
    };
    let hqp = options.controller.unwrap_or(scenario.controller) == ControllerSpec::Hqp;
    if hqp && args.dump_qps.is_some() {
        return Err(Failure::input(
            "--dump-qps: the strict hierarchy solves one QP per level; dumps are of the slack \
             controller's single QP (--controller slack)",
        ));
    }
    // Bad input first (the scenario against its robot), then the places to write, both before
    // the run; only then is anything created on disk.
    let mut simulation = Simulation::new(&scenario, &options).map_err(|e| match e {
        RunError::Scenario(e) => Failure::input(e),
        other => Failure::runtime(other),
    })?;
    let mut staging = Staging::new();
    staging
        .prepare_dir(&args.out)
        .map_err(|e| Failure::input(format!("--out: {e}")))?;
    let dump = match &args.dump_qps {
        None => None,
        Some(target) => Some(stage_dump(&mut staging, target, &args.out)?),
    };
    let mut observer = CliObserver::new(scenario.steps, dump);
    let wall = Instant::now();
    let result = loop {
        match simulation.step(&mut observer) {
            Ok(true) => {}
            Ok(false) => break Ok(()),
            Err(e) => break Err(e),
        }
    };
    let wall_time_s = if args.no_timing {
        0.0
    } else {
        wall.elapsed().as_secs_f64()
    };
    observer.finish_progress();
    result.map_err(Failure::runtime)?;
    let output = simulation.finish(wall_time_s);
    observer.finish_dump()?;
    stage_outputs(
        &mut staging,
        &args.out,
        &scenario,
        &output,
        &OutputOptions {
            plot: !args.no_plot,
            replay: !args.no_replay,
        },
    )
    .map_err(Failure::runtime)?;
    staging.commit().map_err(Failure::runtime)?;

    let s = &output.summary;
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
    let p = &s.priority;
    let kappa = if p.kappa_used < p.kappa {
        format!(
            ", kappa {} lowered to {:.4} for the {} levels of the deepest stack \
             (kappa^(levels - 1) <= {:.0e})",
            p.kappa, p.kappa_used, p.levels, p.max_chain_ratio
        )
    } else {
        String::new()
    };
    let dumped = args
        .dump_qps
        .as_ref()
        .map_or_else(String::new, |d| format!(" and {}", d.display()));
    println!(
        "{}: {} steps ({timing}){kappa}, {solver}, {}, {}; wrote {}{dumped}",
        s.scenario,
        s.steps,
        limits_line(s),
        chatter_line(s),
        args.out.display()
    );
    Ok(())
}

/// What the summary says about chattering and, when it chatters, the conflict behind it.
fn chatter_line(s: &Summary) -> String {
    let c = &s.chatter;
    if !c.chattering {
        return "no chattering".to_owned();
    }
    let joints: Vec<String> = c.joints.iter().map(usize::to_string).collect();
    let most = c.reversals.iter().copied().max().unwrap_or(0);
    let largest = s.max_abs_qdot.iter().copied().fold(0.0, f64::max);
    let mut line = format!(
        "the command chatters: {} {} ({most} reversals from t = {:.3} s, largest |u| {largest:.3} rad/s)",
        if joints.len() == 1 { "joint" } else { "joints" },
        joints.join(", "),
        c.first_reversal_t.unwrap_or(0.0),
    );
    if let Some(w) = &s.worst_conflict {
        line.push_str(&format!(
            ", tasks in conflict: {} against {} (cos {:.3} at t = {:.3} s)",
            w.task, w.with, w.cos, w.t
        ));
    }
    line
}

/// The backend names compiled into this build, for `--backend`'s value list.
pub fn backend_names() -> PossibleValuesParser {
    PossibleValuesParser::new(qp_backends::available_backends().iter().copied())
}

/// What the run's summary says about the robot's limits, in words.
fn limits_line(s: &Summary) -> String {
    let whose = if s.franka_limits_ok.is_some() {
        "the Panda's"
    } else {
        "the robot's"
    };
    let mut line = match &s.first_limit_violation {
        None => {
            let checked: Vec<&str> = s.limits.checked().map(|q| q.as_str()).collect();
            format!("within {whose} limits ({})", checked.join(", "))
        }
        Some(v) => format!(
            "{whose} {} limit broken first at t = {:.3} s: joint {} |{:.4}| > {}",
            v.quantity.as_str(),
            v.t,
            v.joint,
            v.value,
            v.limit
        ),
    };
    if let Some(franka) = s.franka_limits_ok.filter(|&ok| ok != s.limits_ok) {
        let verdict = if franka { "within" } else { "beyond" };
        line.push_str(&format!(" ([robot.limits]; {verdict} the data sheet's)"));
    }
    line
}

/// Stages the `--dump-qps` file: its directory made ready (created if missing), the file not one
/// of the run's own outputs in `out` (prepared already), its temporary file created.
fn stage_dump(
    staging: &mut Staging,
    target: &Path,
    out: &Path,
) -> Result<io::BufWriter<fs::File>, Failure> {
    let bad = |e: &dyn std::fmt::Display| Failure::input(format!("--dump-qps: {e}"));
    let parent = match target.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    staging.prepare_dir(parent).map_err(|e| bad(&e))?;
    if let (Some(name), Ok(dir), Ok(out)) = (
        target.file_name(),
        fs::canonicalize(parent),
        fs::canonicalize(out),
    ) {
        if dir == out && OUTPUT_FILES.iter().any(|f| name == *f) {
            return Err(bad(&format!(
                "'{}' is one of the run's own outputs in --out",
                target.display()
            )));
        }
    }
    let file = staging.create(target).map_err(|e| bad(&e))?;
    Ok(io::BufWriter::new(file))
}

fn load(args: &RunArgs) -> Result<Scenario, Failure> {
    load_scenario(args.scenario.as_deref(), args.scenario_name.as_deref())
}

/// The scenario of a file, or of an embedded name (default `paper-fig3`).
pub fn load_scenario(path: Option<&Path>, name: Option<&str>) -> Result<Scenario, Failure> {
    match (path, name) {
        (Some(path), _) => Scenario::from_file(path).map_err(Failure::input),
        (None, name) => {
            let name = name.unwrap_or(DEFAULT_SCENARIO);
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

/// Progress bar on a terminal, and the `--dump-qps` file (a temporary file of the run's
/// [`Staging`], renamed with the outputs at the end).
struct CliObserver {
    bar: Option<ProgressBar>,
    dump: Option<io::BufWriter<fs::File>>,
}

impl CliObserver {
    fn new(steps: usize, dump: Option<io::BufWriter<fs::File>>) -> Self {
        let bar = (io::stderr().is_terminal() && steps >= 20_000).then(|| {
            let bar = ProgressBar::new(steps as u64);
            if let Ok(style) = ProgressStyle::with_template("{bar:40} {pos}/{len} steps ({eta})") {
                bar.set_style(style);
            }
            bar
        });
        Self { bar, dump }
    }

    fn finish_progress(&mut self) {
        if let Some(bar) = self.bar.take() {
            bar.finish_and_clear();
        }
    }

    /// Flushes the dump into its temporary file.
    fn finish_dump(&mut self) -> Result<(), Failure> {
        if let Some(mut w) = self.dump.take() {
            w.flush()
                .map_err(|e| Failure::runtime(format!("--dump-qps: {e}")))?;
        }
        Ok(())
    }
}

impl Observer for CliObserver {
    fn wants_qps(&self) -> bool {
        self.dump.is_some()
    }

    fn qp(&mut self, t: f64, n_u: usize, qp: &QpRef<'_>, x: &[f64]) -> io::Result<()> {
        if let Some(w) = self.dump.as_mut() {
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
