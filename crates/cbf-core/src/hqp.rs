//! The strict hierarchy of QPs (HQP), the baseline the field uses for priorities (Kanoun,
//! Lamiraux and Wieber 2011; Escande, Mansard and Wieber 2014), on the same tasks, rows and
//! backend as the slack controller, for comparison.
//!
//! The soft tasks are ranked in levels, highest first. Level `k` solves
//!
//! ```text
//! min over (u, delta_k) of |u|_W^2 + l |delta_k|^2
//!   s.t. a_r . u >= b_r                      every safety row (hard at every level)
//!        a_r . u >= b_r - delta_j* - eps     every row of every task j of a level above
//!        a_r . u + delta_i >= b_r            every row of every task i of level k
//!        lb <= u <= ub                       the single-input safety bounds and the input limits
//! ```
//!
//! (`lb`, `ub` merged as in the slack controller: [`crate::InputLimits`]), with one slack per
//! task and the same trade of `|u|_W^2` against `l |delta|^2` as the slack controller (eq. 13), so that only the priority mechanism differs, and `delta_j*` the slacks the
//! levels above found (`eps = 1e-9 (1 + |b_r|)` keeps the next level feasible under the
//! solver's tolerance): each level is optimised while the levels above keep their optimum,
//! and the command is the last level's `u`. Tasks not in the hierarchy are not in any QP, and a
//! change of the hierarchy ([`HqpController::set_levels`]) takes effect at the next step: the
//! command jumps there, which is how the method works and the point of the comparison with a
//! continuous `K(t)`. The prioritization the inner controller was built with (and its `rho`)
//! is not used for the hierarchy; the conflict damping is not used either.

use crate::controller::{fallback_command, safety_bounds, Controller};
use crate::error::{ConfigError, StepError};
use crate::report::{FallbackReason, StepInfo, StepOutcome};
use crate::system::ControlAffine;
use priority::Prioritization;
use qp_backends::{QpDims, QpRef, QpSolution, QpSolver, QpStatus, RowMajor};
use std::time::{Duration, Instant};

/// One level's QP: its tasks, the rows it holds and its buffers.
struct Level<Q> {
    /// The level's tasks (controller task indices).
    tasks: Vec<usize>,
    /// The tasks of every level above (their rows are kept at their optimum).
    above: Vec<usize>,
    solver: Q,
    p: Vec<f64>,
    q: Vec<f64>,
    g: Vec<f64>,
    h: Vec<f64>,
    lb: Vec<f64>,
    ub: Vec<f64>,
    solution: QpSolution,
}

/// A strict hierarchy of QPs on the tasks of a [`Controller`] (see the module docs).
///
/// ```
/// use cbf_core::{AffineOutput, CbfTask, ClassK, ControllerBuilder, FixedTarget, HqpController,
///     Tracking, VelocityResolved};
/// use priority::{FixedPriority, InsertionForm, Stack, TaskSet};
/// use qp_backends::ActiveSetSolver;
///
/// // Two tasks on x0 that cannot both be met: x0 -> 1 and x0 -> -1.
/// let track = |target: f64| CbfTask::soft(
///     AffineOutput::new(vec![1.0, 0.0], vec![0.0]).unwrap(),
///     Tracking::new(1.0, FixedTarget::new(vec![target]).unwrap()).unwrap(),
///     ClassK::linear(1.0).unwrap(),
/// );
/// let tasks = TaskSet::new(["up", "down"]).unwrap();
/// let prio = FixedPriority::from_stack(tasks, &Stack::empty(2), 10.0, InsertionForm::Paper).unwrap();
/// let inner = ControllerBuilder::new(VelocityResolved::new(2))
///     .task("up", track(1.0))
///     .task("down", track(-1.0))
///     .slack_weight(1e6)
///     .build::<ActiveSetSolver, _>(prio, Default::default())?;
/// let mut hqp = HqpController::new(inner, Default::default())?;
/// hqp.set_levels(&[vec!["up"], vec!["down"]])?;
/// assert!(hqp.step(&[0.0, 0.0], 0.0)?.is_solved());
/// // "up" is met (h = -(x0 - 1)^2 = -1 must rise at rate 1: u0 = 0.5, up to the slack weight's
/// // trade); "down" gives way.
/// assert!((hqp.u()[0] - 0.5).abs() < 1e-5);
/// assert!(hqp.delta(0).abs() < 1e-6 && hqp.delta(1) > 0.9);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub struct HqpController<S: ControlAffine, Q: QpSolver, P: Prioritization> {
    inner: Controller<S, Q, P>,
    settings: Q::Settings,
    levels: Vec<Level<Q>>,
    /// The safety rows that are not bounds (controller row indices).
    safety_rows: Vec<usize>,
    u: Vec<f64>,
    /// Per task, its slack at the last step (0 for safety tasks and tasks not ranked).
    delta: Vec<f64>,
    lb: Vec<f64>,
    ub: Vec<f64>,
}

