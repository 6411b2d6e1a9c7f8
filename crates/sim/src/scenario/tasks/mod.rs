//! The task kinds of scenario files, one module each: its keys (a serde struct), their checks
//! (errors name the key, `tasks[i].KEY`), its construction into the controller, the unit of its
//! `h`, and what the sweeps ([`crate::sweep`]) and the replay ([`crate::replay`]) need of it.
//!
//! A new kind is one new file here and one line in the list at the bottom of this file: the
//! list makes [`TaskKind`] (the `kind` word), [`TaskParams`] (the checked keys) and the dispatch
//! from those to each module's `Kind` implementation (a crate-private trait). The keys every task has (`name`,
//! `kind`, `gain`, `alpha`, `safety`) are read by [`TaskSpec`]; the others are kept as written
//! and read by the kind's module once the kind is known, so that a key that no kind has is
//! refused as an unknown field and a key of another kind as not applicable.

mod keys;

pub use keys::{RawKeys, TaskSpec, COMMON_KEYS};

use super::{Problem, ScenarioError, Target};
use crate::build::TaskContext;
use crate::replay::ReplayFrame;
use cbf_core::robot::RobotSystem;
use cbf_core::ControllerBuilder;
use serde::de::DeserializeOwned;
use std::sync::LazyLock;

/// A field (relative to the task, `offset`, `camera.xyz`) and what is wrong with it.
pub(crate) type FieldResult<T> = Result<T, (String, Problem)>;

/// The builder the kinds add their tasks to.
pub(crate) type Builder = ControllerBuilder<RobotSystem>;

/// What every task kind's module implements (for its checked parameters, one variant of
/// [`TaskParams`]).
pub(crate) trait Kind: Sized {
    /// The `kind` word of scenario files.
    const WORD: &'static str;
    /// `safety` when the file does not say.
    const DEFAULT_SAFETY: bool = false;
    /// `Some(kind)`: the task is always safety-critical and `safety = false` is refused as not
    /// applicable to `kind` (the words of the message).
    const ALWAYS_SAFETY: Option<&'static str> = None;
    /// The task has a `target` that the sweeps perturb (`target_spread`).
    const HAS_TARGET: bool = false;
    /// The task takes `gain`, `alpha` and `safety` (`false`: it refuses them; it is no barrier).
    const GAINS: bool = true;
    /// The kind adds a task (rows) to the controller; `false`: the QP's input bounds
    /// (`velocity_limits`), whose `h` in the trace is the controller's
    /// `input_limit_margin()`.
    const IS_TASK: bool = true;
    /// The keys of the kind as the file writes them (a serde struct, every key optional
    /// there; required ones are refused by [`Kind::check`]).
    type Keys: DeserializeOwned;

    /// Checks the keys without the robot (values, lengths that do not depend on the robot).
    ///
    /// # Errors
    /// The key (relative to the task) and the problem.
    fn check(keys: Self::Keys) -> FieldResult<Self>;

    /// The unit of the task's `h` (the plot legends and the replay print it).
    fn h_unit(&self) -> &'static str;

    /// The desired output, for the kinds that have one.
    fn target(&self) -> Option<&Target> {
        None
    }

    /// The desired output, to change (the sweeps' draws).
    fn target_mut(&mut self) -> Option<&mut Target> {
        None
    }

    /// Adds the task to `builder`; what needs the robot is checked here.
    ///
    /// # Errors
    /// A [`ScenarioError`] naming the key (`cx.field(..)`).
    fn add_to(&self, cx: &TaskContext<'_>, builder: Builder) -> Result<Builder, ScenarioError>;

    /// The replay's data of one frame (the forward kinematics of the frame are in `frame`).
    fn replay_frame(&self, frame: &mut ReplayFrame<'_>) {
        let _ = frame;
    }

    /// The replay's data of the whole run (after every frame: `extent` is the image half-width
    /// the frames need).
    fn replay_info(&self, info: &mut serde_json::Map<String, serde_json::Value>, extent: f64) {
        let _ = (info, extent);
    }
}

/// Generates [`TaskKind`], [`TaskParams`] and their dispatch from the list of kinds.
macro_rules! kinds {
    ($($variant:ident => $module:ident :: $ty:ident,)*) => {
        $(pub use $module::$ty;)*

        /// Which kind of task a `[[tasks]]` entry is (its `kind` word).
        #[derive(Debug, Clone, Copy, PartialEq, Eq)]
        pub enum TaskKind {
            $(
                #[doc = concat!("`kind = \"", stringify!($module), "\"`: [`", stringify!($ty), "`].")]
                $variant,
            )*
        }

        /// Kind-specific parameters of a task, checked.
        #[derive(Debug, Clone, PartialEq)]
        pub enum TaskParams {
            $(
                #[doc = concat!("`kind = \"", stringify!($module), "\"`.")]
                $variant($ty),
            )*
        }

        /// The keys of a task's kind, read but not checked yet.
        pub(crate) enum TaskKeys {
            $($variant(<$ty as Kind>::Keys),)*
        }

        impl TaskKind {
            /// Every kind, in the order of the list.
            pub const ALL: &'static [TaskKind] = &[$(TaskKind::$variant,)*];

            /// Every kind's word, in the order of [`TaskKind::ALL`].
            pub const WORDS: &'static [&'static str] = &[$(<$ty as Kind>::WORD,)*];

            /// The word used in scenario files.
            pub fn as_str(self) -> &'static str {
                match self {
                    $(TaskKind::$variant => <$ty as Kind>::WORD,)*
                }
            }

            /// The keys of this kind (besides [`COMMON_KEYS`]), in the order of its struct.
            pub fn keys(self) -> &'static [&'static str] {
                match self {
                    $(TaskKind::$variant => keys::fields_of::<<$ty as Kind>::Keys>(),)*
                }
            }

