//! The closed loop: at every control period the controller solves one QP for the command `u`,
//! the trace records the step, and the configuration is integrated (`q' = u`, held over `dt`).
//!
//! Step `k` runs at `t_k = k dt`, `k = 0..steps`; the trace's row `k` holds `q(t_k)` and the
//! command `u(t_k)` computed from it. The loop allocates nothing per step: the controller owns its
//! buffers and the trace is reserved for every step up front.

use crate::build::{build, Built};
use crate::output::{OutputError, Staging};
use crate::plot::{Figure, PlotError};
use crate::replay::{replay_html, ReplayError, REPLAY_FILE, SCENARIO_FILE};
use crate::scenario::{ControllerSpec, EventAction, IntegratorSpec, Scenario, ScenarioError};
use crate::summary::{ConflictSummary, Fallback, PrioritySummary, RunFacts, Summary};
use crate::trace::{StepRecord, Trace, TraceFull};
use cbf_core::StepOutcome;
use qp_backends::QpRef;
use std::io;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Overrides of the scenario's own choices (the CLI's flags).
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct RunOptions {
    /// QP backend name.
    pub backend: Option<String>,
    /// Transition method of every priority change.
    pub switch: Option<priority::TransitionMethod>,
    /// Insertion form.
    pub insertion: Option<priority::InsertionForm>,
    /// The controller (`slack` or `hqp`), over the scenario's `controller`.
    pub controller: Option<ControllerSpec>,
    /// Measure wall times (`false` writes 0 in the timing columns, for byte-identical traces).
    pub timing: bool,
}

/// Watches a run (the CLI's progress bar and `--dump-qps`). Every method has a no-op default.
pub trait Observer {
    /// Whether [`Observer::qp`] should be called (reading the QP costs time).
    fn wants_qps(&self) -> bool {
        false
    }
    /// The QP of the step at `t` (s): its first `n_u` variables are `u`, the rest the slacks in
    /// task order; `x` is the solution the backend returned.
    ///
    /// # Errors
    /// The observer's own I/O errors (they stop the run).
    fn qp(&mut self, t: f64, n_u: usize, qp: &QpRef<'_>, x: &[f64]) -> io::Result<()> {
        let _ = (t, n_u, qp, x);
        Ok(())
    }
    /// Step `step` is done.
    fn progress(&mut self, step: usize) {
        let _ = step;
    }
}

/// An observer that does nothing.
#[derive(Debug, Clone, Copy, Default)]
pub struct NoObserver;

impl Observer for NoObserver {}

/// Why a run stopped.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum RunError {
    /// The scenario cannot be run (bad input).
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// A control step failed (for example the observed point went behind the camera).
    #[error("{origin}: control step at t = {t} s failed: {source}")]
    Step {
        /// The scenario.
        origin: String,
        /// Time of the step, s.
        t: f64,
        /// The controller's error.
        #[source]
        source: cbf_core::StepError,
    },
    /// The observer failed (its I/O).
    #[error("writing the QP dump at t = {t} s: {source}")]
    Observer {
        /// Time of the step, s.
        t: f64,
        /// The I/O error.
        #[source]
        source: io::Error,
    },
    /// The trace was sized too small (an internal error).
    #[error(transparent)]
    Trace(#[from] TraceFull),
}

/// What a run produced.
#[derive(Debug, Clone)]
pub struct RunOutput {
    /// Every step.
    pub trace: Trace,
    /// The summary.
    pub summary: Summary,
    /// Unit of each task's `h`, for the plot legend.
    pub h_units: Vec<&'static str>,
    /// Which tasks have a slack.
    pub soft: Vec<bool>,
}

/// Runs `scenario` to the end.
///
/// # Errors
/// [`RunError::Scenario`] when it cannot be built (bad input); [`RunError::Step`] when a control
/// step fails; [`RunError::Observer`] when the observer does.
pub fn run_scenario(
    scenario: &Scenario,
    options: &RunOptions,
    observer: &mut dyn Observer,
) -> Result<RunOutput, RunError> {
    let mut simulation = Simulation::new(scenario, options)?;
    let wall = Instant::now();
    while simulation.step(observer)? {}
    let wall_time_s = if options.timing {
        wall.elapsed().as_secs_f64()
    } else {
        0.0
    };
    Ok(simulation.finish(wall_time_s))
}