impl<S: ControlAffine, Q: QpSolver, P: Prioritization> std::fmt::Debug for HqpController<S, Q, P> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("HqpController")
            .field(
                "levels",
                &self.levels.iter().map(|l| &l.tasks).collect::<Vec<_>>(),
            )
            .field("u", &self.u)
            .finish_non_exhaustive()
    }
}

impl<S: ControlAffine, Q: QpSolver, P: Prioritization> HqpController<S, Q, P> {
    /// The hierarchy over `inner`'s tasks, empty until [`HqpController::set_levels`] (one QP
    /// of the safety rows alone then: `u` is the smallest command that keeps them).
    /// `settings` configure the backend of every level.
    ///
    /// # Errors
    /// The backend refusing its settings ([`ConfigError::Solver`]).
    pub fn new(inner: Controller<S, Q, P>, settings: Q::Settings) -> Result<Self, ConfigError> {
        let n_u = inner.n_u;
        let n_tasks = inner.n_tasks();
        let bound: Vec<usize> = inner.bound_rows.iter().map(|&(r, _)| r).collect();
        let safety_rows = (inner.layout.iter())
            .filter(|lay| lay.soft.is_none())
            .flat_map(|lay| lay.rows.clone())
            .filter(|r| !bound.contains(r))
            .collect();
        let mut hqp = Self {
            inner,
            settings,
            levels: Vec::new(),
            safety_rows,
            u: vec![0.0; n_u],
            delta: vec![0.0; n_tasks],
            lb: vec![f64::NEG_INFINITY; n_u],
            ub: vec![f64::INFINITY; n_u],
        };
        hqp.set_levels::<[&str; 0], &str>(&[])?;
        Ok(hqp)
    }

