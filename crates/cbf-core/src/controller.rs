//! The controller: tasks + `K(t)` + `rho(t)` turned into one QP per step (paper eq. 12 / 13) and
//! solved by any [`QpSolver`].

use std::ops::Range;
use std::time::{Duration, Instant};

use priority::{Event, InsertionForm, LiveSchedule, Prioritization, PriorityError, RedundantRows};
use qp_backends::{QpDims, QpError, QpRef, QpSolution, QpSolver, QpStatus, RowMajor};

use crate::class_k::ClassK;
use crate::conflict::{
    priority_degrees, ChainGains, Conflict, ConflictDamping, ConflictState, SoftRow,
};
use crate::error::{
    all_finite, check_finite_eval, check_positive, first_non_finite, ConfigError, EvalError,
    StepError, TargetError,
};
use crate::input_limits::InputLimits;
use crate::report::{FallbackReason, RowsView, StepInfo, StepOutcome, TaskReport};
use crate::system::{ControlAffine, Structure};
use crate::task::{Criticality, Task, TaskRowsMut};
use crate::well_formed::check_k;

/// Collects the system, the named tasks (in order) and the weights; [`ControllerBuilder::build`]
/// then sizes every buffer and sets the solver up.
pub struct ControllerBuilder<S> {
    system: S,
    names: Vec<String>,
    tasks: Vec<Box<dyn Task<S>>>,
    slack_weight: f64,
    conflict_damping: ConflictDamping,
    input_weights: Option<Vec<f64>>,
    input_limits: Option<InputLimits>,
    check_time: f64,
    time_solves: bool,
    warm_start: bool,
}

impl<S: ControlAffine> ControllerBuilder<S> {
    /// Starts a controller for `system`, with slack weight `l = 1` and unit input weights.
    pub fn new(system: S) -> Self {
        Self {
            system,
            names: Vec::new(),
            tasks: Vec::new(),
            slack_weight: 1.0,
            conflict_damping: ConflictDamping::recommended(),
            input_weights: None,
            input_limits: None,
            check_time: 0.0,
            time_solves: false,
            warm_start: true,
        }
    }

    /// Appends a task named `name`. A soft task is bound to the prioritization's column of the
    /// same name when the controller is built (the order of the calls does not matter).
    pub fn task(mut self, name: impl Into<String>, task: impl Task<S> + 'static) -> Self {
        self.names.push(name.into());
        self.tasks.push(Box::new(task));
        self
    }

    /// Appends an already boxed task (for task lists built at run time).
    pub fn boxed_task(mut self, name: impl Into<String>, task: Box<dyn Task<S>>) -> Self {
        self.names.push(name.into());
        self.tasks.push(task);
        self
    }

    /// The slack weight `l > 0` of the cost `|u|_W^2 + l |delta|^2`.
    pub fn slack_weight(mut self, l: f64) -> Self {
        self.slack_weight = l;
        self
    }

    /// The conflict damping of the slack weights ([`ConflictDamping`]): while a soft task's
    /// rows turn against those of the tasks above it (nearly cancelled by them), its slack
    /// weight and those of the tasks below it are lowered from `l` towards `floor l`; the
    /// tasks above keep `l`. That keeps the command bounded and smooth where tasks conflict,
    /// and the higher task accurate. Default [`ConflictDamping::recommended`] (`floor = 1e-4`,
    /// `onset = 1`, `rate = 50` 1/s: docs/method.md#conflicts-and-the-conflict-damping);
    /// [`ConflictDamping::off`] keeps `l` everywhere (the paper's QP).
    pub fn conflict_damping(mut self, damping: ConflictDamping) -> Self {
        self.conflict_damping = damping;
        self
    }

    /// A diagonal input weight `W` (length `n_u`, entries > 0) of the cost `u' W u + l |delta|^2`.
    pub fn input_weights(mut self, w: impl Into<Vec<f64>>) -> Self {
        self.input_weights = Some(w.into());
        self
    }

    /// Hard bounds `|u_i| <= max_i` on the input ([`InputLimits`]; for the velocity-resolved
    /// arm, joint velocity limits), merged with the single-input safety bounds at every step
    /// (docs/method.md#input-limits). Their length is checked against `n_u` by
    /// [`ControllerBuilder::build`].
    pub fn input_limits(mut self, limits: InputLimits) -> Self {
        self.input_limits = Some(limits);
        self
    }

    /// The time at which `K(t)` is checked for well-formedness when building (default 0 s).
    pub fn check_k_at(mut self, t: f64) -> Self {
        self.check_time = t;
        self
    }

    /// Whether [`Controller::step`] measures the wall time of its QP solve into
    /// [`StepInfo::solve_time`] (default `false`: the two clock reads per step cost a noticeable
    /// share of a warm solve; left off, `solve_time` is zero).
    pub fn time_solves(mut self, on: bool) -> Self {
        self.time_solves = on;
        self
    }

    /// Whether each QP solve starts from the previous step's active set (default `true`). The
    /// controller warm-starts when this is on and the backend says it can
    /// ([`QpSolver::supports_warm_start`], read once by [`ControllerBuilder::build`]); after a
    /// failed step the next solve starts cold. Off, or on a backend without warm starts (an
    /// interior-point method), every solve starts cold.
    pub fn warm_start(mut self, on: bool) -> Self {
        self.warm_start = on;
        self
    }

