//! Insertion gains (docs/method.md#inserting-and-removing-a-task), with the priority crate's `Schedule` inserting a task at
//! t = 0.3 s (tau = 0.1 s, lowest level). Before the insertion, `InsertionForm::Inert` has no
//! effect at all (the command equals the run without the task); the paper's form still resists
//! any decrease of the task's `h`, and pays slack for it.

use crate::common;

use cbf_core::{ConflictDamping, ControllerBuilder, VelocityResolved};
use common::{track, track_affine, ConstPriority};
use priority::{
    Event, InsertionForm, Prioritization, Profile, Schedule, ScheduleSpec, Slot, TaskSet,
    TransitionMethod,
};
use qp_backends::ActiveSetSolver;

const DT: f64 = 1e-3;
const STEPS: usize = 500;
const T_INSERT: f64 = 0.3;

/// Commands and the inserted task's slacks of a 0.5 s run; `None`: without the second task.
fn run(with_second: Option<InsertionForm>) -> (Vec<[f64; 3]>, Vec<f64>) {
    // main pulls x0 + x1 up (towards 1.5); the inserted task wants x0 + x1 = -2: they conflict.
    let main = track(&[0, 1, 2], &[1.0, 0.5, -0.3], 1.0, 2.0);
    // The insertion forms alone, with the paper's QP: the conflict damping (on by default)
    // relaxes the inserted task once it conflicts, which is tested in `live_loop` and the sim
    // crate's `chatter` tests.
    let b = ControllerBuilder::new(VelocityResolved::new(3))
        .conflict_damping(ConflictDamping::off())
        .task("main", main);
    let mut ctl = match with_second {
        None => b
            .build::<ActiveSetSolver, _>(
                ConstPriority::none(1).named(&["main"]),
                Default::default(),
            )
            .unwrap(),
        Some(form) => {
            let spec = ScheduleSpec {
                tasks: TaskSet::new(["main", "inserted"]).unwrap(),
                initial: vec![vec!["main".to_owned()]],
                events: vec![Event::insert(
                    T_INSERT,
                    0.1,
                    Profile::Smoothstep,
                    "inserted",
                    Slot::Bottom,
                )],
                kappa: 10.0,
                method: TransitionMethod::Rotate,
                insertion_form: form,
            };
            let inserted = track_affine(&[1.0, 1.0, 0.0], &[0.0], &[-2.0], 1.0, 1.0);
            let schedule = Schedule::new(&spec).unwrap();
            let ctl = b
                .task("inserted", inserted)
                .build::<ActiveSetSolver, _>(schedule, Default::default());
            // The same type is needed for both arms: rebuild the boxed result below.
            return collect(ctl.unwrap());
        }
    };
    collect_alone(&mut ctl)
}

fn collect(
    mut ctl: cbf_core::Controller<VelocityResolved, ActiveSetSolver, Schedule>,
) -> (Vec<[f64; 3]>, Vec<f64>) {
    let (mut x, mut us, mut slacks) = ([0.0; 3], Vec::new(), Vec::new());
    let inert = ctl.prioritization().insertion_form() == InsertionForm::Inert;
    for k in 0..STEPS {
        assert!(ctl.step(&x, k as f64 * DT).unwrap().is_solved());
        if inert && k < before_insertion() {
            assert!(
                ctl.report(1).unwrap().is_active(0) == Some(false),
                "an inert row is never active"
            );
        }
        slacks.push(ctl.report(1).unwrap().delta);
        us.push(advance(&mut x, ctl.u()));
    }
    (us, slacks)
}

fn collect_alone(
    ctl: &mut cbf_core::Controller<VelocityResolved, ActiveSetSolver, ConstPriority>,
) -> (Vec<[f64; 3]>, Vec<f64>) {
    let (mut x, mut us) = ([0.0; 3], Vec::new());
    for k in 0..STEPS {
        assert!(ctl.step(&x, k as f64 * DT).unwrap().is_solved());
        us.push(advance(&mut x, ctl.u()));
    }
    (us, Vec::new())
}

fn advance(x: &mut [f64; 3], u: &[f64]) -> [f64; 3] {
    for (xi, ui) in x.iter_mut().zip(u) {
        *xi += DT * ui;
    }
    [u[0], u[1], u[2]]
}

fn before_insertion() -> usize {
    (T_INSERT / DT) as usize
}

#[test]
fn inert_form_has_no_effect_before_insertion_and_acts_after() {
    let (alone, _) = run(None);
    let (inert, slacks) = run(Some(InsertionForm::Inert));
    for (k, (a, b)) in alone
        .iter()
        .zip(&inert)
        .take(before_insertion())
        .enumerate()
    {
        for (x, y) in a.iter().zip(b) {
            assert!((x - y).abs() <= 1e-10, "step {k}: {a:?} vs {b:?}");
        }
    }
    assert!(
        slacks[..before_insertion()]
            .iter()
            .all(|&d| d.abs() <= 1e-12),
        "the inert row pays no slack"
    );
    // After insertion the task acts: the command differs from the run alone.
    let (a, b) = (alone[STEPS - 1], inert[STEPS - 1]);
    assert!((a[0] - b[0]).abs() > 1e-3, "{a:?} vs {b:?}");
    // And the command stays continuous through the insertion: the total change is ~1.7 rad/s,
    // spread over tau = 0.1 s; no step changes it by more than 0.1 rad/s (a jump would).
    for w in inert.windows(2) {
        assert!(
            w[0].iter().zip(&w[1]).all(|(p, q)| (p - q).abs() < 0.1),
            "{w:?}"
        );
    }
}

#[test]
fn paper_form_acts_before_insertion() {
    let (alone, _) = run(None);
    let (paper, slacks) = run(Some(InsertionForm::Paper));
    let differs = alone
        .iter()
        .zip(&paper)
        .take(before_insertion())
        .any(|(a, b)| a.iter().zip(b).any(|(x, y)| (x - y).abs() > 1e-6));
    assert!(differs, "the paper's form is not inert at rho = 0");
    assert!(
        slacks[..before_insertion()]
            .iter()
            .copied()
            .fold(0.0, f64::max)
            > 1e-6,
        "and it pays slack"
    );
}
