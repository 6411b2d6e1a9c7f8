//! `summary.json`: what a run did, in numbers a script can check (docs/cli.md#summaryjson).

use crate::limits::{check_commands, CommandLimits, Violation};
use crate::scenario::{EventAction, Scenario};
use crate::trace::Trace;
use serde::Serialize;
use std::collections::BTreeMap;

/// Percentiles of the whole control step's wall time, microseconds.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct StepTime {
    /// Median.
    pub p50: f64,
    /// 99th percentile (nearest rank).
    pub p99: f64,
    /// Largest.
    pub max: f64,
}

/// Extremes of one task over the run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TaskSummary {
    /// Smallest `h`.
    pub h_min: f64,
    /// Largest `h`.
    pub h_max: f64,
    /// `h` at the last step.
    pub h_final: f64,
    /// Largest slack.
    pub delta_max: f64,
}

/// One schedule event as the summary lists it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EventSummary {
    /// Start, s.
    pub t: f64,
    /// `insert`, `remove` or `swap`.
    pub kind: &'static str,
    /// The task inserted or removed, or the first of a swap.
    pub task: String,
    /// Both tasks of a swap.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub tasks: Option<[String; 2]>,
    /// Transition length, s.
    pub tau: f64,
}

/// Chattering of the command over the run ([`cbf_core::ChatterDetector`] on the trace's `u`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ChatterSummary {
    /// Some joint reversed its change at least `min_reversals` times.
    pub chattering: bool,
    /// A reversal: `du` changes sign with both changes above this, rad/s per step.
    pub threshold: f64,
    /// Reversals a joint needs to count as chattering.
    pub min_reversals: usize,
    /// Reversals per joint.
    pub reversals: Vec<usize>,
    /// The joints that chatter (0-based).
    pub joints: Vec<usize>,
    /// The first reversal of any joint, s (`null`: none).
    pub first_reversal_t: Option<f64>,
}

/// The strongest conflict between soft tasks over the run (the controller's conflict measure:
/// how nearly the rows of the tasks not below `task` cancel its row).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ConflictSummary {
    /// When it was strongest, s.
    pub t: f64,
    /// The task in conflict (its slack weight is the one lowered).
    pub task: String,
    /// The task not below it whose row does the most to cancel its row.
    pub with: String,
    /// `cos` of the angle between the two rows' `u`-parts (-1: exactly opposed).
    pub cos: f64,
    /// The conflict measure in `[0, 1]`.
    pub measure: f64,
    /// The task's slack weight at that step (`l` times the damping's factor).
    pub slack_weight: f64,
}

/// Reversals of a joint's command change for it to count as chattering in the summary.
pub const CHATTER_MIN_REVERSALS: usize = 10;

/// The content of `summary.json`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Summary {
    /// Scenario name.
    pub scenario: String,
    /// The directory the scenario's relative paths (a URDF) resolve against, absolute; `cbf
    /// replay` reads the recorded `scenario.toml` against it.
    pub scenario_dir: String,
    /// QP backend used.
    pub backend: String,
    /// The controller that ran the tasks: `slack` (one QP, the paper's) or `hqp` (a strict
    /// hierarchy of QPs).
    pub controller: &'static str,
    /// Priority transition method used (`jump`, `linear`, `rotate`).
    pub switch: &'static str,
    /// Insertion form used (`paper`, `inert`).
    pub insertion: &'static str,
    /// Control period, s.
    pub dt: f64,
    /// Control steps run.
    pub steps: usize,
    /// Wall time of the whole loop (without writing outputs), s.
    pub wall_time_s: f64,
    /// Wall time of one control step (kinematics + assembly + solve), microseconds.
    pub step_time_us: StepTime,
    /// Per task, by name.
    pub tasks: BTreeMap<String, TaskSummary>,
    /// The schedule.
    pub events: Vec<EventSummary>,
    /// Steps whose QP did not come back `optimal` (the controller then commands its fallback,
    /// `u = 0`).
    pub non_optimal_steps: usize,
    /// The first such step.
    pub first_fallback: Option<Fallback>,
    /// max |u| per joint, rad/s.
    pub max_abs_qdot: Vec<f64>,
    /// max |du/dt| per joint (finite differences of the commands), rad/s^2.
    pub max_abs_qddot: Vec<f64>,
    /// max |d2u/dt2| per joint, rad/s^3.
    pub max_abs_qdddot: Vec<f64>,
    /// The priority ratio asked for and used, and the deepest stack.
    pub priority: PrioritySummary,
    /// Velocity, acceleration and jerk within the Panda's data-sheet limits at every step (`null`
    /// for a robot that is not the built-in Panda).
    pub franka_limits_ok: Option<bool>,
    /// Every command within [`Summary::limits`] (any robot).
    pub limits_ok: bool,
    /// The first command that broke one of [`Summary::limits`] (the earliest step; within it the
    /// lowest joint; within that velocity, acceleration, jerk), `null` if none did. For the
    /// built-in Panda without `[robot.limits]` these are its data-sheet limits, so this is also
    /// the first violation behind `franka_limits_ok`.
    pub first_limit_violation: Option<Violation>,
    /// The limits checked: `velocity` always (the robot's URDF limits, the Panda's data sheet or
    /// `[robot.limits]`), `acceleration` and `jerk` where the robot has them (`null` otherwise);
    /// a `null` entry is a joint without that limit.
    pub limits: CommandLimits,
    /// The conflict damping of the run: `null` when off, else its `floor`, `onset`, `rate`.
    pub conflict_damping: Option<DampingSummary>,
    /// Chattering of the command.
    pub chatter: ChatterSummary,
    /// The strongest conflict between soft tasks (`null`: none).
    pub worst_conflict: Option<ConflictSummary>,
    /// The run seed of `cbf run --seed`: the scenario of `scenario.toml` with that seed's draws
    /// applied (`crate::sweep::draw`); `null`: the scenario as read.
    pub sweep_seed: Option<u64>,
}