    /// Builds the controller: checks every task against the system, binds every soft task to the
    /// prioritization's column of the same name (its slack is that column of `K`), checks
    /// `K(t0)` well-formed, sizes all buffers and creates the solver.
    ///
    /// # Errors
    /// Any [`ConfigError`]: empty or duplicate names, dimension mismatches, `l <= 0`, bad weights,
    /// a soft task the prioritization does not name ([`ConfigError::UnprioritizedTask`]) or a
    /// name it ranks that is no soft task ([`ConfigError::NotASoftTask`]), an ill-formed `K`, or
    /// the backend refusing its settings.
    pub fn build<Q: QpSolver, P: Prioritization>(
        mut self,
        prioritization: P,
        settings: Q::Settings,
    ) -> Result<Controller<S, Q, P>, ConfigError> {
        check_positive("slack weight l", self.slack_weight)?;
        let n_x = self.system.state_dim();
        let n_u = self.system.input_dim();
        let kinematic = self.system.structure() == Structure::Kinematic;
        if kinematic && n_x != n_u {
            return Err(ConfigError::Dimension {
                what: "kinematic system input dimension (= state dimension)",
                expected: n_x,
                got: n_u,
            });
        }
        let input_weights = self.input_weights.take().unwrap_or_else(|| vec![1.0; n_u]);
        if input_weights.len() != n_u {
            return Err(ConfigError::Dimension {
                what: "input weights",
                expected: n_u,
                got: input_weights.len(),
            });
        }
        for &w in &input_weights {
            check_positive("input weight", w)?;
        }
        if let Some(limits) = &self.input_limits {
            if limits.max().len() != n_u {
                return Err(ConfigError::Dimension {
                    what: "input limits",
                    expected: n_u,
                    got: limits.max().len(),
                });
            }
        }
        self.check_names()?;

        let mut layout = Vec::with_capacity(self.tasks.len());
        let (mut n_rows, mut n_soft, mut n_dense) = (0, 0, 0);
        let mut bound_rows = Vec::new();
        for (task, name) in self.tasks.iter_mut().zip(&self.names) {
            task.setup(&self.system).map_err(|e| ConfigError::Task {
                task: name.clone(),
                source: Box::new(e),
            })?;
            if let Some(limits) = &self.input_limits {
                task.limit_inputs(limits.max());
            }
            let count = task.n_rows();
            if count == 0 {
                return Err(ConfigError::NoRows { task: name.clone() });
            }
            // A soft task's slack is the prioritization's column of the same name.
            let soft = match task.criticality() {
                Criticality::Soft => {
                    let column = prioritization.tasks().index_of(name).ok_or_else(|| {
                        ConfigError::UnprioritizedTask {
                            task: name.clone(),
                            known: prioritization.tasks().names().join(", "),
                        }
                    })?;
                    n_soft += 1;
                    Some(column)
                }
                Criticality::Safety => None,
            };
            let single = task
                .single_state_rows()
                .filter(|_| kinematic && soft.is_none());
            match single {
                Some(indices) => {
                    if indices.len() != count {
                        let source = Box::new(ConfigError::Dimension {
                            what: "single-state row indices",
                            expected: count,
                            got: indices.len(),
                        });
                        return Err(ConfigError::Task {
                            task: name.clone(),
                            source,
                        });
                    }
                    if let Some(&index) = indices.iter().find(|&&i| i >= n_x) {
                        let source = Box::new(ConfigError::IndexOutOfRange {
                            what: "single-state row index",
                            index,
                            size: n_x,
                        });
                        return Err(ConfigError::Task {
                            task: name.clone(),
                            source,
                        });
                    }
                    bound_rows.extend(indices.iter().enumerate().map(|(r, &j)| (n_rows + r, j)));
                }
                None => n_dense += count,
            }
            layout.push(TaskLayout {
                rows: n_rows..n_rows + count,
                soft,
            });
            n_rows += count;
        }

        // Every column must belong to a soft task (the names are unique on both sides, so the
        // binding is then one to one and n_soft = n_tasks).
        for (column, name) in prioritization.tasks().names().iter().enumerate() {
            if !layout.iter().any(|lay| lay.soft == Some(column)) {
                let what = if self.names.contains(name) {
                    "a safety task (safety tasks have no slack and no priority)"
                } else {
                    "no task of the controller"
                };
                return Err(ConfigError::NotASoftTask {
                    name: name.clone(),
                    what,
                });
            }
        }
        debug_assert_eq!(n_soft, prioritization.n_tasks());
        let n_k = prioritization.n_rows();
        let mut k = vec![0.0; n_k * n_soft];
        prioritization.k_at(self.check_time, &mut k);
        check_k(&k, n_k, n_soft, self.check_time)?;

        let n_z = n_u + n_soft;
        let m = n_dense + n_k;
        let dims = QpDims {
            n: n_z,
            m_ineq: m,
            m_eq: 0,
        };
        let solver = Q::new(dims, settings)?;
        let warm = match (
            self.warm_start && solver.supports_warm_start(),
            solver.continues_from_last_solve(),
        ) {
            (false, _) => WarmMode::Cold,
            (true, false) => WarmMode::HandBack,
            (true, true) => WarmMode::Continue,
        };

        let mut p = vec![0.0; n_z * n_z];
        for (i, w) in input_weights
            .iter()
            .chain(std::iter::repeat_n(&self.slack_weight, n_soft))
            .enumerate()
        {
            p[i * n_z + i] = 2.0 * w;
        }
        let mut bound_input = vec![None; n_rows];
        for &(r, j) in &bound_rows {
            bound_input[r] = Some(j);
        }
        let dense_rows: Vec<_> = (layout.iter())
            .flat_map(|lay| lay.rows.clone().map(|r| (r, lay.soft)))
            .filter(|&(r, _)| bound_input[r].is_none())
            .collect();
        // The slack columns of G: -1 for the rows of soft tasks (the rest is written per step).
        let mut g = vec![0.0; m * n_z];
        for (qp_row, &(_, soft)) in dense_rows.iter().enumerate() {
            if let Some(s) = soft {
                g[qp_row * n_z + n_u + s] = -1.0;
            }
        }
        let has_bounds = !bound_rows.is_empty() || self.input_limits.is_some();
        let insertion = prioritization.insertion_form();
        let soft_rows: Vec<SoftRow> = (layout.iter())
            .filter_map(|lay| lay.soft.map(|slack| (lay.rows.clone(), slack)))
            .flat_map(|(rows, slack)| rows.map(move |row| SoftRow { row, slack }))
            .collect();
        Ok(Controller {
            slack_weight: self.slack_weight,
            damping: self.conflict_damping,
            ln_floor: self.conflict_damping.floor().ln(),
            conflict: ConflictState::new(n_soft, soft_rows.len()),
            weight_factor: vec![1.0; n_soft],
            slack_scale: vec![1.0; n_soft],
            above: vec![0.0; n_soft * n_soft],
            ln_chain_gain: vec![0.0; n_soft],
            ln_factor: vec![0.0; n_soft],
            chain_gains: ChainGains::new(n_soft, n_k),
            slack_columns_stale: false,
            damping_time: None,
            soft_rows,
            time_solves: self.time_solves,
            system: self.system,
            solver,
            prioritization,
            insertion,
            names: self.names,
            tasks: self.tasks,
            layout,
            bound_input,
            dense_rows,
            bound_rows,
            n_x,
            n_u,
            n_soft,
            n_dense,
            n_k,
            kinematic,
            f: vec![0.0; if kinematic { 0 } else { n_x }],
            g_sys: vec![0.0; if kinematic { 0 } else { n_x * n_u }],
            dh_dx: vec![0.0; if kinematic { 0 } else { n_rows * n_x }],
            a: vec![0.0; n_rows * n_u],
            b: vec![0.0; n_rows],
            h: vec![0.0; n_rows],
            dh_dt: vec![0.0; n_rows],
            k,
            // Read, with K, by the first step (no steady span is known yet).
            rho: vec![1.0; n_soft],
            steady: None,
            k_rows_stale: true,
            redundant: RedundantRows::new(n_k, n_soft),
            last_time: None,
            p,
            q: vec![0.0; n_z],
            g,
            h_qp: vec![0.0; m],
            lb: vec![f64::NEG_INFINITY; if has_bounds { n_z } else { 0 }],
            ub: vec![f64::INFINITY; if has_bounds { n_z } else { 0 }],
            solution: QpSolution::new(dims),
            u: vec![0.0; n_u],
            delta: vec![0.0; n_soft],
            warm,
            warm_valid: false,
            input_limits: self.input_limits.take(),
            has_bounds,
        })
    }

