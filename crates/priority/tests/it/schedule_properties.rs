//! Property tests of schedules: `K(t)` well-formed at every sampled instant and at every
//! breakpoint +- eps (Rotate), `rho` in `[0, 1]`, Lipschitz bounds promised by the profile, and the
//! resting state equal to the stack the events lead to.

use crate::common;

use common::qp::qp_judge;
use common::{pairwise_judge, random_schedule};
use priority::{Prioritization, Schedule, TransitionMethod};
use proptest::prelude::*;

/// Sample times: a grid of step `h` over `[-0.5, settled + 1]`, plus every breakpoint +- eps.
fn sample_times(schedule: &Schedule, settled: f64, h: f64, eps: f64) -> Vec<f64> {
    let mut ts: Vec<f64> = (0..)
        .map(|i| -0.5 + h * f64::from(i))
        .take_while(|&t| t <= settled + 1.0)
        .collect();
    for &b in schedule.breakpoints() {
        ts.extend([b - eps, b, b + eps]);
    }
    ts
}

fn k_of(s: &Schedule, t: f64) -> Vec<f64> {
    let mut k = vec![0.0; s.n_rows() * s.n_tasks()];
    s.k_at(t, &mut k);
    k
}

fn rho_of(s: &Schedule, t: f64) -> Vec<f64> {
    let mut rho = vec![0.0; s.n_tasks()];
    s.rho_at(t, &mut rho);
    rho
}

