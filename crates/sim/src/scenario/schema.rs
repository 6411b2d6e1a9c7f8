//! The scenario file as written by the user: plain serde structs, unknown keys rejected.
//!
//! These types mirror the TOML one to one; [`super::Scenario::from_toml`] turns them into a
//! checked [`super::Scenario`]. Every field is documented with its unit. A task's entry,
//! [`TaskSpec`], holds the keys every task has; the keys of each kind are in its module of
//! [`super::tasks`]. The words of `switch`, `insertion` and `profile` are priority's enums
//! (its `serde` feature).

use serde::Deserialize;

pub use super::tasks::{RawKeys, TaskSpec};

/// The whole scenario file.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioFile {
    /// Scenario name (used in the summary); defaults to the file stem.
    pub name: Option<String>,
    /// Free text for humans.
    pub description: Option<String>,
    /// Control period, s.
    pub dt: f64,
    /// Length of the run, s (the run has `round(duration / dt) + 1` steps, both ends included).
    pub duration: f64,
    /// How the configuration is integrated over one period.
    #[serde(default)]
    pub integrator: IntegratorSpec,
    /// QP backend name (`active-set`, `clarabel`); the CLI's `--backend` overrides it.
    pub backend: Option<String>,
    /// Weight `l > 0` of the slacks in the cost `|u|^2 + l |delta|^2` (paper eq. 10).
    pub l: f64,
    /// Priority ratio `kappa > 1` of the rows `delta_i - delta_j / kappa <= 0` (paper eq. 12).
    pub kappa: f64,
    /// The conflict damping of the slack weights: `"off"` (the paper's QP: `l` everywhere) or a
    /// table `{ floor, onset, rate }` (each optional; default `floor = 1e-4`, `onset = 1`,
    /// `rate = 50` 1/s, which is also the default when the key is absent).
    pub conflict_damping: Option<ConflictDampingSpec>,
    /// Which controller runs the tasks: `slack` (the paper's, default) or `hqp` (a strict
    /// hierarchy of QPs, the baseline); the CLI's `--controller` overrides it.
    #[serde(default)]
    pub controller: ControllerSpec,
    /// How every priority change moves `K(t)`; the CLI's `--switch` overrides it.
    #[serde(default)]
    pub switch: priority::TransitionMethod,
    /// How an inserted task's row uses its gain `rho(t)` (docs/method.md#inserting-and-removing-a-task).
    #[serde(default)]
    pub insertion: priority::InsertionForm,
    /// The robot and its start configuration.
    pub robot: RobotSpec,
    /// `[[obstacles]]`: what `collision` tasks keep the robot's spheres away from.
    #[serde(default)]
    pub obstacles: Vec<super::geometry::ObstacleSpec>,
    /// The tasks, in the order their columns appear in the trace.
    pub tasks: Vec<TaskSpec>,
    /// The schedule: insertions, removals and swaps of soft tasks, in time order.
    #[serde(default)]
    pub events: Vec<EventSpec>,
    /// `[sweep]`: what `cbf sweep` draws (crate::sweep); absent: the defaults.
    pub sweep: Option<SweepFile>,
}

/// The `[sweep]` table: ranges of the randomized variants of `cbf sweep` (and `cbf run --seed`).
/// Every key is optional; see crate::sweep for the defaults.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepFile {
    /// Half-width of the uniform start pose around `q0`, per joint, rad (m), `>= 0`.
    pub q0_spread: Option<f64>,
    /// Distance a drawn start pose keeps from the joint limits, rad (m), `>= 0`.
    pub q0_margin: Option<f64>,
    /// Half-width of the uniform offset of every component of a target: one number for every
    /// position, visual and posture task (in each task's units), or a table by task name.
    pub target_spread: Option<SpreadSpec>,
    /// Half-width of the uniform shift of every event's time, s, `>= 0`.
    pub event_jitter: Option<f64>,
    /// `[min, max]` of every event's transition length, s.
    pub tau: Option<[f64; 2]>,
    /// `[min, max]` of the priority ratio, each `> 1`.
    pub kappa: Option<[f64; 2]>,
    /// `[min, max]` of the slack weight, each `> 0`.
    pub l: Option<[f64; 2]>,
    /// The methods every variant runs with: `rotate`, `jump`, `linear` (the slack controller
    /// with that transition) or `hqp` (the strict hierarchy of QPs).
    pub switch: Option<Vec<SweepMethod>>,
}

