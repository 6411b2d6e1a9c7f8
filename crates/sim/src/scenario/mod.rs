//! Scenarios: what to simulate, read from TOML ([`schema`]) and checked ([`Scenario::from_toml`]).
//!
//! A checked [`Scenario`] holds only values that make sense on their own (positive gains, events
//! in time order that refer to existing soft tasks, a schedule where nothing is removed before it
//! is inserted). What needs the robot model (the length of `q0`, a camera that sees its point from
//! the front) is checked when the run is built, with the same kind of error.

mod embedded;
mod error;
pub mod geometry;
mod locate;
pub mod schema;
mod target;
pub mod tasks;
mod validate;

pub use embedded::{default_scenario, embedded, EmbeddedScenario, DEFAULT_SCENARIO, EMBEDDED};
pub use error::{Problem, ScenarioError};
pub use locate::{locate, Location};
pub use schema::{ControllerSpec, EventKind, IntegratorSpec, SweepMethod};
pub use target::Target;
pub use tasks::{TaskKind, TaskParams};

use std::path::PathBuf;

/// Most steps a run may have (a memory guard: the trace keeps every step).
pub const MAX_STEPS: usize = 20_000_000;

/// A checked scenario.
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario {
    /// Name used in the summary.
    pub name: String,
    /// Where it came from, as error messages spell it (a path, or `embedded:NAME`).
    pub origin: String,
    /// The TOML text it was read from, which `cbf run` records as `scenario.toml` (a scenario
    /// changed in code after loading no longer matches it).
    pub source: String,
    /// Directory that relative paths (a URDF) are resolved against.
    pub base_dir: PathBuf,
    /// Control period, s.
    pub dt: f64,
    /// Length of the run, s.
    pub duration: f64,
    /// Number of control steps, `round(duration / dt) + 1` (t = 0 and t = duration included).
    pub steps: usize,
    /// Integration scheme.
    pub integrator: IntegratorSpec,
    /// Backend named in the file, if any.
    pub backend: Option<String>,
    /// Slack weight `l`.
    pub l: f64,
    /// Priority ratio `kappa`.
    pub kappa: f64,
    /// The conflict damping of the slack weights.
    pub conflict_damping: cbf_core::ConflictDamping,
    /// The controller that executes the tasks.
    pub controller: ControllerSpec,
    /// Transition method of priority changes.
    pub switch: priority::TransitionMethod,
    /// Insertion form.
    pub insertion: priority::InsertionForm,
    /// The robot model.
    pub robot: RobotSource,
    /// Start configuration (rad / m).
    pub q0: Vec<f64>,
    /// `[robot.limits]`: limits that replace the robot's own in the summary's check.
    pub limits: RobotLimits,
    /// The spheres on the robot's links (`[robot] spheres`), for the collision tasks.
    pub spheres: geometry::RobotSpheres,
    /// The obstacles (`[[obstacles]]`), in file order.
    pub obstacles: Vec<geometry::ObstacleDef>,
    /// The tasks, in file order.
    pub tasks: Vec<TaskDef>,
    /// The schedule, in time order.
    pub events: Vec<Event>,
    /// The checked `[sweep]` table: what `cbf sweep` and `cbf run --seed` draw
    /// ([`crate::sweep`]).
    pub sweep: crate::sweep::SweepSpec,
    /// The run seed whose draws [`crate::sweep::draw`] applied (`None`: the scenario as read).
    pub draw_seed: Option<u64>,
}

/// Where the kinematic chain comes from.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum RobotSource {
    /// The built-in Franka Emika Panda (docs/method.md#the-pandas-data), base `panda_link0`, tip the flange.
    Panda,
    /// A URDF chain.
    Urdf {
        /// The file, resolved against the scenario's directory.
        path: PathBuf,
        /// Base link.
        base: String,
        /// Tip link.
        tip: String,
    },
}

/// The checked `[robot.limits]` table: every value finite and `> 0` (the lengths, which need the
/// robot, are checked when the run is built). `None`: not given.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RobotLimits {
    /// Joint velocity limits, rad/s (m/s).
    pub velocity: Option<Vec<f64>>,
    /// Joint acceleration limits, rad/s^2 (m/s^2).
    pub acceleration: Option<Vec<f64>>,
    /// Joint jerk limits, rad/s^3 (m/s^3).
    pub jerk: Option<Vec<f64>>,
}

/// A checked task.
#[derive(Debug, Clone, PartialEq)]
pub struct TaskDef {
    /// Unique name.
    pub name: String,
    /// `gamma_T > 0` (1 for a kind without a gain: `velocity_limits`).
    pub gain: f64,
    /// Class-K slope `alpha > 0`, 1/s (1 for a kind without one).
    pub alpha: f64,
    /// Safety-critical (no slack, always active).
    pub safety: bool,
    /// What the task controls: the checked keys of its kind ([`tasks`]).
    pub kind: TaskParams,
}

/// A checked schedule event.
#[derive(Debug, Clone, PartialEq)]
pub struct Event {
    /// Start, s.
    pub t: f64,
    /// Transition length, s.
    pub tau: f64,
    /// Transition profile.
    pub profile: priority::Profile,
    /// What happens, with task indices into [`Scenario::tasks`].
    pub action: EventAction,
}

/// What an event does.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum EventAction {
    /// Insert a soft task at `level` (`None`: a new lowest level).
    Insert {
        /// Task index.
        task: usize,
        /// Level to join, 0 = highest soft level.
        level: Option<usize>,
    },
    /// Remove a soft task.
    Remove {
        /// Task index.
        task: usize,
    },
    /// Exchange the levels of two soft tasks.
    Swap {
        /// First task index.
        a: usize,
        /// Second task index.
        b: usize,
    },
}

impl EventAction {
    /// The kind word (`insert`, `remove`, `swap`).
    pub fn kind(&self) -> EventKind {
        match self {
            EventAction::Insert { .. } => EventKind::Insert,
            EventAction::Remove { .. } => EventKind::Remove,
            EventAction::Swap { .. } => EventKind::Swap,
        }
    }
}

impl Scenario {
    /// Parses and checks a scenario. `origin` names the file in error messages; relative paths in
    /// it resolve against `base_dir`; `default_name` is used when the file has no `name`.
    ///
    /// # Errors
    /// A [`ScenarioError`] naming the file, the field and the problem.
    pub fn from_toml(
        text: &str,
        origin: &str,
        base_dir: PathBuf,
        default_name: &str,
    ) -> Result<Self, ScenarioError> {
        validate::parse(text, origin, base_dir, default_name)
    }

    /// Reads and checks the scenario file at `path`.
    ///
    /// # Errors
    /// An unreadable file, or any problem of [`Scenario::from_toml`].
    pub fn from_file(path: &std::path::Path) -> Result<Self, ScenarioError> {
        let origin = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| {
            ScenarioError::new(
                &origin,
                "",
                Problem::Unreadable {
                    path: origin.clone(),
                    reason: e.to_string(),
                },
            )
        })?;
        let base_dir = path.parent().map(PathBuf::from).unwrap_or_default();
        let stem = path
            .file_stem()
            .and_then(|s| s.to_str())
            .unwrap_or("scenario");
        Self::from_toml(&text, &origin, base_dir, stem)
    }

    /// Index of the task named `name`.
    pub fn task_index(&self, name: &str) -> Option<usize> {
        self.tasks.iter().position(|t| t.name == name)
    }

    /// An error about `field` of this scenario's file.
    pub fn error(&self, field: impl Into<String>, problem: Problem) -> ScenarioError {
        ScenarioError::new(&self.origin, field, problem)
    }
}
