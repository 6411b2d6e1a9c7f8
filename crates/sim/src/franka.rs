//! What a real Franka Emika Panda accepts: its data-sheet limits of joint velocity, acceleration
//! and jerk (as `robot_kin::panda` holds them), checked by [`crate::limits::check_commands`].
//! `summary.json`'s `franka_limits_ok` is that check for a run of the built-in Panda.

use crate::limits::CommandLimits;
pub use crate::limits::{Quantity, Violation};
use robot_kin::panda::{ACCELERATION_LIMITS, JERK_LIMITS, VELOCITY_LIMITS};

/// The Panda's data-sheet limits: velocity (rad/s), acceleration (rad/s^2) and jerk (rad/s^3)
/// of each of its seven joints.
pub fn limits() -> CommandLimits {
    CommandLimits {
        velocity: VELOCITY_LIMITS.to_vec(),
        acceleration: Some(ACCELERATION_LIMITS.to_vec()),
        jerk: Some(JERK_LIMITS.to_vec()),
    }
}