/// A run in progress: the controller, the state and the trace, advanced one control step at a
/// time by [`Simulation::step`] (which allocates nothing).
pub struct Simulation<'s> {
    scenario: &'s Scenario,
    built: Built,
    timing: bool,
    /// Record every step in the trace (`false`: [`Simulation::untraced`]).
    record: bool,
    trace: Trace,
    h: Vec<f64>,
    /// The command of the last step (the stage-1 command with RK4).
    u: Vec<f64>,
    last_step_us: f64,
    last_fallback: bool,
    delta: Vec<f64>,
    q: Vec<f64>,
    stage: Stages,
    k: usize,
    non_optimal_steps: usize,
    first_fallback: Option<Fallback>,
    /// The scenario task of each of the controller's tasks (report order).
    task_of_report: Vec<usize>,
    /// The scenario tasks that are input bounds (their `h` is the input limit margin).
    margin_tasks: Vec<usize>,
    /// The strongest conflict so far: time, task, the task it is against, cos, measure, slack
    /// weight (indices, so that a step allocates nothing).
    worst_conflict: Option<(f64, usize, usize, f64, f64, f64)>,
}

impl std::fmt::Debug for Simulation<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Simulation")
            .field("scenario", &self.scenario.name)
            .field("step", &self.k)
            .field("q", &self.q)
            .finish_non_exhaustive()
    }
}

impl<'s> Simulation<'s> {
    /// Builds the controller and reserves the trace for every step.
    ///
    /// # Errors
    /// [`RunError::Scenario`] when the scenario cannot be built.
    pub fn new(scenario: &'s Scenario, options: &RunOptions) -> Result<Self, RunError> {
        Self::with_recording(scenario, options, true)
    }

    /// Like [`Simulation::new`] but keeps no trace (nothing is reserved for the steps): a caller
    /// reads each step through [`Simulation::last_step`] (the sweeps, which run thousands of
    /// runs). [`Simulation::finish`] then summarises an empty trace.
    ///
    /// # Errors
    /// [`RunError::Scenario`] when the scenario cannot be built.
    pub fn untraced(scenario: &'s Scenario, options: &RunOptions) -> Result<Self, RunError> {
        Self::with_recording(scenario, options, false)
    }

    fn with_recording(
        scenario: &'s Scenario,
        options: &RunOptions,
        record: bool,
    ) -> Result<Self, RunError> {
        let built = build(scenario, options)?;
        let n = scenario.q0.len();
        let names: Vec<String> = scenario.tasks.iter().map(|t| t.name.clone()).collect();
        let m = names.len();
        let (bounds, tasks): (Vec<usize>, Vec<usize>) =
            (0..m).partition(|&i| !scenario.tasks[i].kind.kind().is_task());
        Ok(Self {
            task_of_report: tasks,
            margin_tasks: bounds,
            scenario,
            built,
            timing: options.timing,
            record,
            trace: Trace::new(n, names, if record { scenario.steps } else { 0 }),
            h: vec![0.0; m],
            u: vec![0.0; n],
            last_step_us: 0.0,
            last_fallback: false,
            delta: vec![0.0; m],
            q: scenario.q0.clone(),
            stage: Stages::new(n),
            k: 0,
            non_optimal_steps: 0,
            first_fallback: None,
            worst_conflict: None,
        })
    }

    /// The current configuration (rad / m).
    pub fn q(&self) -> &[f64] {
        &self.q
    }

    /// The trace so far.
    pub fn trace(&self) -> &Trace {
        &self.trace
    }