    fn check_names(&self) -> Result<(), ConfigError> {
        for (index, name) in self.names.iter().enumerate() {
            if name.is_empty() {
                return Err(ConfigError::EmptyTaskName { index });
            }
            if self.names[..index].contains(name) {
                return Err(ConfigError::DuplicateTaskName { name: name.clone() });
            }
        }
        Ok(())
    }
}

#[derive(Debug, Clone)]
pub(crate) struct TaskLayout {
    /// The task's rows in the controller's row buffers.
    pub(crate) rows: Range<usize>,
    /// Its slack index (soft tasks).
    pub(crate) soft: Option<usize>,
}

/// How the controller warm-starts its backend, chosen once at build from the switch
/// ([`ControllerBuilder::warm_start`]) and the backend's answers.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum WarmMode {
    /// Every solve starts cold ([`QpSolver::reset_warm_start`] before each).
    Cold,
    /// After a solved step, the solution is handed back ([`QpSolver::warm_start_from`]).
    HandBack,
    /// [`QpSolver::continues_from_last_solve`]: the solution of a solved step need not be handed
    /// back (it is the solver's own, unchanged: the controller never writes it).
    Continue,
}

/// The multi-task CBF controller (paper eq. 12 / 13, docs/method.md).
///
/// Each [`Controller::step`] builds, for `z = (u, delta)` (`delta` one slack per soft task, in
/// the order of the prioritization's columns, [`priority::Prioritization::tasks`]):
///
/// ```text
/// minimize    u' W u + l |delta|^2
/// subject to  a_r . u + delta_m >= rho_m b_r          soft task m, row r (InsertionForm::Paper)
///             rho_m a_r . u + delta_m >= rho_m b_r    soft task m, row r (InsertionForm::Inert)
///             a_r . u >= b_r                          safety rows (single-variable ones as bounds)
///             K(t) delta <= 0
/// ```
///
/// with `a_r = dh_r/dx g`, `b_r = -(dh_r/dt + dh_r/dx f + gamma(h_r))`. Every buffer is sized by
/// the builder; `step` does not allocate.
///
/// **When the QP fails** (the backend returns an error or a status other than `Optimal`, the solution
/// is not finite, or the safety bounds contradict each other), `step` still returns `Ok`: the
/// command is the system's [`ControlAffine::fallback_input`] (zero velocity for the kinematic
/// system), all slacks read 0, and [`StepInfo::outcome`] says [`StepOutcome::Fallback`] with the
/// reason. The command is never NaN. `Err` is reserved for bad input (wrong-size or non-finite
/// state or time, a task that cannot be evaluated, a non-finite `K(t)` / `rho(t)`).
///
/// `K(t)` and `rho(t)` are read, checked and written into the QP by the first step, and again
/// by each step whose time leaves the [`Prioritization::steady_span`] of the last read (for a
/// [`priority::Schedule`], at each transition and on every step of one; for a
/// [`priority::FixedPriority`], never).
pub struct Controller<S, Q, P> {
    /// Whether `step` measures the solve's wall time.
    time_solves: bool,
    /// The slack weight `l`.
    slack_weight: f64,
    /// The alignment-dependent slack weight rule.
    damping: ConflictDamping,
    /// `ln floor` of the conflict damping (kept with it, not taken every step).
    ln_floor: f64,
    /// The conflicts of the last step.
    conflict: ConflictState,
    /// `f_i = l_i / l` per slack at the last step.
    weight_factor: Vec<f64>,
    /// `1 / sqrt(f_i)` per slack: the QP's slack variables are `sigma_i = sqrt(f_i) delta_i`
    /// (see [`Controller::update_slack_weights`]).
    slack_scale: Vec<f64>,
    /// How far each soft task is above each other in `K` (`n_soft x n_soft`, read with `K`
    /// while the rule is on).
    above: Vec<f64>,
    /// `ln A_i`, how much the tasks below each soft task make its slack dearer (see
    /// `ChainGains`).
    ln_chain_gain: Vec<f64>,
    /// `ln f_i` per slack.
    ln_factor: Vec<f64>,
    /// Scratch of the chain gains.
    chain_gains: ChainGains,
    /// Whether the slack columns of `G` must be written again (the scales changed).
    slack_columns_stale: bool,
    /// The latest time the factors were updated at.
    damping_time: Option<f64>,
    /// Every row of a soft task, with its slack.
    soft_rows: Vec<SoftRow>,
    /// The prioritization's steady span ([`Prioritization::steady_span`]) at the last time it
    /// was read: while a step's time is in it, `K`, `rho` and the rows of `K` in `G` are left as
    /// they are.
    steady: Option<Range<f64>>,
    /// Whether `K` was read since its rows were last written into `G` (they are written with the
    /// rest of the QP, so that a step that fails before leaves `G` as the last assembled QP).
    k_rows_stale: bool,
    /// Finds the rows of `K` that cannot bind: their right-hand side in the QP is `+inf`, which
    /// the backends leave out (a chain at rest keeps its `L - 1` neighbour relations of the
    /// `n (n - 1) / 2` pairwise rows).
    redundant: RedundantRows,
    /// The time of the latest step whose input was valid (live events may not start before it).
    last_time: Option<f64>,
    pub(crate) system: S,
    solver: Q,
    prioritization: P,
    insertion: InsertionForm,
    names: Vec<String>,
    tasks: Vec<Box<dyn Task<S>>>,
    pub(crate) layout: Vec<TaskLayout>,
    /// Per row, the input it bounds (single-variable safety rows passed as bounds), else `None`
    /// (a row of `G`).
    bound_input: Vec<Option<usize>>,
    /// The row behind each row of `G` (the rows not passed as bounds), in order, with the slack
    /// of its task (soft tasks).
    dense_rows: Vec<(usize, Option<usize>)>,
    /// `(row, input index)` of every row passed as a bound.
    pub(crate) bound_rows: Vec<(usize, usize)>,
    n_x: usize,
    pub(crate) n_u: usize,
    pub(crate) n_soft: usize,
    n_dense: usize,
    n_k: usize,
    kinematic: bool,
    f: Vec<f64>,
    g_sys: Vec<f64>,
    dh_dx: Vec<f64>,
    pub(crate) a: Vec<f64>,
    pub(crate) b: Vec<f64>,
    h: Vec<f64>,
    dh_dt: Vec<f64>,
    k: Vec<f64>,
    rho: Vec<f64>,
    pub(crate) p: Vec<f64>,
    q: Vec<f64>,
    g: Vec<f64>,
    h_qp: Vec<f64>,
    lb: Vec<f64>,
    ub: Vec<f64>,
    solution: QpSolution,
    u: Vec<f64>,
    delta: Vec<f64>,
    warm: WarmMode,
    warm_valid: bool,
    /// The hard bounds on `u`, if any.
    pub(crate) input_limits: Option<InputLimits>,
    /// Whether the QP has variable bounds (single-input safety rows or input limits).
    pub(crate) has_bounds: bool,
}

