//! What a real robot accepts: a check of the commanded joint velocities, and of their
//! finite-difference acceleration and jerk, against the robot's limits.
//!
//! A velocity-controlled arm takes a joint velocity `u_k` every period `dt` and rejects a command
//! whose velocity `u_k`, acceleration `(u_k - u_{k-1}) / dt` or jerk
//! `(u_k - 2 u_{k-1} + u_{k-2}) / dt^2` breaks a limit (joint by joint, in rad/s, rad/s^2,
//! rad/s^3; m/s, m/s^2, m/s^3 for a prismatic joint). The arm is at rest before the first
//! command (`u_{-1} = u_{-2} = 0`), as a real run starts.
//!
//! Which limits ([`CommandLimits`]): every URDF states each joint's velocity limit
//! (`<limit velocity=...>`, none for a continuous joint without `<limit>`), so velocities are
//! always checked; a URDF has no acceleration or jerk limits, so those are checked where the
//! robot has them: the built-in Panda's data sheet ([`crate::franka`]), or a scenario's
//! `[robot.limits]` table, whose `velocity`, `acceleration` and `jerk` arrays replace the
//! robot's own.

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

impl Quantity {
    /// The word `summary.json` uses.
    pub fn as_str(self) -> &'static str {
        match self {
            Quantity::Velocity => "velocity",
            Quantity::Acceleration => "acceleration",
            Quantity::Jerk => "jerk",
        }
    }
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
    /// Its value (signed; rad/s, rad/s^2 or rad/s^3).
    pub value: f64,
    /// The limit its magnitude broke.
    pub limit: f64,
}

/// Per-joint limits of the command, each `> 0`; `+inf` means no limit for that joint (a
/// continuous URDF joint without `<limit>`; `summary.json` writes it as `null`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CommandLimits {
    /// `|u_j|` limits, rad/s (m/s).
    pub velocity: Vec<f64>,
    /// `|du_j/dt|` limits, rad/s^2 (m/s^2); `None`: acceleration is not checked.
    pub acceleration: Option<Vec<f64>>,
    /// `|d2u_j/dt2|` limits, rad/s^3 (m/s^3); `None`: jerk is not checked.
    pub jerk: Option<Vec<f64>>,
}

impl CommandLimits {
    /// The quantities these limits check, in the order they are checked.
    pub fn checked(&self) -> impl Iterator<Item = Quantity> + '_ {
        [
            Some(Quantity::Velocity),
            self.acceleration.as_ref().map(|_| Quantity::Acceleration),
            self.jerk.as_ref().map(|_| Quantity::Jerk),
        ]
        .into_iter()
        .flatten()
    }
}

/// Largest magnitudes of the command and its finite differences, per joint, and the first
/// violation.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CommandCheck {
    /// max |u| per joint, rad/s.
    pub max_abs_qdot: Vec<f64>,
    /// max |du/dt| per joint, rad/s^2.
    pub max_abs_qddot: Vec<f64>,
    /// max |d2u/dt2| per joint, rad/s^3.
    pub max_abs_qdddot: Vec<f64>,
    /// The first command that broke a limit: the earliest step; within it the lowest joint;
    /// within that velocity, then acceleration, then jerk.
    pub first_violation: Option<Violation>,
}

/// Checks commands `u(k)` (one slice of `n` joint velocities per step, `dt` apart, step `k` at
/// time `t(k)`) against `limits` (`None`: the maxima only). A limit list shorter than `n` leaves
/// the joints beyond it unchecked. The same check as a [`CommandChecker`] fed step by step.
pub fn check_commands<'a>(
    n: usize,
    dt: f64,
    steps: usize,
    t: impl Fn(usize) -> f64,
    u: impl Fn(usize) -> &'a [f64],
    limits: Option<&CommandLimits>,
) -> CommandCheck {
    let mut checker = CommandChecker::new(n, dt, limits);
    for k in 0..steps {
        checker.push(t(k), u(k));
    }
    checker.finish()
}

/// The largest `|du/dt|` of a command sequence: where and when.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Peak {
    /// The magnitude, rad/s^2 (m/s^2); 0 for an empty or constant-zero sequence.
    pub value: f64,
    /// Time of the command, s (the first time the peak was reached).
    pub t: f64,
    /// Joint index (0-based; the lowest joint at that time).
    pub joint: usize,
}

/// [`check_commands`] as a stream: [`CommandChecker::push`] one command at a time, without
/// keeping them (its buffers are allocated once, in [`CommandChecker::new`]), then
/// [`CommandChecker::finish`]. The result is the same, bit for bit.
#[derive(Debug, Clone)]
pub struct CommandChecker<'l> {
    dt: f64,
    limits: Option<&'l CommandLimits>,
    check: CommandCheck,
    prev: Vec<f64>,
    prev2: Vec<f64>,
    peak: Peak,
}

