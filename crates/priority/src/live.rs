//! A schedule that takes its events while the controller runs: priorities changed by an operator,
//! a planner or a state machine at times no one knew in advance.

use std::cell::Cell;
use std::ops::Range;

use crate::error::{Origin, PriorityError};
use crate::event::Event;
use crate::kappa::Kappa;
use crate::plan::Plan;
use crate::schedule::apply_at;
use crate::stack::{Stack, TaskSet};
use crate::{InsertionForm, Prioritization, TransitionMethod};

/// `K(t)` and `rho(t)` from an initial stack and events pushed one at a time while it is read,
/// with the semantics of a precomputed [`crate::Schedule`] (crate docs): each event starts a
/// transition *from the current state*, whatever it is (half-way through an earlier one, which
/// it supersedes), and under [`TransitionMethod::Rotate`] `K` stays well-formed at every instant,
/// whatever arrives when.
///
/// * **Time only moves forward.** [`LiveSchedule::push`] refuses an event that starts before the
///   latest time read (through [`Prioritization::k_at`], [`Prioritization::rho_at`] or
///   [`Prioritization::steady_span`], or marked with [`LiveSchedule::mark_read`]) or before the
///   latest event pushed, with [`PriorityError::EventInPast`]: what was read stays what it was.
///   Events at one instant compose, as in a `Schedule` (the last one's `tau` and profile govern
///   the combined transition).
/// * **The same numbers as a `Schedule`.** Fed the events of a `Schedule` in time order, each
///   before the first read past its time, it gives `K` and `rho` bit for bit equal to the
///   `Schedule`'s at every time read (a property test checks it).
/// * **Bounded memory, no allocation when read.** Reading is the `Schedule`'s binary search and
///   multiply-adds. Each push drops the segments that ended before the latest time read, so a
///   run of any length holds only the segments of the transitions still to come (times before
///   the oldest kept segment read as that segment). A push allocates a few small vectors (the
///   new stack and the ramps' end points); it is not meant for every control step of a 1 kHz
///   loop, though it costs microseconds.
///
/// Inside a controller, push through the controller (`cbf_core::Controller::push_event`), which
/// marks its latest step's time first: a controller reads `K` only when a step leaves a steady
/// span, so the schedule's own latest read can lag behind the controller.
///
/// ```
/// use priority::{Event, InsertionForm, LiveSchedule, Prioritization, Profile, Slot, TaskSet,
///                TransitionMethod};
/// let tasks = TaskSet::new(["visual", "position"])?;
/// let mut live = LiveSchedule::new(tasks, &[["visual"]], 10.0, TransitionMethod::Rotate,
///                                  InsertionForm::Inert)?;
/// let (mut k, mut rho) = ([0.0; 2], [0.0; 2]);
/// live.rho_at(3.0, &mut rho);
/// assert_eq!(rho, [1.0, 0.0]);
/// // An operator inserts the position task at 3.2 s, below the visual one ...
/// live.push(Event::insert(3.2, 1.0, Profile::Smoothstep, "position", Slot::Bottom))?;
/// live.k_at(5.0, &mut k);
/// assert_eq!(k, [1.0, -0.1]); // visual above position
/// // ... but the past cannot change.
/// assert!(live.push(Event::swap(4.0, 1.0, Profile::Smoothstep, "visual", "position")).is_err());
/// # Ok::<(), priority::PriorityError>(())
/// ```
#[derive(Debug, Clone)]
pub struct LiveSchedule {
    tasks: TaskSet,
    insertion_form: InsertionForm,
    plan: Plan,
    /// The stack after every event pushed so far (where the last transition ends).
    stack: Stack,
    /// The deepest stack allowed (`kappa` is capped for it).
    max_levels: usize,
    /// The latest (finite) time read, `-inf` before the first read.
    latest_read: Cell<f64>,
    /// The time of the latest event pushed, `-inf` before the first.
    latest_event: f64,
    /// Events pushed so far (refused ones included): names a pushed event in errors.
    pushed: usize,
}