/// The largest `sigma'_max / tau` over events with `tau > 0`, and whether any event has `tau = 0`.
fn rate_bound(spec: &priority::ScheduleSpec) -> (f64, bool) {
    let mut rate: f64 = 0.0;
    let mut has_instant = false;
    for e in &spec.events {
        if e.tau > 0.0 {
            rate = rate.max(e.profile.max_slope() / e.tau);
        } else {
            has_instant = true;
        }
    }
    (rate, has_instant)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 128, failure_persistence: None, rng_seed: proptest::test_runner::RngSeed::Fixed(0x5eed_0005), ..ProptestConfig::default() })]

    /// Rotate: well-formed (independent Bellman-Ford judge, tolerance 1e-9 per row) at a 5 ms grid
    /// and at every breakpoint +- 1e-9 s, and by the active-set QP judge at every breakpoint +- 1e-9 s;
    /// rho in [0, 1]; no NaN.
    #[test]
    fn rotate_is_well_formed_everywhere(seed in any::<u64>(), n in 2_usize..=5, n_events in 1_usize..=6) {
        let r = random_schedule(seed, n, n_events, TransitionMethod::Rotate);
        let s = Schedule::new(&r.spec).unwrap();
        for t in sample_times(&s, r.settled, 5e-3, 1e-9) {
            let k = k_of(&s, t);
            prop_assert!(k.iter().all(|v| v.is_finite()));
            prop_assert!(pairwise_judge(&k, s.n_rows(), n, 1e-9), "ill-formed K at t = {t}: {k:?}\nspec: {:?}", r.spec);
            let rho = rho_of(&s, t);
            prop_assert!(rho.iter().all(|v| (0.0..=1.0).contains(v)), "rho {rho:?} at {t}");
        }
        // The active-set QP judge at every breakpoint +- 1e-9 s as well.
        for &b in s.breakpoints() {
            for t in [b - 1e-9, b + 1e-9] {
                prop_assert!(qp_judge(&k_of(&s, t), s.n_rows(), n), "QP judge: ill-formed K at t = {t}");
            }
        }
    }

    /// Lipschitz constants the profiles promise (crate docs): entrywise |dK/dt| <= 4 sigma'/tau
    /// (Rotate), <= 2 sigma'/tau (Linear), |d rho/dt| <= sigma'/tau; Jump is constant between
    /// breakpoints. Checked on chords of 1 ms (mean value theorem), across intervals without an
    /// instant (tau = 0) event or a Jump switch; tolerance 1e-9.
    #[test]
    fn lipschitz_as_promised(seed in any::<u64>(), n in 2_usize..=4, n_events in 1_usize..=5, m in 0_usize..3) {
        let method = [TransitionMethod::Rotate, TransitionMethod::Linear, TransitionMethod::Jump][m];
        let r = random_schedule(seed, n, n_events, method);
        let s = Schedule::new(&r.spec).unwrap();
        let (rate, _) = rate_bound(&r.spec);
        let k_bound = match method { TransitionMethod::Rotate => 4.0 * rate, TransitionMethod::Linear => 2.0 * rate, _ => 0.0 };
        let instants: Vec<f64> = r.spec.events.iter().filter(|e| e.tau == 0.0 || method == TransitionMethod::Jump).map(|e| e.time).collect();
        let h = 1e-3;
        let mut t = -0.5;
        while t <= r.settled + 1.0 {
            let jumps_inside = instants.iter().any(|&ti| ti > t && ti <= t + h);
            if !jumps_inside {
                let (k0, k1) = (k_of(&s, t), k_of(&s, t + h));
                let slope = k0.iter().zip(&k1).map(|(a, b)| (b - a).abs() / h).fold(0.0, f64::max);
                prop_assert!(slope <= k_bound + 1e-9, "|dK/dt| = {slope} > {k_bound} at t = {t}");
                let instant_rho = r.spec.events.iter().any(|e| e.tau == 0.0 && e.time > t && e.time <= t + h);
                if !instant_rho {
                    let (r0, r1) = (rho_of(&s, t), rho_of(&s, t + h));
                    let slope = r0.iter().zip(&r1).map(|(a, b)| (b - a).abs() / h).fold(0.0, f64::max);
                    prop_assert!(slope <= rate + 1e-9, "|drho/dt| = {slope} > {rate} at t = {t}");
                }
            }
            t += h;
        }
    }

    /// After the last transition every method rests on the stack the generator simulated:
    /// K rows [1, -1/kappa] / [-1/kappa, 1] / [-1, -1] and rho = presence.
    #[test]
    fn rests_on_the_final_stack(seed in any::<u64>(), n in 2_usize..=5, n_events in 1_usize..=6, m in 0_usize..3) {
        let method = [TransitionMethod::Rotate, TransitionMethod::Linear, TransitionMethod::Jump][m];
        let r = random_schedule(seed, n, n_events, method);
        let s = Schedule::new(&r.spec).unwrap();
        let t = r.settled + 0.5;
        let (k, rho) = (k_of(&s, t), rho_of(&s, t));
        let inv = 1.0 / r.spec.kappa;
        for (row, &(i, j)) in s.pairs().iter().enumerate() {
            let expected = match (r.final_levels[i], r.final_levels[j]) {
                (Some(a), Some(b)) if a < b => [1.0, -inv],
                (Some(a), Some(b)) if a > b => [-inv, 1.0],
                _ => [-1.0, -1.0],
            };
            let got = [k[row * n + i], k[row * n + j]];
            prop_assert!((got[0] - expected[0]).abs() < 1e-12 && (got[1] - expected[1]).abs() < 1e-12, "pair ({i},{j}): {got:?} vs {expected:?}");
            prop_assert_eq!(k.iter().enumerate().filter(|(c, v)| c / n == row && **v != 0.0).count(), 2);
        }
        for (task, level) in r.final_levels.iter().enumerate() {
            prop_assert_eq!(rho[task], if level.is_some() { 1.0 } else { 0.0 });
        }
    }

    /// Steady spans, what a controller may skip reading over: each contains its `t`, and at its
    /// start, its middle, just inside its end and at every sample time inside it, `K` and `rho`
    /// are the bits they are at `t`. Spans exist before the first event and after the last
    /// transition (there the last one never ends). Sampled on a 5 ms grid and at every
    /// breakpoint +- 1e-9 s.
    #[test]
    fn steady_spans_hold_the_same_bits(seed in any::<u64>(), n in 2_usize..=4, n_events in 1_usize..=5, m in 0_usize..3) {
        let method = [TransitionMethod::Rotate, TransitionMethod::Linear, TransitionMethod::Jump][m];
        let r = random_schedule(seed, n, n_events, method);
        let s = Schedule::new(&r.spec).unwrap();
        let bits = |v: Vec<f64>| -> Vec<u64> { v.iter().map(|x| x.to_bits()).collect() };
        let ts = sample_times(&s, r.settled, 5e-3, 1e-9);
        let first_event = r.spec.events.iter().map(|e| e.time).fold(f64::INFINITY, f64::min);
        for &t in &ts {
            let Some(span) = s.steady_span(t) else {
                prop_assert!(t >= first_event && t <= r.settled, "no span at t = {t}, outside every transition");
                continue;
            };
            prop_assert!(span.contains(&t), "{span:?} does not contain {t}");
            let (k, rho) = (bits(k_of(&s, t)), bits(rho_of(&s, t)));
            let lo = if span.start.is_finite() { span.start } else { t - 10.0 };
            let hi = if span.end.is_finite() { span.end } else { t + 10.0 };
            let probes = [lo, 0.5 * (lo + hi), hi - 1e-9 * (1.0 + hi.abs())];
            for u in probes.into_iter().chain(ts.iter().copied()).filter(|u| span.contains(u)) {
                prop_assert_eq!(&bits(k_of(&s, u)), &k, "K at {} differs from K at {} in {:?}", u, t, span);
                prop_assert_eq!(&bits(rho_of(&s, u)), &rho, "rho at {} differs from rho at {} in {:?}", u, t, span);
            }
            if t > r.settled {
                prop_assert_eq!(span.end, f64::INFINITY);
            }
        }
    }
}

