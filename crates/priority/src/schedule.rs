//! Schedules: `K(t)` and `rho(t)` from an initial stack and timed events (paper Prop. 6, 7, Remark 8).

use crate::error::{Origin, PriorityError};
use crate::event::{Change, Event};
use crate::kappa::Kappa;
use crate::plan::Plan;
use crate::stack::{Misfit, Stack, TaskSet};
use crate::{InsertionForm, Prioritization, Profile, TransitionMethod};
use std::ops::Range;

/// Everything a [`Schedule`] is built from.
#[derive(Debug, Clone, PartialEq)]
pub struct ScheduleSpec {
    /// Every soft task that will ever exist; indices are the columns of `K`.
    pub tasks: TaskSet,
    /// The stack before the first event (levels of names, highest first); tasks not listed are
    /// absent (`rho = 0`) until inserted.
    pub initial: Vec<Vec<String>>,
    /// The events, in any order (they are sorted by time; events at one instant keep this order).
    pub events: Vec<Event>,
    /// Ratio between the slacks of consecutive levels, `> 1`; capped for deep stacks so that
    /// the ratio across the deepest stack the schedule holds stays within
    /// [`crate::MAX_CHAIN_RATIO`] ([`Schedule::kappa`] is the ratio used).
    pub kappa: f64,
    /// How every priority change moves `K` (the CLI's `--switch`).
    pub method: TransitionMethod,
    /// How the controller's rows use `rho` (reported to it through [`Prioritization`]).
    pub insertion_form: InsertionForm,
}

/// `K(t)` and `rho(t)` over time, precomputed into segments; evaluating them is a binary search
/// and a few multiply-adds, with no allocation.
///
/// `K` has one row per pair of tasks `(i, j)`, `i < j` (see [`Schedule::pairs`]), on the turning
/// path of the crate docs; the semantics of events (including overlapping ones) are stated there.
/// [`crate::LiveSchedule`] takes the same events while a controller runs.
#[derive(Debug, Clone, PartialEq)]
pub struct Schedule {
    tasks: TaskSet,
    insertion_form: InsertionForm,
    plan: Plan,
    breakpoints: Vec<f64>,
    depth: usize,
}

/// One transition: the events of one instant, composed.
struct Transition {
    time: f64,
    tau: f64,
    profile: Profile,
    target: Stack,
}

impl Schedule {
    /// Validates `spec` and precomputes the segments of `K(t)` and `rho(t)`.
    ///
    /// # Errors
    /// [`PriorityError::InvalidKappa`]; for the initial stack or an event (named by its index in
    /// `spec.events` and its kind): [`PriorityError::UnknownTask`], [`PriorityError::DuplicateTask`],
    /// [`PriorityError::InvalidTime`], [`PriorityError::InvalidDuration`],
    /// [`PriorityError::NotInStack`], [`PriorityError::AlreadyInStack`],
    /// [`PriorityError::SwapWithItself`], [`PriorityError::LevelOutOfRange`]; for two events at
    /// one instant: [`PriorityError::AmbiguousEvents`], [`PriorityError::ConflictingTransitions`].
    pub fn new(spec: &ScheduleSpec) -> Result<Self, PriorityError> {
        let requested = Kappa::new(spec.kappa)?;
        let initial = spec.tasks.stack_at(&spec.initial, Origin::InitialStack)?;
        let transitions = compose_events(&spec.tasks, &initial, &spec.events)?;
        let depth = (transitions.iter().map(|tr| tr.target.levels().len()))
            .fold(initial.levels().len(), usize::max);
        let kappa = requested.capped_for(depth);
        let mut plan = Plan::new(&initial, kappa, spec.method);
        for tr in &transitions {
            plan.transition(tr.time, tr.tau, tr.profile, &tr.target);
        }
        Ok(Self {
            tasks: spec.tasks.clone(),
            insertion_form: spec.insertion_form,
            breakpoints: plan.breakpoints(),
            plan,
            depth,
        })
    }