    /// The step just run (`None` before the first): what its trace row holds, read in place.
    pub fn last_step(&self) -> Option<LastStep<'_>> {
        let k = self.k.checked_sub(1)?;
        Some(LastStep {
            t: k as f64 * self.scenario.dt,
            u: &self.u,
            h: &self.h,
            step_us: self.last_step_us,
            fallback: self.last_fallback,
        })
    }

    /// Steps so far whose QP was not optimal.
    pub fn non_optimal_steps(&self) -> usize {
        self.non_optimal_steps
    }

    /// The limits the summary's `limits_ok` checks the commands against.
    pub fn command_limits(&self) -> &crate::limits::CommandLimits {
        &self.built.limits
    }

    /// The robot is the built-in Panda (the summary then also checks its data sheet's limits).
    pub fn is_panda(&self) -> bool {
        self.built.panda
    }

    /// The transition method word of the run (`jump`, `linear`, `rotate`).
    pub fn switch_word(&self) -> &'static str {
        self.built.switch
    }

    /// Runs the next control step: solve, record, integrate. Returns `false` (doing nothing) once
    /// every step of the scenario has run.
    ///
    /// # Errors
    /// [`RunError::Step`] when the controller fails; [`RunError::Observer`] when the observer does.
    pub fn step(&mut self, observer: &mut dyn Observer) -> Result<bool, RunError> {
        if self.k >= self.scenario.steps {
            return Ok(false);
        }
        let scenario = self.scenario;
        let dt = scenario.dt;
        let t = self.k as f64 * dt;
        let n = self.q.len();
        let step_failed = |t: f64, source| RunError::Step {
            origin: scenario.origin.clone(),
            t,
            source,
        };
        if let Some(hierarchy) = &mut self.built.hierarchy {
            hierarchy.advance(t);
        }
        let start = self.timing.then(Instant::now);
        let info = self.built.step(&self.q, t).map_err(|e| step_failed(t, e))?;
        let step_us = start.map_or(0.0, |s| s.elapsed().as_secs_f64() * 1e6);
        self.last_step_us = step_us;
        self.last_fallback = matches!(info.outcome, StepOutcome::Fallback(_));
        if let StepOutcome::Fallback(reason) = &info.outcome {
            self.non_optimal_steps += 1;
            if self.first_fallback.is_none() {
                // Allocates once, on the first failed step only.
                self.first_fallback = Some(Fallback {
                    t,
                    reason: format!("{reason:?}"),
                });
            }
        }
        let hierarchy = self.built.hierarchy.as_ref().map(|h| &h.hqp);
        let controller = &mut self.built.controller;
        if hierarchy.is_none() && controller.conflict_damping().is_off() {
            // The diagnostics the damping computes anyway, for the summary.
            controller.measure_conflicts();
        }
        let controller = hierarchy.map_or(&*controller, |h| h.controller());
        for (r, report) in controller.reports().enumerate() {
            let i = self.task_of_report[r];
            self.h[i] = report.h_min();
            self.delta[i] = hierarchy.map_or(report.delta, |h| h.delta(r));
            if hierarchy.is_some() {
                continue;
            }
            if let Some(c) = report.conflict {
                if self.worst_conflict.is_none_or(|w| c.measure > w.4) {
                    let with = scenario.tasks.iter().position(|t| t.name == c.with);
                    self.worst_conflict =
                        with.map(|j| (t, i, j, c.cos, c.measure, report.slack_weight));
                }
            }
        }
        let solve_us = if self.timing {
            info.solve_time.as_secs_f64() * 1e6
        } else {
            0.0
        };
        self.u.copy_from_slice(self.built.u());
        if !self.margin_tasks.is_empty() {
            // Input bounds (velocity_limits): the smallest margin of the command, rad/s.
            let inner = match &self.built.hierarchy {
                Some(h) => h.hqp.controller(),
                None => &self.built.controller,
            };
            let margin = (inner.input_limits()).map_or(f64::INFINITY, |l| l.margin(&self.u));
            for &i in &self.margin_tasks {
                self.h[i] = margin;
                self.delta[i] = 0.0;
            }
        }
        if self.record {
            self.trace.record(&StepRecord {
                t,
                q: &self.q,
                u: &self.u,
                h: &self.h,
                delta: &self.delta,
                iterations: info.iterations,
                solve_us,
                step_us,
            })?;
        }
        if observer.wants_qps() && self.built.hierarchy.is_none() {
            let controller = &self.built.controller;
            let qp = controller.last_qp();
            observer
                .qp(t, n, &qp, &controller.last_solution().x)
                .map_err(|source| RunError::Observer { t, source })?;
        }
        match scenario.integrator {
            IntegratorSpec::Euler => {
                for (qj, uj) in self.q.iter_mut().zip(self.built.u()) {
                    *qj += dt * uj;
                }
            }
            IntegratorSpec::Rk4 => {
                // q' = u(q, t) with the QP re-solved at the stages; row k keeps the stage-1 command.
                let stage = &mut self.stage;
                stage.k[0].copy_from_slice(self.built.u());
                for c in 1..4 {
                    let s = if c == 3 { 1.0 } else { 0.5 };
                    for j in 0..n {
                        stage.x[j] = self.q[j] + s * dt * stage.k[c - 1][j];
                    }
                    if let Some(hierarchy) = &mut self.built.hierarchy {
                        hierarchy.advance(t + s * dt);
                    }
                    self.built
                        .step(&stage.x, t + s * dt)
                        .map_err(|e| step_failed(t + s * dt, e))?;
                    stage.k[c].copy_from_slice(self.built.u());
                }
                let k = &stage.k;
                for (j, qj) in self.q.iter_mut().enumerate() {
                    *qj += dt / 6.0 * (k[0][j] + 2.0 * k[1][j] + 2.0 * k[2][j] + k[3][j]);
                }
            }
        }
        self.k += 1;
        observer.progress(self.k);
        Ok(true)
    }

    /// Ends the run: the trace and its summary (`wall_time_s` as measured by the caller).
    pub fn finish(self, wall_time_s: f64) -> RunOutput {
        let controller = if self.built.hierarchy.is_some() {
            "hqp"
        } else {
            "slack"
        };
        let schedule = self.built.controller.prioritization();
        let priority = PrioritySummary {
            kappa: self.scenario.kappa,
            kappa_used: schedule.kappa(),
            levels: schedule.depth(),
            max_chain_ratio: priority::MAX_CHAIN_RATIO,
        };
        let Built {
            backend,
            switch,
            insertion,
            panda,
            limits,
            ..
        } = self.built;
        let name = |i: usize| self.scenario.tasks[i].name.clone();
        let worst_conflict = self
            .worst_conflict
            .map(|(t, i, j, cos, measure, slack_weight)| ConflictSummary {
                t,
                task: name(i),
                with: name(j),
                cos,
                measure,
                slack_weight,
            });
        let facts = RunFacts {
            backend,
            controller,
            switch,
            insertion,
            wall_time_s,
            non_optimal_steps: self.non_optimal_steps,
            first_fallback: self.first_fallback,
            panda,
            limits,
            worst_conflict,
            priority,
        };
        let summary = Summary::new(self.scenario, &self.trace, &facts);
        let h_units = self
            .scenario
            .tasks
            .iter()
            .map(|t| t.kind.h_unit())
            .collect();
        let soft = self.scenario.tasks.iter().map(|t| !t.safety).collect();
        RunOutput {
            trace: self.trace,
            summary,
            h_units,
            soft,
        }
    }
}

