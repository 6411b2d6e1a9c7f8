//! Events of a schedule: a change of the stack at a time, with a transition time and profile.

use crate::error::EventKind;
use crate::profile::Profile;
use crate::stack::Slot;

/// A change of the stack (tasks named as in the schedule's [`crate::TaskSet`]).
#[derive(Debug, Clone, PartialEq)]
pub enum Change {
    /// Insert an absent task at `slot`. Its `rho` ramps `0 -> 1` and its pairs turn from "no
    /// relation" into place.
    Insert {
        /// The task.
        task: String,
        /// Where it goes.
        slot: Slot,
    },
    /// Remove a present task. Its `rho` ramps back to 0 and its pairs return to "no relation".
    Remove {
        /// The task.
        task: String,
    },
    /// Exchange the levels of two present tasks (a no-op when they share a level).
    Swap {
        /// One task.
        a: String,
        /// The other task.
        b: String,
    },
    /// Move a present task to `slot`; the slot index refers to the stack after the task has been
    /// taken out (a level it leaves empty has disappeared).
    Move {
        /// The task.
        task: String,
        /// Where it goes.
        slot: Slot,
    },
    /// Replace the whole stack (levels of names, highest first). Tasks that enter are inserted,
    /// tasks that leave are removed.
    Replace {
        /// The new levels.
        levels: Vec<Vec<String>>,
    },
}

impl Change {
    /// The kind of change (for messages).
    pub fn kind(&self) -> EventKind {
        match self {
            Change::Insert { .. } => EventKind::Insert,
            Change::Remove { .. } => EventKind::Remove,
            Change::Swap { .. } => EventKind::Swap,
            Change::Move { .. } => EventKind::Move,
            Change::Replace { .. } => EventKind::Replace,
        }
    }

    /// The tasks the change names (empty for [`Change::Replace`], which concerns the whole stack).
    pub(crate) fn named_tasks(&self) -> Vec<&str> {
        match self {
            Change::Insert { task, .. } | Change::Remove { task } | Change::Move { task, .. } => {
                vec![task]
            }
            Change::Swap { a, b } => vec![a, b],
            Change::Replace { .. } => Vec::new(),
        }
    }
}

/// A change of the stack starting at `time` and completed at `time + tau` (seconds), following
/// `profile`.
#[derive(Debug, Clone, PartialEq)]
pub struct Event {
    /// When the transition starts, in seconds (finite, `>= 0`).
    pub time: f64,
    /// How long the transition takes, in seconds (finite, `>= 0`; 0 is an instant switch).
    pub tau: f64,
    /// The transition's shape in time.
    pub profile: Profile,
    /// What changes.
    pub change: Change,
}

impl Event {
    /// An event with all its parts.
    pub fn new(time: f64, tau: f64, profile: Profile, change: Change) -> Self {
        Self {
            time,
            tau,
            profile,
            change,
        }
    }

    /// Insert `task` at `slot`.
    pub fn insert(
        time: f64,
        tau: f64,
        profile: Profile,
        task: impl Into<String>,
        slot: Slot,
    ) -> Self {
        Self::new(
            time,
            tau,
            profile,
            Change::Insert {
                task: task.into(),
                slot,
            },
        )
    }

    /// Remove `task`.
    pub fn remove(time: f64, tau: f64, profile: Profile, task: impl Into<String>) -> Self {
        Self::new(time, tau, profile, Change::Remove { task: task.into() })
    }

    /// Swap the levels of `a` and `b`.
    pub fn swap(
        time: f64,
        tau: f64,
        profile: Profile,
        a: impl Into<String>,
        b: impl Into<String>,
    ) -> Self {
        Self::new(
            time,
            tau,
            profile,
            Change::Swap {
                a: a.into(),
                b: b.into(),
            },
        )
    }

    /// Move `task` to `slot`.
    pub fn relocate(
        time: f64,
        tau: f64,
        profile: Profile,
        task: impl Into<String>,
        slot: Slot,
    ) -> Self {
        Self::new(
            time,
            tau,
            profile,
            Change::Move {
                task: task.into(),
                slot,
            },
        )
    }

    /// Replace the whole stack by `levels` (names, highest level first).
    pub fn replace<L, S>(time: f64, tau: f64, profile: Profile, levels: &[L]) -> Self
    where
        L: AsRef<[S]>,
        S: AsRef<str>,
    {
        let levels = levels
            .iter()
            .map(|l| l.as_ref().iter().map(|s| s.as_ref().to_owned()).collect())
            .collect();
        Self::new(time, tau, profile, Change::Replace { levels })
    }
}