    /// Sets the hierarchy: soft task names per level, highest first (tasks left out take no
    /// part). Takes effect at the next step. Allocates the levels' QPs.
    ///
    /// # Errors
    /// [`ConfigError::HierarchyTask`] for a name that is no soft task of the controller or a
    /// task ranked twice, or the backend refusing its settings; the hierarchy is then
    /// unchanged.
    pub fn set_levels<L: AsRef<[N]>, N: AsRef<str>>(
        &mut self,
        levels: &[L],
    ) -> Result<(), ConfigError> {
        let mut ranked: Vec<Vec<usize>> = Vec::with_capacity(levels.len());
        let mut seen = vec![false; self.inner.n_tasks()];
        for level in levels {
            let mut tasks = Vec::new();
            for name in level.as_ref() {
                let name = name.as_ref();
                let i = (self.inner.task_names().position(|n| n == name))
                    .filter(|&i| self.inner.layout[i].soft.is_some())
                    .ok_or_else(|| ConfigError::HierarchyTask {
                        name: name.to_owned(),
                        why: "no soft task of the controller",
                    })?;
                if std::mem::replace(&mut seen[i], true) {
                    return Err(ConfigError::HierarchyTask {
                        name: name.to_owned(),
                        why: "ranked twice",
                    });
                }
                tasks.push(i);
            }
            if !tasks.is_empty() {
                ranked.push(tasks);
            }
        }
        if ranked.is_empty() {
            ranked.push(Vec::new()); // the safety rows alone
        }
        let n_u = self.inner.n_u;
        let weight = |j: usize| self.inner.p[j * (n_u + self.inner.n_soft) + j];
        let slack = if self.inner.n_soft > 0 {
            weight(n_u)
        } else {
            0.0
        };
        let mut built = Vec::with_capacity(ranked.len());
        let mut above: Vec<usize> = Vec::new();
        for tasks in ranked {
            let n_z = n_u + tasks.len();
            let rows = |list: &[usize]| -> usize {
                list.iter().map(|&i| self.inner.layout[i].rows.len()).sum()
            };
            let m = self.safety_rows.len() + rows(&above) + rows(&tasks);
            let solver = Q::new(
                QpDims {
                    n: n_z,
                    m_ineq: m,
                    m_eq: 0,
                },
                self.settings.clone(),
            )
            .map_err(ConfigError::Solver)?;
            let mut p = vec![0.0; n_z * n_z];
            for j in 0..n_z {
                p[j * n_z + j] = if j < n_u { weight(j) } else { slack };
            }
            let mut g = vec![0.0; m * n_z];
            // Slack columns of the level's own rows (after the safety and upper rows).
            let mut r = self.safety_rows.len() + rows(&above);
            for (s, &i) in tasks.iter().enumerate() {
                for _ in self.inner.layout[i].rows.clone() {
                    g[r * n_z + n_u + s] = -1.0;
                    r += 1;
                }
            }
            built.push(Level {
                above: above.clone(),
                solver,
                p,
                q: vec![0.0; n_z],
                g,
                h: vec![0.0; m],
                lb: vec![f64::NEG_INFINITY; n_z],
                ub: vec![f64::INFINITY; n_z],
                solution: QpSolution::new(QpDims {
                    n: n_z,
                    m_ineq: m,
                    m_eq: 0,
                }),
                tasks: tasks.clone(),
            });
            above.extend(tasks);
        }
        self.levels = built;
        Ok(())
    }