    /// The ratio between the slacks of consecutive levels that `K` uses: the spec's `kappa`,
    /// or, when the deepest stack the schedule holds has `L` levels with `kappa^(L - 1)` above
    /// [`crate::MAX_CHAIN_RATIO`], the ratio `MAX_CHAIN_RATIO^(1 / (L - 1))` (smaller, still
    /// `> 1`: every level stays above the next, each by that ratio).
    pub fn kappa(&self) -> f64 {
        self.plan.kappa()
    }

    /// The number of levels of the deepest stack the schedule holds (the initial one or one an
    /// event leads to).
    pub fn depth(&self) -> usize {
        self.depth
    }

    /// Every time at which a segment of `K(t)` or `rho(t)` starts (event times, stage boundaries,
    /// ends of transitions), sorted, without repeats. Between two breakpoints both are smooth.
    pub fn breakpoints(&self) -> &[f64] {
        &self.breakpoints
    }

    /// The pair of tasks `(i, j)`, `i < j`, that row `r` of `K` relates, for every row.
    pub fn pairs(&self) -> &[(usize, usize)] {
        self.plan.pairs()
    }

    /// The transition method every event uses.
    pub fn method(&self) -> TransitionMethod {
        self.plan.method()
    }
}

impl Prioritization for Schedule {
    fn tasks(&self) -> &TaskSet {
        &self.tasks
    }

    fn n_rows(&self) -> usize {
        self.plan.pairs().len()
    }

    /// # Panics
    /// When `k.len() != n_rows * n_tasks` (a caller's sizing bug, not user input).
    fn k_at(&self, t: f64, k: &mut [f64]) {
        self.plan.k_at(t, k);
    }

    /// # Panics
    /// When `rho.len() != n_tasks` (a caller's sizing bug, not user input).
    fn rho_at(&self, t: f64, rho: &mut [f64]) {
        self.plan.rho_at(t, rho);
    }

    fn insertion_form(&self) -> InsertionForm {
        self.insertion_form
    }

    /// The stretch around `t` where neither `K` nor `rho` is in a transition: the intersection
    /// of the constant segments of both at `t` (`None` during a transition).
    fn steady_span(&self, t: f64) -> Option<Range<f64>> {
        self.plan.steady_span(t)
    }
}

/// Validates the events, sorts them by time, composes those of one instant and returns the
/// resulting transitions with their target stacks.
fn compose_events(
    tasks: &TaskSet,
    initial: &Stack,
    events: &[Event],
) -> Result<Vec<Transition>, PriorityError> {
    for (index, e) in events.iter().enumerate() {
        let at = Origin::Event {
            index,
            kind: e.change.kind(),
        };
        if !(e.time.is_finite() && e.time >= 0.0) {
            return Err(PriorityError::InvalidTime { at, value: e.time });
        }
        if !(e.tau.is_finite() && e.tau >= 0.0) {
            return Err(PriorityError::InvalidDuration { at, value: e.tau });
        }
    }
    let mut order: Vec<usize> = (0..events.len()).collect();
    order.sort_by(|&a, &b| events[a].time.total_cmp(&events[b].time));

    let mut transitions: Vec<Transition> = Vec::new();
    let mut stack = initial.clone();
    let mut group_start = 0;
    while group_start < order.len() {
        let time = events[order[group_start]].time;
        let group_end = order[group_start..]
            .iter()
            .position(|&i| events[i].time != time)
            .map_or(order.len(), |p| group_start + p);
        let group = &order[group_start..group_end];
        check_instant(events, group)?;
        for &index in group {
            apply(tasks, &mut stack, index, &events[index])?;
        }
        let first = &events[group[0]];
        transitions.push(Transition {
            time,
            tau: first.tau,
            profile: first.profile,
            target: stack.clone(),
        });
        group_start = group_end;
    }
    Ok(transitions)
}