impl LiveSchedule {
    /// A live schedule over `tasks` that starts in the stack `levels` (names, highest level
    /// first; tasks not listed are absent, `rho = 0`, until inserted).
    ///
    /// Events pushed later may build a stack of up to one level per task, so `kappa` is capped
    /// as a [`crate::Schedule`] caps it for a stack that deep: `K` uses
    /// `min(kappa, MAX_CHAIN_RATIO^(1 / (n - 1)))` for `n` tasks ([`crate::MAX_CHAIN_RATIO`];
    /// [`LiveSchedule::kappa`] is the ratio used). With up to three tasks and `kappa <= 31.6`
    /// it is `kappa` itself; [`LiveSchedule::with_max_levels`] caps for fewer levels.
    ///
    /// # Errors
    /// [`PriorityError::InvalidKappa`] unless `kappa` is finite and `> 1`; as
    /// [`TaskSet::stack`] for the levels (named as the initial stack).
    pub fn new<L, S>(
        tasks: TaskSet,
        levels: &[L],
        kappa: f64,
        method: TransitionMethod,
        insertion_form: InsertionForm,
    ) -> Result<Self, PriorityError>
    where
        L: AsRef<[S]>,
        S: AsRef<str>,
    {
        // No stack of these tasks can have more levels than there are tasks.
        let max_levels = tasks.len().max(1);
        Self::with_max_levels(tasks, levels, kappa, max_levels, method, insertion_form)
    }

    /// As [`LiveSchedule::new`], for stacks of at most `max_levels` levels: `K` uses
    /// `min(kappa, MAX_CHAIN_RATIO^(1 / (max_levels - 1)))`, and a pushed event that would make
    /// the stack deeper is refused ([`PriorityError::TooManyLevels`]). Fed the events of a
    /// [`crate::Schedule`] with `max_levels` its [`crate::Schedule::depth`], it reads the same
    /// bits.
    ///
    /// # Errors
    /// As [`LiveSchedule::new`]; [`PriorityError::TooManyLevels`] when the initial stack has more
    /// than `max_levels` levels (or `max_levels` is 0).
    pub fn with_max_levels<L, S>(
        tasks: TaskSet,
        levels: &[L],
        kappa: f64,
        max_levels: usize,
        method: TransitionMethod,
        insertion_form: InsertionForm,
    ) -> Result<Self, PriorityError>
    where
        L: AsRef<[S]>,
        S: AsRef<str>,
    {
        let kappa = Kappa::new(kappa)?.capped_for(max_levels);
        let stack = tasks.stack_at(levels, Origin::InitialStack)?;
        if max_levels == 0 || stack.levels().len() > max_levels {
            return Err(PriorityError::TooManyLevels {
                at: Origin::InitialStack,
                levels: stack.levels().len(),
                max_levels,
            });
        }
        Ok(Self {
            plan: Plan::new(&stack, kappa, method),
            tasks,
            insertion_form,
            stack,
            max_levels,
            latest_read: Cell::new(f64::NEG_INFINITY),
            latest_event: f64::NEG_INFINITY,
            pushed: 0,
        })
    }

    /// The ratio between the slacks of consecutive levels that `K` uses (see
    /// [`LiveSchedule::new`]).
    pub fn kappa(&self) -> f64 {
        self.plan.kappa()
    }

