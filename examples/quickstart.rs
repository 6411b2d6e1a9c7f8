//! The smallest complete use of the stack, crate by crate: a Franka Emika Panda at 1 kHz with
//! three tasks in one QP per step (paper eq. 12),
//!
//! * joint limits, safety-critical (never relaxed): `h_i = (q_max_i - q_i)(q_i - q_min_i)`;
//! * an end-effector position task `h = -|p - p_d|^2` (m^2), the higher soft task;
//! * a posture task `h = -|q - q_ready|^2` (rad^2), the lower soft task,
//!
//! with the fixed priority `position > posture` (the row `delta_position - delta_posture / kappa <= 0`,
//! kappa = 100), solved by the hand-written active-set backend. The two soft tasks conflict (the
//! target is away from the ready pose): both are relaxed, the posture task kappa times more, so the
//! arm ends much closer to the target than to the ready pose.
//!
//! Run it with `cargo run --release --example quickstart`.

#![allow(clippy::print_stdout)] // an example reports to its user on stdout

use cbf_stack::cbf_core::robot::{joint_limits, FramePosition, RobotSystem};
use cbf_stack::cbf_core::{
    CbfTask, ClassK, ControllerBuilder, FixedTarget, StateSelection, Tracking,
};
use cbf_stack::priority::{FixedPriority, InsertionForm, TaskSet};
use cbf_stack::qp_backends::ActiveSetSolver;
use cbf_stack::robot_kin::panda::READY;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let system = RobotSystem::panda();
    let tip = system.chain().tip_frame();
    let limits = joint_limits(system.chain(), 1.0, ClassK::linear(5.0)?)?;
    let target = [0.45, 0.25, 0.40]; // m, in the base frame panda_link0
    let position = CbfTask::soft(
        FramePosition::new(tip),
        Tracking::new(1.0, FixedTarget::new(target)?)?,
        ClassK::linear(2.0)?,
    );
    let posture = CbfTask::soft(
        StateSelection::new([0, 1, 2, 3, 4, 5, 6]),
        Tracking::new(1.0, FixedTarget::new(READY)?)?,
        ClassK::linear(2.0)?,
    );

    // The soft tasks by name (each is bound to the controller's task of the same name) and
    // their stack, highest level first.
    let tasks = TaskSet::new(["position", "posture"])?;
    let priorities = FixedPriority::new(
        tasks,
        &[["position"], ["posture"]],
        100.0,
        InsertionForm::Inert,
    )?;

    let mut controller = ControllerBuilder::new(system)
        .task("limits", limits)
        .task("position", position)
        .task("posture", posture)
        .slack_weight(100.0)
        .build::<ActiveSetSolver, _>(priorities, Default::default())?;

    let dt = 1e-3; // s
    let mut q = READY;
    for k in 0..5000 {
        let info = controller.step(&q, k as f64 * dt)?;
        assert!(info.is_solved(), "step {k}: {:?}", info.outcome);
        for (qi, ui) in q.iter_mut().zip(controller.u()) {
            *qi += dt * ui; // the velocity-resolved arm: q' = u
        }
    }
    println!("after 5 s at 1 kHz:");
    for report in controller.reports() {
        println!(
            "  {:<9} h = {:+.3e}   slack = {:.3e}",
            report.name,
            report.h_min(),
            report.delta
        );
    }
    Ok(())
}