impl<S: ControlAffine, Q: QpSolver, P: Prioritization> Controller<S, Q, P> {
    /// One control step at state `x` (length `n_x`) and time `t` (s): evaluates every task, builds
    /// the QP, solves it and fills `u`, the slacks and the tasks' `h` (the rows' values and active
    /// flags are computed when [`Controller::report`] is read).
    ///
    /// # Errors
    /// [`StepError`] for bad input; solver trouble is *not* an error (see the type's docs).
    pub fn step(&mut self, x: &[f64], t: f64) -> Result<StepInfo, StepError> {
        self.assemble(x, t)?;
        self.update_slack_weights(t);
        if let Err(reason) = self.fill_qp() {
            self.fallback(x);
            return Ok(StepInfo {
                outcome: StepOutcome::Fallback(reason),
                iterations: 0,
                solve_time: Duration::ZERO,
            });
        }
        let started = self.time_solves.then(Instant::now);
        let result = self.solve();
        let solve_time = started.map_or(Duration::ZERO, |s| s.elapsed());
        let (outcome, iterations) = match result {
            Ok(info)
                if info.status == QpStatus::Optimal
                    && first_non_finite(&self.solution.x).is_none() =>
            {
                self.u.copy_from_slice(&self.solution.x[..self.n_u]);
                if let Some(limits) = &self.input_limits {
                    // The backend meets bounds to its tolerance: the limits hold exactly.
                    limits.clamp(&mut self.u);
                }
                for ((d, &sigma), &scale) in self
                    .delta
                    .iter_mut()
                    .zip(&self.solution.x[self.n_u..])
                    .zip(&self.slack_scale)
                {
                    *d = scale * sigma;
                }
                self.warm_valid = true;
                (StepOutcome::Solved, info.iterations)
            }
            Ok(info) => {
                self.fallback(x);
                let reason = if info.status == QpStatus::Optimal {
                    FallbackReason::NonFiniteSolution
                } else {
                    FallbackReason::Status(info.status)
                };
                (StepOutcome::Fallback(reason), info.iterations)
            }
            Err(e) => {
                self.fallback(x);
                (StepOutcome::Fallback(FallbackReason::Solver(e)), 0)
            }
        };
        Ok(StepInfo {
            outcome,
            iterations,
            solve_time,
        })
    }

    /// The first half of [`Controller::step`]: checks the input, reads `K(t)` and `rho(t)`,
    /// evaluates every task and forms its rows `a_r . u >= b_r` (checked finite). The strict
    /// hierarchy ([`crate::HqpController`]) solves its own QPs from these rows.
    #[inline]
    pub(crate) fn assemble(&mut self, x: &[f64], t: f64) -> Result<(), StepError> {
        self.check_input(x, t)?;
        self.last_time = Some(self.last_time.map_or(t, |last| last.max(t)));
        self.system.prepare(x).map_err(StepError::System)?;
        if !self.kinematic {
            self.system.drift(x, &mut self.f);
            self.system.input_matrix(x, &mut self.g_sys);
            check_finite_eval("drift f(x)", &self.f).map_err(StepError::System)?;
            check_finite_eval("input matrix g(x)", &self.g_sys).map_err(StepError::System)?;
        }
        if !self.steady.as_ref().is_some_and(|span| span.contains(&t)) {
            self.read_prioritization(t)?;
        }
        for i in 0..self.tasks.len() {
            self.evaluate_task(i, x, t)
                .map_err(|source| StepError::Task {
                    task: self.names[i].clone(),
                    source,
                })?;
        }
        // h is checked finite in one pass before any class-K function sees it; the rows are then
        // formed, and dh/dx and the right-hand sides checked in one pass each. `b = -(dh/dt +
        // dh/dx f + gamma(h))` is finite only if dh/dt is, so dh/dt needs no pass of its own.
        // Only when a check fails is each task checked field by field before its rows are
        // formed, so that the error names the first bad task and field.
        let h_finite = all_finite(&self.h);
        if h_finite {
            self.form_all_rows();
        }
        let dh_dx = if self.kinematic { &self.a } else { &self.dh_dx };
        let all_finite = h_finite && all_finite(dh_dx) & all_finite(&self.b);
        if !all_finite {
            for i in 0..self.tasks.len() {
                self.check_task_values(i)
                    .and_then(|()| {
                        self.form_rows(i);
                        let rows = self.layout[i].rows.clone();
                        match first_non_finite(&self.b[rows.clone()]) {
                            Some(r) => Err(rhs_error(rows.start + r, self.b[rows.start + r])),
                            None => Ok(()),
                        }
                    })
                    .map_err(|source| StepError::Task {
                        task: self.names[i].clone(),
                        source,
                    })?;
            }
        }
        Ok(())
    }

    fn check_input(&self, x: &[f64], t: f64) -> Result<(), StepError> {
        if x.len() != self.n_x {
            return Err(StepError::StateDimension {
                expected: self.n_x,
                got: x.len(),
            });
        }
        if let Some(index) = first_non_finite(x) {
            return Err(StepError::NonFiniteState {
                index,
                value: x[index],
            });
        }
        if !t.is_finite() {
            return Err(StepError::NonFiniteTime { t });
        }
        Ok(())
    }