/// The conflict damping's parameters.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct DampingSummary {
    /// Smallest factor on `l`.
    pub floor: f64,
    /// `1 - c` below which the weight is lowered.
    pub onset: f64,
    /// Largest `|d ln f / dt|`, 1/s.
    pub rate: f64,
}

/// The first control step whose QP was not solved.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Fallback {
    /// Time, s.
    pub t: f64,
    /// The controller's reason (solver status or error).
    pub reason: String,
}

/// What the simulation knows beyond the trace.
#[derive(Debug, Clone, PartialEq)]
pub struct RunFacts<'a> {
    /// Backend name.
    pub backend: &'a str,
    /// `slack` or `hqp`.
    pub controller: &'static str,
    /// Transition method word.
    pub switch: &'static str,
    /// Insertion form word.
    pub insertion: &'static str,
    /// Loop wall time, s.
    pub wall_time_s: f64,
    /// Steps whose QP was not optimal.
    pub non_optimal_steps: usize,
    /// The first of them.
    pub first_fallback: Option<Fallback>,
    /// The robot is the built-in Panda (its data-sheet limits give `franka_limits_ok`).
    pub panda: bool,
    /// The limits `limits_ok` checks.
    pub limits: CommandLimits,
    /// The strongest conflict seen.
    pub worst_conflict: Option<ConflictSummary>,
    /// The priority ratio the schedule used and its deepest stack.
    pub priority: PrioritySummary,
}

/// The ratio between the slacks of consecutive levels: asked for and used.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PrioritySummary {
    /// The scenario's `kappa`.
    pub kappa: f64,
    /// The ratio `K` used: `kappa`, or lower when the deepest stack would take the ratio across
    /// it beyond `max_chain_ratio` (`kappa_used^(levels - 1) <= max_chain_ratio`).
    pub kappa_used: f64,
    /// Levels of the deepest stack the schedule holds.
    pub levels: usize,
    /// `priority::MAX_CHAIN_RATIO`.
    pub max_chain_ratio: f64,
}