// ---------------------------------------------------------------------------------------------
// The live schedule: events pushed while it is read.

use priority::{Event, LiveSchedule, PriorityError, Profile, Slot, Stack, TaskSet};
use test_kit::SplitMix64;

fn live_k(s: &impl Prioritization, t: f64) -> Vec<f64> {
    let mut k = vec![0.0; s.n_rows() * s.n_tasks()];
    s.k_at(t, &mut k);
    k
}

fn live_rho(s: &impl Prioritization, t: f64) -> Vec<f64> {
    let mut rho = vec![0.0; s.n_tasks()];
    s.rho_at(t, &mut rho);
    rho
}

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

/// `spec`'s events with every time and `tau` scaled by `scale`, so that events land at arbitrary
/// real times (the generator draws them on a 10 ms grid).
fn rescaled(spec: &priority::ScheduleSpec, scale: f64) -> priority::ScheduleSpec {
    let mut spec = spec.clone();
    for e in &mut spec.events {
        e.time *= scale;
        e.tau *= scale;
    }
    spec
}

/// A random event that fits `stack` (tasks `names`), at `time`, with a random tau and profile.
fn random_live_event(rng: &mut SplitMix64, stack: &Stack, names: &[String], time: f64) -> Event {
    let tau = [0.0, 0.05, 0.3, 0.8, 1.5][(rng.next_u64() % 5) as usize] * rng.uniform(0.5, 1.5);
    let profile =
        [Profile::Linear, Profile::Smoothstep, Profile::Quintic][(rng.next_u64() % 3) as usize];
    let n = names.len();
    let present: Vec<usize> = (0..n).filter(|&t| stack.contains(t)).collect();
    let absent: Vec<usize> = (0..n).filter(|&t| !stack.contains(t)).collect();
    let pick = |rng: &mut SplitMix64, from: &[usize]| from[(rng.next_u64() as usize) % from.len()];
    let n_levels = stack.levels().len();
    let slot = |rng: &mut SplitMix64, n_levels: usize| match rng.next_u64() % 3 {
        0 if n_levels > 0 => Slot::Join((rng.next_u64() as usize) % n_levels),
        1 => Slot::NewLevel((rng.next_u64() as usize) % (n_levels + 1)),
        _ => Slot::Bottom,
    };
    match rng.next_u64() % 4 {
        0 if !absent.is_empty() => {
            let t = pick(rng, &absent);
            Event::insert(time, tau, profile, names[t].clone(), slot(rng, n_levels))
        }
        1 if !present.is_empty() => {
            Event::remove(time, tau, profile, names[pick(rng, &present)].clone())
        }
        2 if present.len() >= 2 => {
            let a = pick(rng, &present);
            let others: Vec<usize> = present.iter().copied().filter(|&x| x != a).collect();
            Event::swap(
                time,
                tau,
                profile,
                names[a].clone(),
                names[pick(rng, &others)].clone(),
            )
        }
        _ if !present.is_empty() => {
            let t = pick(rng, &present);
            // The slot refers to the stack with the task taken out.
            let alone = stack.levels().iter().any(|l| l.len() == 1 && l[0] == t);
            let s = slot(rng, n_levels - usize::from(alone));
            Event::relocate(time, tau, profile, names[t].clone(), s)
        }
        _ => Event::insert(
            time,
            tau,
            profile,
            names[pick(rng, &absent)].clone(),
            Slot::Bottom,
        ),
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, failure_persistence: None, rng_seed: proptest::test_runner::RngSeed::Fixed(0x5eed_0019), ..ProptestConfig::default() })]

    /// Fed a schedule's events in time order, each pushed just before the first read past its
    /// time, a live schedule reads the same bits of `K`, `rho` and the same steady spans as the
    /// precomputed one, on a 1 ms grid and at every breakpoint +- 1e-9 s, for every method.
    #[test]
    fn live_reads_what_the_precomputed_schedule_reads(seed in any::<u64>(), n in 2_usize..=5, n_events in 1_usize..=6, m in 0_usize..3, scale in 0.3..1.7_f64) {
        let method = [TransitionMethod::Rotate, TransitionMethod::Linear, TransitionMethod::Jump][m];
        let r = random_schedule(seed, n, n_events, method);
        let spec = rescaled(&r.spec, scale);
        let s = Schedule::new(&spec).unwrap();
        // Built for the schedule's deepest stack, so that both cap kappa alike.
        let mut live = LiveSchedule::with_max_levels(spec.tasks.clone(), &spec.initial, spec.kappa, s.depth(), method, spec.insertion_form).unwrap();
        let mut ts: Vec<f64> = (0..).map(|i| 1e-3 * f64::from(i)).take_while(|&t| t <= r.settled * scale + 0.5).collect();
        for &b in s.breakpoints() {
            ts.extend([b - 1e-9, b, b + 1e-9]);
        }
        ts.retain(|t| *t >= 0.0);
        ts.sort_by(f64::total_cmp);
        let mut next = 0;
        let mut peak_segments = 0;
        for &t in &ts {
            while next < spec.events.len() && spec.events[next].time <= t {
                live.push(spec.events[next].clone()).unwrap();
                next += 1;
            }
            peak_segments = peak_segments.max(live.n_segments());
            prop_assert_eq!(bits(&live_k(&live, t)), bits(&live_k(&s, t)), "K at t = {}", t);
            prop_assert_eq!(bits(&live_rho(&live, t)), bits(&live_rho(&s, t)), "rho at t = {}", t);
            // A live schedule cannot know the events still to come: its span may reach further,
            // never less far, and is the same once every event is in.
            match (live.steady_span(t), s.steady_span(t)) {
                (Some(l), Some(p)) if next < spec.events.len() => prop_assert!(l.start == p.start && l.end >= p.end, "span at t = {}: {:?} vs {:?}", t, l, p),
                (l, p) if next < spec.events.len() => prop_assert!(l.is_none() && p.is_none(), "span at t = {}: {:?} vs {:?}", t, l, p),
                (l, p) => prop_assert_eq!(l, p, "span at t = {}", t),
            }
        }
        prop_assert_eq!(next, spec.events.len());
        for (task, level) in r.final_levels.iter().enumerate() {
            prop_assert_eq!(live.stack().level_of(task), *level);
        }
        // Old segments are dropped: at most the transitions in flight are held (3 timelines,
        // each at most 4 segments per event still running, plus the first).
        prop_assert!(peak_segments <= 3 * (1 + 4 * spec.events.len()));
    }

    /// Events arriving online, at any time (often during other transitions, sometimes at the very
    /// instant just read), each drawn to fit the stack the earlier ones lead to: under `Rotate`,
    /// `K` is well-formed (independent Bellman-Ford judge) at every 1 ms read and at every pending
    /// breakpoint +- 1e-9 s, `rho` stays in [0, 1], and memory stays bounded over 20 s of reads
    /// with hundreds of events.
    #[test]
    fn live_rotate_is_well_formed_whatever_arrives_when(seed in any::<u64>(), n in 2_usize..=5, rate in 2.0..40.0_f64) {
        let mut rng = SplitMix64::new(seed);
        let names: Vec<String> = (0..n).map(|i| format!("t{i}")).collect();
        let kappa = [1.5, 3.0, 10.0, 30.0][(rng.next_u64() % 4) as usize];
        let initial: Vec<Vec<String>> = names.iter().take(n - 1).map(|x| vec![x.clone()]).collect();
        let mut live = LiveSchedule::new(TaskSet::new(names.clone()).unwrap(), &initial, kappa, TransitionMethod::Rotate, priority::InsertionForm::Inert).unwrap();
        let dt = 1e-3;
        let (mut pushed, mut max_segments) = (0, 0);
        for step in 0..20_000 {
            let t = f64::from(step) * dt;
            // About `rate` events per second; sometimes two at one instant.
            while rng.unit() < rate * dt * if pushed % 7 == 3 { 20.0 } else { 1.0 } {
                let now = t.max(live.earliest_event_time());
                let at = if rng.unit() < 0.5 { now } else { now + rng.uniform(0.0, dt) };
                let event = random_live_event(&mut rng, live.stack(), &names, at);
                live.push(event.clone()).unwrap_or_else(|e| panic!("{event:?}: {e}"));
                pushed += 1;
                for b in live.breakpoints().into_iter().filter(|&b| b > t) {
                    for probe in [b - 1e-9, b + 1e-9] {
                        let mut k = vec![0.0; live.n_rows() * n];
                        // Read a copy: probing must not move the live schedule's clock.
                        live.clone().k_at(probe, &mut k);
                        prop_assert!(pairwise_judge(&k, live.n_rows(), n, 1e-9), "ill-formed K at {probe}: {k:?}");
                    }
                }
                if rng.unit() < 0.5 { break; }
            }
            let k = live_k(&live, t);
            prop_assert!(pairwise_judge(&k, live.n_rows(), n, 1e-9), "ill-formed K at t = {t}: {k:?}");
            let rho = live_rho(&live, t);
            prop_assert!(rho.iter().all(|v| (0.0..=1.0).contains(v)), "rho {rho:?} at {t}");
            max_segments = max_segments.max(live.n_segments());
        }
        prop_assert!(pushed > 30, "only {pushed} events");
        prop_assert!(max_segments <= 3 * (1 + 4 * 64), "{max_segments} segments held after {pushed} events");
    }
}