/// Events of one instant must name disjoint tasks, not replace the stack alongside anything else,
/// and agree on `tau` and the profile.
fn check_instant(events: &[Event], group: &[usize]) -> Result<(), PriorityError> {
    let origin = |i: usize| Origin::Event {
        index: i,
        kind: events[i].change.kind(),
    };
    for (n, &a) in group.iter().enumerate() {
        for &b in &group[n + 1..] {
            let (first, second) = (origin(a.min(b)), origin(a.max(b)));
            let (ea, eb) = (&events[a], &events[b]);
            let time = ea.time;
            let replaces = matches!(ea.change, Change::Replace { .. })
                || matches!(eb.change, Change::Replace { .. });
            if replaces {
                return Err(PriorityError::AmbiguousEvents {
                    first,
                    second,
                    time,
                    what: "the whole stack".into(),
                });
            }
            if let Some(task) = ea
                .change
                .named_tasks()
                .into_iter()
                .find(|t| eb.change.named_tasks().contains(t))
            {
                return Err(PriorityError::AmbiguousEvents {
                    first,
                    second,
                    time,
                    what: format!("task '{task}'"),
                });
            }
            if ea.tau != eb.tau || ea.profile != eb.profile {
                return Err(PriorityError::ConflictingTransitions {
                    first,
                    second,
                    time,
                });
            }
        }
    }
    Ok(())
}

/// Applies event `index` to `stack`.
fn apply(
    tasks: &TaskSet,
    stack: &mut Stack,
    index: usize,
    event: &Event,
) -> Result<(), PriorityError> {
    let at = Origin::Event {
        index,
        kind: event.change.kind(),
    };
    apply_at(tasks, stack, at, event)
}

/// Applies `event`, named `at` in errors, to `stack` (left unchanged on error).
pub(crate) fn apply_at(
    tasks: &TaskSet,
    stack: &mut Stack,
    at: Origin,
    event: &Event,
) -> Result<(), PriorityError> {
    let id = |name: &str| tasks.resolve(name, at);
    let result = match &event.change {
        Change::Insert { task, slot } => stack.insert(id(task)?, *slot),
        Change::Remove { task } => stack.remove(id(task)?),
        Change::Swap { a, b } => {
            let (ia, ib) = (id(a)?, id(b)?);
            if ia == ib {
                return Err(PriorityError::SwapWithItself {
                    at,
                    task: a.clone(),
                });
            }
            stack.swap(ia, ib)
        }
        Change::Move { task, slot } => stack.relocate(id(task)?, *slot),
        Change::Replace { levels } => {
            *stack = tasks.stack_at(levels, at)?;
            Ok(())
        }
    };
    let name = |t: usize| tasks.name(t).unwrap_or_default().to_owned();
    result.map_err(|misfit| match misfit {
        Misfit::NotIn(t) => PriorityError::NotInStack {
            at,
            task: name(t),
            time: event.time,
        },
        Misfit::AlreadyIn(t) => PriorityError::AlreadyInStack {
            at,
            task: name(t),
            time: event.time,
        },
        Misfit::Level { level, n_levels } => PriorityError::LevelOutOfRange {
            at,
            level,
            n_levels,
        },
    })
}

#[cfg(test)]
mod deep_stack_tests {
    use super::*;
    use crate::{FixedPriority, LiveSchedule, Slot, MAX_CHAIN_RATIO};

    fn names(n: usize) -> Vec<String> {
        (0..n).map(|i| format!("p{i}")).collect()
    }

    /// `n` tasks inserted at t = 0, each on a new lowest level: a chain of `n` levels.
    fn chain(n: usize, kappa: f64) -> Schedule {
        let events = (names(n).into_iter())
            .map(|task| Event::insert(0.0, 1.0, Profile::Smoothstep, task, Slot::Bottom))
            .collect();
        Schedule::new(&ScheduleSpec {
            tasks: TaskSet::new(names(n)).unwrap(),
            initial: vec![],
            events,
            kappa,
            method: TransitionMethod::Rotate,
            insertion_form: InsertionForm::Inert,
        })
        .unwrap()
    }

