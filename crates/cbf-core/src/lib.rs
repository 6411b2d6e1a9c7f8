#![doc = include_str!("../README.md")]

mod barrier;
mod cbf_task;
mod chatter;
mod class_k;
#[cfg(feature = "robot")]
mod collision;
mod conflict;
mod controller;
mod error;
#[cfg(feature = "robot")]
mod field_of_view;
mod hqp;
mod input_limits;
mod joint_limits;
mod output;
#[cfg(feature = "robot")]
mod pose;
mod report;
#[cfg(feature = "robot")]
pub mod robot;
mod system;
mod task;
mod well_formed;

pub use barrier::{BallSet, Barrier, BoxSet, FixedTarget, FnTarget, Target, TargetFn, Tracking};
pub use cbf_task::CbfTask;
pub use chatter::{ChatterDetector, ChatterError};
pub use class_k::{ClassK, CustomClassK};
pub use conflict::{Conflict, ConflictDamping};
pub use controller::{Controller, ControllerBuilder};
pub use error::{ConfigError, EvalError, SetTargetError, StepError, TargetError};
pub use hqp::HqpController;
pub use input_limits::InputLimits;
pub use joint_limits::JointLimits;
pub use output::{AffineOutput, Output, StateSelection};
pub use report::{FallbackReason, StepInfo, StepOutcome, TaskReport};
pub use system::{ControlAffine, Structure, VelocityResolved};
pub use task::{Criticality, Task, TaskRowsMut};