            /// `safety` when the file does not say.
            pub fn default_safety(self) -> bool {
                match self {
                    $(TaskKind::$variant => <$ty as Kind>::DEFAULT_SAFETY,)*
                }
            }

            /// `Some(words)`: always safety-critical (`safety = false` is not applicable).
            pub(crate) fn always_safety(self) -> Option<&'static str> {
                match self {
                    $(TaskKind::$variant => <$ty as Kind>::ALWAYS_SAFETY,)*
                }
            }

            /// The kind takes `gain`, `alpha` and `safety`.
            pub fn takes_gains(self) -> bool {
                match self {
                    $(TaskKind::$variant => <$ty as Kind>::GAINS,)*
                }
            }

            /// The kind adds a task to the controller (`false`: input bounds, whose trace
            /// column is the controller's input limit margin).
            pub fn is_task(self) -> bool {
                match self {
                    $(TaskKind::$variant => <$ty as Kind>::IS_TASK,)*
                }
            }

            /// The kind has a `target` that the sweeps perturb.
            pub fn has_target(self) -> bool {
                match self {
                    $(TaskKind::$variant => <$ty as Kind>::HAS_TARGET,)*
                }
            }

            /// Reads the keys of this kind from `raw` (the others are left for the check).
            pub(crate) fn read(self, raw: &RawKeys, text: &str) -> Result<TaskKeys, keys::KeyError> {
                Ok(match self {
                    $(TaskKind::$variant => TaskKeys::$variant(raw.read(self.keys(), text)?),)*
                })
            }
        }

        impl TaskKeys {
            /// Checks the keys read ([`Kind::check`]).
            pub(crate) fn check(self) -> FieldResult<TaskParams> {
                Ok(match self {
                    $(TaskKeys::$variant(keys) => TaskParams::$variant(<$ty as Kind>::check(keys)?),)*
                })
            }
        }

        $(
            impl From<$ty> for TaskParams {
                fn from(params: $ty) -> Self {
                    TaskParams::$variant(params)
                }
            }
        )*

        /// Calls `$call` on the kind's parameters of a [`TaskParams`].
        macro_rules! dispatch {
            ($params:expr, $p:ident => $call:expr) => {
                match $params {
                    $(TaskParams::$variant($p) => $call,)*
                }
            };
        }

        impl TaskParams {
            /// Its kind.
            pub fn kind(&self) -> TaskKind {
                match self {
                    $(TaskParams::$variant(_) => TaskKind::$variant,)*
                }
            }
        }
    };
}

// The kinds' modules, declared here rather than by `kinds!` so that rustfmt visits them.
pub mod collision;
pub mod ee_orientation;
pub mod ee_pose;
pub mod ee_position;
pub mod field_of_view;
pub mod joint_limits;
pub mod joint_posture;
pub mod keep_set;
pub mod self_collision;
pub mod velocity_limits;
pub mod visual_point;

kinds! {
    JointLimits => joint_limits::JointLimits,
    JointPosture => joint_posture::JointPosture,
    EePosition => ee_position::EePosition,
    VisualPoint => visual_point::VisualPoint,
    KeepSet => keep_set::KeepSet,
    EeOrientation => ee_orientation::EeOrientation,
    EePose => ee_pose::EePose,
    VelocityLimits => velocity_limits::VelocityLimits,
    Collision => collision::Collision,
    SelfCollision => self_collision::SelfCollision,
    FieldOfView => field_of_view::FieldOfView,
}