    /// Reads `K(t)` and `rho(t)`, checks them finite, and remembers the span over which they
    /// hold (the rows of `K` are written into `G` by [`Controller::fill_qp`]).
    fn read_prioritization(&mut self, t: f64) -> Result<(), StepError> {
        self.steady = None;
        self.prioritization.k_at(t, &mut self.k);
        self.prioritization.rho_at(t, &mut self.rho);
        for (what, values) in [("K", &self.k), ("rho", &self.rho)] {
            if let Some(index) = first_non_finite(values) {
                return Err(StepError::NonFinitePriority {
                    what,
                    index,
                    t,
                    value: values[index],
                });
            }
        }
        self.k_rows_stale = true;
        if !self.damping.is_off() && self.n_soft >= 2 {
            priority_degrees(&self.k, self.n_soft, &mut self.above);
            (self.chain_gains).compute(&self.k, self.n_soft, &mut self.ln_chain_gain);
        }
        self.steady = self.prioritization.steady_span(t);
        Ok(())
    }

    /// Evaluates task `i`: its `h`, `dh/dt` and `dh/dx` (written straight into `a` when the
    /// system is kinematic).
    fn evaluate_task(&mut self, i: usize, x: &[f64], t: f64) -> Result<(), EvalError> {
        let rows = self.layout[i].rows.clone();
        let (n_x, n_u) = (self.n_x, self.n_u);
        let h = &mut self.h[rows.clone()];
        let dh_dt = &mut self.dh_dt[rows.clone()];
        let dh_dx = if self.kinematic {
            &mut self.a[rows.start * n_u..rows.end * n_u]
        } else {
            &mut self.dh_dx[rows.start * n_x..rows.end * n_x]
        };
        self.tasks[i].evaluate(&self.system, x, t, TaskRowsMut { h, dh_dx, dh_dt })
    }

    /// The finiteness checks of task `i`'s values, field by field.
    fn check_task_values(&self, i: usize) -> Result<(), EvalError> {
        let rows = self.layout[i].rows.clone();
        let (n_x, n_u) = (self.n_x, self.n_u);
        check_finite_eval("h", &self.h[rows.clone()])?;
        check_finite_eval("dh/dt", &self.dh_dt[rows.clone()])?;
        if self.kinematic {
            check_finite_eval("dh/dx", &self.a[rows.start * n_u..rows.end * n_u])
        } else {
            check_finite_eval("dh/dx", &self.dh_dx[rows.start * n_x..rows.end * n_x])
        }
    }

    /// Forms every task's rows, as [`Self::form_rows`] does task by task.
    fn form_all_rows(&mut self) {
        if !self.kinematic {
            for i in 0..self.tasks.len() {
                self.form_rows(i);
            }
            return;
        }
        for (task, lay) in self.tasks.iter().zip(&self.layout) {
            let gamma = task.class_k();
            let rows = lay.rows.clone();
            let (h, dh_dt) = (&self.h[rows.clone()], &self.dh_dt[rows.clone()]);
            kinematic_rhs(gamma, h, dh_dt, &mut self.b[rows]);
        }
    }

    /// Forms task `i`'s rows `a_r`, `b_r = -(dh/dt + dh/dx f + gamma(h))` from its checked values
    /// (`b` is checked finite by the caller).
    fn form_rows(&mut self, i: usize) {
        let rows = self.layout[i].rows.clone();
        let (n_x, n_u) = (self.n_x, self.n_u);
        let (h, dh_dt) = (&self.h[rows.clone()], &self.dh_dt[rows.clone()]);
        let b = &mut self.b[rows.clone()];
        let gamma = self.tasks[i].class_k();
        if self.kinematic {
            kinematic_rhs(gamma, h, dh_dt, b);
        } else {
            let a = &mut self.a[rows.start * n_u..rows.end * n_u];
            let dh_dx = &self.dh_dx[rows.start * n_x..rows.end * n_x];
            for (r, (dh, a)) in dh_dx
                .chunks_exact(n_x)
                .zip(a.chunks_exact_mut(n_u))
                .enumerate()
            {
                // a = dh/dx g, drift = dh/dx f, skipping the zero entries of dh/dx.
                let mut drift = 0.0;
                a.fill(0.0);
                for ((&d, &f), g_row) in dh.iter().zip(&self.f).zip(self.g_sys.chunks_exact(n_u)) {
                    if d != 0.0 {
                        drift += d * f;
                        for (aj, &gj) in a.iter_mut().zip(g_row) {
                            *aj += d * gj;
                        }
                    }
                }
                b[r] = -(dh_dt[r] + drift + gamma.eval(h[r]));
            }
        }
    }

    /// Measures the conflicts of the soft rows and sets the factor `f_i = f(1 - c_i)` on each
    /// slack weight ([`ConflictDamping`]), `c_i` the conflict measure of task `i` against the
    /// tasks not below it; the tasks above a conflict keep `l`.
    ///
    /// The cost `|u|_W^2 + l sum f_i delta_i^2` is not written into `P`: the QP's slack
    /// variables are `sigma_i = sqrt(f_i) delta_i`, so the cost is `|u|_W^2 + l |sigma|^2` with
    /// the same `P` as without the rule (the backend keeps its factorisation), and the slack
    /// entries of the soft rows are `-1 / sqrt(f_i)`, written again only when a factor changes.
    /// `K` acts on `sigma` (`K sigma <= 0`, eq. 13 in the slacks the cost weighs equally): the
    /// same matrix, so the same well-formedness, and a lower task that relaxes cheaply by
    /// `delta_j` lets the task above it relax by `sqrt(f_j) delta_j / kappa` only, which keeps
    /// the higher task of a conflict as accurate as without the rule; and the tasks below the
    /// relaxed one, bound by `sigma_k >= kappa sigma_j`, pay in proportion to `f_j` too.
    fn update_slack_weights(&mut self, t: f64) {
        if self.damping.is_off() || self.n_soft < 2 {
            return;
        }
        let elapsed = self.damping_time.map_or(f64::INFINITY, |last| t - last);
        self.damping_time = Some(self.damping_time.map_or(t, |last| last.max(t)));
        self.conflict.update(
            &self.soft_rows,
            &self.a,
            self.n_u,
            &self.rho,
            &self.above,
            false,
        );
        // In logarithms, so that a step costs one exp per slack whose factor moves:
        // ln f_target = (ln floor - ln A_i) (1 - s / onset) below the onset, ln f moving at
        // most rate * elapsed.
        let step = self.damping.rate() * elapsed.max(0.0);
        let (ln_floor, onset) = (self.ln_floor, self.damping.onset());
        let mut changed = false;
        for ((((ln_f, factor), scale), &c), &ln_gain) in (self.ln_factor.iter_mut())
            .zip(&mut self.weight_factor)
            .zip(&mut self.slack_scale)
            .zip(&self.conflict.measure)
            .zip(&self.ln_chain_gain)
        {
            let s = 1.0 - c;
            let target = if c > 0.0 && s < onset {
                ((ln_floor - ln_gain) * (1.0 - s.max(0.0) / onset)).max(LN_SMALLEST_FACTOR)
            } else {
                0.0
            };
            let next = if step.is_finite() {
                target.clamp(*ln_f - step, (*ln_f + step).min(0.0))
            } else {
                target
            };
            if next != *ln_f {
                *ln_f = next;
                *factor = next.exp();
                *scale = 1.0 / factor.sqrt();
                changed = true;
            }
        }
        self.slack_columns_stale |= changed;
    }

