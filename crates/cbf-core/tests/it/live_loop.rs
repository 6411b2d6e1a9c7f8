//! Driving the controller from a live loop, on the Panda: priorities pushed while it runs, targets
//! set between steps, soft tasks bound to the columns of `K` by name, and `Controller: Send`.
#![cfg(feature = "robot")]

use cbf_core::robot::{joint_limits, FramePosition, RobotSystem};
use cbf_core::{
    CbfTask, ClassK, Controller, ControllerBuilder, FixedTarget, FnTarget, SetTargetError,
    StateSelection, Target, TargetError, Tracking, VelocityResolved,
};
use priority::{
    Event, FixedPriority, InsertionForm, LiveSchedule, Prioritization, PriorityError, Profile,
    Schedule, ScheduleSpec, Slot, TaskSet, TransitionMethod,
};
use proptest::prelude::*;
use qp_backends::{ActiveSetSolver, AnySolver, ClarabelSolver};
use robot_kin::panda;
use test_kit::SplitMix64;

const DT: f64 = 1e-3;
const KAPPA: f64 = 30.0;
/// A flange target 20 cm from where the posture task wants the flange: the two conflict.
const TARGET: [f64; 3] = [0.5, 0.25, 0.35];

#[test]
fn the_controller_is_send_for_every_shipped_backend_and_prioritization() {
    fn send<T: Send>() {}
    send::<Controller<RobotSystem, ActiveSetSolver, LiveSchedule>>();
    send::<Controller<RobotSystem, ClarabelSolver, Schedule>>();
    send::<Controller<RobotSystem, AnySolver, FixedPriority>>();
    send::<Controller<VelocityResolved, AnySolver, LiveSchedule>>();
    // And it can be moved into another thread and stepped there.
    let mut ctl = panda_controller(
        &["limits", "position", "posture"],
        fixed(&["position", "posture"]),
    );
    let u = std::thread::spawn(move || {
        ctl.step(&panda::READY, 0.0).unwrap();
        ctl.u().to_vec()
    })
    .join()
    .unwrap();
    assert!(u.iter().all(|v| v.is_finite()) && u.iter().any(|v| *v != 0.0));
}

/// The Panda's joint limits (safety), a flange position task and a posture task (soft), added in
/// the order `order` gives their names.
fn panda_controller<P: Prioritization>(
    order: &[&str],
    prioritization: P,
) -> Controller<RobotSystem, ActiveSetSolver, P> {
    let system = RobotSystem::panda();
    let limits = joint_limits(system.chain(), 1.0, ClassK::linear(5.0).unwrap()).unwrap();
    let position = CbfTask::soft(
        FramePosition::new(system.chain().tip_frame()),
        Tracking::new(1.0, FixedTarget::new(TARGET).unwrap()).unwrap(),
        ClassK::linear(2.0).unwrap(),
    );
    let posture = CbfTask::soft(
        StateSelection::new([0, 1, 2, 3, 4, 5, 6]),
        Tracking::new(1.0, FixedTarget::new(panda::READY).unwrap()).unwrap(),
        ClassK::linear(2.0).unwrap(),
    );
    let (mut limits, mut position, mut posture) = (Some(limits), Some(position), Some(posture));
    let mut builder = ControllerBuilder::new(system);
    for name in order {
        builder = match *name {
            "limits" => builder.task("limits", limits.take().unwrap()),
            "position" => builder.task("position", position.take().unwrap()),
            "posture" => builder.task("posture", posture.take().unwrap()),
            other => panic!("no task {other}"),
        };
    }
    builder
        .slack_weight(100.0)
        .build::<ActiveSetSolver, _>(prioritization, Default::default())
        .unwrap()
}

/// The stack `levels` (one task per level, highest first) over the tasks `position`, `posture`.
fn fixed(levels: &[&str]) -> FixedPriority {
    let tasks = TaskSet::new(["position", "posture"]).unwrap();
    let levels: Vec<Vec<&str>> = levels.iter().map(|n| vec![*n]).collect();
    FixedPriority::new(tasks, &levels, KAPPA, InsertionForm::Inert).unwrap()
}

/// Steps `ctl` in closed loop from the ready pose for `steps` steps of `dt`, calling `before`
/// ahead of each step; returns every command.
fn run<P: Prioritization>(
    ctl: &mut Controller<RobotSystem, ActiveSetSolver, P>,
    steps: usize,
    dt: f64,
    mut before: impl FnMut(&mut Controller<RobotSystem, ActiveSetSolver, P>, f64),
) -> Vec<Vec<f64>> {
    let mut q = panda::READY;
    let mut commands = Vec::with_capacity(steps);
    for k in 0..steps {
        let t = k as f64 * dt;
        before(ctl, t);
        let info = ctl.step(&q, t).unwrap();
        assert!(info.is_solved(), "t = {t}: {:?}", info.outcome);
        for (qi, ui) in q.iter_mut().zip(ctl.u()) {
            *qi += dt * ui;
        }
        commands.push(ctl.u().to_vec());
    }
    commands
}