    /// The hierarchy in use: task indices per level, highest first.
    pub fn levels(&self) -> impl Iterator<Item = &[usize]> + '_ {
        self.levels.iter().map(|l| &l.tasks[..])
    }

    /// One step at state `x` and time `t`: the rows as the slack controller forms them, then
    /// one QP per level. A level whose QP fails ends the step with the system's fallback input.
    ///
    /// # Errors
    /// [`StepError`] for bad input, as [`Controller::step`].
    pub fn step(&mut self, x: &[f64], t: f64) -> Result<StepInfo, StepError> {
        self.inner.assemble(x, t)?;
        self.delta.fill(0.0);
        let inner = &self.inner;
        let n_u = inner.n_u;
        if let Err(reason) = safety_bounds(
            &inner.a,
            &inner.b,
            &inner.bound_rows,
            &mut self.lb,
            &mut self.ub,
        ) {
            return Ok(self.fallback(x, reason, 0, Duration::ZERO));
        }
        if let Some(limits) = &inner.input_limits {
            limits.clip(&mut self.lb, &mut self.ub);
        }
        let (mut iterations, mut solve_time) = (0, Duration::ZERO);
        for k in 0..self.levels.len() {
            let level = &mut self.levels[k];
            let n_z = n_u + level.tasks.len();
            let row_of = |r: usize| &inner.a[r * n_u..(r + 1) * n_u];
            let write = |qp_row: usize, r: usize, rhs: f64, g: &mut [f64], h: &mut [f64]| {
                for (gz, &a) in g[qp_row * n_z..qp_row * n_z + n_u]
                    .iter_mut()
                    .zip(row_of(r))
                {
                    *gz = -a;
                }
                h[qp_row] = -rhs;
            };
            let mut qp_row = 0;
            for &r in &self.safety_rows {
                write(qp_row, r, inner.b[r], &mut level.g, &mut level.h);
                qp_row += 1;
            }
            for &j in &level.above {
                let kept = self.delta[j];
                for r in inner.layout[j].rows.clone() {
                    let b = inner.b[r];
                    let rhs = b - kept - 1e-9 * (1.0 + b.abs());
                    write(qp_row, r, rhs, &mut level.g, &mut level.h);
                    qp_row += 1;
                }
            }
            for &i in &level.tasks {
                for r in inner.layout[i].rows.clone() {
                    write(qp_row, r, inner.b[r], &mut level.g, &mut level.h);
                    qp_row += 1;
                }
            }
            level.lb[..n_u].copy_from_slice(&self.lb);
            level.ub[..n_u].copy_from_slice(&self.ub);
            let has_bounds = inner.has_bounds;
            let m = level.h.len();
            let qp = QpRef {
                p: RowMajor::new("P", &level.p, n_z, n_z).expect("sized by set_levels"),
                q: &level.q,
                g: RowMajor::new("G", &level.g, m, n_z).expect("sized by set_levels"),
                h: &level.h,
                a: RowMajor::empty(n_z),
                b: &[],
                lb: has_bounds.then_some(&level.lb[..]),
                ub: has_bounds.then_some(&level.ub[..]),
            };
            let started = Instant::now();
            let result = level.solver.solve(&qp, &mut level.solution);
            solve_time += started.elapsed();
            let x_level = &level.solution.x;
            match result {
                Ok(info)
                    if info.status == QpStatus::Optimal
                        && x_level.iter().all(|v| v.is_finite()) =>
                {
                    iterations += info.iterations;
                    for (s, &i) in level.tasks.iter().enumerate() {
                        self.delta[i] = x_level[n_u + s];
                    }
                    self.u.copy_from_slice(&x_level[..n_u]);
                    if let Some(limits) = &inner.input_limits {
                        limits.clamp(&mut self.u);
                    }
                }
                Ok(info) => {
                    let reason = if info.status == QpStatus::Optimal {
                        FallbackReason::NonFiniteSolution
                    } else {
                        FallbackReason::Status(info.status)
                    };
                    return Ok(self.fallback(x, reason, iterations + info.iterations, solve_time));
                }
                Err(e) => {
                    return Ok(self.fallback(x, FallbackReason::Solver(e), iterations, solve_time))
                }
            }
        }
        Ok(StepInfo {
            outcome: StepOutcome::Solved,
            iterations,
            solve_time,
        })
    }

    fn fallback(
        &mut self,
        x: &[f64],
        reason: FallbackReason,
        iterations: u32,
        solve_time: Duration,
    ) -> StepInfo {
        fallback_command(&self.inner.system, x, &mut self.u);
        self.delta.fill(0.0);
        StepInfo {
            outcome: StepOutcome::Fallback(reason),
            iterations,
            solve_time,
        }
    }

    /// The command of the last step (the last level's `u`, or the fallback). Never NaN.
    pub fn u(&self) -> &[f64] {
        &self.u
    }

    /// Task `i`'s slack at the last step (its level's optimum; 0 for a safety task or a task
    /// not ranked).
    pub fn delta(&self, i: usize) -> f64 {
        self.delta.get(i).copied().unwrap_or(0.0)
    }

    /// The controller whose tasks and rows the hierarchy uses; its reports give every task's
    /// `h` at the last step (their slack, `rho` and conflict fields are not the hierarchy's).
    pub fn controller(&self) -> &Controller<S, Q, P> {
        &self.inner
    }
}
