//! A controller reads `K(t)` and `rho(t)` only when a step's time leaves the prioritization's
//! steady span; its steps must be those of a controller that reads them at every step, bit for
//! bit, and it must actually skip the reads inside a span.

use crate::common;

use std::cell::Cell;
use std::ops::Range;

use cbf_core::{Controller, VelocityResolved};
use common::{ball_and_three_targets, ConstPriority, NanDuring, Spoiled};
use priority::{
    Event, FixedPriority, InsertionForm, Prioritization, Profile, Schedule, ScheduleSpec, Slot,
    TaskSet, TransitionMethod,
};
use qp_backends::ActiveSetSolver;

/// `inner`, counting its reads of `K`, with or without its steady spans.
struct Counted<P> {
    inner: P,
    with_spans: bool,
    k_reads: Cell<usize>,
}

impl<P> Counted<P> {
    fn new(inner: P, with_spans: bool) -> Self {
        Self {
            inner,
            with_spans,
            k_reads: Cell::new(0),
        }
    }
}

impl<P: Prioritization> Prioritization for Counted<P> {
    fn tasks(&self) -> &priority::TaskSet {
        self.inner.tasks()
    }
    fn n_rows(&self) -> usize {
        self.inner.n_rows()
    }
    fn k_at(&self, t: f64, k: &mut [f64]) {
        self.k_reads.set(self.k_reads.get() + 1);
        self.inner.k_at(t, k);
    }
    fn rho_at(&self, t: f64, rho: &mut [f64]) {
        self.inner.rho_at(t, rho);
    }
    fn insertion_form(&self) -> InsertionForm {
        self.inner.insertion_form()
    }
    fn steady_span(&self, t: f64) -> Option<Range<f64>> {
        self.with_spans.then(|| self.inner.steady_span(t)).flatten()
    }
}

fn controller<P: Prioritization>(
    prioritization: P,
) -> Controller<VelocityResolved, ActiveSetSolver, P> {
    ball_and_three_targets(prioritization, Default::default())
}

/// Runs both controllers over `times` (closed loop on the first one's commands) and asserts
/// their steps equal bit for bit: `u`, slacks, `G`, `h` and every task's `rho`.
fn assert_same_steps<P: Prioritization, R: Prioritization>(
    spans: &mut Controller<VelocityResolved, ActiveSetSolver, P>,
    every: &mut Controller<VelocityResolved, ActiveSetSolver, R>,
    times: &[f64],
    what: &str,
) {
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    let (mut x, mut solved) = ([0.1, -0.2], 0);
    for (k, &t) in times.iter().enumerate() {
        // (The linear blend's K is ill-formed halfway through a swap: both fall back there.)
        let (a, b) = (spans.step(&x, t).unwrap(), every.step(&x, t).unwrap());
        assert_eq!(a.outcome, b.outcome, "{what}, step {k}");
        solved += usize::from(a.is_solved());
        assert_eq!(bits(spans.u()), bits(every.u()), "{what}, step {k}");
        assert_eq!(
            bits(spans.slacks()),
            bits(every.slacks()),
            "{what}, step {k}"
        );
        let (a, b) = (spans.last_qp(), every.last_qp());
        assert_eq!(
            bits(a.g.as_slice()),
            bits(b.g.as_slice()),
            "{what}: G, step {k}"
        );
        assert_eq!(bits(a.h), bits(b.h), "{what}: h, step {k}");
        for (ra, rb) in spans.reports().zip(every.reports()) {
            assert_eq!(ra.rho.to_bits(), rb.rho.to_bits(), "{what}: rho, step {k}");
        }
        for (xi, ui) in x.iter_mut().zip(spans.u()) {
            *xi += 1e-3 * ui;
        }
    }
    assert!(solved * 10 > times.len() * 9, "{what}: {solved} solved");
}

#[test]
fn a_fixed_stack_is_read_once_and_steps_bit_for_bit_as_reading_it_every_step() {
    for form in [InsertionForm::Inert, InsertionForm::Paper] {
        // T1 > T3, T2 left out of the stack: its rho is 0, not the buffer's initial 1.
        let fixed = FixedPriority::new(common::numbered(3), &[["t1"], ["t3"]], 10.0, form).unwrap();
        let mut once = controller(Counted::new(fixed.clone(), true));
        let mut every = controller(ConstPriority::read_from(&fixed));
        let times: Vec<f64> = (0..2000).map(|k| k as f64 * 1e-3).collect();
        assert_same_steps(&mut once, &mut every, &times, &format!("{form:?}"));
        assert_eq!(once.report(2).unwrap().rho, 0.0, "T2 is not in the stack");
        // The builder's well-formedness check reads K once, the first step once more.
        assert_eq!(once.prioritization().k_reads.get(), 2);
        // T1 and T3 conflict with the ball: the run ends with both relaxed.
        let d = once.slacks();
        assert!(d[0] > 1e-6 && d[2] > 1e-6, "{d:?}");
    }
}