/// A spread for every target task, or per task name.
#[derive(Debug, Clone, Deserialize)]
#[serde(untagged)]
pub enum SpreadSpec {
    /// The same half-width for every target task.
    All(f64),
    /// Half-width by task name (tasks not named are not perturbed).
    PerTask(std::collections::BTreeMap<String, f64>),
}

/// `conflict_damping = "off"` or `conflict_damping = { floor = .., onset = .., rate = .. }`.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(untagged)]
pub enum ConflictDampingSpec {
    /// The word `"off"` (checked when the scenario is validated).
    Word(DampingWord),
    /// The rule's parameters.
    Table(ConflictDampingTable),
}

/// The one word `conflict_damping` takes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DampingWord {
    /// No damping.
    Off,
}

/// The parameters of the conflict damping; absent ones take the recommended values.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ConflictDampingTable {
    /// The smallest factor on `l`, in `(0, 1]`.
    pub floor: Option<f64>,
    /// `1 - c` below which the weight is lowered, in `(0, 1]`.
    pub onset: Option<f64>,
    /// The largest `|d ln f / dt|`, 1/s, > 0.
    pub rate: Option<f64>,
}

/// Integration scheme of `q' = u` over one control period (`u` held constant).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum IntegratorSpec {
    /// `q += dt * u` (exact for the velocity-resolved arm with `u` held over the period).
    #[default]
    Euler,
    /// Classic fourth-order Runge-Kutta on `q' = u(q, t)`, re-solving the QP at the stages.
    Rk4,
}

/// One method a sweep compares: a transition method of the slack controller, or the strict
/// hierarchy.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SweepMethod {
    /// Slack controller, `K` rotated through its non-binding directions.
    Rotate,
    /// Slack controller, `K` jumping at the event.
    Jump,
    /// Slack controller, entrywise blend of `K`.
    Linear,
    /// The strict hierarchy of QPs (`controller = "hqp"`).
    Hqp,
}

impl SweepMethod {
    /// Its word in `sweep.csv` and `sweep.json`.
    pub fn word(self) -> &'static str {
        match self {
            SweepMethod::Rotate => "rotate",
            SweepMethod::Jump => "jump",
            SweepMethod::Linear => "linear",
            SweepMethod::Hqp => "hqp",
        }
    }

    /// The controller and transition method it runs (`None`: the scenario's, for `hqp`,
    /// whose hierarchy switches at the events whatever the method).
    pub fn controller_and_switch(self) -> (ControllerSpec, Option<priority::TransitionMethod>) {
        match self {
            SweepMethod::Rotate => (
                ControllerSpec::Slack,
                Some(priority::TransitionMethod::Rotate),
            ),
            SweepMethod::Jump => (
                ControllerSpec::Slack,
                Some(priority::TransitionMethod::Jump),
            ),
            SweepMethod::Linear => (
                ControllerSpec::Slack,
                Some(priority::TransitionMethod::Linear),
            ),
            SweepMethod::Hqp => (ControllerSpec::Hqp, None),
        }
    }

    /// `base` with this method's controller and transition method.
    pub fn options(self, base: &crate::simulate::RunOptions) -> crate::simulate::RunOptions {
        let (controller, switch) = self.controller_and_switch();
        crate::simulate::RunOptions {
            controller: Some(controller),
            switch: switch.or(base.switch),
            ..base.clone()
        }
    }
}

/// The controller that executes the tasks.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ControllerSpec {
    /// One QP with prioritized slacks (paper eq. 13).
    #[default]
    Slack,
    /// A strict hierarchy of QPs, one per priority level (`cbf_core::HqpController`): priority
    /// changes switch the hierarchy at the event time (no `tau`, no `rho`).
    Hqp,
}

