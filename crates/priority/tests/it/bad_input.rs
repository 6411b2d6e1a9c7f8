//! Bad input: typed errors at build time that name the event (index and kind) or the stack.

use priority::{
    Event, EventKind, InsertionForm, Origin, PriorityError, Profile, Schedule, ScheduleSpec, Slot,
    TaskSet, TransitionMethod,
};

fn spec(initial: &[&[&str]], events: Vec<Event>) -> ScheduleSpec {
    ScheduleSpec {
        tasks: TaskSet::new(["a", "b", "c"]).unwrap(),
        initial: initial
            .iter()
            .map(|l| l.iter().map(|s| (*s).to_owned()).collect())
            .collect(),
        events,
        kappa: 2.0,
        method: TransitionMethod::Rotate,
        insertion_form: InsertionForm::Inert,
    }
}

const P: Profile = Profile::Smoothstep;

fn ev(index: usize, kind: EventKind) -> Origin {
    Origin::Event { index, kind }
}

fn err(s: &ScheduleSpec) -> PriorityError {
    Schedule::new(s).unwrap_err()
}

#[test]
fn unknown_task_in_an_event_or_the_initial_stack() {
    let s = spec(&[&["a"]], vec![Event::swap(1.0, 1.0, P, "a", "zz")]);
    assert_eq!(
        err(&s),
        PriorityError::UnknownTask {
            at: ev(0, EventKind::Swap),
            task: "zz".into()
        }
    );
    let s = spec(&[&["x"]], vec![]);
    assert_eq!(
        err(&s),
        PriorityError::UnknownTask {
            at: Origin::InitialStack,
            task: "x".into()
        }
    );
    let s = spec(
        &[&["a"]],
        vec![Event::replace(1.0, 1.0, P, &[vec!["a"], vec!["q"]])],
    );
    assert_eq!(
        err(&s),
        PriorityError::UnknownTask {
            at: ev(0, EventKind::Replace),
            task: "q".into()
        }
    );
}

#[test]
fn removal_before_the_task_exists_and_double_insertion() {
    // Listed out of time order on purpose: the insertion at 5 s comes after the removal at 2 s.
    let s = spec(
        &[&["a"]],
        vec![
            Event::insert(5.0, 1.0, P, "b", Slot::Bottom),
            Event::remove(2.0, 1.0, P, "b"),
        ],
    );
    let e = err(&s);
    assert_eq!(
        e,
        PriorityError::NotInStack {
            at: ev(1, EventKind::Remove),
            task: "b".into(),
            time: 2.0
        }
    );
    assert_eq!(
        e.to_string(),
        "event 1 (remove): task 'b' is not in the stack at t = 2 s"
    );
    let s = spec(
        &[&["a"]],
        vec![Event::insert(1.0, 1.0, P, "a", Slot::Bottom)],
    );
    assert_eq!(
        err(&s),
        PriorityError::AlreadyInStack {
            at: ev(0, EventKind::Insert),
            task: "a".into(),
            time: 1.0
        }
    );
    let s = spec(
        &[&["a"]],
        vec![Event::relocate(1.0, 1.0, P, "c", Slot::Bottom)],
    );
    assert!(matches!(
        err(&s),
        PriorityError::NotInStack {
            at: Origin::Event {
                index: 0,
                kind: EventKind::Move
            },
            ..
        }
    ));
}

#[test]
fn negative_or_nan_time_and_tau() {
    for bad in [-1.0, f64::NAN, f64::INFINITY] {
        let s = spec(&[&["a"]], vec![Event::remove(bad, 1.0, P, "a")]);
        assert!(matches!(
            err(&s),
            PriorityError::InvalidTime {
                at: Origin::Event {
                    index: 0,
                    kind: EventKind::Remove
                },
                ..
            }
        ));
        let s = spec(
            &[&["a"]],
            vec![
                Event::remove(1.0, 1.0, P, "a"),
                Event::insert(2.0, bad, P, "a", Slot::Bottom),
            ],
        );
        assert!(matches!(
            err(&s),
            PriorityError::InvalidDuration {
                at: Origin::Event {
                    index: 1,
                    kind: EventKind::Insert
                },
                ..
            }
        ));
    }
}

#[test]
fn kappa_must_exceed_one() {
    for bad in [1.0, 0.5, -3.0, f64::NAN, f64::INFINITY] {
        let mut s = spec(&[&["a"]], vec![]);
        s.kappa = bad;
        assert!(
            matches!(err(&s), PriorityError::InvalidKappa { .. }),
            "{bad}"
        );
    }
}