#[test]
fn a_schedule_is_read_only_outside_its_steady_spans_and_steps_bit_for_bit() {
    for method in [
        TransitionMethod::Rotate,
        TransitionMethod::Linear,
        TransitionMethod::Jump,
    ] {
        for form in [InsertionForm::Inert, InsertionForm::Paper] {
            // t1 alone, t3 inserted at the bottom at 0.5 s, t2 inserted at the top at 0.9 s,
            // t1 and t3 swapped at 1.4 s: each transition 0.2 s long.
            let spec = ScheduleSpec {
                tasks: TaskSet::new(["t1", "t2", "t3"]).unwrap(),
                initial: vec![vec!["t1".to_owned()]],
                events: vec![
                    Event::insert(0.5, 0.2, Profile::Smoothstep, "t3", Slot::Bottom),
                    Event::insert(0.9, 0.2, Profile::Quintic, "t2", Slot::NewLevel(0)),
                    Event::swap(1.4, 0.2, Profile::Smoothstep, "t1", "t3"),
                ],
                kappa: 10.0,
                method,
                insertion_form: form,
            };
            let schedule = Schedule::new(&spec).unwrap();
            let mut spans = controller(Counted::new(schedule.clone(), true));
            let mut every = controller(Counted::new(schedule, false));
            // 2 s forward at 1 kHz, then back to 0.3 s (into an earlier span) and on to 1.0 s
            // (into a transition): a span is left backwards as well as forwards.
            let times: Vec<f64> = (0..2000)
                .chain(300..1000)
                .map(|k| k as f64 * 1e-3)
                .collect();
            let what = format!("{method:?}, {form:?}");
            assert_same_steps(&mut spans, &mut every, &times, &what);
            let (read, all) = (
                spans.prioritization().k_reads.get(),
                every.prioritization().k_reads.get(),
            );
            // Without spans: the builder's check and every step. With them: the steps inside a
            // transition, the first step of each of the six spans met (four forward, two on
            // the way back) and the builder's check, at most.
            let in_transition = (times.iter())
                .filter(|&&t| (spec.events.iter()).any(|e| t >= e.time && t <= e.time + e.tau))
                .count();
            assert_eq!(all, 1 + times.len(), "{what}");
            assert!(
                read <= 1 + 6 + in_transition,
                "{what}: {read} reads, {in_transition} steps in a transition"
            );
        }
    }
}

#[test]
fn a_read_that_failed_is_not_kept_for_the_span_it_left() {
    // Constant K (the chain t1 > t2 > t3) and rho = 1, but a NaN rho of t2 for t in [1, 2);
    // steady on (-inf, 1) and [2, inf).
    let mut ctl = controller(NanDuring {
        inner: ConstPriority::chain(&[0, 1, 2], 3, 10.0),
        what: Spoiled::Rho,
        index: 1,
        during: 1.0..2.0,
        spans: true,
    });
    let x = [0.1, -0.2];
    assert!(ctl.step(&x, 0.5).unwrap().is_solved());
    let e = ctl.step(&x, 1.5).unwrap_err();
    assert!(
        matches!(
            e,
            cbf_core::StepError::NonFinitePriority {
                what: "rho",
                index: 1,
                ..
            }
        ),
        "{e:?}"
    );
    // Back in the first span: read again (a NaN rho kept from the failed read would make the
    // QP's rows NaN and the step fall back).
    assert!(ctl.step(&x, 0.6).unwrap().is_solved());
    assert!(ctl.step(&x, 2.5).unwrap().is_solved());
}

/// A step that fails after reading a new `K` (here a task's `h` overflows) leaves the QP of the
/// last step whole: `G` is not given the new rows of `K` next to the old task rows.
#[test]
fn a_step_that_fails_after_a_read_leaves_the_last_qp_whole() {
    let spec = ScheduleSpec {
        tasks: TaskSet::new(["t1", "t2", "t3"]).unwrap(),
        initial: vec![
            vec!["t1".to_owned()],
            vec!["t2".to_owned()],
            vec!["t3".to_owned()],
        ],
        events: vec![Event::swap(1.0, 0.0, Profile::Smoothstep, "t1", "t3")],
        kappa: 10.0,
        method: TransitionMethod::Jump,
        insertion_form: InsertionForm::Inert,
    };
    let schedule = Schedule::new(&spec).unwrap();
    let mut ctl = controller(schedule.clone());
    let x = [0.1, -0.2];
    assert!(ctl.step(&x, 0.5).unwrap().is_solved());
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    let (g0, h0) = (bits(ctl.last_qp().g.as_slice()), bits(ctl.last_qp().h));
    // |x|^2 overflows: the ball's h is -inf, after K(1.5) (the swapped stack) was read.
    let e = ctl.step(&[1e200, 0.0], 1.5).unwrap_err();
    assert!(matches!(e, cbf_core::StepError::Task { .. }), "{e:?}");
    assert_eq!(bits(ctl.last_qp().g.as_slice()), g0);
    assert_eq!(bits(ctl.last_qp().h), h0);
    // The next step writes the rows of K(1.6) (the last rows of G, slack columns).
    assert!(ctl.step(&x, 1.6).unwrap().is_solved());
    let (n_rows, n_tasks) = (schedule.n_rows(), schedule.n_tasks());
    let mut k = vec![0.0; n_rows * n_tasks];
    schedule.k_at(1.6, &mut k);
    let g = ctl.last_qp().g;
    let (m, n_z) = (g.nrows(), g.ncols());
    for r in 0..n_rows {
        let row = g.row(m - n_rows + r);
        assert_eq!(
            &row[n_z - n_tasks..],
            &k[r * n_tasks..(r + 1) * n_tasks],
            "row {r}"
        );
    }
    assert_ne!(bits(g.as_slice()), g0);
}