/// The robot: the built-in Panda or a URDF chain.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotSpec {
    /// `"panda"` for the built-in Franka Emika Panda. Exclusive with `urdf`.
    pub builtin: Option<String>,
    /// Path of a URDF file, relative to the scenario file. Needs `base` and `tip`.
    pub urdf: Option<String>,
    /// Base link of the chain (URDF only).
    pub base: Option<String>,
    /// Tip link of the chain (URDF only).
    pub tip: Option<String>,
    /// Start configuration, rad (or m for prismatic joints), one per joint of the chain.
    pub q0: Vec<f64>,
    /// Limits the commands are checked against in `summary.json` (`limits_ok`), replacing the
    /// robot's own: the URDF's velocity limits, the built-in Panda's data sheet.
    pub limits: Option<LimitsSpec>,
    /// Spheres attached to the links, for the collision tasks: `"panda"` (the built-in set) or
    /// `[[robot.spheres]]` tables (`link`, `xyz` m in the link frame, `radius` m).
    pub spheres: Option<super::geometry::SpheresSpec>,
}

/// `[robot.limits]`: per-joint limits of the commanded motion, each list one value `> 0` per
/// joint of the chain (m/s, m/s^2, m/s^3 for a prismatic joint). Each is optional: without
/// `velocity` the robot's own apply; without `acceleration` or `jerk` that quantity is checked
/// only where the robot has limits for it (the built-in Panda).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LimitsSpec {
    /// `|u_j|` limits, rad/s.
    pub velocity: Option<Vec<f64>>,
    /// `|du_j/dt|` limits, rad/s^2.
    pub acceleration: Option<Vec<f64>>,
    /// `|d2u_j/dt2|` limits, rad/s^3.
    pub jerk: Option<Vec<f64>>,
}

/// A camera rigidly attached to the tip frame.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CameraSpec {
    /// Camera origin in the tip frame, m.
    pub xyz: [f64; 3],
    /// Camera orientation in the tip frame as roll-pitch-yaw (URDF convention), rad.
    #[serde(default)]
    pub rpy: [f64; 3],
}

/// A desired output: a constant list of numbers or a simple trajectory.
#[derive(Debug, Clone, Deserialize)]
#[serde(untagged)]
pub enum TargetSpec {
    /// A constant value.
    Constant(Vec<f64>),
    /// A function of time.
    Trajectory(TrajectorySpec),
}

/// A simple trajectory of the desired output.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields, tag = "kind", rename_all = "snake_case")]
pub enum TrajectorySpec {
    /// From `from` at `t0` to `to` at `t1` along a smoothstep, constant outside.
    Ramp {
        /// Value up to `t0`.
        from: Vec<f64>,
        /// Value from `t1` on.
        to: Vec<f64>,
        /// Start of the motion, s.
        t0: f64,
        /// End of the motion, s.
        t1: f64,
    },
    /// `center + amplitude * sin(2 pi frequency t + phase)`, componentwise.
    Sine {
        /// Mean value.
        center: Vec<f64>,
        /// Amplitude per component.
        amplitude: Vec<f64>,
        /// Frequency, Hz.
        frequency: f64,
        /// Phase, rad.
        #[serde(default)]
        phase: f64,
    },
}

/// One `[[events]]` entry of the schedule.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EventSpec {
    /// Start of the event, s.
    pub t: f64,
    /// What happens.
    pub kind: EventKind,
    /// The task inserted or removed (`insert`, `remove`).
    pub task: Option<String>,
    /// The two tasks exchanged (`swap`).
    pub tasks: Option<[String; 2]>,
    /// Priority level of an inserted task, 0 = highest soft level; default: a new lowest level.
    pub level: Option<usize>,
    /// Duration of the transition, s (0 = instantaneous).
    #[serde(default = "default_tau")]
    pub tau: f64,
    /// Time profile of the transition.
    #[serde(default)]
    pub profile: priority::Profile,
}

fn default_tau() -> f64 {
    1.0
}

/// Kind of a schedule event.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum EventKind {
    /// A soft task enters the stack.
    Insert,
    /// A soft task leaves the stack.
    Remove,
    /// Two soft tasks exchange their priority levels.
    Swap,
}

impl EventKind {
    /// The word used in scenario files and in the summary.
    pub fn as_str(self) -> &'static str {
        match self {
            EventKind::Insert => "insert",
            EventKind::Remove => "remove",
            EventKind::Swap => "swap",
        }
    }
}