impl TaskParams {
    /// The unit of `h`, for plot legends and the replay.
    pub fn h_unit(&self) -> &'static str {
        dispatch!(self, p => p.h_unit())
    }

    /// The desired output, for the kinds that have one.
    pub fn target(&self) -> Option<&Target> {
        dispatch!(self, p => p.target())
    }

    /// The desired output, to change.
    pub fn target_mut(&mut self) -> Option<&mut Target> {
        dispatch!(self, p => p.target_mut())
    }

    /// Adds the task to `builder` ([`Kind::add_to`]).
    pub(crate) fn add_to(
        &self,
        cx: &TaskContext<'_>,
        builder: Builder,
    ) -> Result<Builder, ScenarioError> {
        dispatch!(self, p => p.add_to(cx, builder))
    }

    /// The replay's data of one frame.
    pub(crate) fn replay_frame(&self, frame: &mut ReplayFrame<'_>) {
        dispatch!(self, p => p.replay_frame(frame))
    }

    /// The replay's data of the whole run.
    pub(crate) fn replay_info(
        &self,
        info: &mut serde_json::Map<String, serde_json::Value>,
        extent: f64,
    ) {
        dispatch!(self, p => p.replay_info(info, extent))
    }
}

impl<'de> serde::Deserialize<'de> for TaskKind {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let word = String::deserialize(d)?;
        match TaskKind::WORDS.iter().position(|w| *w == word) {
            Some(k) => Ok(TaskKind::ALL[k]),
            None => Err(serde::de::Error::unknown_variant(&word, TaskKind::WORDS)),
        }
    }
}

/// Every key a task may have: [`COMMON_KEYS`], then each kind's own in the order of the list
/// (each once).
pub fn all_keys() -> &'static [&'static str] {
    static ALL: LazyLock<Vec<&'static str>> = LazyLock::new(|| {
        let mut all: Vec<&'static str> = COMMON_KEYS.to_vec();
        for kind in TaskKind::ALL {
            for key in kind.keys() {
                if !all.contains(key) {
                    all.push(key);
                }
            }
        }
        all
    });
    &ALL
}

/// The words of the kinds that have a target, for messages (`a, b and c`).
pub fn kinds_with_target() -> String {
    let words: Vec<&str> = (TaskKind::ALL.iter())
        .filter(|k| k.has_target())
        .map(|k| k.as_str())
        .collect();
    match words.split_last() {
        Some((last, rest)) if !rest.is_empty() => format!("{} and {last}", rest.join(", ")),
        Some((last, _)) => (*last).to_owned(),
        None => String::new(),
    }
}

/// The checks every kind shares.
pub(crate) mod check {
    use super::{FieldResult, Problem};

    /// A finite number `> 0`.
    pub fn positive(value: f64) -> Result<f64, Problem> {
        if value.is_finite() && value > 0.0 {
            Ok(value)
        } else {
            Err(Problem::NotPositive { value })
        }
    }

    /// Every value finite (the error names `field[k]`).
    pub fn finite_all(field: &str, values: &[f64]) -> FieldResult<()> {
        match values.iter().position(|v| !v.is_finite()) {
            Some(k) => Err((
                format!("{field}[{k}]"),
                Problem::NotFinite { value: values[k] },
            )),
            None => Ok(()),
        }
    }

    /// A finite number (the error names `field`).
    pub fn finite(field: &str, value: f64) -> FieldResult<f64> {
        if value.is_finite() {
            Ok(value)
        } else {
            Err((field.to_owned(), Problem::NotFinite { value }))
        }
    }

    /// `value` or a [`Problem::Missing`] of `key` for `kind`.
    pub fn required<T>(key: &str, value: Option<T>, kind: &'static str) -> FieldResult<T> {
        value.ok_or_else(|| (key.to_owned(), Problem::Missing { kind }))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each kind's word is its module's name, and no kind has a key of the common ones.
    #[test]
    fn words_and_keys_are_consistent() {
        assert_eq!(
            TaskKind::WORDS,
            [
                "joint_limits",
                "joint_posture",
                "ee_position",
                "visual_point",
                "keep_set",
                "ee_orientation",
                "ee_pose",
                "velocity_limits",
                "collision",
                "self_collision",
                "field_of_view",
            ]
        );
        for kind in TaskKind::ALL {
            for key in kind.keys() {
                assert!(!COMMON_KEYS.contains(key), "{kind:?}: {key}");
            }
            assert_eq!(
                kind.has_target(),
                kind.keys().contains(&"target"),
                "{kind:?}"
            );
        }
    }
}