impl Summary {
    /// Summarises a recorded run.
    pub fn new(scenario: &Scenario, trace: &Trace, facts: &RunFacts<'_>) -> Self {
        let steps = trace.len();
        let n = trace.n_joints();
        let check_against = |limits: &CommandLimits| {
            check_commands(
                n,
                scenario.dt,
                steps,
                |k| trace.t(k),
                |k| trace.u(k),
                Some(limits),
            )
        };
        let check = check_against(&facts.limits);
        let franka_limits_ok = facts.panda.then(|| {
            let datasheet = crate::franka::limits();
            if datasheet == facts.limits {
                check.first_violation.is_none()
            } else {
                check_against(&datasheet).first_violation.is_none()
            }
        });
        let mut tasks = BTreeMap::new();
        for (m, name) in trace.task_names().iter().enumerate() {
            let mut s = TaskSummary {
                h_min: f64::INFINITY,
                h_max: f64::NEG_INFINITY,
                h_final: 0.0,
                delta_max: 0.0,
            };
            for k in 0..steps {
                let h = trace.h(k)[m];
                s.h_min = s.h_min.min(h);
                s.h_max = s.h_max.max(h);
                s.delta_max = s.delta_max.max(trace.delta(k)[m]);
            }
            if steps > 0 {
                s.h_final = trace.h(steps - 1)[m];
            } else {
                s.h_min = 0.0;
                s.h_max = 0.0;
            }
            tasks.insert(name.clone(), s);
        }
        let name = |i: usize| scenario.tasks[i].name.clone();
        let events = scenario
            .events
            .iter()
            .map(|e| {
                let (task, tasks) = match e.action {
                    EventAction::Insert { task, .. } | EventAction::Remove { task } => {
                        (name(task), None)
                    }
                    EventAction::Swap { a, b } => (name(a), Some([name(a), name(b)])),
                };
                EventSummary {
                    t: e.t,
                    kind: e.action.kind().as_str(),
                    task,
                    tasks,
                    tau: e.tau,
                }
            })
            .collect();
        let mut times: Vec<f64> = (0..steps).map(|k| trace.step_us(k)).collect();
        let chatter = chatter(trace);
        let damping = scenario.conflict_damping;
        Summary {
            scenario: scenario.name.clone(),
            scenario_dir: std::path::absolute(&scenario.base_dir)
                .unwrap_or_else(|_| scenario.base_dir.clone())
                .display()
                .to_string(),
            backend: facts.backend.to_owned(),
            controller: facts.controller,
            switch: facts.switch,
            insertion: facts.insertion,
            dt: scenario.dt,
            steps,
            wall_time_s: facts.wall_time_s,
            step_time_us: percentiles(&mut times),
            tasks,
            events,
            non_optimal_steps: facts.non_optimal_steps,
            first_fallback: facts.first_fallback.clone(),
            priority: facts.priority,
            max_abs_qdot: check.max_abs_qdot,
            max_abs_qddot: check.max_abs_qddot,
            max_abs_qdddot: check.max_abs_qdddot,
            franka_limits_ok,
            limits_ok: check.first_violation.is_none(),
            first_limit_violation: check.first_violation,
            limits: facts.limits.clone(),
            conflict_damping: (!damping.is_off()).then(|| DampingSummary {
                floor: damping.floor(),
                onset: damping.onset(),
                rate: damping.rate(),
            }),
            chatter,
            worst_conflict: facts.worst_conflict.clone(),
            sweep_seed: scenario.draw_seed,
        }
    }
}

/// The chattering of the trace's commands.
fn chatter(trace: &Trace) -> ChatterSummary {
    let mut detector = chatter_detector(trace.n_joints());
    for k in 0..trace.len() {
        // The trace holds finite commands only (the controller never returns NaN).
        let _ = detector.push(trace.t(k), trace.u(k));
    }
    chatter_of(&detector)
}

/// The detector behind [`Summary::chatter`] for `n` joints (threshold
/// [`cbf_core::ChatterDetector::DEFAULT_THRESHOLD`]), to be fed every command of a run.
pub fn chatter_detector(n: usize) -> cbf_core::ChatterDetector {
    cbf_core::ChatterDetector::new(n, cbf_core::ChatterDetector::DEFAULT_THRESHOLD)
        .expect("the default threshold is valid")
}

/// What `detector` (from [`chatter_detector`], fed a run's commands) says, by the summary's rule:
/// a joint chatters with at least [`CHATTER_MIN_REVERSALS`] reversals.
pub fn chatter_of(detector: &cbf_core::ChatterDetector) -> ChatterSummary {
    let joints: Vec<usize> = detector.chattering_inputs(CHATTER_MIN_REVERSALS).collect();
    ChatterSummary {
        chattering: !joints.is_empty(),
        threshold: cbf_core::ChatterDetector::DEFAULT_THRESHOLD,
        min_reversals: CHATTER_MIN_REVERSALS,
        reversals: detector.reversals().to_vec(),
        joints,
        first_reversal_t: detector
            .first_reversal()
            .iter()
            .flatten()
            .copied()
            .reduce(f64::min),
    }
}

/// Nearest-rank percentiles of `values` (sorted in place); zeros for an empty slice.
pub fn percentiles(values: &mut [f64]) -> StepTime {
    if values.is_empty() {
        return StepTime {
            p50: 0.0,
            p99: 0.0,
            max: 0.0,
        };
    }
    values.sort_by(f64::total_cmp);
    let rank =
        |p: f64| values[((p * values.len() as f64).ceil() as usize).clamp(1, values.len()) - 1];
    StepTime {
        p50: rank(0.50),
        p99: rank(0.99),
        max: values[values.len() - 1],
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nearest_rank_percentiles_of_1_to_100() {
        let mut v: Vec<f64> = (1..=100).rev().map(f64::from).collect();
        assert_eq!(
            percentiles(&mut v),
            StepTime {
                p50: 50.0,
                p99: 99.0,
                max: 100.0
            }
        );
        assert_eq!(
            percentiles(&mut [7.0]),
            StepTime {
                p50: 7.0,
                p99: 7.0,
                max: 7.0
            }
        );
    }
}