fn largest_difference(a: &[Vec<f64>], b: &[Vec<f64>]) -> f64 {
    a.iter()
        .flatten()
        .zip(b.iter().flatten())
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

/// Soft tasks are bound to `K` by name: listing the tasks in another order changes no command
/// (up to the solver's rounding, the QP's rows being in another order), while the reverse stack
/// changes them by far more: the check would see priorities attached to the wrong tasks.
#[test]
fn the_order_of_the_task_calls_changes_nothing() {
    let reference = run(
        &mut panda_controller(
            &["limits", "position", "posture"],
            fixed(&["position", "posture"]),
        ),
        2000,
        DT,
        |_, _| {},
    );
    for order in [
        ["limits", "posture", "position"],
        ["posture", "position", "limits"],
        ["position", "limits", "posture"],
    ] {
        let mut ctl = panda_controller(&order, fixed(&["position", "posture"]));
        let other = run(&mut ctl, 2000, DT, |_, _| {});
        let diff = largest_difference(&reference, &other);
        assert!(diff < 1e-9, "{order:?}: commands differ by {diff} rad/s");
        // The slacks follow K's columns, whatever the order of the calls.
        let slack = |name| ctl.report(ctl.task_index(name).unwrap()).unwrap().delta;
        assert_eq!(ctl.slacks(), &[slack("position"), slack("posture")]);
        assert!(slack("position") < slack("posture") / KAPPA * (1.0 + 1e-6));
    }
    let reversed = run(
        &mut panda_controller(
            &["limits", "position", "posture"],
            fixed(&["posture", "position"]),
        ),
        2000,
        DT,
        |_, _| {},
    );
    assert!(largest_difference(&reference, &reversed) > 1e-3);
}

/// Three events: the posture task inserted at 0.3 s, a swap at 1.0 s and a swap back at 1.2 s,
/// while the first swap still turns.
fn events() -> Vec<Event> {
    vec![
        Event::insert(0.3, 0.5, Profile::Smoothstep, "posture", Slot::Bottom),
        Event::swap(1.0, 0.4, Profile::Quintic, "position", "posture"),
        Event::swap(1.2, 0.6, Profile::Linear, "position", "posture"),
    ]
}

fn live(method: TransitionMethod) -> LiveSchedule {
    let tasks = TaskSet::new(["position", "posture"]).unwrap();
    LiveSchedule::new(tasks, &[["position"]], KAPPA, method, InsertionForm::Inert).unwrap()
}

/// Events pushed while the controller runs, each when the loop reaches its time, give the
/// commands of the precomputed schedule bit for bit; an event before the latest step is refused
/// and changes nothing.
#[test]
fn live_events_give_the_commands_of_the_precomputed_schedule() {
    for method in TransitionMethod::ALL {
        let spec = ScheduleSpec {
            tasks: TaskSet::new(["position", "posture"]).unwrap(),
            initial: vec![vec!["position".into()]],
            events: events(),
            kappa: KAPPA,
            method,
            insertion_form: InsertionForm::Inert,
        };
        let order = ["limits", "position", "posture"];
        let precomputed = run(
            &mut panda_controller(&order, Schedule::new(&spec).unwrap()),
            2500,
            DT,
            |_, _| {},
        );
        let mut pending = events().into_iter().peekable();
        let mut refused = 0;
        let pushed = run(
            &mut panda_controller(&order, live(method)),
            2500,
            DT,
            |ctl, t| {
                while let Some(event) = pending.next_if(|e| e.time <= t) {
                    // Too late by one step: the controller's latest step is at t - dt.
                    let mut late = event.clone();
                    late.time = t - 2.0 * DT;
                    if t > 2.0 * DT {
                        let e = ctl.push_event(late).unwrap_err();
                        assert!(matches!(e, PriorityError::EventInPast { .. }), "{e}");
                        refused += 1;
                    }
                    ctl.push_event(event).unwrap();
                }
            },
        );
        assert_eq!(refused, 3);
        let bits =
            |c: &[Vec<f64>]| -> Vec<u64> { c.iter().flatten().map(|v| v.to_bits()).collect() };
        assert!(
            bits(&precomputed) == bits(&pushed),
            "{method:?}: commands differ by {}",
            largest_difference(&precomputed, &pushed)
        );
    }
}

/// The largest `|u_i(t_{k+1}) - u_i(t_k)|` over the run, rad/s.
fn peak_step_change(commands: &[Vec<f64>]) -> f64 {
    commands
        .windows(2)
        .flat_map(|w| w[0].iter().zip(&w[1]).map(|(a, b)| (a - b).abs()))
        .fold(0.0, f64::max)
}

/// Random swaps of the two conflicting tasks (starting after 0.8 s, when the conflict has
/// settled), pushed as the loop reaches them, at the same times whatever the period.
fn random_swaps(seed: u64) -> Vec<Event> {
    let mut rng = SplitMix64::new(seed);
    let profiles = [Profile::Linear, Profile::Smoothstep, Profile::Quintic];
    let mut t = 0.8;
    (0..4)
        .map(|_| {
            let tau = rng.uniform(0.2, 0.8);
            let profile = profiles[(rng.next_u64() % 3) as usize];
            let event = Event::swap(t, tau, profile, "position", "posture");
            t += rng.uniform(0.05, 0.5);
            event
        })
        .collect()
}

fn run_with_swaps(method: TransitionMethod, swaps: &[Event], dt: f64) -> Vec<Vec<f64>> {
    let mut schedule = live(method);
    schedule
        .push(Event::insert(
            0.0,
            0.3,
            Profile::Smoothstep,
            "posture",
            Slot::Bottom,
        ))
        .unwrap();
    let mut ctl = panda_controller(&["limits", "position", "posture"], schedule);
    let end = swaps.last().map_or(1.0, |e| e.time + e.tau + 0.3);
    let mut pending = swaps.iter().cloned().peekable();
    run(&mut ctl, (end / dt).round() as usize, dt, |ctl, t| {
        while let Some(event) = pending.next_if(|e| e.time <= t + 1e-12) {
            ctl.push_event(event).unwrap();
        }
    })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 6, failure_persistence: None, rng_seed: proptest::test_runner::RngSeed::Fixed(0x5eed_0019), ..ProptestConfig::default() })]

    /// Priorities changed while the arm moves, at random times (mostly during the previous
    /// swap): under `rotate` the command is Lipschitz in time, judged as the whole-chain test
    /// judges it (the peak change of `u` per step shrinks by more than 2 from dt to dt / 4);
    /// under `jump` it does not shrink (a jump in `u`).
    #[test]
    fn live_swaps_keep_the_panda_command_lipschitz_under_rotate(seed in any::<u64>()) {
        let swaps = random_swaps(seed);
        let (coarse, fine) = (
            peak_step_change(&run_with_swaps(TransitionMethod::Rotate, &swaps, DT)),
            peak_step_change(&run_with_swaps(TransitionMethod::Rotate, &swaps, DT / 4.0)),
        );
        prop_assert!(coarse / fine > 2.0, "rotate: peak |du| per step {coarse} at dt, {fine} at dt/4");
        let (coarse, fine) = (
            peak_step_change(&run_with_swaps(TransitionMethod::Jump, &swaps, DT)),
            peak_step_change(&run_with_swaps(TransitionMethod::Jump, &swaps, DT / 4.0)),
        );
        prop_assert!(coarse / fine < 1.3, "jump: peak |du| per step {coarse} at dt, {fine} at dt/4");
    }
}