#[test]
fn duplicates_in_stacks() {
    let s = spec(&[&["a", "b"], &["a"]], vec![]);
    assert_eq!(
        err(&s),
        PriorityError::DuplicateTask {
            at: Origin::InitialStack,
            task: "a".into()
        }
    );
    let s = spec(
        &[&["a"]],
        vec![Event::replace(1.0, 1.0, P, &[vec!["b"], vec!["c", "b"]])],
    );
    assert_eq!(
        err(&s),
        PriorityError::DuplicateTask {
            at: ev(0, EventKind::Replace),
            task: "b".into()
        }
    );
}

#[test]
fn swap_with_itself_and_levels_out_of_range() {
    let s = spec(&[&["a"], &["b"]], vec![Event::swap(1.0, 1.0, P, "a", "a")]);
    assert_eq!(
        err(&s),
        PriorityError::SwapWithItself {
            at: ev(0, EventKind::Swap),
            task: "a".into()
        }
    );
    let s = spec(
        &[&["a"], &["b"]],
        vec![Event::insert(1.0, 1.0, P, "c", Slot::Join(2))],
    );
    assert_eq!(
        err(&s),
        PriorityError::LevelOutOfRange {
            at: ev(0, EventKind::Insert),
            level: 2,
            n_levels: 2
        }
    );
    let s = spec(
        &[&["a"], &["b"]],
        vec![Event::insert(1.0, 1.0, P, "c", Slot::NewLevel(3))],
    );
    assert_eq!(
        err(&s),
        PriorityError::LevelOutOfRange {
            at: ev(0, EventKind::Insert),
            level: 3,
            n_levels: 2
        }
    );
    // Moving "a" out leaves one level, so Join(1) does not exist any more.
    let s = spec(
        &[&["a"], &["b"]],
        vec![Event::relocate(1.0, 1.0, P, "a", Slot::Join(1))],
    );
    assert_eq!(
        err(&s),
        PriorityError::LevelOutOfRange {
            at: ev(0, EventKind::Move),
            level: 1,
            n_levels: 1
        }
    );
}

#[test]
fn ambiguous_events_at_one_instant() {
    // Two events naming one task at the same time.
    let s = spec(
        &[&["a"], &["b"]],
        vec![
            Event::swap(3.0, 1.0, P, "a", "b"),
            Event::remove(3.0, 1.0, P, "b"),
        ],
    );
    let e = err(&s);
    assert_eq!(
        e,
        PriorityError::AmbiguousEvents {
            first: ev(0, EventKind::Swap),
            second: ev(1, EventKind::Remove),
            time: 3.0,
            what: "task 'b'".into()
        }
    );
    assert_eq!(
        e.to_string(),
        "event 0 (swap) and event 1 (remove) at t = 3 s are ambiguous: both concern task 'b'"
    );
    // A replacement alongside anything else.
    let s = spec(
        &[&["a"]],
        vec![
            Event::insert(3.0, 1.0, P, "c", Slot::Bottom),
            Event::replace(3.0, 1.0, P, &[vec!["b"]]),
        ],
    );
    assert!(
        matches!(err(&s), PriorityError::AmbiguousEvents { what, .. } if what == "the whole stack")
    );
    // Disjoint tasks but different transitions.
    let s = spec(
        &[&["a"]],
        vec![
            Event::insert(3.0, 1.0, P, "b", Slot::Bottom),
            Event::insert(3.0, 2.0, P, "c", Slot::Bottom),
        ],
    );
    assert_eq!(
        err(&s),
        PriorityError::ConflictingTransitions {
            first: ev(0, EventKind::Insert),
            second: ev(1, EventKind::Insert),
            time: 3.0
        }
    );
}

#[test]
fn disjoint_events_at_one_instant_compose_in_list_order() {
    use priority::Prioritization;
    // Insert b below a, and c on a new top level, both at 1 s: the stack becomes c > a > b.
    let s = spec(
        &[&["a"]],
        vec![
            Event::insert(1.0, 0.5, P, "b", Slot::Bottom),
            Event::insert(1.0, 0.5, P, "c", Slot::NewLevel(0)),
        ],
    );
    let sched = Schedule::new(&s).unwrap();
    let mut k = vec![0.0; 9];
    sched.k_at(2.0, &mut k);
    // pairs (a,b), (a,c), (b,c): a above b, c above a, c above b.
    assert_eq!(k, vec![1.0, -0.5, 0.0, -0.5, 0.0, 1.0, 0.0, -0.5, 1.0]);
    assert_eq!(sched.breakpoints(), &[1.0, 1.5]);
}