    /// Writes `G`, `h`, `lb`, `ub` from the rows. Fails when the safety bounds contradict each other.
    fn fill_qp(&mut self) -> Result<(), FallbackReason> {
        let (n_u, n_z) = (self.n_u, self.n_u + self.n_soft);
        let inert = self.insertion == InsertionForm::Inert;
        // The bounds first: a safety row that they imply is left out of G (below). When they
        // contradict each other, G and h are still written (the step falls back, and `last_qp`
        // shows this step's problem).
        let mut bounds_hold = Ok(());
        if self.has_bounds {
            bounds_hold = safety_bounds(
                &self.a,
                &self.b,
                &self.bound_rows,
                &mut self.lb[..n_u],
                &mut self.ub[..n_u],
            );
            if let (Some(limits), Ok(())) = (&self.input_limits, &bounds_hold) {
                limits.clip(&mut self.lb[..n_u], &mut self.ub[..n_u]);
            }
        }
        let bounds =
            (self.has_bounds && bounds_hold.is_ok()).then(|| (&self.lb[..n_u], &self.ub[..n_u]));
        // The rows of G: the rows not passed as bounds, in row order.
        for ((&(r, soft), g), h) in self
            .dense_rows
            .iter()
            .zip(self.g.chunks_exact_mut(n_z))
            .zip(&mut self.h_qp)
        {
            let (rho, scale) = row_gains(&self.rho, soft, inert);
            let a = &self.a[r * n_u..(r + 1) * n_u];
            if let (None, Some((lb, ub))) = (soft, bounds) {
                if least_within(a, lb, ub) >= self.b[r] {
                    // `a . u >= b` for every `u` within the bounds: the row binds nothing. It is
                    // handed over as `0 <= +inf`, which stays the same from step to step.
                    g[..n_u].fill(0.0);
                    *h = f64::INFINITY;
                    continue;
                }
            }
            for (gz, &a) in g[..n_u].iter_mut().zip(a) {
                *gz = -scale * a;
            }
            if let (Some(s), true) = (soft, self.slack_columns_stale) {
                g[n_u + s] = -self.slack_scale[s];
            }
            *h = -rho * self.b[r];
        }
        self.slack_columns_stale = false;
        // The rows of K, when read since they were written: right-hand side 0, or `+inf` (left
        // out by the solver) for a row that cannot bind (`priority::RedundantRows`).
        if self.k_rows_stale {
            write_k_rows(&mut self.g, &self.k, self.n_dense, n_u, self.n_soft);
            let redundant = self.redundant.find(&self.k);
            for (h, &redundant) in self.h_qp[self.n_dense..].iter_mut().zip(redundant) {
                *h = if redundant { f64::INFINITY } else { 0.0 };
            }
            self.k_rows_stale = false;
        }
        bounds_hold
    }

    fn solve(&mut self) -> Result<qp_backends::QpInfo, QpError> {
        let n_z = self.n_u + self.n_soft;
        let m = self.n_dense + self.n_k;
        let has_bounds = self.has_bounds;
        let qp = QpRef {
            p: RowMajor::new("P", &self.p, n_z, n_z)?,
            q: &self.q,
            g: RowMajor::new("G", &self.g, m, n_z)?,
            h: &self.h_qp,
            a: RowMajor::empty(n_z),
            b: &[],
            lb: has_bounds.then_some(&self.lb[..]),
            ub: has_bounds.then_some(&self.ub[..]),
        };
        match self.warm {
            WarmMode::Cold => self.solver.reset_warm_start(),
            _ if !self.warm_valid => self.solver.reset_warm_start(),
            WarmMode::HandBack => self.solver.warm_start_from(&self.solution),
            WarmMode::Continue => {}
        }
        self.solver.solve(&qp, &mut self.solution)
    }

    fn fallback(&mut self, x: &[f64]) {
        fallback_command(&self.system, x, &mut self.u);
        self.delta.fill(0.0);
        self.warm_valid = false;
    }

    /// The command `u` of the last step (length `n_u`; the fallback after a failed step). Never NaN.
    pub fn u(&self) -> &[f64] {
        &self.u
    }

    /// The slacks `delta` of the last step, one per soft task in the order of the
    /// prioritization's columns (0 after a fallback; [`TaskReport::delta`] gives a task's own).
    pub fn slacks(&self) -> &[f64] {
        &self.delta
    }

    /// Measures the conflicts of the last step's soft rows now, for [`TaskReport::conflict`],
    /// with the conflict damping off ([`ConflictDamping::off`]): the same diagnostics as the
    /// rule computes, on request, at the cost of one conflict pass over every row. With the rule
    /// on, the step measures them itself (with more than four soft rows, one of them per step,
    /// in turn) and this does nothing. Changes nothing of the command or of the next step.
    pub fn measure_conflicts(&mut self) {
        if self.n_soft < 2 || !self.damping.is_off() {
            return;
        }
        priority_degrees(&self.k, self.n_soft, &mut self.above);
        self.conflict.update(
            &self.soft_rows,
            &self.a,
            self.n_u,
            &self.rho,
            &self.above,
            true,
        );
    }

    /// The alignment-dependent slack weight rule in use.
    pub fn conflict_damping(&self) -> ConflictDamping {
        self.damping
    }