/// The past cannot change, and a refused event changes nothing.
#[test]
fn live_refuses_the_past_and_bad_events_without_changing_anything() {
    let tasks = TaskSet::new(["a", "b", "c"]).unwrap();
    let mut live = LiveSchedule::new(
        tasks,
        &[["a"], ["b"]],
        10.0,
        TransitionMethod::Rotate,
        priority::InsertionForm::Inert,
    )
    .unwrap();
    live.push(Event::swap(1.0, 1.0, Profile::Smoothstep, "a", "b"))
        .unwrap();
    let before = (live_k(&live.clone(), 3.0), live.breakpoints());
    // A read at 1.5 s (during the swap) fixes the past up to 1.5 s.
    let _ = live_k(&live, 1.5);
    let refused = [
        (
            Event::remove(1.2, 0.5, Profile::Linear, "a"),
            "before t = 1.5 s (the last time read)",
        ),
        (
            Event::remove(-1.0, 0.5, Profile::Linear, "a"),
            "time must be finite and >= 0 s",
        ),
        (
            Event::remove(2.0, f64::NAN, Profile::Linear, "a"),
            "tau must be finite",
        ),
        (
            Event::remove(2.0, 0.5, Profile::Linear, "c"),
            "task 'c' is not in the stack",
        ),
        (
            Event::insert(2.0, 0.5, Profile::Linear, "a", Slot::Bottom),
            "task 'a' is already in the stack",
        ),
        (
            Event::insert(2.0, 0.5, Profile::Linear, "c", Slot::Join(5)),
            "level 5 does not exist",
        ),
        (
            Event::swap(2.0, 0.5, Profile::Linear, "a", "zz"),
            "unknown task 'zz'",
        ),
    ];
    for (i, (event, words)) in refused.into_iter().enumerate() {
        let e = live.push(event).unwrap_err();
        let text = e.to_string();
        assert!(
            text.starts_with(&format!("pushed event {}", i + 1)),
            "{text}"
        );
        assert!(text.contains(words), "{text}");
        assert_eq!(
            (live_k(&live.clone(), 3.0), live.breakpoints()),
            before,
            "changed by {text}"
        );
    }
    // After an event at 2 s, one at 1.8 s is refused for that reason.
    live.push(Event::insert(2.0, 0.5, Profile::Linear, "c", Slot::Bottom))
        .unwrap();
    let e = live
        .push(Event::remove(1.8, 0.5, Profile::Linear, "c"))
        .unwrap_err();
    assert!(
        matches!(
            e,
            PriorityError::EventInPast {
                why: "the last event pushed",
                ..
            }
        ),
        "{e}"
    );
    // mark_read moves the earliest time as a read would; NaN is ignored.
    live.mark_read(f64::NAN);
    assert_eq!(live.earliest_event_time(), 2.0);
    live.mark_read(2.5);
    assert_eq!(live.earliest_event_time(), 2.5);
    assert!(live
        .push(Event::remove(2.4, 0.5, Profile::Linear, "c"))
        .is_err());
    live.push(Event::remove(2.5, 0.5, Profile::Linear, "c"))
        .unwrap();
}
