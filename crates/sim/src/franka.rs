//! What a real Franka Emika Panda accepts: a check of a commanded joint-velocity sequence against
//! its data-sheet limits (MATH.md section 9, as `robot_kin::panda` holds them).
//!
//! The robot takes a joint velocity `u` every period `dt`; it rejects a command whose velocity,
//! finite-difference acceleration `(u_k - u_{k-1}) / dt` or jerk
//! `(u_k - 2 u_{k-1} + u_{k-2}) / dt^2` breaks a limit. The arm is at rest before the first command
//! (`u_{-1} = u_{-2} = 0`), as a real run starts.

use robot_kin::panda::{
    ACCELERATION_LIMITS as ACCELERATION, JERK_LIMITS as JERK, VELOCITY_LIMITS as VELOCITY,
};
use serde::Serialize;

/// Which derivative of the command broke a limit.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Quantity {
    /// The commanded velocity itself.
    Velocity,
    /// Its first finite difference.
    Acceleration,
    /// Its second finite difference.
    Jerk,
}

/// The first limit a command sequence broke.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Violation {
    /// Which quantity.
    pub quantity: Quantity,
    /// Joint index (0-based).
    pub joint: usize,
    /// Time of the offending command, s.
    pub t: f64,
    /// Its value (rad/s, rad/s^2 or rad/s^3).
    pub value: f64,
    /// The limit it broke.
    pub limit: f64,
}

/// Largest magnitudes of the command and its finite differences, per joint, and the first violation.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CommandCheck {
    /// max |u| per joint, rad/s.
    pub max_abs_qdot: Vec<f64>,
    /// max |du/dt| per joint, rad/s^2.
    pub max_abs_qddot: Vec<f64>,
    /// max |d2u/dt2| per joint, rad/s^3.
    pub max_abs_qdddot: Vec<f64>,
    /// The earliest command that broke a Panda limit (velocity checked first at equal times).
    pub first_violation: Option<Violation>,
}

/// Checks commands `u(k)` (one slice of `n` joint velocities per step, `dt` apart, the first at
/// time `t(k)`). With `panda = false` the maxima are computed but no limit is checked.
pub fn check_commands<'a>(
    n: usize,
    dt: f64,
    steps: usize,
    t: impl Fn(usize) -> f64,
    u: impl Fn(usize) -> &'a [f64],
    panda: bool,
) -> CommandCheck {
    let mut check = CommandCheck {
        max_abs_qdot: vec![0.0; n],
        max_abs_qddot: vec![0.0; n],
        max_abs_qdddot: vec![0.0; n],
        first_violation: None,
    };
    let zeros = vec![0.0; n];
    let (mut prev, mut prev2): (&[f64], &[f64]) = (&zeros, &zeros);
    for k in 0..steps {
        let now = u(k);
        for j in 0..n {
            let v = now[j];
            let a = (now[j] - prev[j]) / dt;
            let jerk = (now[j] - 2.0 * prev[j] + prev2[j]) / (dt * dt);
            check.max_abs_qdot[j] = check.max_abs_qdot[j].max(v.abs());
            check.max_abs_qddot[j] = check.max_abs_qddot[j].max(a.abs());
            check.max_abs_qdddot[j] = check.max_abs_qdddot[j].max(jerk.abs());
            if panda && check.first_violation.is_none() && j < 7 {
                let tests = [
                    (Quantity::Velocity, v, VELOCITY[j]),
                    (Quantity::Acceleration, a, ACCELERATION[j]),
                    (Quantity::Jerk, jerk, JERK[j]),
                ];
                if let Some(&(quantity, value, limit)) =
                    tests.iter().find(|(_, x, lim)| x.abs() > *lim)
                {
                    check.first_violation = Some(Violation {
                        quantity,
                        joint: j,
                        t: t(k),
                        value,
                        limit,
                    });
                }
            }
        }
        prev2 = prev;
        prev = now;
    }
    check
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(commands: &[[f64; 7]], dt: f64) -> CommandCheck {
        check_commands(
            7,
            dt,
            commands.len(),
            |k| k as f64 * dt,
            |k| &commands[k][..],
            true,
        )
    }

    #[test]
    fn a_smooth_ramp_passes() {
        // u = 0.5 t^2 on joint 0 over 1 s at 1 kHz: |u| <= 0.5, |u'| <= 1, |u''| = 1 (all tiny).
        let dt = 1e-3;
        let commands: Vec<[f64; 7]> = (0..1000)
            .map(|k| {
                let t = k as f64 * dt;
                let mut u = [0.0; 7];
                u[0] = 0.5 * t * t;
                u
            })
            .collect();
        let check = run(&commands, dt);
        assert_eq!(check.first_violation, None);
        assert!(
            (check.max_abs_qddot[0] - 1.0).abs() < 1e-2,
            "{}",
            check.max_abs_qddot[0]
        );
        assert!(
            (check.max_abs_qdddot[0] - 1.0).abs() < 1e-2,
            "{}",
            check.max_abs_qdddot[0]
        );
    }

    #[test]
    fn a_jump_of_10_mrad_per_s_breaks_the_acceleration_limit_of_joint_1() {
        // A step of 0.01 rad/s in one 1 ms period is 10 rad/s^2 > 7.5 (joint 1), and the jump
        // also breaks no velocity limit; the violation is reported at the step's time.
        let dt = 1e-3;
        let mut commands = vec![[0.0; 7]; 10];
        for c in commands.iter_mut().skip(5) {
            c[1] = 0.01;
        }
        let v = run(&commands, dt).first_violation.expect("a violation");
        // The jerk of that step is 0.01 / 1e-6 = 1e4 > 3750 too; acceleration is checked first.
        assert_eq!((v.quantity, v.joint), (Quantity::Acceleration, 1));
        assert!((v.t - 0.005).abs() < 1e-12);
        assert!((v.value - 10.0).abs() < 1e-9);
    }

    #[test]
    fn too_fast_is_a_velocity_violation() {
        let mut commands = vec![[0.0; 7]; 3];
        commands[2][6] = 3.0;
        let v = run(&commands, 1.0).first_violation.expect("a violation");
        assert_eq!((v.quantity, v.joint, v.value), (Quantity::Velocity, 6, 3.0));
    }
}
