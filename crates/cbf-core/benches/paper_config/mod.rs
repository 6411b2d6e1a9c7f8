//! The paper's controller configuration (docs/method.md#the-experiment) with the kinematics stubbed by fixed
//! Jacobians, shared by `benches/step.rs` and `examples/profile_step.rs`: 7 joints, joint limits
//! (safety, as bounds), a 3-D position task and a 2-D image-point task (soft, image above
//! position, kappa = 10); and the same plus a soft posture task (3 soft tasks).

use cbf_core::{
    AffineOutput, CbfTask, ClassK, Controller, ControllerBuilder, FixedTarget, JointLimits,
    StateSelection, Tracking, VelocityResolved,
};
use priority::{FixedPriority, InsertionForm, TaskSet};
use qp_backends::ActiveSetSolver;

const Q_MIN: [f64; 7] = [
    -2.8973, -1.7628, -2.8973, -3.0718, -2.8973, -0.0175, -2.8973,
];
const Q_MAX: [f64; 7] = [2.8973, 1.7628, 2.8973, -0.0698, 2.8973, 3.7525, 2.8973];
const READY: [f64; 7] = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785];

/// A deterministic, full-rank 'Jacobian' of `rows x 7`.
fn jacobian(rows: usize, seed: f64) -> Vec<f64> {
    (0..rows * 7)
        .map(|i| ((i as f64 + 1.0) * seed).sin())
        .collect()
}

/// The benchmarked state: the Panda's ready pose with joints 0 and 3 moved.
pub fn state() -> [f64; 7] {
    let mut q = READY;
    q[0] = 0.2;
    q[3] = -2.0;
    q
}

/// The paper's configuration (docs/method.md#the-experiment): joint limits (safety, as bounds), the position
/// task and the image task (soft, image above position, kappa = 10): a QP with 9 variables, 3 rows
/// and 7 bounds.
pub fn controller() -> Controller<VelocityResolved, ActiveSetSolver, FixedPriority> {
    // Soft tasks (columns of K): position, image; image > position.
    let tasks = TaskSet::new(["position", "image"]).unwrap();
    builder()
        .slack_weight(10.0)
        .build::<ActiveSetSolver, _>(
            priority(tasks, &[&["image"], &["position"]]),
            Default::default(),
        )
        .unwrap()
}

/// The paper's configuration plus a soft posture task at the lowest level (image > position >
/// posture): a QP with 10 variables, 5 rows and 7 bounds.
pub fn controller_with_posture() -> Controller<VelocityResolved, ActiveSetSolver, FixedPriority> {
    // Soft tasks (columns of K): position, image, posture; image > position > posture.
    let tasks = TaskSet::new(["position", "image", "posture"]).unwrap();
    let posture = CbfTask::soft(
        StateSelection::new([0, 1, 2, 3, 4, 5, 6]),
        Tracking::new(0.1, FixedTarget::new(READY).unwrap()).unwrap(),
        ClassK::linear(1.0).unwrap(),
    );
    builder()
        .task("posture", posture)
        .slack_weight(10.0)
        .build::<ActiveSetSolver, _>(
            priority(tasks, &[&["image"], &["position"], &["posture"]]),
            Default::default(),
        )
        .unwrap()
}

fn priority(tasks: TaskSet, levels: &[&[&str]]) -> FixedPriority {
    FixedPriority::new(tasks, levels, 10.0, InsertionForm::Inert).unwrap()
}

/// The joint limits, the position task and the image task.
fn builder() -> ControllerBuilder<VelocityResolved> {
    let gamma = ClassK::linear(1.0).unwrap();
    let limits = JointLimits::new(Q_MIN, Q_MAX, 1.0, ClassK::linear(10.0).unwrap()).unwrap();
    let position = CbfTask::soft(
        AffineOutput::new(jacobian(3, 0.7), [0.3, 0.0, 0.5]).unwrap(),
        Tracking::new(1.0, FixedTarget::new([0.5, 0.2, 0.4]).unwrap()).unwrap(),
        gamma.clone(),
    );
    let image = CbfTask::soft(
        AffineOutput::new(jacobian(2, 1.3), [0.0, 0.0]).unwrap(),
        Tracking::new(1.0, FixedTarget::new([0.1, -0.05]).unwrap()).unwrap(),
        gamma,
    );
    ControllerBuilder::new(VelocityResolved::new(7))
        .task("limits", limits)
        .task("position", position)
        .task("image", image)
}