    /// Changes the alignment-dependent slack weight rule between steps (the next step uses it).
    pub fn set_conflict_damping(&mut self, damping: ConflictDamping) {
        if self.damping.is_off() && !damping.is_off() {
            // From l everywhere: the factors start at 1 and follow at the rate from the last
            // step on, rather than jumping to their targets.
            self.damping_time = self.last_time;
        }
        self.damping = damping;
        self.ln_floor = damping.floor().ln();
        // Read K (and the degrees) again at the next step; back to l where the rule is off.
        self.steady = None;
        if damping.is_off() {
            self.weight_factor.fill(1.0);
            self.ln_factor.fill(0.0);
            self.slack_scale.fill(1.0);
            self.conflict.clear();
            self.damping_time = None;
            self.slack_columns_stale = true;
        }
    }

    /// The hard input bounds given to the builder ([`ControllerBuilder::input_limits`]).
    pub fn input_limits(&self) -> Option<&InputLimits> {
        self.input_limits.as_ref()
    }

    /// The smallest margin of the last command to the input limits, `min_i (max_i - |u_i|)`
    /// (units of `u`: rad/s for the arm's joint velocities; the trace's `h` of a
    /// `velocity_limits` task), computed when asked. `None` without input limits.
    pub fn input_limit_margin(&self) -> Option<f64> {
        self.input_limits.as_ref().map(|l| l.margin(&self.u))
    }

    /// The slack weight `l` given to the builder.
    pub fn slack_weight(&self) -> f64 {
        self.slack_weight
    }

    /// Number of tasks.
    pub fn n_tasks(&self) -> usize {
        self.tasks.len()
    }

    /// Input dimension `n_u` (the first `n_u` QP variables are `u`, then the slacks).
    pub fn n_u(&self) -> usize {
        self.n_u
    }

    /// State dimension `n_x`.
    pub fn n_x(&self) -> usize {
        self.n_x
    }

    /// Task names, in the order given.
    pub fn task_names(&self) -> impl ExactSizeIterator<Item = &str> + '_ {
        self.names.iter().map(String::as_str)
    }

    /// Index of the task named `name`.
    pub fn task_index(&self, name: &str) -> Option<usize> {
        self.names.iter().position(|n| n == name)
    }

    /// Diagnostics of task `i` at the last step (`None` if `i >= n_tasks()`).
    pub fn report(&self, i: usize) -> Option<TaskReport<'_>> {
        let lay = self.layout.get(i)?;
        let rows = lay.rows.clone();
        let (rhs_gain, scale) =
            row_gains(&self.rho, lay.soft, self.insertion == InsertionForm::Inert);
        let n_u = self.n_u;
        Some(TaskReport {
            name: &self.names[i],
            criticality: if lay.soft.is_some() {
                Criticality::Soft
            } else {
                Criticality::Safety
            },
            slack_index: lay.soft,
            h: &self.h[rows.clone()],
            delta: lay.soft.map_or(0.0, |s| self.delta[s]),
            rho: lay.soft.map_or(1.0, |s| self.rho[s]),
            slack_weight: lay
                .soft
                .map_or(0.0, |s| self.slack_weight * self.weight_factor[s]),
            conflict: lay.soft.and_then(|s| {
                let other = self.conflict.with[s]?;
                let task = self.layout.iter().position(|l| l.soft == Some(other))?;
                Some(Conflict {
                    with: &self.names[task],
                    cos: self.conflict.cos[s],
                    measure: self.conflict.measure[s],
                })
            }),
            rows: RowsView {
                a: &self.a[rows.start * n_u..rows.end * n_u],
                b: &self.b[rows.clone()],
                bound_input: &self.bound_input[rows],
                u: &self.u,
                scale,
                rhs_gain,
            },
        })
    }

    /// Diagnostics of every task, in order.
    pub fn reports(&self) -> impl ExactSizeIterator<Item = TaskReport<'_>> + '_ {
        (0..self.tasks.len()).map(|i| self.report(i).expect("index in range"))
    }

    /// The QP assembled at the last step (for logging, or to hand to another backend). A dense
    /// safety row that the step's bounds imply (`a . u >= b` for every `u` within them) is in it
    /// as a zero row with `h = +inf`, and so is a row of `K` that cannot bind; the solution is
    /// that of the QP with those rows. Its variables are `u`, then the scaled slacks `sigma_i = sqrt(f_i) delta_i`, `f_i` the
    /// conflict damping's factor on slack `i` at that step ([`TaskReport::slack_weight`] `/ l`;
    /// `sigma = delta` where no conflict is under way).
    pub fn last_qp(&self) -> QpRef<'_> {
        let n_z = self.n_u + self.n_soft;
        let m = self.n_dense + self.n_k;
        let has_bounds = self.has_bounds;
        QpRef {
            p: RowMajor::new("P", &self.p, n_z, n_z).expect("sized at build"),
            q: &self.q,
            g: RowMajor::new("G", &self.g, m, n_z).expect("sized at build"),
            h: &self.h_qp,
            a: RowMajor::empty(n_z),
            b: &[],
            lb: has_bounds.then_some(&self.lb[..]),
            ub: has_bounds.then_some(&self.ub[..]),
        }
    }

    /// Whether the solves warm-start from the previous step's active set: the builder's switch
    /// ([`ControllerBuilder::warm_start`]) on and a backend that supports it.
    pub fn warm_starts(&self) -> bool {
        self.warm != WarmMode::Cold
    }

    /// The backend's raw solution of the last solve (`x = (u, sigma)`, `sigma_i = sqrt(f_i)
    /// delta_i` as in [`Controller::last_qp`]; multipliers, active set).
    pub fn last_solution(&self) -> &QpSolution {
        &self.solution
    }

    /// The system (for example to read its kinematics cache after a step).
    pub fn system(&self) -> &S {
        &self.system
    }

    /// The prioritization.
    pub fn prioritization(&self) -> &P {
        &self.prioritization
    }

    /// The prioritization, to change it between steps; the next step reads `K` and `rho` again
    /// (whatever its steady span said). Its task names must stay those the controller was built
    /// with. For a [`LiveSchedule`], push events through [`Controller::push_event`] instead,
    /// which also refuses events before the latest step.
    pub fn prioritization_mut(&mut self) -> &mut P {
        self.steady = None;
        &mut self.prioritization
    }

    /// The time of the latest step given a valid state and time (`None` before the first).
    pub fn last_step_time(&self) -> Option<f64> {
        self.last_time
    }

    /// Sets the target of the task named `task` between steps: its position `sigma_d` and
    /// velocity `sigma_d'` (`None`: 0), in the task's output units and frame (for an
    /// end-effector position task, metres in the base frame; for a posture task, rad). No
    /// allocation; a refused value changes nothing.
    ///
    /// The next step's row uses them as they are: `h = -gamma_T |sigma - sigma_d|^2` with this
    /// `sigma_d`, and `dh/dt = 2 gamma_T (sigma - sigma_d) . sigma_d'` with this velocity as the
    /// target's feed-forward (the paper's eq. 9 term for a moving target). The position is not
    /// extrapolated between sets: a planner that sets the target every step gives the position
    /// of this step and, if it has one, the velocity of its trajectory; without a velocity the
    /// row treats the target as momentarily at rest.
    ///
    /// # Errors
    /// [`TargetError::UnknownTask`] for a name no task has; [`TargetError::Task`] when the task
    /// has no target that can be set (a safety set, a target given as a function of time), or
    /// for a wrong length or a non-finite entry.
    pub fn set_target(
        &mut self,
        task: &str,
        position: &[f64],
        velocity: Option<&[f64]>,
    ) -> Result<(), TargetError> {
        let Some(i) = self.names.iter().position(|n| n == task) else {
            return Err(TargetError::UnknownTask {
                name: task.to_owned(),
                known: self.names.join(", "),
            });
        };
        self.tasks[i]
            .set_target(position, velocity)
            .map_err(|source| TargetError::Task {
                task: self.names[i].clone(),
                source,
            })
    }
}

