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
    /// Ratio between the slacks of consecutive levels, `> 1`.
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
        let kappa = Kappa::new(spec.kappa)?;
        let initial = spec.tasks.stack_at(&spec.initial, Origin::InitialStack)?;
        let transitions = compose_events(&spec.tasks, &initial, &spec.events)?;
        let mut plan = Plan::new(&initial, kappa, spec.method);
        for tr in &transitions {
            plan.transition(tr.time, tr.tau, tr.profile, &tr.target);
        }
        Ok(Self {
            tasks: spec.tasks.clone(),
            insertion_form: spec.insertion_form,
            breakpoints: plan.breakpoints(),
            plan,
        })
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
