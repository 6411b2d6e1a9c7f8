//! The error of a scenario that cannot be run: which file, which field, what is wrong.

use thiserror::Error;

/// A scenario file that cannot be run. Displays as one line: `FILE: FIELD: REASON`.
#[derive(Debug, Error)]
#[error("{file}: {field}: {problem}")]
pub struct ScenarioError {
    /// The scenario file (a path, or `embedded:NAME` for a built-in scenario).
    pub file: String,
    /// Dotted path of the offending field, `tasks[1].gain`; `(document)` for the whole file.
    pub field: String,
    /// What is wrong (boxed: some diagnoses from the other crates are large).
    pub problem: Box<Problem>,
}

impl ScenarioError {
    /// An error about `field` of `file`.
    pub fn new(file: &str, field: impl Into<String>, problem: Problem) -> Self {
        let field = field.into();
        let field = if field.is_empty() {
            "(document)".to_owned()
        } else {
            field
        };
        Self {
            file: file.to_owned(),
            field,
            problem: Box::new(problem),
        }
    }
}

/// What is wrong with a field.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum Problem {
    /// The TOML does not parse, or a value has the wrong type, or a key is unknown or missing
    /// (serde's message, with the position in the file).
    #[error("line {line}, column {column}: {message}")]
    Syntax {
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
        /// The parser's description.
        message: String,
    },
    /// A number that must be finite and strictly positive is not.
    #[error("must be a finite number > 0, got {value}")]
    NotPositive {
        /// The value given.
        value: f64,
    },
    /// A number that must be finite is not.
    #[error("must be finite, got {value}")]
    NotFinite {
        /// The value given.
        value: f64,
    },
    /// A number below its lower bound.
    #[error("must be greater than {min}, got {value}")]
    TooSmall {
        /// The value given.
        value: f64,
        /// The exclusive lower bound.
        min: f64,
    },
    /// A list with the wrong number of entries.
    #[error("expected {expected} values, got {got}")]
    Length {
        /// Entries required.
        expected: usize,
        /// Entries given.
        got: usize,
    },
    /// A task name that is empty or would break the CSV header.
    #[error("task name '{name}' must be non-empty and use only letters, digits, '_' and '-'")]
    BadName {
        /// The name given.
        name: String,
    },
    /// Two tasks with one name.
    #[error("task name '{name}' is used by tasks[{first}] already")]
    DuplicateTask {
        /// The repeated name.
        name: String,
        /// Index of the first task with it.
        first: usize,
    },
    /// A reference to a task that does not exist.
    #[error("no task is named '{name}'")]
    UnknownTask {
        /// The name referred to.
        name: String,
    },
    /// A removal or swap of a task that is not in the stack at that time.
    #[error(
        "'{name}' is not in the stack at t = {t} s (it is inserted later, or was removed already)"
    )]
    NotInStack {
        /// The task.
        name: String,
        /// The event's time, s.
        t: f64,
    },
    /// An insertion of a task that is in the stack already.
    #[error("'{name}' is already in the stack at t = {t} s")]
    AlreadyInStack {
        /// The task.
        name: String,
        /// The event's time, s.
        t: f64,
    },
    /// A schedule event about a safety-critical task (those are always active, above every soft task).
    #[error("'{name}' is safety-critical: it is always active and takes no part in the schedule")]
    SafetyScheduled {
        /// The task.
        name: String,
    },
    /// A level beyond the current stack.
    #[error("level {level} does not exist at t = {t} s (the stack has {levels} levels; {levels} makes a new lowest one)")]
    NoSuchLevel {
        /// The level asked for.
        level: usize,
        /// Levels in the stack then.
        levels: usize,
        /// The event's time, s.
        t: f64,
    },
    /// A swap of a task with itself.
    #[error("a swap needs two different tasks, got '{name}' twice")]
    SwapWithItself {
        /// The task.
        name: String,
    },
    /// A field the kind requires is absent.
    #[error("required for kind = {kind}")]
    Missing {
        /// The kind (`ee_position`, `insert`, ...).
        kind: &'static str,
    },
    /// A field given that its kind does not use.
    #[error("not a field of kind = {kind}")]
    NotApplicable {
        /// The kind.
        kind: &'static str,
    },
    /// Events out of time order.
    #[error("events must be in time order: t = {t} s comes after t = {previous} s")]
    OutOfOrder {
        /// This event's time, s.
        t: f64,
        /// The previous event's time, s.
        previous: f64,
    },
    /// An event outside the run.
    #[error("t = {t} s lies outside the run [0, {duration}] s")]
    OutsideRun {
        /// The event's time, s.
        t: f64,
        /// The run's length, s.
        duration: f64,
    },
    /// A trajectory whose end comes before its start.
    #[error("t1 = {t1} s must be after t0 = {t0} s")]
    EmptyRamp {
        /// Start, s.
        t0: f64,
        /// End, s.
        t1: f64,
    },
    /// Too many steps for one run.
    #[error("duration / dt gives {steps} steps, more than the {max} a run may have")]
    TooManySteps {
        /// Steps the run would have.
        steps: f64,
        /// The cap.
        max: usize,
    },
    /// Neither or both of `builtin` and `urdf`.
    #[error("give exactly one of builtin = \"panda\" or urdf = \"FILE\" (with base and tip)")]
    RobotSource,
    /// A built-in robot that does not exist.
    #[error("unknown built-in robot '{name}' (built in: panda)")]
    UnknownRobot {
        /// The name given.
        name: String,
    },
    /// A file the scenario refers to cannot be read.
    #[error("cannot read '{path}': {reason}")]
    Unreadable {
        /// The path as resolved.
        path: String,
        /// The operating system's reason.
        reason: String,
    },
    /// The URDF is invalid or names links it lacks (robot-kin's diagnosis).
    #[error("{0}")]
    Urdf(#[source] robot_kin::ModelError),
    /// The kinematics cannot be evaluated at the start configuration.
    #[error("{0}")]
    Kinematics(#[source] robot_kin::KinError),
    /// A visual target the camera sees from behind (or on its plane) at the start configuration.
    #[error("the camera sees the point from behind at q0 (depth Z = {depth} m; it must be > 0)")]
    BehindCamera {
        /// Depth of the point along the camera's optical axis, m.
        depth: f64,
    },
    /// A backend name that is not compiled in.
    #[error("unknown QP backend '{name}' (compiled in: {available})")]
    UnknownBackend {
        /// The name given.
        name: String,
        /// Comma-separated names that exist.
        available: String,
    },
    /// The controller refused a task or the task set (cbf-core's diagnosis).
    #[error("{0}")]
    Controller(#[source] cbf_core::ConfigError),
    /// The schedule is invalid (the priority crate's diagnosis).
    #[error("{0}")]
    Schedule(#[source] priority::PriorityError),
    /// A `[min, max]` range whose bounds are the wrong way round.
    #[error("the range [{min}, {max}] has min > max")]
    BadRange {
        /// Lower bound given.
        min: f64,
        /// Upper bound given.
        max: f64,
    },
    /// A number that must be finite and `>= 0` is not.
    #[error("must be a finite number >= 0, got {value}")]
    Negative {
        /// The value given.
        value: f64,
    },
    /// A list that must not be empty or repeat an entry.
    #[error("{0}")]
    BadList(String),
    /// A link that is not on the chain.
    #[error("'{name}' is not a link of the chain (its links: {links})")]
    UnknownLink {
        /// The name given.
        name: String,
        /// The chain's links, base to tip, comma-separated.
        links: String,
    },
    /// A joint without a velocity limit and no `max` for it.
    #[error("joint {joint} ('{name}') has no velocity limit in the robot model: give max = [...] (rad/s, one per joint)")]
    NoVelocityLimit {
        /// Index of the joint.
        joint: usize,
        /// Its name.
        name: String,
    },
    /// A second task of a kind that a scenario may have once.
    #[error("a scenario has one {kind} task at most (tasks[{first}] is one)")]
    OnlyOne {
        /// The kind.
        kind: &'static str,
        /// Index of the first.
        first: usize,
    },
    /// A reference to an obstacle that does not exist.
    #[error("no obstacle is named '{name}' (obstacles: {known})")]
    UnknownObstacle {
        /// The name given.
        name: String,
        /// The obstacles' names, comma-separated.
        known: String,
    },
    /// A name used twice in a list whose names must be unique.
    #[error("'{name}' is used by {first} already")]
    DuplicateName {
        /// The repeated name.
        name: String,
        /// The first entry with it (`obstacles[0]`).
        first: String,
    },
    /// A collision task without what it needs (robot spheres, obstacles, pairs).
    #[error("{0}")]
    Nothing(String),
    /// A plane normal that is not of unit length.
    #[error("must have unit length (within 1e-9), got |normal| = {norm}")]
    NotUnit {
        /// Its length.
        norm: f64,
    },
    /// A number outside its open or half-open range.
    #[error("must be in {range}, got {value}")]
    OutOfRange {
        /// The value given.
        value: f64,
        /// The range (`(0, 1]`).
        range: &'static str,
    },
    /// An unknown word among fixed ones.
    #[error("unknown {what} '{name}' (known: {known})")]
    UnknownWord {
        /// What it names (`sphere set`).
        what: &'static str,
        /// The word given.
        name: String,
        /// The words known, comma-separated.
        known: &'static str,
    },
    /// A sweep draw that makes the scenario invalid (the drawn scenario's own error, with the
    /// run seed that drew it).
    #[error("the draw of run seed {seed} is invalid: {reason}")]
    BadDraw {
        /// The run seed.
        seed: u64,
        /// What is wrong with the drawn scenario.
        reason: String,
    },
}
