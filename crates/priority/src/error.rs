//! The crate's error type: every variant says what is wrong and where.

use std::fmt;

use thiserror::Error;

/// Which kind of change an event makes (used to name events in errors).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EventKind {
    /// Insert a task into the stack.
    Insert,
    /// Remove a task from the stack.
    Remove,
    /// Exchange the levels of two tasks.
    Swap,
    /// Move a task to another level.
    Move,
    /// Replace the whole stack.
    Replace,
}

impl EventKind {
    /// The lower-case word used in messages and file formats (`insert`, `remove`, ...).
    pub fn as_str(self) -> &'static str {
        match self {
            EventKind::Insert => "insert",
            EventKind::Remove => "remove",
            EventKind::Swap => "swap",
            EventKind::Move => "move",
            EventKind::Replace => "replace",
        }
    }
}

impl fmt::Display for EventKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// Where a piece of schedule input came from: the initial stack or an event (by its index in the
/// list given to [`crate::Schedule::new`], 0-based, and its kind).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Origin {
    /// A stack given on its own (for example to [`crate::TaskSet::stack`]).
    Stack,
    /// The schedule's initial stack.
    InitialStack,
    /// Event number `index` of the schedule's event list.
    Event {
        /// 0-based position in the event list as given (before sorting by time).
        index: usize,
        /// The kind of change the event makes.
        kind: EventKind,
    },
    /// An event pushed into a [`crate::LiveSchedule`] while it runs.
    Pushed {
        /// 0-based count of the events pushed before it (refused ones included).
        index: usize,
        /// The kind of change the event makes.
        kind: EventKind,
    },
}

impl fmt::Display for Origin {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Origin::Stack => f.write_str("stack"),
            Origin::InitialStack => f.write_str("initial stack"),
            Origin::Event { index, kind } => write!(f, "event {index} ({kind})"),
            Origin::Pushed { index, kind } => write!(f, "pushed event {index} ({kind})"),
        }
    }
}