impl<S, Q> Controller<S, Q, LiveSchedule> {
    /// Pushes a priority change while the controller runs ([`LiveSchedule::push`]): its
    /// transition starts at `event.time` from the state `K` and `rho` are in then, and under
    /// `rotate` keeps `K` well-formed whatever else is under way. The next step reads `K` again.
    ///
    /// # Errors
    /// As [`LiveSchedule::push`]; in particular [`PriorityError::EventInPast`] for an event
    /// that starts before this controller's latest step (or before an event already pushed).
    /// Nothing changes on error.
    pub fn push_event(&mut self, event: Event) -> Result<(), PriorityError> {
        if let Some(t) = self.last_time {
            // The controller reads K only when a step leaves a steady span: tell the schedule
            // how far its past reaches.
            self.prioritization.mark_read(t);
        }
        self.prioritization.push(event)?;
        self.steady = None;
        Ok(())
    }
}

/// A kinematic system's right-hand sides `b = -(dh/dt + 0.0 + gamma(h))` of one task's rows
/// (f = 0: the drift term `dh/dx f` is 0.0, added so that `b` matches the general path bit for
/// bit).
#[inline]
fn kinematic_rhs(gamma: &ClassK, h: &[f64], dh_dt: &[f64], b: &mut [f64]) {
    for ((b, &h), &dh_dt) in b.iter_mut().zip(h).zip(dh_dt) {
        *b = -(dh_dt + 0.0 + gamma.eval(h));
    }
}

/// Writes the rows `[0 | K]` of `G` (after the `n_dense` task rows; `G` has `n_u + n_soft` columns).
fn write_k_rows(g: &mut [f64], k: &[f64], n_dense: usize, n_u: usize, n_soft: usize) {
    if n_soft == 0 {
        return; // no slacks: the rows of K, if any, have no entries
    }
    let n_z = n_u + n_soft;
    for (g_row, k_row) in g[n_dense * n_z..]
        .chunks_exact_mut(n_z)
        .zip(k.chunks_exact(n_soft))
    {
        g_row[n_u..].copy_from_slice(k_row);
    }
}

/// The system's fallback input at `x` into `u`, or zero if it is not finite (never NaN).
pub(crate) fn fallback_command<S: ControlAffine>(system: &S, x: &[f64], u: &mut [f64]) {
    system.fallback_input(x, u);
    if u.iter().any(|v| !v.is_finite()) {
        u.fill(0.0);
    }
}

/// The smallest factor the conflict damping puts on a slack weight, `ln 1e-12` (whatever the
/// floor and the chain below: a slack column scaled by at most `1e6`).
const LN_SMALLEST_FACTOR: f64 = -27.631_021_115_928_547;

/// The bounds `lb <= u <= ub` (length `n_u`) of the safety rows that act on one input each
/// (`bound_rows`: row `r`, input `j`; `a_rj u_j >= b_r`). Fails when they contradict each other.
#[inline]
pub(crate) fn safety_bounds(
    a: &[f64],
    b: &[f64],
    bound_rows: &[(usize, usize)],
    lb: &mut [f64],
    ub: &mut [f64],
) -> Result<(), FallbackReason> {
    let n_u = lb.len();
    lb.fill(f64::NEG_INFINITY);
    ub.fill(f64::INFINITY);
    for &(r, j) in bound_rows {
        let (c, b) = (a[r * n_u + j], b[r]);
        if c > 0.0 {
            lb[j] = lb[j].max(b / c);
        } else if c < 0.0 {
            ub[j] = ub[j].min(b / c);
        } else if b > 0.0 {
            return Err(FallbackReason::InfeasibleSafetyBound { input: j });
        }
    }
    match (0..n_u).find(|&j| lb[j] > ub[j]) {
        Some(input) => Err(FallbackReason::InfeasibleSafetyBound { input }),
        None => Ok(()),
    }
}

/// The error for a right-hand side `b` that is not finite (`row` of the controller's rows).
fn rhs_error(row: usize, value: f64) -> EvalError {
    EvalError::NonFinite {
        what: "row right-hand side b",
        index: row,
        value,
    }
}

/// The insertion gain `rho` of a task's rows (`rho(t)` of its slack `soft`, 1 for a safety task)
/// and the factor on their `a . u` (`rho` for soft rows in the Inert form, 1 otherwise).
#[inline]
fn row_gains(rho: &[f64], soft: Option<usize>, inert: bool) -> (f64, f64) {
    match soft {
        Some(s) => (rho[s], if inert { rho[s] } else { 1.0 }),
        None => (1.0, 1.0),
    }
}

/// `min a . u` over the box `lb <= u <= ub` (`-inf` when an unbounded side meets a non-zero
/// entry; a zero entry adds nothing, whatever its bounds).
#[inline]
fn least_within(a: &[f64], lb: &[f64], ub: &[f64]) -> f64 {
    let mut least = 0.0;
    for ((&a, &lb), &ub) in a.iter().zip(lb).zip(ub) {
        least += if a > 0.0 {
            a * lb
        } else if a < 0.0 {
            a * ub
        } else {
            0.0
        };
    }
    least
}