/// One control step as [`Simulation::last_step`] shows it.
#[derive(Debug, Clone, Copy)]
pub struct LastStep<'a> {
    /// Time, s.
    pub t: f64,
    /// The command, rad/s.
    pub u: &'a [f64],
    /// `h` of every task, in scenario order (the trace's `h` columns).
    pub h: &'a [f64],
    /// Wall time of the step, microseconds (0 without timing).
    pub step_us: f64,
    /// The QP was not optimal (the controller commanded its fallback).
    pub fallback: bool,
}

/// Runge-Kutta stage buffers (allocated once).
struct Stages {
    x: Vec<f64>,
    k: [Vec<f64>; 4],
}

impl Stages {
    fn new(n: usize) -> Self {
        Self {
            x: vec![0.0; n],
            k: std::array::from_fn(|_| vec![0.0; n]),
        }
    }
}

/// What to write besides the trace, the summary and the scenario.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct OutputOptions {
    /// Draw fig3.png and fig3.svg.
    pub plot: bool,
    /// Write replay.html (the 3-D replay, [`crate::replay`]).
    pub replay: bool,
}

/// An output that could not be produced.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum WriteError {
    /// A file or directory could not be written.
    #[error(transparent)]
    Output(#[from] OutputError),
    /// A figure could not be drawn.
    #[error(transparent)]
    Plot(#[from] PlotError),
    /// The replay could not be made.
    #[error(transparent)]
    Replay(#[from] ReplayError),
}

/// Size of fig3.png in pixels (and of fig3.svg in user units).
pub const FIGURE_SIZE: (u32, u32) = (1400, 1900);

/// The files a run writes into its output directory, and the only ones it ever replaces there
/// (`fig3.png` and `fig3.svg` only with [`OutputOptions::plot`], `replay.html` only with
/// [`OutputOptions::replay`]; `scenario.toml` is the scenario's TOML text as it was read).
/// Every other file of the directory is left alone.
pub const OUTPUT_FILES: [&str; 6] = [
    "trace.csv",
    "summary.json",
    "fig3.png",
    "fig3.svg",
    REPLAY_FILE,
    SCENARIO_FILE,
];

/// Writes `trace.csv`, `summary.json`, `scenario.toml`, (with `plot`) `fig3.png` and
/// `fig3.svg`, and (with `replay`) `replay.html` into `dir`,
/// creating it and its parents if missing: [`stage_outputs`] and [`Staging::commit`]. No other
/// file of `dir` is touched; on failure the previous outputs are left as they were.
///
/// # Errors
/// [`WriteError`] naming the file or directory.
pub fn write_outputs(
    dir: &Path,
    scenario: &Scenario,
    output: &RunOutput,
    options: &OutputOptions,
) -> Result<PathBuf, WriteError> {
    let mut staging = Staging::new();
    staging.prepare_dir(dir)?;
    stage_outputs(&mut staging, dir, scenario, output, options)?;
    staging.commit()?;
    Ok(dir.to_owned())
}

/// Writes the files of [`write_outputs`] into `staging`, as temporary files next to their final
/// names in `dir` (which [`Staging::prepare_dir`] must have made ready); [`Staging::commit`] puts
/// them in place, together with anything else staged (the CLI's `--dump-qps` file).
///
/// # Errors
/// [`WriteError`] naming the file.
pub fn stage_outputs(
    staging: &mut Staging,
    dir: &Path,
    scenario: &Scenario,
    output: &RunOutput,
    options: &OutputOptions,
) -> Result<(), WriteError> {
    let [trace, summary, png, svg, replay, toml] = OUTPUT_FILES.map(|name| dir.join(name));
    staging.write(&trace, |w| output.trace.write_csv(w))?;
    staging.write(&summary, |w| {
        serde_json::to_writer_pretty(&mut *w, &output.summary)?;
        io::Write::write_all(w, b"\n")
    })?;
    staging.write(&toml, |w| {
        io::Write::write_all(w, scenario.source.as_bytes())
    })?;
    let s = &output.summary;
    let title = format!(
        "{}: switch = {}, insertion = {}, backend = {}",
        s.scenario, s.switch, s.insertion, s.backend
    );
    if options.replay {
        let name = trace.display().to_string();
        let page = replay_html(scenario, &output.trace, &name, &title)?;
        staging.write(&replay, |w| io::Write::write_all(w, page.as_bytes()))?;
    }
    if options.plot {
        let events = scenario
            .events
            .iter()
            .map(|e| {
                let name = |i: usize| scenario.tasks[i].name.as_str();
                let label = match e.action {
                    EventAction::Insert { task, .. } => format!("insert {}", name(task)),
                    EventAction::Remove { task } => format!("remove {}", name(task)),
                    EventAction::Swap { a, b } => format!("swap {} / {}", name(a), name(b)),
                };
                (e.t, label)
            })
            .collect();
        let figure =
            Figure::from_trace(&title, &output.trace, &output.h_units, &output.soft, events);
        for (target, svg) in [(&png, false), (&svg, true)] {
            let temp = staging.create_path(target)?;
            if svg {
                figure.write_svg(&temp, FIGURE_SIZE)?;
            } else {
                figure.write_png(&temp, FIGURE_SIZE)?;
            }
        }
    }
    Ok(())
}