/// Everything that can be wrong with priorities, stacks and schedules.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum PriorityError {
    /// `kappa` (the ratio between the slacks of consecutive levels) must be finite and `> 1`.
    #[error("kappa must be a finite number greater than 1, got {value}")]
    InvalidKappa {
        /// The value given.
        value: f64,
    },
    /// A buffer or matrix has the wrong number of entries.
    #[error("{what}: expected {expected} entries, got {got}")]
    Dimension {
        /// Which piece of data.
        what: &'static str,
        /// The size required.
        expected: usize,
        /// The size given.
        got: usize,
    },
    /// An entry of a user-given prioritization matrix is NaN or infinite.
    #[error("K[{row}][{col}] is not finite ({value})")]
    NonFiniteEntry {
        /// Row index (0-based).
        row: usize,
        /// Column (task) index (0-based).
        col: usize,
        /// The offending value.
        value: f64,
    },
    /// No `d > 0` satisfies `K d <= 0`: the QP could become infeasible (docs/method.md#priorities-the-matrix-k).
    #[error(
        "K ({n_rows} x {n_tasks}) is not well-formed: no d > 0 satisfies K d <= 0; rows {rows:?} together force a slack to 0"
    )]
    NotWellFormed {
        /// Rows of `K`.
        n_rows: usize,
        /// Columns (tasks) of `K`.
        n_tasks: usize,
        /// Rows with a positive LP multiplier: a subset of rows that alone admits no `d > 0`.
        rows: Vec<usize>,
    },
    /// The rows of a user-given `K` ask the slacks for a ratio along a chain of relations that
    /// the QP cannot meet in double precision.
    #[error(
        "the rows of K ask the slacks for a ratio of {ratio:.3e} between task {top} and task \
         {bottom} along a chain of {length} relations, beyond the bound {bound:.0e} \
         (priority::MAX_CHAIN_RATIO): lower the ratios of the rows (kappa) or use fewer levels"
    )]
    ChainTooDeep {
        /// The largest product of the rows' ratios along a chain.
        ratio: f64,
        /// Column of the task at the top of that chain.
        top: usize,
        /// Column of the task at its bottom.
        bottom: usize,
        /// Relations along it.
        length: usize,
        /// [`crate::MAX_CHAIN_RATIO`].
        bound: f64,
    },
    /// A stack deeper than a [`crate::LiveSchedule`] was built for.
    #[error(
        "{at}: the stack would have {levels} levels, more than the {max_levels} this live \
         schedule was built for (its kappa is capped for that depth); build it with \
         LiveSchedule::with_max_levels and more levels"
    )]
    TooManyLevels {
        /// The initial stack or the event.
        at: Origin,
        /// Levels the stack would have.
        levels: usize,
        /// Levels allowed.
        max_levels: usize,
    },
    /// Two tasks of a task set share a name.
    #[error("task name '{name}' is given twice (tasks {first} and {second})")]
    DuplicateTaskName {
        /// The repeated name.
        name: String,
        /// Index of its first occurrence.
        first: usize,
        /// Index of its second occurrence.
        second: usize,
    },
    /// A name that is not in the task set.
    #[error("{at}: unknown task '{task}'")]
    UnknownTask {
        /// Where the name was used.
        at: Origin,
        /// The name.
        task: String,
    },
    /// A task index `>= n_tasks`.
    #[error("{at}: task index {index} is out of range (there are {n_tasks} tasks)")]
    TaskIndexOutOfRange {
        /// Where the index was used.
        at: Origin,
        /// The index.
        index: usize,
        /// Number of tasks.
        n_tasks: usize,
    },
    /// A stack lists a task more than once.
    #[error("{at}: task '{task}' appears more than once in the stack")]
    DuplicateTask {
        /// Which stack.
        at: Origin,
        /// The task (its name, or its index for index-built stacks).
        task: String,
    },
    /// An event's time is negative, NaN or infinite.
    #[error("{at}: time must be finite and >= 0 s, got {value}")]
    InvalidTime {
        /// The event.
        at: Origin,
        /// The value given, in seconds.
        value: f64,
    },
    /// An event's transition time `tau` is negative, NaN or infinite.
    #[error("{at}: transition time tau must be finite and >= 0 s, got {value}")]
    InvalidDuration {
        /// The event.
        at: Origin,
        /// The value given, in seconds.
        value: f64,
    },
    /// An event removes, swaps or moves a task that is not in the stack at that time.
    #[error("{at}: task '{task}' is not in the stack at t = {time} s")]
    NotInStack {
        /// The event.
        at: Origin,
        /// The task.
        task: String,
        /// The event's time, in seconds.
        time: f64,
    },
    /// An event inserts a task that is already in the stack at that time.
    #[error("{at}: task '{task}' is already in the stack at t = {time} s")]
    AlreadyInStack {
        /// The event.
        at: Origin,
        /// The task.
        task: String,
        /// The event's time, in seconds.
        time: f64,
    },
    /// A swap names the same task twice.
    #[error("{at}: cannot swap task '{task}' with itself")]
    SwapWithItself {
        /// The event.
        at: Origin,
        /// The task.
        task: String,
    },
    /// A level index beyond the stack.
    #[error("{at}: level {level} does not exist (the stack has {n_levels} levels at that point)")]
    LevelOutOfRange {
        /// The event.
        at: Origin,
        /// The level asked for.
        level: usize,
        /// Levels available.
        n_levels: usize,
    },
    /// An event pushed into a [`crate::LiveSchedule`] starts before a time already read or an
    /// event already pushed: the past cannot change.
    #[error("{at}: starts at t = {time} s, before t = {earliest} s ({why}); a live event must start at or after it")]
    EventInPast {
        /// The event.
        at: Origin,
        /// Its time, in seconds.
        time: f64,
        /// The earliest time it could start, in seconds.
        earliest: f64,
        /// What fixed that time (`the last time read`, `the last event pushed`).
        why: &'static str,
    },
    /// A task set and a stack (or matrix) of different sizes.
    #[error("{what}: the task set has {expected} tasks, the {what} has {got}")]
    TaskCount {
        /// What was given with the task set (`stack`, `matrix`).
        what: &'static str,
        /// Number of names in the task set.
        expected: usize,
        /// Number of tasks it has.
        got: usize,
    },
    /// Two events at the same instant both concern one task (or one of them replaces the whole
    /// stack): their combined effect would depend on an order the user did not state.
    #[error("{first} and {second} at t = {time} s are ambiguous: both concern {what}")]
    AmbiguousEvents {
        /// The earlier event in the list.
        first: Origin,
        /// The later event in the list.
        second: Origin,
        /// The common time, in seconds.
        time: f64,
        /// What both concern (`task 'x'` or `the whole stack`).
        what: String,
    },
    /// Two events at the same instant ask for different transition times or profiles; they form
    /// one transition, which has one `tau` and one profile.
    #[error("{first} and {second} at t = {time} s start one transition but ask for different tau or profile")]
    ConflictingTransitions {
        /// The earlier event in the list.
        first: Origin,
        /// The later event in the list.
        second: Origin,
        /// The common time, in seconds.
        time: f64,
    },
}
