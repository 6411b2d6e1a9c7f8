//! Schedules: `K(t)` and `rho(t)` from an initial stack and timed events (paper Prop. 6, 7, Remark 8).

use crate::error::{Origin, PriorityError};
use crate::event::{Change, Event};
use crate::kappa::Kappa;
use crate::pairs::{all_pairs, path_rows, stack_phases};
use crate::stack::{Misfit, Stack, TaskSet};
use crate::timeline::Timeline;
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
#[derive(Debug, Clone, PartialEq)]
pub struct Schedule {
    tasks: TaskSet,
    pairs: Vec<(usize, usize)>,
    method: TransitionMethod,
    insertion_form: InsertionForm,
    /// `K` row-major, dense (zeros stored: one fused multiply-add per entry at evaluation).
    k_line: Timeline,
    rho_line: Timeline,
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
        let pairs = all_pairs(spec.tasks.len());

        let presence = |s: &Stack| -> Vec<f64> {
            (0..s.n_tasks())
                .map(|t| f64::from(u8::from(s.contains(t))))
                .collect()
        };
        let phases0 = stack_phases(&initial, &pairs);
        let mut rho_line = Timeline::constant(&presence(&initial));
        let n = spec.tasks.len();
        let k_of = |phases: &[f64]| dense(&pairs, n, &path_rows(phases, kappa));
        let mut k_line = Timeline::constant(&k_of(&phases0));
        let mut phase_line = Timeline::constant(&phases0);

        for (g, tr) in transitions.iter().enumerate() {
            let next = transitions.get(g + 1).map_or(f64::INFINITY, |n| n.time);
            let emit =
                |line: &mut Timeline, start: f64, duration: f64, from: &[f64], to: &[f64]| {
                    if start < next {
                        line.push_ramp(start, duration, tr.profile, from, to);
                    }
                };
            let (t, tau) = (tr.time, tr.tau);

            let rho_to = presence(&tr.target);
            let rho_from = rho_line.value(t);
            emit(&mut rho_line, t, tau, &rho_from, &rho_to);
            emit(&mut rho_line, t + tau, 0.0, &rho_to, &rho_to);

            let phases_to = stack_phases(&tr.target, &pairs);
            let k_to = k_of(&phases_to);
            match spec.method {
                TransitionMethod::Jump => emit(&mut k_line, t, 0.0, &k_to, &k_to),
                TransitionMethod::Linear => {
                    let k_from = k_line.value(t);
                    emit(&mut k_line, t, tau, &k_from, &k_to);
                    emit(&mut k_line, t + tau, 0.0, &k_to, &k_to);
                }
                TransitionMethod::Rotate => {
                    let from = phase_line.value(t);
                    let mid = released(&from, &phases_to);
                    let stages = [from != mid, mid != phases_to];
                    let stage_tau = if stages[0] && stages[1] {
                        0.5 * tau
                    } else {
                        tau
                    };
                    let mut start = t;
                    for (on, a, b) in [(stages[0], &from, &mid), (stages[1], &mid, &phases_to)] {
                        if on {
                            emit(&mut phase_line, start, stage_tau, a, b);
                            emit(&mut k_line, start, stage_tau, &k_of(a), &k_of(b));
                            start += stage_tau;
                        }
                    }
                    emit(&mut phase_line, start, 0.0, &phases_to, &phases_to);
                    emit(&mut k_line, start, 0.0, &k_to, &k_to);
                }
            }
        }

        let mut breakpoints: Vec<f64> = k_line
            .breakpoints()
            .iter()
            .chain(rho_line.breakpoints())
            .copied()
            .collect();
        breakpoints.sort_by(f64::total_cmp);
        breakpoints.dedup();
        Ok(Self {
            tasks: spec.tasks.clone(),
            pairs,
            method: spec.method,
            insertion_form: spec.insertion_form,
            k_line,
            rho_line,
            breakpoints,
        })
    }

    /// Every time at which a segment of `K(t)` or `rho(t)` starts (event times, stage boundaries,
    /// ends of transitions), sorted, without repeats. Between two breakpoints both are smooth.
    pub fn breakpoints(&self) -> &[f64] {
        &self.breakpoints
    }

    /// The pair of tasks `(i, j)`, `i < j`, that row `r` of `K` relates, for every row.
    pub fn pairs(&self) -> &[(usize, usize)] {
        &self.pairs
    }

    /// The task set (names of the columns).
    pub fn tasks(&self) -> &TaskSet {
        &self.tasks
    }

    /// The transition method every event uses.
    pub fn method(&self) -> TransitionMethod {
        self.method
    }
}

impl Prioritization for Schedule {
    fn n_tasks(&self) -> usize {
        self.tasks.len()
    }

    fn n_rows(&self) -> usize {
        self.pairs.len()
    }

    /// # Panics
    /// When `k.len() != n_rows * n_tasks` (a caller's sizing bug, not user input).
    fn k_at(&self, t: f64, k: &mut [f64]) {
        let n = self.tasks.len();
        assert_eq!(
            k.len(),
            self.pairs.len() * n,
            "k_at: K buffer must be n_rows x n_tasks"
        );
        self.k_line.eval(t, k);
    }

    /// # Panics
    /// When `rho.len() != n_tasks` (a caller's sizing bug, not user input).
    fn rho_at(&self, t: f64, rho: &mut [f64]) {
        assert_eq!(
            rho.len(),
            self.tasks.len(),
            "rho_at: rho buffer must have n_tasks entries"
        );
        self.rho_line.eval(t, rho);
        for r in rho.iter_mut() {
            // A ramp between values in [0, 1] can leave the interval by one rounding error.
            *r = r.clamp(0.0, 1.0);
        }
    }

    fn insertion_form(&self) -> InsertionForm {
        self.insertion_form
    }

    /// The stretch around `t` where neither `K` nor `rho` is in a transition: the intersection
    /// of the constant segments of both at `t` (`None` during a transition).
    fn steady_span(&self, t: f64) -> Option<Range<f64>> {
        let (k, rho) = (self.k_line.hold_span(t)?, self.rho_line.hold_span(t)?);
        Some(k.start.max(rho.start)..k.end.min(rho.end))
    }
}

/// `K` row-major from two entries per pair (`K[r][i]`, `K[r][j]` for pair `r = (i, j)`).
fn dense(pairs: &[(usize, usize)], n: usize, pair_entries: &[f64]) -> Vec<f64> {
    let mut k = vec![0.0; pairs.len() * n];
    for (r, &(i, j)) in pairs.iter().enumerate() {
        k[r * n + i] = pair_entries[2 * r];
        k[r * n + j] = pair_entries[2 * r + 1];
    }
    k
}

/// The phases after the release stage: every pair whose relation must end or flip sign goes to 0,
/// the others keep their phase.
fn released(from: &[f64], to: &[f64]) -> Vec<f64> {
    from.iter()
        .zip(to)
        .map(|(&p, &q)| {
            if p != 0.0 && (q == 0.0 || (p > 0.0) != (q > 0.0)) {
                0.0
            } else {
                p
            }
        })
        .collect()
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