impl<'l> CommandChecker<'l> {
    /// A checker of `n` joints at period `dt` against `limits` (`None`: the maxima only); the
    /// arm is at rest before the first command.
    pub fn new(n: usize, dt: f64, limits: Option<&'l CommandLimits>) -> Self {
        Self {
            dt,
            limits,
            check: CommandCheck {
                max_abs_qdot: vec![0.0; n],
                max_abs_qddot: vec![0.0; n],
                max_abs_qdddot: vec![0.0; n],
                first_violation: None,
            },
            prev: vec![0.0; n],
            prev2: vec![0.0; n],
            peak: Peak {
                value: 0.0,
                t: 0.0,
                joint: 0,
            },
        }
    }

    /// The command `now` (one value per joint) at time `t` (s).
    pub fn push(&mut self, t: f64, now: &[f64]) {
        let dt = self.dt;
        let check = &mut self.check;
        let limit = |list: Option<&Vec<f64>>, j: usize| {
            list.and_then(|l| l.get(j).copied())
                .unwrap_or(f64::INFINITY)
        };
        for (j, &v) in now.iter().enumerate().take(self.prev.len()) {
            let (prev, prev2) = (self.prev[j], self.prev2[j]);
            let a = (v - prev) / dt;
            let jerk = (v - 2.0 * prev + prev2) / (dt * dt);
            check.max_abs_qdot[j] = check.max_abs_qdot[j].max(v.abs());
            check.max_abs_qddot[j] = check.max_abs_qddot[j].max(a.abs());
            check.max_abs_qdddot[j] = check.max_abs_qdddot[j].max(jerk.abs());
            if a.abs() > self.peak.value {
                self.peak = Peak {
                    value: a.abs(),
                    t,
                    joint: j,
                };
            }
            if let (Some(l), None) = (self.limits, check.first_violation) {
                let tests = [
                    (Quantity::Velocity, v, limit(Some(&l.velocity), j)),
                    (Quantity::Acceleration, a, limit(l.acceleration.as_ref(), j)),
                    (Quantity::Jerk, jerk, limit(l.jerk.as_ref(), j)),
                ];
                // A NaN command is never within a limit.
                if let Some(&(quantity, value, limit)) = tests
                    .iter()
                    .find(|(_, x, lim)| x.is_nan() || x.abs() > *lim)
                {
                    check.first_violation = Some(Violation {
                        quantity,
                        joint: j,
                        t,
                        value,
                        limit,
                    });
                }
            }
        }
        std::mem::swap(&mut self.prev, &mut self.prev2);
        self.prev.copy_from_slice(&now[..self.prev2.len()]);
    }

    /// The first violation so far.
    pub fn first_violation(&self) -> Option<&Violation> {
        self.check.first_violation.as_ref()
    }

    /// The largest `|du/dt|` so far (equal to the largest entry of
    /// [`CommandCheck::max_abs_qddot`]).
    pub fn peak_qddot(&self) -> Peak {
        self.peak
    }

    /// The check of every command pushed.
    pub fn finish(self) -> CommandCheck {
        self.check
    }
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
            Some(&crate::franka::limits()),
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

    /// Velocity limits only (a URDF robot without `[robot.limits]`): an acceleration of 1e4
    /// passes, a velocity above the joint's limit does not; `+inf` is no limit; NaN is flagged.
    #[test]
    fn velocity_only_limits_ignore_acceleration_and_jerk() {
        let limits = CommandLimits {
            velocity: vec![1.0, f64::INFINITY],
            acceleration: None,
            jerk: None,
        };
        assert_eq!(limits.checked().collect::<Vec<_>>(), [Quantity::Velocity]);
        let check = |commands: &[[f64; 2]]| {
            check_commands(
                2,
                1e-3,
                commands.len(),
                |k| k as f64,
                |k| &commands[k][..],
                Some(&limits),
            )
            .first_violation
        };
        assert_eq!(check(&[[0.0, 0.0], [0.9, 1e9], [0.0, -1e9]]), None);
        let v = check(&[[0.0, 5.0], [-1.5, 0.0]]).expect("joint 0 too fast at step 1");
        assert_eq!(
            (v.quantity, v.joint, v.t, v.value, v.limit),
            (Quantity::Velocity, 0, 1.0, -1.5, 1.0)
        );
        let v = check(&[[0.0, f64::NAN]]).expect("NaN is never within a limit");
        assert_eq!((v.quantity, v.joint), (Quantity::Velocity, 1));
        let unchecked = check_commands(2, 1.0, 1, |_| 0.0, |_| &[9.0, 9.0][..], None);
        assert_eq!(
            (unchecked.first_violation, unchecked.max_abs_qdot[0]),
            (None, 9.0)
        );
    }
}