/// The Panda's joint limits and a flange position task tracking `target`, alone in the stack.
fn tracker<T: Target + Send + 'static>(
    target: Tracking<T>,
) -> Controller<RobotSystem, ActiveSetSolver, FixedPriority> {
    let system = RobotSystem::panda();
    let limits = joint_limits(system.chain(), 1.0, ClassK::linear(5.0).unwrap()).unwrap();
    let position = CbfTask::soft(
        FramePosition::new(system.chain().tip_frame()),
        target,
        ClassK::linear(5.0).unwrap(),
    );
    let tasks = TaskSet::new(["position"]).unwrap();
    let prio = FixedPriority::new(tasks, &[["position"]], KAPPA, InsertionForm::Inert).unwrap();
    ControllerBuilder::new(system)
        .task("limits", limits)
        .task("position", position)
        .slack_weight(100.0)
        .build::<ActiveSetSolver, _>(prio, Default::default())
        .unwrap()
}

/// A target set every step to a moving trajectory, with its velocity, gives bit for bit the
/// commands of the same trajectory given as a function of time; without the velocity the
/// commands differ (the row has no feed-forward) and the tracking error is larger.
#[test]
fn targets_set_every_step_act_as_the_trajectory_they_follow() {
    let path = |t: f64, p: &mut [f64], v: &mut [f64]| {
        let w = 2.0;
        p.copy_from_slice(&[0.45 + 0.1 * (w * t).cos(), 0.1 * (w * t).sin(), 0.4]);
        v.copy_from_slice(&[-0.1 * w * (w * t).sin(), 0.1 * w * (w * t).cos(), 0.0]);
    };
    let moving = Tracking::new(1.0, FnTarget::new(3, path)).unwrap();
    let reference = run(&mut tracker(moving), 3000, DT, |_, _| {});
    let held = || Tracking::new(1.0, FixedTarget::new([0.55, 0.0, 0.4]).unwrap()).unwrap();
    let mut with_velocity = tracker(held());
    let fed = run(&mut with_velocity, 3000, DT, |ctl, t| {
        let (mut p, mut v) = ([0.0; 3], [0.0; 3]);
        path(t, &mut p, &mut v);
        ctl.set_target("position", &p, Some(&v)).unwrap();
    });
    let bits = |c: &[Vec<f64>]| -> Vec<u64> { c.iter().flatten().map(|v| v.to_bits()).collect() };
    assert!(
        bits(&reference) == bits(&fed),
        "differ by {}",
        largest_difference(&reference, &fed)
    );
    let mut without = tracker(held());
    let unfed = run(&mut without, 3000, DT, |ctl, t| {
        let (mut p, mut v) = ([0.0; 3], [0.0; 3]);
        path(t, &mut p, &mut v);
        ctl.set_target("position", &p, None).unwrap();
    });
    assert!(largest_difference(&reference, &unfed) > 1e-3);
    let error = |ctl: &Controller<RobotSystem, ActiveSetSolver, FixedPriority>| {
        ctl.report(1).unwrap().h_min()
    };
    assert!(
        error(&with_velocity) > 2.0 * error(&without),
        "h with feed-forward {} vs without {}",
        error(&with_velocity),
        error(&without)
    );
}