    #[test]
    fn a_deep_chain_is_capped_to_the_bound_and_a_shallow_one_is_not() {
        let deep = chain(16, 30.0);
        assert_eq!(deep.depth(), 16);
        let kappa = deep.kappa();
        assert!(
            (kappa.powi(15) / MAX_CHAIN_RATIO - 1.0).abs() < 1e-12,
            "{kappa}"
        );
        // At rest every binding row reads delta_i <= delta_j / kappa with the capped ratio, and
        // the order of the tasks is the order of insertion.
        let mut k = vec![0.0; deep.n_rows() * 16];
        deep.k_at(5.0, &mut k);
        for (r, &(i, j)) in deep.pairs().iter().enumerate() {
            assert_eq!(k[r * 16 + i], 1.0, "pair ({i}, {j})");
            assert!(
                (k[r * 16 + j] + 1.0 / kappa).abs() < 1e-15,
                "pair ({i}, {j})"
            );
        }
        assert_eq!(chain(3, 30.0).kappa(), 30.0); // 30^2 = 900 <= 1e3
        assert!((chain(4, 30.0).kappa() - 10.0).abs() < 1e-12); // 30^3 > 1e3: 1e3^(1/3)
        assert_eq!(chain(2, 10.0).kappa(), 10.0);
        assert_eq!(chain(16, 1.5).kappa(), 1.5); // 1.5^15 = 438 <= 1e3
    }

    #[test]
    fn a_live_schedule_caps_for_one_level_per_task() {
        let live = |n: usize, kappa: f64| {
            let tasks = TaskSet::new(names(n)).unwrap();
            let levels: Vec<Vec<String>> = Vec::new();
            LiveSchedule::new(
                tasks,
                &levels,
                kappa,
                TransitionMethod::Rotate,
                InsertionForm::Inert,
            )
            .unwrap()
        };
        assert_eq!(live(16, 30.0).kappa(), chain(16, 30.0).kappa());
        // Built for two levels: kappa itself, and a third level is refused by name.
        let tasks = TaskSet::new(names(16)).unwrap();
        let mut two = LiveSchedule::with_max_levels(
            tasks,
            &[vec!["p0".to_owned()], vec!["p1".to_owned()]],
            30.0,
            2,
            TransitionMethod::Rotate,
            InsertionForm::Inert,
        )
        .unwrap();
        assert_eq!(two.kappa(), 30.0);
        let join = Event::insert(1.0, 1.0, Profile::Smoothstep, "p2", Slot::Join(1));
        two.push(join).unwrap();
        let deeper = Event::insert(2.0, 1.0, Profile::Smoothstep, "p3", Slot::Bottom);
        let err = two.push(deeper).unwrap_err();
        assert!(
            matches!(
                err,
                PriorityError::TooManyLevels {
                    levels: 3,
                    max_levels: 2,
                    ..
                }
            ),
            "{err:?}"
        );
        assert!(
            err.to_string().starts_with("pushed event 1 (insert)"),
            "{err}"
        );
        assert_eq!(live(2, 10.0).kappa(), 10.0);
        assert_eq!(live(3, 30.0).kappa(), 30.0);
    }

    #[test]
    fn a_fixed_stack_is_capped_and_a_user_matrix_beyond_the_bound_is_refused() {
        let tasks = TaskSet::new(names(16)).unwrap();
        let levels: Vec<Vec<String>> = names(16).into_iter().map(|n| vec![n]).collect();
        let fixed = FixedPriority::new(tasks.clone(), &levels, 30.0, InsertionForm::Inert).unwrap();
        let kappa = chain(16, 30.0).kappa();
        assert!((fixed.matrix()[1] + 1.0 / kappa).abs() < 1e-15);

        let stack = tasks.stack(&levels).unwrap();
        let (k, n_rows) = stack.chain_matrix(30.0).unwrap();
        let err =
            FixedPriority::from_matrix(tasks.clone(), k, n_rows, InsertionForm::Inert).unwrap_err();
        match &err {
            PriorityError::ChainTooDeep {
                ratio,
                top,
                bottom,
                length,
                bound,
            } => {
                assert!((ratio / 30f64.powi(15) - 1.0).abs() < 1e-9, "{ratio}");
                assert_eq!((*top, *bottom, *length), (0, 15, 15));
                assert_eq!(*bound, MAX_CHAIN_RATIO);
            }
            other => panic!("{other:?}"),
        }
        let message = err.to_string();
        assert!(
            message.contains("kappa") && message.contains("1e3"),
            "{message}"
        );
        // Within the bound, the same chain is accepted.
        let (k, n_rows) = stack.chain_matrix(1.5).unwrap();
        let fixed = FixedPriority::from_matrix(tasks, k, n_rows, InsertionForm::Inert);
        assert!(fixed.is_ok(), "{fixed:?}");
    }
}