    /// Starts the transition of `event` at its time, from the state at that time.
    ///
    /// # Errors
    /// Nothing changes on error. [`PriorityError::InvalidTime`] / [`PriorityError::InvalidDuration`]
    /// for a negative or non-finite time or `tau`; [`PriorityError::EventInPast`] for a time
    /// before the latest time read or the latest event; [`PriorityError::UnknownTask`],
    /// [`PriorityError::NotInStack`], [`PriorityError::AlreadyInStack`],
    /// [`PriorityError::SwapWithItself`], [`PriorityError::LevelOutOfRange`],
    /// [`PriorityError::DuplicateTask`] when the change does not fit the stack the earlier events
    /// lead to; [`PriorityError::TooManyLevels`] when it would make the stack deeper than the
    /// schedule was built for. Errors name the event as [`Origin::Pushed`].
    pub fn push(&mut self, event: Event) -> Result<(), PriorityError> {
        let at = Origin::Pushed {
            index: self.pushed,
            kind: event.change.kind(),
        };
        self.pushed += 1;
        if !(event.time.is_finite() && event.time >= 0.0) {
            return Err(PriorityError::InvalidTime {
                at,
                value: event.time,
            });
        }
        if !(event.tau.is_finite() && event.tau >= 0.0) {
            return Err(PriorityError::InvalidDuration {
                at,
                value: event.tau,
            });
        }
        let read = self.latest_read.get();
        for (earliest, why) in [
            (read, "the last time read"),
            (self.latest_event, "the last event pushed"),
        ] {
            if event.time < earliest {
                return Err(PriorityError::EventInPast {
                    at,
                    time: event.time,
                    earliest,
                    why,
                });
            }
        }
        let mut stack = self.stack.clone();
        apply_at(&self.tasks, &mut stack, at, &event)?;
        if stack.levels().len() > self.max_levels {
            return Err(PriorityError::TooManyLevels {
                at,
                levels: stack.levels().len(),
                max_levels: self.max_levels,
            });
        }
        self.plan
            .transition(event.time, event.tau, event.profile, &stack);
        self.stack = stack;
        self.latest_event = event.time;
        if read.is_finite() {
            self.plan.forget_before(read);
        }
        Ok(())
    }

    /// Marks `t` as read, as reading `K` or `rho` at `t` would: events before it are refused from
    /// now on. A NaN or infinite `t` is ignored.
    pub fn mark_read(&self, t: f64) {
        if t.is_finite() && t > self.latest_read.get() {
            self.latest_read.set(t);
        }
    }

    /// The earliest time the next event may start: the latest time read or event pushed
    /// (`-inf` before either).
    pub fn earliest_event_time(&self) -> f64 {
        self.latest_read.get().max(self.latest_event)
    }

    /// The stack every event pushed so far leads to (reached when their transitions end).
    pub fn stack(&self) -> &Stack {
        &self.stack
    }

    /// The pair of tasks `(i, j)`, `i < j`, that row `r` of `K` relates, for every row.
    pub fn pairs(&self) -> &[(usize, usize)] {
        self.plan.pairs()
    }

    /// The transition method every event uses.
    pub fn method(&self) -> TransitionMethod {
        self.plan.method()
    }

    /// Every segment start still held (event times, stage boundaries, ends of transitions),
    /// sorted, without repeats (allocates; for tests and diagnostics).
    pub fn breakpoints(&self) -> Vec<f64> {
        self.plan.breakpoints()
    }

    /// Segments held in memory (all timelines together): bounded over an unbounded run.
    pub fn n_segments(&self) -> usize {
        self.plan.n_segments()
    }
}

impl Prioritization for LiveSchedule {
    fn tasks(&self) -> &TaskSet {
        &self.tasks
    }

    fn n_rows(&self) -> usize {
        self.plan.pairs().len()
    }

    /// # Panics
    /// When `k.len() != n_rows * n_tasks` (a caller's sizing bug, not user input).
    fn k_at(&self, t: f64, k: &mut [f64]) {
        self.mark_read(t);
        self.plan.k_at(t, k);
    }

    /// # Panics
    /// When `rho.len() != n_tasks` (a caller's sizing bug, not user input).
    fn rho_at(&self, t: f64, rho: &mut [f64]) {
        self.mark_read(t);
        self.plan.rho_at(t, rho);
    }

    fn insertion_form(&self) -> InsertionForm {
        self.insertion_form
    }

    /// As a [`crate::Schedule`]'s, for the events pushed so far; a later push may end the span
    /// early (a controller forgets its span when an event is pushed through it).
    fn steady_span(&self, t: f64) -> Option<Range<f64>> {
        self.mark_read(t);
        self.plan.steady_span(t)
    }
}