/// Bad targets are typed errors that name the task, and change nothing.
#[test]
fn bad_targets_are_refused_and_change_nothing() {
    let order = ["limits", "position", "posture"];
    let mut ctl = panda_controller(&order, fixed(&["position", "posture"]));
    let mut twin = panda_controller(&order, fixed(&["position", "posture"]));
    // (task, position, velocity, message)
    type Case<'a> = (&'a str, &'a [f64], Option<&'a [f64]>, &'a str);
    let cases: [Case; 6] = [
        (
            "nowhere",
            &[0.0; 3],
            None,
            "no task is named 'nowhere' (tasks: limits, position, posture)",
        ),
        (
            "limits",
            &[0.0; 7],
            None,
            "task 'limits': its target cannot be set: the task has no target",
        ),
        (
            "position",
            &[0.0; 2],
            None,
            "task 'position': target position has 2 entries, expected 3",
        ),
        (
            "position",
            &[0.1, f64::NAN, 0.2],
            None,
            "task 'position': target position[1] is not finite (NaN)",
        ),
        (
            "position",
            &[0.1, 0.2, 0.3],
            Some(&[0.0; 4]),
            "task 'position': target velocity has 4 entries, expected 3",
        ),
        (
            "posture",
            &panda::READY,
            Some(&[0.0, 0.0, f64::INFINITY, 0.0, 0.0, 0.0, 0.0]),
            "task 'posture': target velocity[2] is not finite (inf)",
        ),
    ];
    for (task, position, velocity, message) in cases {
        let e = ctl.set_target(task, position, velocity).unwrap_err();
        assert_eq!(e.to_string(), message);
    }
    assert!(matches!(
        ctl.set_target("limits", &[0.0; 7], None),
        Err(TargetError::Task {
            source: SetTargetError::NotSettable { .. },
            ..
        })
    ));
    // A target given as a function of time cannot be set.
    let fill = |_: f64, p: &mut [f64], v: &mut [f64]| {
        p.fill(0.4);
        v.fill(0.0);
    };
    let mut by_time = tracker(Tracking::new(1.0, FnTarget::new(3, fill)).unwrap());
    assert_eq!(
        by_time
            .set_target("position", &[0.1; 3], None)
            .unwrap_err()
            .to_string(),
        "task 'position': its target cannot be set: the target is a function of time"
    );
    // Nothing changed: the two controllers step alike.
    let a = run(&mut ctl, 200, DT, |_, _| {});
    let b = run(&mut twin, 200, DT, |_, _| {});
    assert_eq!(a, b);
}
